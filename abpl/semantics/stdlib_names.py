"""Which standard module declares a name: for "did you forget `import assembly;`?" hints."""

from __future__ import annotations

import functools

from ..diagnostics.suggest import did_you_mean
from ..syntax import ast
from ..syntax.parser import parse


@functools.lru_cache(maxsize=1)
def stdlib_declarations() -> dict[tuple[str, str], str]:
    """(kind, name) → the standard module declaring it; kind is "type" or "action"."""
    from .imports import read_disk, stdlib_dir

    out: dict[tuple[str, str], str] = {}
    for path in sorted(stdlib_dir().glob("*.abpl")):
        for item in parse(read_disk(str(path)), str(path)).module.items:
            if isinstance(item, ast.TypeDecl):
                out.setdefault(("type", item.name.name), path.stem)
            elif isinstance(item, ast.ActionDecl):
                out.setdefault(("action", item.name.name), path.stem)
    return out


def import_hint(kind: str, name: str) -> str | None:
    """`add `import assembly;`…` if a standard module declares `name`, else None."""
    module = stdlib_declarations().get((kind, name))
    if module is None:
        return None
    return f"the {kind} `{name}` is declared in the standard module `{module}`: add `import {module};` at the top of the file"


def unknown_name_help(kind: str, name: str, candidates) -> str | None:
    """The help for an unknown type or action: the missing import, else the closest name."""
    return import_hint(kind, name) or did_you_mean(name, candidates)
