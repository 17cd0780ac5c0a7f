"""Starting the language server: its command-line options and logging (used by `abplc lsp`
and `python -m abpl.lsp`). The server talks to the editor over stdio; its log goes to
stderr (warnings) or to `--log-file` (everything from INFO up)."""

from __future__ import annotations

import argparse
import logging
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--tcp", type=_port, metavar="PORT", default=None, help="listen on 127.0.0.1:PORT instead of stdio")
    parser.add_argument("--log-file", default=None, help="write the server's log to this file")


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"a port is between 1 and 65535, not {port}")
    return port


def serve(tcp: int | None = None, log_file: str | None = None) -> int:
    """Run the server until the client says `exit` (or closes the connection); the exit code."""
    from .server import create_server

    try:
        handler: logging.Handler = logging.FileHandler(log_file) if log_file else logging.StreamHandler(sys.stderr)
    except OSError as exc:
        print(f"abplc lsp: cannot write the log file {log_file}: {exc.strerror}", file=sys.stderr)
        return 1
    logging.basicConfig(level=logging.INFO if log_file else logging.WARNING, handlers=[handler], force=True)
    # pygls logs every message it sends at INFO, and a warning for each $/cancelRequest of a
    # request already answered (editors send many): its errors only, unless there is a log file
    logging.getLogger("pygls").setLevel(logging.WARNING if log_file else logging.ERROR)
    server = create_server()
    return server.start_tcp("127.0.0.1", tcp) if tcp else server.start_io()


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m abpl.lsp", description="The ABPL language server (the same as `abplc lsp`).")
    add_arguments(parser)
    args = parser.parse_args(argv)
    return serve(args.tcp, args.log_file)
