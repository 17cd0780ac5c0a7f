"""Parsing ABPL text into an AST, reporting every syntax error and recovering where it can.

The LALR parser is driven token by token (lark's interactive parser), so that
after an error we can (1) insert a missing `;`, or (2) skip tokens until the
parser accepts one again (panic mode), and go on to report later errors too.
"""

from __future__ import annotations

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


def parse(text: str, path: str = "<input>") -> ParseResult:
    source = SourceFile(path, text)
    lexed = tokenize(text)
    diagnostics: list[Diagnostic] = _bad_characters(source, lexed.bad_chars)
    tree = _parse_tokens(lexed.tokens, source, diagnostics)
    comments = tuple(
        ast.Comment(_token_span(source, c), str(c)) for c in lexed.comments
    )
    module = ToAst(source).module(tree, comments)
    return ParseResult(module, source, tuple(diagnostics))


def _bad_characters(source: SourceFile, bad: tuple[Token, ...]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    skip_until = -1
    for tok in bad:
        if tok.start_pos < skip_until:
            continue
        span = _token_span(source, tok)
        if source.text.startswith("/*", tok.start_pos):
            out.append(error(codes.SYNTAX_UNTERMINATED_COMMENT, "unterminated block comment", source.span(tok.start_pos, tok.start_pos + 2),
                             "this `/*` has no closing `*/`", help="close the comment with `*/`"))
            skip_until = len(source.text)
            continue
        ch = str(tok)
        hint = {"&": "conditions in `pre` are all required: write one per line, each ending with `;`",
                "|": "ABPL has no disjunction: write a second action for the other case",
                "!": "`!=` compares; there is no `!` negation: compare with `False`",
                "\"": "only `import \"file.abpl\";` takes a string"}.get(ch)
        out.append(error(codes.SYNTAX_UNEXPECTED_CHAR, f"unexpected character `{ch}`", span, "not valid in ABPL", help=hint))
    return out


def _token_span(source: SourceFile, tok: Token) -> Span:
    return Span(
        source.path, tok.start_pos, tok.end_pos, tok.line, tok.column, tok.end_line, tok.end_column
    )


_STATEMENT_STARTS = frozenset({"TYPE", "ACTION", "GOAL", "STEP", "IMPORT"})
_SYNC = frozenset({"SEMICOLON", "RBRACE"})


def _parse_tokens(tokens: tuple[Token, ...], source: SourceFile, diagnostics: list[Diagnostic]) -> Tree:
    ip = lalr_parser().parse_interactive("")
    state = ip.parser_state
    panic = False  # after an error: report nothing until the broken statement is skipped
    previous: Token | None = None
    # The parser as it was after the last `{`, `;` or `}`: the start of a statement.
    # Panic mode returns there, discarding the broken statement (shallow copies
    # are enough: lark never mutates a subtree once it is built).
    snapshot = (list(state.state_stack), list(state.value_stack))

    def save() -> None:
        nonlocal snapshot
        snapshot = (list(state.state_stack), list(state.value_stack))

    def restore() -> None:
        state.state_stack[:] = snapshot[0]
        state.value_stack[:] = snapshot[1]

    for tok in tokens:
        try:
            ip.feed_token(tok)
            if tok.type in _SYNC or tok.type == "LBRACE":
                panic = False
                save()
            previous = tok
            continue
        except UnexpectedToken as exc:
            expected = set(exc.expected) if exc.expected else set()
        # A declaration keyword inside an unclosed block: close the block(s).
        if tok.type in _STATEMENT_STARTS and "RBRACE" in expected and _close_blocks(ip, tok, previous or tok):
            if not panic:
                diagnostics.append(_unclosed_block(source, previous or tok, tok))
            panic = False
            previous = tok
            save()
            continue
        if panic:
            if tok.type in _SYNC:
                restore()
                if tok.type == "SEMICOLON":
                    panic = False
                else:
                    try:
                        ip.feed_token(tok)
                        panic = False
                        save()
                    except UnexpectedToken:
                        pass
            continue
        # Missing `;`: insert one and retry the token.
        if "SEMICOLON" in expected and previous is not None and _insert_and_retry(ip, tok, "SEMICOLON", previous):
            diagnostics.append(_missing_semicolon(source, previous, tok))
            previous = tok
            if tok.type in _SYNC or tok.type == "LBRACE":
                save()
            continue
        diagnostics.append(_unexpected(source, tok, expected, previous))
        panic = True
        if tok.type in _SYNC:  # the unexpected token itself ends the statement
            restore()
            if tok.type == "SEMICOLON":
                panic = False
            else:
                try:
                    ip.feed_token(tok)
                    panic = False
                    save()
                except UnexpectedToken:
                    pass
    if panic:
        restore()
    return _finish(ip, tokens, source, diagnostics, reported=panic)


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


def _synthetic(type_: str, at: Token) -> Token:
    values = {"SEMICOLON": ";", "RBRACE": "}", "RPAR": ")", "RSQB": "]", "NAME": "_", "INT": "0"}
    return Token(
        type_,
        values.get(type_, ""),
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
            names = ", ".join(sorted(describe_terminal(e) for e in expected if e != "$END"))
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


def _unexpected(source: SourceFile, tok: Token, expected: set[str], previous: Token | None) -> Diagnostic:
    span = _token_span(source, tok)
    names = sorted({describe_terminal(e) for e in expected if e != "BAD_CHAR"})
    if len(names) > 6:
        shown = ", ".join(names[:6]) + ", …"
    else:
        shown = " or ".join(names) if len(names) <= 2 else ", ".join(names[:-1]) + " or " + names[-1]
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
    hint = None
    is_keyword = tok.type in {"TRUE", "FALSE", "NONE", "PRE", "POST"} or tok.type.lower() == str(tok)
    if is_keyword and "NAME" in expected:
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
