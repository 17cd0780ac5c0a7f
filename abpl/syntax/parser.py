"""Parsing ABPL text into an AST, reporting every syntax error and recovering where it can.

The LALR parser is driven token by token (lark's interactive parser), so that
after an error we can (1) insert a missing `;`, or (2) skip tokens until the
parser accepts one again (panic mode), and go on to report later errors too.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from lark import Token, Tree
from lark.exceptions import UnexpectedToken

from ..diagnostics import codes
from ..diagnostics.diagnostic import Diagnostic, error
from ..diagnostics.span import SourceFile, Span
from . import ast
from .grammar import describe_terminal, lalr_parser
from .lexer import tokenize
from .transform import ToAst


@dataclass(frozen=True)
class ParseResult:
    module: ast.Module
    source: SourceFile
    diagnostics: tuple[Diagnostic, ...]


_CLOSERS = ("SEMICOLON", "RBRACE", "RPAR", "RSQB")
# What to invent, in order of preference, to bring a truncated text to an end.
_COMPLETIONS = _CLOSERS + ("NONE", "EQUAL", "COMPARE", "LBRACE", "NAME", "INT")


MAX_NESTING = 64
"""The deepest nesting of `{ … }` blocks parsed (E0008 beyond it): the tree is built and
checked recursively, so a bound keeps any input from exhausting the stack."""


def parse(text: str, path: str = "<input>") -> ParseResult:
    source = SourceFile(path, text)
    lexed = tokenize(text)
    tokens, strings = _unterminated_strings(text, lexed.tokens, lexed.bad_chars)
    diagnostics: list[Diagnostic] = [_unterminated_string(source, start, end) for start, end in strings.items()]
    diagnostics += _bad_characters(source, tuple(t for t in lexed.bad_chars if t.start_pos not in strings))
    syntax: list[Diagnostic] = []
    tree = _parse_tokens(tokens, source, syntax)
    # A stray character is reported once: not also as the `;` the parser had to insert before it.
    # Nor as the token after it, split from its neighbour (`rоbot`: `r`, `о`, `bot`).
    bad_starts = {d.span.start for d in diagnostics}
    bad_ends = {d.span.end for d in diagnostics}
    for d in syntax:
        if d.code is codes.SYNTAX_MISSING_SEMICOLON and _next_non_space(text, d.span.end) in bad_starts:
            continue
        if d.span.start in bad_ends or any(start <= d.span.start <= end for start, end in strings.items()):
            continue
        diagnostics.append(d)
    comments = tuple(
        ast.Comment(_token_span(source, c), str(c)) for c in lexed.comments
    )
    module = ToAst(source).module(tree, comments)
    return ParseResult(module, source, tuple(diagnostics))


def _unterminated_strings(text: str, tokens: tuple[Token, ...], bad: tuple[Token, ...]):
    """Tokens with each unterminated string (a `"` the lexer could not match: no closing `"`
    on its line) read as a string up to where it most likely ends, the first `;` on the line
    or else the line's end (`import "parts.abpl;` → `"parts.abpl"` `;`); and those strings,
    start → end offset."""
    strings: dict[int, int] = {}
    for tok in bad:
        if str(tok) == '"' and not any(start <= tok.start_pos < end for start, end in strings.items()):
            eol = text.find("\n", tok.start_pos)
            eol = len(text) if eol == -1 else eol
            semicolon = text.find(";", tok.start_pos, eol)
            strings[tok.start_pos] = len(text[:eol if semicolon == -1 else semicolon].rstrip())
    if not strings:
        return tokens, strings
    out: list[Token] = []
    for start, end in strings.items():
        line = text.count("\n", 0, start) + 1
        line_start = text.rfind("\n", 0, start) + 1
        out.append(Token("STRING", f'"{text[start + 1:end]}"', start_pos=start, line=line,
                         column=start - line_start + 1, end_line=line, end_column=end - line_start + 1, end_pos=end))
    kept = [t for t in tokens if not any(start <= t.start_pos < end for start, end in strings.items())]
    return tuple(sorted(kept + out, key=lambda t: t.start_pos)), strings


def _unterminated_string(source: SourceFile, start: int, end: int) -> Diagnostic:
    return error(codes.SYNTAX_UNTERMINATED_STRING, "unterminated string", source.span(start, max(start + 1, end)),
                 "this string has no closing `\"` on its line",
                 help="close the string with `\"`; a string cannot span lines (only `import \"file.abpl\";` takes one)")


def _limit_nesting(tokens: tuple[Token, ...], source: SourceFile, diagnostics: list[Diagnostic]) -> tuple[Token, ...]:
    """The tokens without the content of blocks nested deeper than MAX_NESTING (each such
    block is parsed as empty, and reported once, E0008)."""
    depth = 0
    for tok in tokens:
        if tok.type == "LBRACE":
            depth += 1
            if depth > MAX_NESTING:
                break
        elif tok.type == "RBRACE":
            depth -= 1
    else:
        return tokens
    out: list[Token] = []
    depth = 0
    skipping = 0  # > 0: inside a block too deep, at this many levels below the limit
    for tok in tokens:
        kind = tok.type
        if skipping:
            if kind == "LBRACE":
                skipping += 1
            elif kind == "RBRACE":
                skipping -= 1
                if skipping == 0:
                    out.append(tok)
                    depth -= 1
            continue
        if kind == "LBRACE":
            depth += 1
            if depth > MAX_NESTING:
                diagnostics.append(error(
                    codes.SYNTAX_TOO_DEEP, f"blocks nested more than {MAX_NESTING} deep", _token_span(source, tok),
                    f"block at depth {depth}; its content is not read",
                    help=f"ABPL reads blocks nested at most {MAX_NESTING} deep; declare the inner objects' types "
                         "separately and refer to them by name"))
                depth -= 1
                skipping = 1
                out.append(tok)
                continue
        elif kind == "RBRACE":
            depth -= 1
        out.append(tok)
    return tuple(out)


def _next_non_space(text: str, pos: int) -> int:
    while pos < len(text) and text[pos] in " \t\f\r":
        pos += 1
    return pos


def _bad_characters(source: SourceFile, bad: tuple[Token, ...]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    skip_until = -1
    for i, tok in enumerate(bad):
        if tok.start_pos < skip_until:
            continue
        # a run of the same character (`&&`, `||`) is one mistake
        end = tok.end_pos
        j = i + 1
        while j < len(bad) and bad[j].start_pos == end and str(bad[j]) == str(tok) and str(tok) != "/":
            end = bad[j].end_pos
            j += 1
        skip_until = end
        span = source.span(tok.start_pos, end)
        if source.text.startswith("/*", tok.start_pos):
            out.append(error(codes.SYNTAX_UNTERMINATED_COMMENT, "unterminated block comment", source.span(tok.start_pos, tok.start_pos + 2),
                             "this `/*` has no closing `*/`", help="close the comment with `*/`"))
            skip_until = len(source.text)
            continue
        ch = source.text[tok.start_pos:end]
        hint = {"&": "conditions in `pre` are all required: write one per line, each ending with `;`",
                "&&": "conditions in `pre` are all required: write one per line, each ending with `;`",
                "||": "ABPL has no disjunction: write a second action for the other case",
                "|": "ABPL has no disjunction: write a second action for the other case",
                "!": "`!=` compares; there is no `!` negation: compare with `False`",
                "\"": "only `import \"file.abpl\";` takes a string",
                "-": "integers in ABPL are never negative",
                "'": "strings use double quotes, and only in `import \"file.abpl\";`"}.get(ch)
        plural = "s" if len(ch) > 1 else ""
        if hint is None and not ch.isascii():
            import unicodedata

            name = unicodedata.name(ch[0], "")
            hint = (f"this is U+{ord(ch[0]):04X}{' ' + name if name else ''}; names and keywords use ASCII letters, "
                    "digits and `_` only")
        elif hint is None and not ch.isprintable():
            hint = f"this is the invisible character U+{ord(ch[0]):04X}; delete it"
        out.append(error(codes.SYNTAX_UNEXPECTED_CHAR, f"unexpected character{plural} `{ch}`" if ch.isprintable() else
                         f"unexpected character U+{ord(ch[0]):04X}", span, "not valid in ABPL", help=hint))
    return out


def _token_span(source: SourceFile, tok: Token) -> Span:
    return Span(
        source.path, tok.start_pos, tok.end_pos, tok.line, tok.column, tok.end_line, tok.end_column
    )


_QUIET_TOKENS = 3
_STATEMENT_STARTS = frozenset({"TYPE", "ACTION", "GOAL", "STEP", "IMPORT"})
_SYNC = frozenset({"SEMICOLON", "RBRACE"})


def _parse_tokens(tokens: tuple[Token, ...], source: SourceFile, diagnostics: list[Diagnostic]) -> Tree:
    tokens = _limit_nesting(tokens, source, diagnostics)
    ip = lalr_parser().parse_interactive("")
    state = ip.parser_state
    panic = False  # after an error: report nothing until the broken statement is skipped
    depth = 0  # in panic mode: braces opened by the skipped statement and not yet closed
    previous: Token | None = None
    first: Token | None = None  # the first token of the current statement
    at_start = True
    # The parser as it was after the last `{`, `;` or `}`: the start of a statement.
    # Panic mode returns there, discarding the broken statement. Shallow copies of
    # the stacks are not quite enough: for left-recursive rules (`item*`) lark
    # appends to the children of a subtree already on the stack, so the lengths
    # of those lists are recorded too and cut back on restore.
    snapshot: tuple = ()

    def save() -> None:
        nonlocal snapshot
        values = state.value_stack
        snapshot = (list(state.state_stack), list(values),
                    [(v, len(v.children)) for v in values if isinstance(v, Tree)])

    def restore() -> None:
        state.state_stack[:] = snapshot[0]
        state.value_stack[:] = snapshot[1]
        for tree, n in snapshot[2]:
            del tree.children[n:]

    def try_feed(tok: Token) -> bool:
        trial = ip.copy()
        try:
            trial.feed_token(tok)
        except UnexpectedToken:
            return False
        ip.feed_token(tok)
        return True

    # As in yacc: after an error, new errors are reported only once a few tokens
    # have been accepted again, so that one mistake does not come with echoes.
    quiet = 0

    def report(diagnostic: Diagnostic) -> None:
        nonlocal quiet
        if quiet == 0:
            diagnostics.append(diagnostic)
        quiet = _QUIET_TOKENS

    save()
    feed = state.feed_token  # = ip.feed_token without the wrapper (the hot path)
    for tok in tokens:
        if panic:
            # skip the rest of the broken statement, nested blocks included
            kind = tok.type
            if kind == "LBRACE":
                depth += 1
            elif kind == "RBRACE":
                quiet = _QUIET_TOKENS
                if depth > 0:
                    depth -= 1
                    if depth == 0:  # a block statement ends: the next one starts
                        panic = False
                else:  # closes the enclosing block (or is a stray `}`: skipped)
                    try_feed(tok)
                    panic = False
                    save()
            elif kind == "SEMICOLON" and depth == 0:
                panic = False
            elif kind in _STATEMENT_STARTS and depth == 0:
                if try_feed(tok) or _close_blocks(ip, tok, previous or tok):
                    panic = False
                    first, at_start = tok, False
                    save()
            if not panic:
                at_start = at_start or kind in _SYNC
            previous = tok
            continue
        if at_start:
            first, at_start = tok, False
        try:
            feed(tok)
            if quiet:
                quiet -= 1
            if tok.type in _SYNC or tok.type == "LBRACE":
                at_start = True
                save()
            previous = tok
            continue
        except UnexpectedToken as exc:
            expected = set(exc.expected) if exc.expected else set()
        # A declaration keyword inside an unclosed block: close the block(s).
        if tok.type in _STATEMENT_STARTS and "RBRACE" in expected and _close_blocks(ip, tok, previous or tok):
            report(_unclosed_block(source, previous or tok, tok))
            previous = tok
            first, at_start = tok, False
            save()
            continue
        # Missing `;`: insert one and retry the token.
        if "SEMICOLON" in expected and previous is not None and _insert_and_retry(ip, tok, "SEMICOLON", previous):
            report(_missing_semicolon(source, previous, tok))
            previous = tok
            first, at_start = tok, False
            if tok.type in _SYNC or tok.type == "LBRACE":
                at_start = True
                save()
            continue
        if previous is not None and previous is first and previous.type == "NAME" and tok.type in ("NAME", "LPAR"):
            # `stpe pick_up(…)`, `obejct x(T) {}`, `Robot r;`: a statement starting with a misspelt keyword
            report(_unknown_keyword(source, previous, tok))
        else:
            report(_unexpected(source, tok, _accepted(ip, expected), previous))
        restore()
        at_start = True
        panic, depth = True, 0
        # the unexpected token is the first one skipped
        if tok.type == "LBRACE":
            depth = 1
        elif tok.type == "RBRACE":
            try_feed(tok)
            panic = False
            save()
        elif tok.type == "SEMICOLON":
            panic = False
        previous = tok
    if panic:
        restore()
    return _finish(ip, tokens, source, diagnostics, reported=panic)


def _accepted(ip, fallback: set[str]) -> set[str]:
    """The terminals the parser accepts now: exact (lark simulates each one),
    unlike the LALR table's row, whose merged look-aheads name tokens that would fail later."""
    try:
        accepted = set(ip.accepts())
    except Exception:  # noqa: BLE001 — only a nicer message is at stake
        return fallback
    return accepted or fallback


