"""A `Document`: one version of one open file, compiled with the program it belongs to.

Every feature works on a `Document` (pure data), never on the server.

Which files make up a document's program: the document and what it imports;
and, for a recipe (a file of `step`s that declares no action), the blueprints
next to it (the other `.abpl` files of its directory that declare actions and
no steps), named first, as `abplc check blueprint.abpl recipe.abpl` would.
Texts of other open documents are read before the disk.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from ..diagnostics import codes
from ..diagnostics.span import SourceFile
from ..syntax.source_text import MAX_SOURCE_BYTES, SourceError
from ..driver import CompileResult, compile_paths
from ..semantics.imports import ParseCache, read_disk



def _starts_a_line(text: str, word: str) -> bool:
    """Whether some line of `text` starts with the keyword `word` (after blanks).

    `str.find` for the word, then a look at its line: a multi-line regular expression
    tries every position of the text (≈ 8 ms on a 2,000-line document, on every keystroke)."""
    at = text.find(word)
    while at >= 0:
        end = at + len(word)
        line = text.rfind("\n", 0, at) + 1
        if (not text[line:at].strip(" \t\r\f\v")
                and (end == len(text) or not (text[end].isalnum() or text[end] == "_"))):
            return True
        at = text.find(word, end)
    return False


@dataclass(frozen=True)
class Document:
    uri: str
    path: str
    version: int
    text: str
    result: CompileResult
    companions: tuple[str, ...] = ()  # blueprints compiled with a recipe

    @property
    def source(self) -> SourceFile:
        return self.result.sources.get(self.path) or SourceFile(self.path, self.text)

    @property
    def module(self):
        return next((m for m in self.result.modules if m.path == self.path), None)

    @property
    def program(self):
        return self.result.program

    @property
    def index(self):
        return self.result.index

    @property
    def too_large(self) -> bool:
        """Over the size limit: compiled to its one diagnostic (E0604), never read by a feature."""
        return any(d.code == codes.FILE_TOO_LARGE and d.span.file == self.path for d in self.result.diagnostics)


def is_recipe(text: str) -> bool:
    return _starts_a_line(text, "step") and not _starts_a_line(text, "action")


def companions(path: str, text: str, read: Callable[[str], str]) -> tuple[str, ...]:
    """The blueprints a recipe is checked against (none for any other file)."""
    if not is_recipe(text):
        return ()
    folder = os.path.dirname(path)
    try:
        names = sorted(n for n in os.listdir(folder) if n.endswith(".abpl"))
    except OSError:
        return ()
    found = []
    for name in names:
        other = os.path.join(folder, name)
        if other == path or not os.path.isfile(other):  # not a FIFO: reading it would wait forever
            continue
        try:
            body = read(other)
        except (OSError, SourceError):  # unreadable, too large or not UTF-8: not a blueprint to use
            continue
        if _starts_a_line(body, "action") and not _starts_a_line(body, "step"):
            found.append(other)
    return tuple(found)


def _within_limit(text: str) -> str:
    """An open document's text, held to the size limit of files on disk (E0604, not a compilation
    that would keep the server busy for minutes)."""
    if len(text) > MAX_SOURCE_BYTES // 4 and len(text.encode("utf-8")) > MAX_SOURCE_BYTES:
        raise SourceError(f"the document is larger than {MAX_SOURCE_BYTES // (1024 * 1024)} MiB, the largest source "
                          "file abplc reads", too_large=True)
    return text


def analyse(uri: str, path: str, version: int, text: str, overlay: Mapping[str, str] | None = None,
            parse_cache: ParseCache | None = None) -> Document:
    """Compile one version of a document. With `parse_cache` (the workspace's: path → last parse),
    unchanged files are not parsed again and changed ones are parsed incrementally."""
    files = dict(overlay or {})
    files[path] = text

    def read(p: str) -> str:
        key = p if p in files else os.path.normpath(os.path.abspath(p))
        if key in files:
            return _within_limit(files[key])
        return read_disk(p)

    with_files = companions(path, text, read)
    result = compile_paths(list(with_files) + [path], read=read, parse_cache=parse_cache)
    return Document(uri, path, version, text, result, with_files)
