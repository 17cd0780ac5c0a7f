"""Loading the packaged grammar (grammars/abpl.lark, shipped as abpl.grammars)."""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

import lark


def grammar_text() -> str:
    try:
        return resources.files("abpl.grammars").joinpath("abpl.lark").read_text(encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError):  # running from a source tree
        return (Path(__file__).resolve().parents[2] / "grammars" / "abpl.lark").read_text(encoding="utf-8")


@functools.lru_cache(maxsize=1)
def lalr_parser() -> lark.Lark:
    """The LALR(1) parser. Built once per process; it holds no per-parse state."""
    return lark.Lark(
        grammar_text(),
        parser="lalr",
        lexer="basic",
        propagate_positions=True,
        maybe_placeholders=True,
        cache=False,
    )


# Terminals as a user would name them in an error message.
TERMINAL_NAMES = {
    "NAME": "an identifier",
    "INT": "an integer",
    "STRING": "a string",
    "COMPARE": "`==` or `!=`",
    "TRUE": "`True`",
    "FALSE": "`False`",
    "NONE": "`None`",
    "PRE": "`pre`",
    "POST": "`post`",
    "$END": "end of file",
    "BAD_CHAR": "a character",
}


@functools.lru_cache(maxsize=None)
def describe_terminal(name: str) -> str:
    if name in TERMINAL_NAMES:
        return TERMINAL_NAMES[name]
    for term in lalr_parser().terminals:
        if term.name == name and term.pattern.type == "str":
            return f"`{term.pattern.value}`"
    return name.lower()
