"""Shrinking a failing generated program to a minimal one (delta debugging on its description).

`shrink(g, still_fails)` repeatedly tries the smaller variants of a GenProgram
(abpl.testing.generate) — every declaration, property, sub-object, initial
assignment, parameter, condition and effect deleted on its own, a base type
dropped, a group (or group parameter) made one smaller, a group of one made a
single object — keeps the first variant that still compiles cleanly and on which
`still_fails(program)` is true, and starts again, until no variant fails: the
result is 1-minimal with respect to these edits.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator

from ..driver import compile_text
from ..ir.model import Program
from .generate import GenProgram


ATOMIC = ("assigns",)  # tuples of (path, value) pairs: items are deleted, not shrunk


def _variants(value, atomic: bool = False) -> Iterator[object]:
    """Smaller versions of one value of the description (a dataclass, a tuple of items)."""
    if isinstance(value, tuple):
        for i in range(len(value)):
            yield value[:i] + value[i + 1:]
        if atomic:
            return
        for i, item in enumerate(value):
            for smaller in _variants(item):
                yield value[:i] + (smaller,) + value[i + 1:]
        return
    if dataclasses.is_dataclass(value):
        for f in dataclasses.fields(value):
            v = getattr(value, f.name)
            if f.name == "size" and isinstance(v, int):
                if v > 1:
                    yield dataclasses.replace(value, size=v - 1)
                continue
            if f.name == "base" and v is not None:
                yield dataclasses.replace(value, base=None)
                continue
            if isinstance(v, tuple):
                for smaller in _variants(v, f.name in ATOMIC):
                    yield dataclasses.replace(value, **{f.name: smaller})


def compiles(g: GenProgram) -> Program | None:
    result = compile_text(g.text(), f"shrink{g.seed}.abpl")
    return result.program if result.ok else None


def shrink(g: GenProgram, still_fails: Callable[[Program], bool], max_tries: int = 5_000) -> GenProgram:
    """A 1-minimal variant of g on which still_fails holds (g itself must fail)."""
    tries = 0
    progress = True
    while progress and tries < max_tries:
        progress = False
        for top in dataclasses.fields(g):
            if top.name == "seed":
                continue
            for smaller in _variants(getattr(g, top.name), top.name in ATOMIC):
                candidate = dataclasses.replace(g, **{top.name: smaller})
                if not candidate.goals:
                    continue  # a program without a goal has nothing to plan for
                tries += 1
                program = compiles(candidate)
                if program is not None and still_fails(program):
                    g = candidate
                    progress = True
                    break
                if tries >= max_tries:
                    break
            if progress or tries >= max_tries:
                break
    return g
