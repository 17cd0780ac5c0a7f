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
    parser = lark.Lark(
        grammar_text(),
        parser="lalr",
        lexer="basic",
        propagate_positions=True,
        maybe_placeholders=True,
        cache=True,  # lark pickles the built tables in the temp dir (keyed by grammar hash); a failure just rebuilds
    )
    install_fast_callbacks(parser)
    return parser


def lark_callbacks(parser: lark.Lark) -> dict:
    return parser.parser.parser.parser.callbacks


def install_fast_callbacks(parser: lark.Lark) -> None:
    """Replace lark's tree-building callbacks by equivalent, faster ones.

    Lark builds each node through a chain of wrappers (position propagation,
    child filtering, single-child expansion), a third of the front end's time.
    `_fast_callback` does the same in one function for this grammar's options
    (LALR, maybe_placeholders, propagate_positions, no ambiguity); the test
    suite checks that both build identical trees, positions included.
    """
    callbacks = lark_callbacks(parser)
    for rule in list(callbacks):
        callbacks[rule] = _fast_callback(rule)


def _fast_callback(rule):
    from lark import Token, Tree

    options = rule.options
    name = rule.alias or options.template_source or rule.origin.name
    expansion = rule.expansion
    empty = options.empty_indices
    if empty:
        s = "".join(str(int(b)) for b in empty)
        nones = [len(ones) for ones in s.split("0")]
    else:
        nones = [0] * (len(expansion) + 1)
    plan = []  # (index in the raw children, splice its children?, Nones before it)
    pending = 0
    for i, sym in enumerate(expansion):
        pending += nones[i]
        if options.keep_all_tokens or not (sym.is_term and sym.filter_out):
            plan.append((i, not sym.is_term and sym.name.startswith("_"), pending))
            pending = 0
    trailing = pending + nones[len(expansion)]
    expand1 = bool(options.expand1 and not rule.alias)
    plan = tuple(plan)

    def first_position(children):
        for c in children:
            if type(c) is Token or isinstance(c, Token):
                return c.line, c.column, c.start_pos
            if isinstance(c, Tree):
                m = c._meta
                if m is not None and not m.empty:
                    return m.line, m.column, m.start_pos
        return None

    def last_position(children):
        for c in reversed(children):
            if type(c) is Token or isinstance(c, Token):
                return c.end_line, c.end_column, c.end_pos
            if isinstance(c, Tree):
                m = c._meta
                if m is not None and not m.empty:
                    return m.end_line, m.end_column, m.end_pos
        return None

    def callback(children):
        filtered = []
        for i, splice, before in plan:
            if before:
                filtered.extend([None] * before)
            if splice:
                if filtered:
                    filtered.extend(children[i].children)
                else:
                    # left recursion (`item*`): grow the list in place, as lark does, or the
                    # parse would be quadratic (abpl/syntax/parser.py undoes this on recovery)
                    filtered = children[i].children
            else:
                filtered.append(children[i])
        if trailing:
            filtered.extend([None] * trailing)
        if expand1 and len(filtered) == 1:
            return filtered[0]  # `?rule`: the child itself, whose positions are already those of the rule
        tree = Tree(name, filtered)
        first = first_position(children)
        if first is not None:
            meta = tree.meta
            meta.line, meta.column, meta.start_pos = first
            meta.end_line, meta.end_column, meta.end_pos = last_position(children)
            meta.empty = False
        return tree

    return callback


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