_KEYWORDS = ("import", "type", "object", "group", "property", "action", "pre", "post", "goal", "step", "with", "after")


def _unknown_keyword(source: SourceFile, word: Token, tok: Token) -> Diagnostic:
    from ..diagnostics.suggest import closest

    best = closest(str(word), _KEYWORDS)
    if best is not None:
        return error(codes.SYNTAX_UNEXPECTED_TOKEN, f"unknown keyword `{word}`", _token_span(source, word),
                     "expected a declaration keyword", help=f"did you mean `{best}`?")
    return error(codes.SYNTAX_UNEXPECTED_TOKEN, f"expected a declaration, found identifier `{word}`", _token_span(source, word),
                 f"a statement cannot start with `{word} {tok}`",
                 help="declarations start with a keyword: `object name(Type) {}`, `group name(Type) [N] {}`, "
                      "`property(Type) name = value;`; an assignment is `path = value;`")


def _close_blocks(ip, tok: Token, previous: Token) -> bool:
    trial = ip.copy()
    for depth in range(1, 8):
        try:
            trial.feed_token(_synthetic("RBRACE", previous))
        except UnexpectedToken:
            return False
        probe = trial.copy()
        try:
            probe.feed_token(tok)
        except UnexpectedToken:
            continue
        for _ in range(depth):
            ip.feed_token(_synthetic("RBRACE", previous))
        ip.feed_token(tok)
        return True
    return False


