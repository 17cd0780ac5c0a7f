"""`abplc lsp`: the language server, over stdio (or TCP, for debugging)."""

from __future__ import annotations

import argparse
import logging
import sys


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("lsp", help="run the ABPL language server (LSP over stdio)",
                                   description="Run the ABPL language server. Editors start it and talk LSP over stdio.")
    parser.add_argument("--tcp", type=int, metavar="PORT", default=None, help="listen on 127.0.0.1:PORT instead of stdio")
    parser.add_argument("--log-file", default=None, help="write the server's log to this file")
    parser.set_defaults(run=run)
    return parser


def run(args) -> int:
    from ..lsp.server import create_server

    handlers = [logging.FileHandler(args.log_file)] if getattr(args, "log_file", None) else [logging.StreamHandler(sys.stderr)]
    logging.basicConfig(level=logging.INFO if getattr(args, "log_file", None) else logging.WARNING, handlers=handlers)
    server = create_server()
    if getattr(args, "tcp", None):
        server.start_tcp("127.0.0.1", args.tcp)
    else:
        server.start_io()
    return 0


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="abplc")
    sub = parser.add_subparsers(dest="command")
    register(sub)
    args = parser.parse_args(["lsp", *argv])
    return run(args)
