"""`abplc lsp`: the language server, over stdio (or TCP, for debugging)."""

from __future__ import annotations

import argparse

from ..lsp.main import add_arguments, serve


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("lsp", help="run the ABPL language server (LSP over stdio)",
                                   description="Run the ABPL language server. Editors start it and talk LSP over stdio.")
    add_arguments(parser)
    parser.set_defaults(run=run)
    return parser


def run(args) -> int:
    return serve(args.tcp, args.log_file)
