"""Open documents: their texts and versions, incremental edits, compiled snapshots, debouncing.

Each file's last parse is kept (`Workspace.parses`): a new version of a document is parsed
incrementally from it, and the files it imports (the standard library) are not parsed again
while their text is unchanged (the cache is keyed by path and checked against the text read).

`Workspace.snapshot(uri)` always answers for the latest version of a document
(compiling it if it changed since the last compilation), so no request is ever
answered from an older text. Diagnostics are published from a debounced task
that checks, before publishing, that its version is still the latest.
"""

from __future__ import annotations

import asyncio
import os
import stat
from collections.abc import Awaitable, Callable, Iterable
from dataclasses import dataclass


from ..syntax.parser import ParseResult, parse
from ..syntax.source_text import SourceError, read_source
from .convert import path_of, text_offset
from .document import Document, analyse


@dataclass
class OpenFile:
    uri: str
    path: str
    version: int
    text: str


def apply_change(text: str, change) -> str:
    """One `TextDocumentContentChangeEvent` applied to a text (a range, or the whole text)."""
    rng = getattr(change, "range", None)
    if rng is None:
        return change.text
    start = text_offset(text, rng.start)
    end = text_offset(text, rng.end)
    if end < start:
        start, end = end, start
    return text[:start] + change.text + text[end:]


class Workspace:
    def __init__(self) -> None:
        self.files: dict[str, OpenFile] = {}
        self.snapshots: dict[str, Document] = {}
        self.roots: list[str] = []
        self.parses: dict[str, ParseResult] = {}  # path → last parse of that text (see module doc)

    # ------------------------------------------------------------ texts
    def open(self, uri: str, version: int, text: str) -> None:
        self.files[uri] = OpenFile(uri, path_of(uri), version, text)
        self.invalidate(self.files[uri].path)

    def change(self, uri: str, version: int, changes: Iterable) -> None:
        f = self.files.get(uri)
        if f is None:
            return
        text = f.text
        for change in changes:
            text = apply_change(text, change)
        f.text, f.version = text, version
        self.invalidate(f.path)

    def close(self, uri: str) -> None:
        f = self.files.pop(uri, None)
        self.snapshots.pop(uri, None)
        if f is not None:
            self.parses.pop(f.path, None)
            self.invalidate(f.path)

    def invalidate(self, path: str | None = None) -> None:
        """Forget the snapshots that read `path` (all of them if None): they are compiled again when asked for."""
        for uri, doc in list(self.snapshots.items()):
            if path is None or doc.path == path or path in doc.result.sources or path in doc.companions:
                del self.snapshots[uri]

    def version(self, uri: str) -> int | None:
        f = self.files.get(uri)
        return f.version if f else None

    def overlay(self) -> dict[str, str]:
        return {f.path: f.text for f in self.files.values()}

    # ------------------------------------------------------------ snapshots
    def snapshot(self, uri: str) -> Document | None:
        """The compiled latest version of an open document (None if it is not open)."""
        f = self.files.get(uri)
        if f is None:
            return None
        doc = self.snapshots.get(uri)
        if doc is not None and doc.version == f.version and doc.text == f.text:
            return doc
        doc = analyse(uri, f.path, f.version, f.text, self.overlay(), self.parses)
        self.snapshots[uri] = doc
        return doc

    def documents(self) -> list[Document]:
        return [d for d in (self.snapshot(u) for u in sorted(self.files)) if d is not None]

    def dependents(self, uri: str) -> list[str]:
        """Other open documents whose program includes this one (to re-check them after it changes).

        Call before changing `uri`: it reads the programs of the current snapshots."""
        path = self.files[uri].path if uri in self.files else path_of(uri)
        out = []
        for other, doc in sorted(self.snapshots.items()):
            if other != uri and (path in doc.result.sources or path in doc.companions):
                out.append(other)
        return out


class Debouncer:
    """Runs the last job scheduled for a key once no other was scheduled for `delay` seconds."""

    def __init__(self, delay: float) -> None:
        self.delay = delay
        self.pending: dict[str, asyncio.Task] = {}

    def schedule(self, key: str, job: Callable[[], Awaitable[None]]) -> None:
        old = self.pending.pop(key, None)
        if old is not None:
            old.cancel()

        async def run() -> None:
            await asyncio.sleep(self.delay)
            if self.pending.get(key) is task:
                del self.pending[key]
            await job()

        task = asyncio.ensure_future(run())
        self.pending[key] = task

    def cancel(self, key: str) -> None:
        old = self.pending.pop(key, None)
        if old is not None:
            old.cancel()


_SKIP_DIRS = frozenset({".git", ".venv", "venv", "node_modules", "__pycache__", ".hypothesis", ".pytest_cache"})


class FileIndex:
    """The `.abpl` files under the workspace folders, parsed once per modification (for workspace symbols).

    The walk is bounded (files found, folders visited): a workspace folder such as `/` or a
    home directory must not keep the server busy walking the disk."""

    def __init__(self, limit: int = 2000, max_folders: int = 5000) -> None:
        self.limit = limit
        self.max_folders = max_folders
        self.cache: dict[str, tuple[float, object]] = {}

    def files(self, roots: Iterable[str]) -> list[str]:
        out: list[str] = []
        visited = 0
        for root in roots:
            for folder, dirs, names in os.walk(root):
                visited += 1
                if visited > self.max_folders:
                    return out
                dirs[:] = sorted(d for d in dirs if d not in _SKIP_DIRS)
                for n in sorted(names):
                    if n.endswith(".abpl"):
                        out.append(os.path.normpath(os.path.join(folder, n)))
                        if len(out) >= self.limit:
                            return out
        return out

    def parsed(self, path: str):
        """(module, source) of a file on disk, or None if it cannot be read (or is not a regular
        file: opening a FIFO named `x.abpl` would wait for a writer forever)."""
        try:
            info = os.stat(path)
        except OSError:
            return None
        if not stat.S_ISREG(info.st_mode):
            return None
        mtime = info.st_mtime
        hit = self.cache.get(path)
        if hit is not None and hit[0] == mtime:
            return hit[1]
        try:
            result = parse(read_source(path), path)
        except (OSError, SourceError):
            return None
        value = (result.module, result.source)
        self.cache[path] = (mtime, value)
        return value
