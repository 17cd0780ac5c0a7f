"""Reading ABPL source text from bytes: size limit, UTF-8 (a byte-order mark is accepted).

`read_source(path)` returns the text of a file, or raises `SourceError`, which says
what is wrong and, for a byte that is not UTF-8, where: the file's text decoded with
replacement characters and the character offset of the bad byte, so that the
diagnostic can point at its line and column.

Only regular files and character devices are read (`open_source`): a named pipe
(FIFO), a socket or a block device is refused before anything is read, since
opening or reading one can block (a FIFO without a writer); a character device
such as /dev/zero is read up to the size limit.
"""

from __future__ import annotations

import errno
import os
import stat

MAX_SOURCE_BYTES = 32 * 1024 * 1024
"""The largest source file read (32 MiB): larger inputs are refused before they are
read whole (`abplc check /dev/zero` stops after MAX_SOURCE_BYTES + 1 bytes)."""

BOM = "\ufeff"
_CHUNK = 1 << 20


class SourceError(Exception):
    """A source file that cannot be used: `reason` (one line); for a decoding error, the
    text decoded with replacement characters and the offset of the bad character."""

    def __init__(self, reason: str, text: str | None = None, offset: int = 0, too_large: bool = False) -> None:
        super().__init__(reason)
        self.reason = reason
        self.text = text
        self.offset = offset
        self.too_large = too_large


def read_source(path: str, limit: int = MAX_SOURCE_BYTES) -> str:
    """The text of the file `path` (OSError if it cannot be opened or read)."""
    with open_source(path) as handle:
        data = read_limited(handle, limit)
    return decode_source(data)


STDIN = ("-", "/dev/stdin")
_REFUSED = ((stat.S_ISFIFO, "a named pipe (FIFO)"), (stat.S_ISSOCK, "a socket"), (stat.S_ISBLK, "a block device"))


def open_source(path: str):
    """A binary stream of the file `path`, opened without blocking: SourceError if it is
    not a regular file or a character device, IsADirectoryError for a directory, OSError
    if it cannot be opened. `-` and `/dev/stdin` are this process's standard input, whatever
    it is (a pipe there is what the user asked for)."""
    if path in STDIN:
        return os.fdopen(os.dup(0), "rb")
    _refuse(os.stat(path).st_mode, path)  # a socket cannot even be opened
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # a FIFO opens at once, without a writer
    try:
        _refuse(os.fstat(fd).st_mode, path)  # what was opened (it may have been replaced since)
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def _refuse(mode: int, path: str) -> None:
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), path)
    for test, what in _REFUSED:
        if test(mode):
            raise SourceError(f"it is {what}, not a regular file" + (" (`-` reads standard input)"
                                                                      if test is stat.S_ISFIFO else ""))


def read_limited(handle, limit: int = MAX_SOURCE_BYTES) -> bytes:
    """At most `limit` bytes of a binary stream; SourceError if there are more."""
    chunks: list[bytes] = []
    size = 0
    while True:
        chunk = handle.read(min(_CHUNK, limit + 1 - size))
        if not chunk:
            break
        chunks.append(chunk)
        size += len(chunk)
        if size > limit:
            raise SourceError(f"the file is larger than {limit // (1024 * 1024)} MiB, the largest source "
                              "file abplc reads", too_large=True)
    return b"".join(chunks)


def decode_source(data: bytes) -> str:
    """UTF-8 text without its byte-order mark; SourceError at the first byte that is not UTF-8."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        offset = len(data[: exc.start].decode("utf-8"))
        shown = data.decode("utf-8", errors="replace")
        if shown.startswith(BOM):
            shown, offset = shown[1:], offset - 1
        raise SourceError(f"not UTF-8 text: byte 0x{data[exc.start]:02x} cannot start or continue a character",
                          shown, offset) from None
    return text[1:] if text.startswith(BOM) else text