def _unclosed_block(source: SourceFile, previous: Token, tok: Token) -> Diagnostic:
    return error(
        codes.SYNTAX_UNEXPECTED_TOKEN,
        f"expected `}}` before `{tok}`",
        _token_span(source, tok),
        f"`{tok}` starts a new declaration, but a block is still open",
        secondary=[ast_label(source, previous, "the open block should have been closed after this")],
        help="add the missing `}`",
    )


def _insert_and_retry(ip, tok: Token, missing: str, previous: Token) -> bool:
    trial = ip.copy()
    try:
        trial.feed_token(_synthetic(missing, previous))
        trial.feed_token(tok)
    except UnexpectedToken:
        return False
    ip.feed_token(_synthetic(missing, previous))
    ip.feed_token(tok)
    return True


@functools.lru_cache(maxsize=1)
def _synthetic_values() -> dict[str, str]:
    """The text of a token invented by recovery: its literal text, or a placeholder."""
    values = {t.name: t.pattern.value for t in lalr_parser().terminals if t.pattern.type == "str"}
    values.update({"NAME": "_", "INT": "0", "COMPARE": "==", "STRING": '""'})
    return values


def _synthetic(type_: str, at: Token) -> Token:
    return Token(
        type_,
        _synthetic_values().get(type_, ""),
        start_pos=at.end_pos,
        line=at.end_line,
        column=at.end_column,
        end_line=at.end_line,
        end_column=at.end_column,
        end_pos=at.end_pos,
    )


