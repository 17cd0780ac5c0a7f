"""The server's input loop: bytes → frames (`framing`) → messages (`messages`) → the protocol.

It replaces pygls' own loop, which leaves unanswered a request it cannot read (bad JSON,
parameters of the wrong type, an array), drops the framing on a bad header, and whose
stdin reader thread keeps the process alive after `exit`. Here every frame is
accounted for: dispatched, answered with an error, or logged as dropped.
"""

from __future__ import annotations

import asyncio
import io
import logging
import os
import threading
from collections.abc import AsyncIterator
from typing import BinaryIO

from lsprotocol.types import ErrorCodes

from .framing import Body, Frame, FrameParser, MissingLength, Skipped, TooLarge
from .messages import Decoded, Dropped, Message, Reply, decode
from .protocol import AbplProtocol

log = logging.getLogger("abpl.lsp")

CHUNK = 64 * 1024


async def serve(chunks: AsyncIterator[bytes], protocol: AbplProtocol, parser: FrameParser | None = None) -> None:
    """Read until the end of the stream (or until `exit` raises SystemExit)."""
    parser = parser or FrameParser()
    async for data in chunks:
        for frame in parser.feed(data):
            deliver(frame, protocol)
    for frame in parser.finish():
        deliver(frame, protocol)


def deliver(frame: Frame, protocol: AbplProtocol) -> None:
    if isinstance(frame, Body):
        for item in decode(frame.data):
            dispatch(item, protocol)
    elif isinstance(frame, TooLarge):
        protocol.send_error(Reply(None, ErrorCodes.InvalidRequest,
                                  f"a message of {frame.length} bytes is over the limit of {frame.limit} bytes; it was skipped"))
    elif isinstance(frame, MissingLength):
        protocol.send_error(Reply(None, ErrorCodes.ParseError, "a message without a Content-Length header was skipped"))
    elif isinstance(frame, Skipped):
        log.warning("skipped %d bytes outside any message", frame.size)


def dispatch(item: Decoded, protocol: AbplProtocol) -> None:
    if isinstance(item, Reply):
        protocol.send_error(item)
    elif isinstance(item, Dropped):
        protocol.drop(item)
    elif isinstance(item, Message):
        try:
            protocol.receive(item)
        except (SystemExit, BrokenPipeError, ConnectionError):
            raise
        except Exception:  # a bug in the server: answer it as one, and go on with the next message
            log.exception("handling %s %s failed", item.kind, item.method)
            if item.kind == "request":
                protocol.send_error(Reply(item.id, ErrorCodes.InternalError,
                                          f"internal error in abplc lsp while handling `{item.method}` (see the server's log)"))


async def stdin_chunks(stream: BinaryIO) -> AsyncIterator[bytes]:
    """The chunks of a binary stream as they arrive, read by a daemon thread (which never
    keeps the process alive: `exit` ends the server even while the thread waits for input).

    A stream with a file descriptor is read with `os.read`: a thread blocked inside the
    buffered reader would hold its lock, which the interpreter takes again when it exits."""
    loop = asyncio.get_running_loop()
    queue: asyncio.Queue[bytes] = asyncio.Queue()
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, io.UnsupportedOperation):
        fd = None

    def pump() -> None:
        while True:
            try:
                data = os.read(fd, CHUNK) if fd is not None else stream.read(CHUNK)
            except (OSError, ValueError):
                data = b""
            try:
                loop.call_soon_threadsafe(queue.put_nowait, data)
            except RuntimeError:  # the loop is closed: the server has stopped
                return
            if not data:
                return

    threading.Thread(target=pump, name="abpl-lsp-stdin", daemon=True).start()
    while data := await queue.get():
        yield data


async def stream_chunks(reader: asyncio.StreamReader) -> AsyncIterator[bytes]:
    while data := await reader.read(CHUNK):
        yield data
