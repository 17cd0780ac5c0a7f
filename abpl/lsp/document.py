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

from ..diagnostics.span import SourceFile
from ..syntax.source_text import SourceError
from ..driver import CompileResult, compile_paths
from ..semantics.imports import ParseCache, read_disk

_STEP = re.compile(r"^\s*step\b", re.MULTILINE)
_ACTION = re.compile(r"^\s*action\b", re.MULTILINE)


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


def is_recipe(text: str) -> bool:
    return bool(_STEP.search(text)) and not _ACTION.search(text)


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
        if _ACTION.search(body) and not _STEP.search(body):
            found.append(other)
    return tuple(found)


def analyse(uri: str, path: str, version: int, text: str, overlay: Mapping[str, str] | None = None,
            parse_cache: ParseCache | None = None) -> Document:
    """Compile one version of a document. With `parse_cache` (the workspace's: path → last parse),
    unchanged files are not parsed again and changed ones are parsed incrementally."""
    files = dict(overlay or {})
    files[path] = text

    def read(p: str) -> str:
        if p in files:
            return files[p]
        key = os.path.normpath(os.path.abspath(p))
        if key in files:
            return files[key]
        return read_disk(p)

    with_files = companions(path, text, read)
    result = compile_paths(list(with_files) + [path], read=read, parse_cache=parse_cache)
    return Document(uri, path, version, text, result, with_files)