def _finish(ip, tokens, source: SourceFile, diagnostics: list[Diagnostic], reported: bool) -> Tree:
    """Feed end of input, closing open blocks if the text stopped short."""
    last = tokens[-1] if tokens else Token("$END", "", 0, 1, 1, 1, 1, 0)
    eof = Token("$END", "", start_pos=len(source.text), line=last.end_line or 1, column=last.end_column or 1,
                end_line=last.end_line or 1, end_column=last.end_column or 1, end_pos=len(source.text))
    eof_span = source.span(len(source.text), len(source.text))
    for _ in range(10_000):
        try:
            return ip.feed_eof(eof)
        except UnexpectedToken:
            expected = set(ip.accepts())
        if not reported:
            names = _one_of(sorted({describe_terminal(e) for e in expected if e != "$END"}))
            diagnostics.append(
                error(
                    codes.SYNTAX_UNEXPECTED_EOF,
                    "unexpected end of file",
                    eof_span,
                    f"expected {names}" if names else "",
                    help="a block or statement is not closed" if "RBRACE" in expected or "SEMICOLON" in expected else None,
                )
            )
            reported = True
        closer = next((c for c in _COMPLETIONS if c in expected), None)
        if closer is None:
            closer = next(iter(sorted(expected - {"$END", "DOT", "LSQB", "COMMA"})), None)
        if closer is None:  # e.g. the `[` of a group's size
            closer = next(iter(sorted(expected - {"$END"})), None)
        if closer is None:
            raise RuntimeError("parser cannot reach end of input")
        try:
            ip.feed_token(_synthetic(closer, last))
        except UnexpectedToken:
            raise RuntimeError("parser recovery failed at end of input")
    raise RuntimeError("parser recovery did not terminate")


