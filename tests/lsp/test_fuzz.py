"""Random edits to an open document: the server keeps answering, and its final diagnostics
are those of the compiler on the final text (same codes and ranges)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lsprotocol import types as lsp

from abpl.driver import compile_text

pytestmark = pytest.mark.asyncio

FRAGMENTS = ["{", "}", ";", ".", "(", ")", "[", "]", ",", "0", "4", " ", "\n", "type ", "object ", "group ", "property",
             "action ", "pre", "post", "step ", "goal ", "robot", "leg", "arm", "holding", "hole", "==", "!=", "=", "None",
             "True", "False", "// c\n", "/*", "*/", "\"", "é", "\U0001F600", "bool", "Robot", "import assembly;"]

edits = st.lists(
    st.tuples(st.floats(0, 1), st.floats(0, 0.05), st.lists(st.sampled_from(FRAGMENTS), max_size=4).map("".join)),
    min_size=1, max_size=6,
)


def lsp_position(text: str, offset: int) -> lsp.Position:
    line = text.count("\n", 0, offset)
    start = text.rfind("\n", 0, offset) + 1
    return lsp.Position(line=line, character=len(text[start:offset].encode("utf-16-le")) // 2)


def expected(text: str, path: str) -> list[tuple]:
    """Codes and LSP ranges computed from the compiler's 1-based line/column spans."""
    lines = text.split("\n")

    def pos(line: int, col: int) -> tuple[int, int]:
        prefix = lines[line - 1][: col - 1] if line - 1 < len(lines) else ""
        return (line - 1, len(prefix.encode("utf-16-le")) // 2)

    out = []
    for d in compile_text(text, path).diagnostics:
        if d.span.file != path:
            continue
        s = d.span
        out.append((d.code.code, pos(s.line, s.col), pos(s.end_line, s.end_col)))
    return sorted(out)


def scripts(n: int) -> list:
    """`n` edit scripts drawn by hypothesis (derandomized: the same scripts on every run).

    They are drawn first and replayed against one server afterwards: the server
    runs on pytest-asyncio's event loop, which hypothesis' own runner cannot drive."""
    drawn = []

    @settings(max_examples=n, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(script=edits)
    def draw(script):
        drawn.append(script)

    draw()
    return drawn


async def test_random_edits(session):
    for script in scripts(40):
        await replay(session, script)


async def replay(session, script):
    name = "fuzz.abpl"
    uri = session.uri(name)
    base = (session.root / "blueprint.abpl").read_text()
    if uri not in session.versions:
        await session.open(name, base)
    else:
        await session.replace_all(name, base)
    text = base
    for where, length, insert in script:
        start = int(where * len(text))
        end = min(len(text), start + int(length * len(text)))
        change = lsp.TextDocumentContentChangePartial(
            range=lsp.Range(start=lsp_position(text, start), end=lsp_position(text, end)), text=insert)
        text = text[:start] + insert + text[end:]
        session.edit(name, [change])
        # the server answers requests at every step
        hover = await session.client.text_document_hover_async(lsp.HoverParams(
            text_document=session.doc(name), position=lsp_position(text, start)))
        assert hover is None or hover.contents.value
        done = await session.client.text_document_completion_async(lsp.CompletionParams(
            text_document=session.doc(name), position=lsp_position(text, start + len(insert))))
        assert done is not None
    session.texts[uri] = text
    diags = await session.diagnostics(uri, session.versions[uri])
    got = sorted((d.code, (d.range.start.line, d.range.start.character), (d.range.end.line, d.range.end.character))
                 for d in diags)
    assert got == expected(text, str(session.root / name))
