"""The base protocol's framing: a byte stream cut into message bodies (pure, no I/O).

A message is a header block (`Name: value` lines, each ended by CRLF; `Content-Length`
is required) and an empty line, then exactly `Content-Length` bytes of body. A
client that breaks this must not wedge the server, so the parser resynchronises
on the next `Content-Length` header whatever came before:

- lines that are not headers are skipped, and a `Content-Length` header is also
  recognised at the end of such a line (a body sent without headers, then the
  next message's header: they share a line);
- a header block without `Content-Length` yields `MissingLength`;
- a length above the limit yields `TooLarge`, and its bytes are not read as a body
  (the stream is searched for the next header instead, so a bogus length cannot
  swallow the messages after it);
- memory stays bounded: a line without an end is kept only up to `MAX_LINE` bytes.

Headers are matched case-insensitively and a bare LF ends a line as well as CRLF.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

MAX_BODY = 64 * 1024 * 1024  # bytes: far above any document the compiler accepts
MAX_LINE = 8 * 1024  # bytes: a header line is short; longer lines are skipped

_LENGTH = re.compile(rb"content-length[ \t]*:[ \t]*(\d{1,20})[ \t]*$", re.IGNORECASE)
_HEADER = re.compile(rb"^[A-Za-z0-9-]+[ \t]*:")


@dataclass(frozen=True)
class Body:
    data: bytes


@dataclass(frozen=True)
class TooLarge:
    length: int
    limit: int


@dataclass(frozen=True)
class MissingLength:
    headers: tuple[bytes, ...]


@dataclass(frozen=True)
class Skipped:
    """Bytes outside any message (reported once per run of them, for the log)."""

    size: int


Frame = Body | TooLarge | MissingLength | Skipped


class FrameParser:
    """Feed it bytes as they arrive; it returns the frames completed so far."""

    def __init__(self, max_body: int = MAX_BODY, max_line: int = MAX_LINE) -> None:
        self.max_body = max_body
        self.max_line = max_line
        self._buffer = bytearray()
        self._length: int | None = None  # Content-Length of the header block being read
        self._headers: list[bytes] = []
        self._body: int | None = None  # bytes of body still expected (None: reading headers)
        self._skipped = 0

    def feed(self, data: bytes) -> list[Frame]:
        self._buffer += data
        out: list[Frame] = []
        while True:
            if self._body is not None:
                if len(self._buffer) < self._body:
                    break
                body = bytes(self._buffer[: self._body])
                del self._buffer[: self._body]
                self._body = None
                out.append(Body(body))
                continue
            end = self._buffer.find(b"\n")
            if end < 0:
                if len(self._buffer) > self.max_line:  # no header is this long: skip, keep a tail
                    cut = len(self._buffer) - self.max_line // 2
                    self._skipped += cut
                    del self._buffer[:cut]
                break
            line = bytes(self._buffer[:end]).rstrip(b"\r")
            del self._buffer[: end + 1]
            self._line(line, end + 1, out)
        return out

    def _line(self, line: bytes, size: int, out: list[Frame]) -> None:
        if not line.strip():
            if self._length is not None:
                self._end_headers(out)
            elif self._headers:
                out.append(MissingLength(tuple(self._headers)))
                self._headers = []
            return  # else: a blank line between messages
        match = _LENGTH.search(line)
        if match is not None:
            if not _HEADER.match(line):  # junk before the header on the same line
                self._skipped += match.start()
                self._headers = []
            if self._skipped:
                out.append(Skipped(self._skipped))
                self._skipped = 0
            self._length = int(match.group(1))
            self._headers.append(line[match.start():])
        elif _HEADER.match(line):
            self._headers.append(line)
        else:
            self._skipped += size

    def _end_headers(self, out: list[Frame]) -> None:
        length = self._length
        assert length is not None
        self._length, self._headers = None, []
        if length > self.max_body:
            out.append(TooLarge(length, self.max_body))
        else:
            self._body = length

    def finish(self) -> list[Frame]:
        """At the end of the stream: what was left incomplete (for the log)."""
        out: list[Frame] = []
        left = len(self._buffer) + self._skipped
        if left or self._headers:
            out.append(Skipped(left + sum(len(h) for h in self._headers)))
        self._buffer.clear()
        self._headers, self._length, self._body, self._skipped = [], None, None, 0
        return out