def _missing_semicolon(source: SourceFile, previous: Token, tok: Token) -> Diagnostic:
    at = source.span(previous.end_pos, previous.end_pos)
    return error(
        codes.SYNTAX_MISSING_SEMICOLON,
        "expected `;`",
        at,
        "add `;` here",
        secondary=[] if tok.type == "$END" else [ast_label(source, tok, f"found {_describe_found(tok)}")] if tok.line == previous.end_line else [],
        help="every statement in ABPL ends with `;`",
    )


def ast_label(source: SourceFile, tok: Token, message: str):
    from ..diagnostics.diagnostic import Label

    return Label(_token_span(source, tok), message)


def _describe_found(tok: Token) -> str:
    if tok.type == "NAME":
        return f"identifier `{tok}`"
    if tok.type == "INT":
        return f"integer `{tok}`"
    if tok.type == "BAD_CHAR":
        return f"character `{tok}`"
    return f"`{tok}`"


def _one_of(names: list[str]) -> str:
    """`a`, `b` or `c` (at most six, then …)."""
    if len(names) > 6:
        return ", ".join(names[:6]) + ", …"
    return " or ".join(names) if len(names) <= 2 else ", ".join(names[:-1]) + " or " + names[-1]


def _unexpected(source: SourceFile, tok: Token, expected: set[str], previous: Token | None) -> Diagnostic:
    span = _token_span(source, tok)
    shown = _one_of(sorted({describe_terminal(e) for e in expected if e != "BAD_CHAR"}))
    if tok.type == "BAD_CHAR":
        if str(tok) == "/" and source.text.startswith("/*", tok.start_pos):
            return error(
                codes.SYNTAX_UNTERMINATED_COMMENT,
                "unterminated block comment",
                span,
                "this `/*` has no closing `*/`",
                help="close the comment with `*/`",
            )
        return error(
            codes.SYNTAX_UNEXPECTED_CHAR,
            f"unexpected character `{tok}`",
            span,
            f"expected {shown}" if shown else "not valid in ABPL",
        )
    if tok.type == "RBRACE" and "RBRACE" not in expected:
        return error(codes.SYNTAX_UNEXPECTED_TOKEN, "unmatched `}`", span, "no block is open here",
                     help="remove this `}`, or look for a block above that was closed too early")
    hint = None
    if expected == {"LSQB"} and tok.type == "INT":
        hint = f"write the size in brackets: `[{tok}]`"
    elif expected == {"LPAR"} and previous is not None and previous.type == "PROPERTY":
        hint = f"write the type in parentheses: `property({tok}) …`" if tok.type == "NAME" else "write `property(Type) name = value;`"
    elif tok.type == "LBRACE" and "RPAR" in expected:
        hint = "close the parameter list with `)` before the body"
    elif expected == {"LSQB"} and previous is not None and previous.type == "RPAR":
        hint = "a group needs a size, e.g. `group leg(Leg) [4] {}`; for a single object write `object name(Type) {}`"
    elif tok.type == "COLON" and expected == {"LPAR"}:
        hint = "a parameter is written `name(Type)`, e.g. `robot(Robot)`; a group parameter `name(Type) [N]`"
    elif tok.type in ("NAME", "LSQB") and "COMMA" in expected and "RPAR" in expected:
        hint = "separate the arguments with `,`"
    elif (expected == {"NAME"} and previous is not None and previous.type in ("ACTION", "GOAL", "TYPE", "OBJECT", "GROUP", "STEP")
          and tok.type.lower() != str(tok) and tok.type not in ("TRUE", "FALSE", "NONE")):
        hint = f"`{previous}` is followed by the name being declared, e.g. `{previous} name…`"
    elif tok.type == "NAME" and expected == {"LBRACE"} and previous is not None and previous.type in ("PRE", "POST"):
        hint = f"the conditions of `{previous}` go in a block: `{previous} {{ … }}`"
    is_keyword = tok.type in {"TRUE", "FALSE", "NONE", "PRE", "POST"} or tok.type.lower() == str(tok)
    if hint is not None:
        pass
    elif is_keyword and "NAME" in expected:
        hint = f"`{tok}` is a reserved word and cannot be used as a name"
    elif tok.type == "EQUAL" and "COMPARE" in expected:
        hint = "conditions compare with `==` or `!=`; `=` assigns, in `post`"
    elif tok.type == "COMPARE" and "EQUAL" in expected:
        hint = "assignments use `=`; `==` compares, in `pre` and goals"
    return error(
        codes.SYNTAX_UNEXPECTED_TOKEN,
        f"expected {shown}, found {_describe_found(tok)}" if shown else f"unexpected {_describe_found(tok)}",
        span,
        "unexpected " + _describe_found(tok),
        help=hint,
    )
