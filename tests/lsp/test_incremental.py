"""Incremental parsing (abpl.syntax.incremental) equals a full parse, for any edit;
and the parse cache of the driver reuses parses only for the very same text."""

from __future__ import annotations

import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.driver import compile_paths, compile_text
from abpl.semantics.imports import stdlib_dir
from abpl.syntax.incremental import reparse
from abpl.syntax.parser import parse

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from lsp import generate  # noqa: E402

TEXTS = [p.read_text() for p in sorted(ROOT.glob("examples/*/*.abpl"))]
TEXTS += [p.read_text() for p in sorted((ROOT / "tests" / "frontend" / "programs").glob("*.abpl"))]
TEXTS += [p.read_text() for p in sorted(stdlib_dir().glob("*.abpl"))]
BIG = generate(300)
TEXTS.append(BIG)

# Pieces that make and break tokens, comments, strings and items.
FRAGMENTS = ["", " ", "\n", "\n\n", "x", "_1", "0", "}", "{", ";", "(", ")", "[", "]", ".", ",", "=", "==", "!=",
             "/*", "*/", "//", "#", "\"", "\"a.abpl\"", "type", "type T {}\n", "object o(T) {}", "action",
             "step s();", "import assembly;", "property(bool) b = True;", "pre", "post", "goal g() { x == True; }",
             "// note\n", "/* c */", "\t", "é", "&&", "a.b = c;"]


def check(previous, text: str, path: str = "<input>") -> object:
    result = reparse(previous, text, path)
    full = parse(text, path)
    assert result.module == full.module
    assert result.diagnostics == full.diagnostics
    assert result.source.text == text and result.source.line_starts == full.source.line_starts
    return result


@st.composite
def edits(draw, text: str):
    start = draw(st.integers(0, len(text)))
    end = draw(st.integers(start, min(len(text), start + draw(st.sampled_from([0, 1, 3, 20, 200])))))
    new = "".join(draw(st.lists(st.sampled_from(FRAGMENTS), max_size=3)))
    if draw(st.booleans()):  # or a copy of a piece of the text itself (e.g. a whole item)
        a = draw(st.integers(0, len(text)))
        new += text[a:a + draw(st.integers(0, 120))]
    return start, end, new


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_any_edit_sequence_parses_as_a_full_parse(data):
    text = data.draw(st.sampled_from(TEXTS))
    previous = parse(text, "<input>")
    for _ in range(data.draw(st.integers(1, 4))):
        start, end, new = data.draw(edits(text))
        text = text[:start] + new + text[end:]
        previous = check(previous, text)


def _offset(text: str, needle: str, nth_after: int = 0) -> int:
    return text.index(needle, nth_after)


def test_an_edit_inside_one_item_reuses_the_others():
    text = BIG
    old = parse(text)
    at = _offset(text, "p.arm.holding == None;", len(text) // 2) + len("p.arm.holding")
    new_text = text[:at] + "x" + text[at:]
    new = check(old, new_text)
    assert not new.diagnostics
    old_items, new_items = old.module.items, new.module.items
    assert len(old_items) == len(new_items)
    # before the edit: the very same nodes; the edited item: parsed again; after: shifted copies
    changed = [i for i, (a, b) in enumerate(zip(old_items, new_items)) if a is not b]
    assert changed and all(old_items[i] is new_items[i] for i in range(changed[0]))
    edited = next(i for i, item in enumerate(old_items) if item.span.start <= at < item.span.end)
    assert changed[0] == edited
    after = new_items[edited + 1]
    assert after.span.start == old_items[edited + 1].span.start + 1
    assert after.span.line == old_items[edited + 1].span.line


def test_a_new_line_shifts_later_items_and_comments():
    text = "type A {}\n// about B\ntype B {} type C {}\n"
    old = parse(text)
    new = check(old, text.replace("type A {}", "type A {\n}"))
    assert new.module.items[1].span.line == 4 and new.module.comments[0].span.line == 3
    # a change of column on the line where the re-parsed region ends
    check(old, text.replace("type B {}", "type Bee {}"))
    check(old, text.replace("type A {}\n", "type A {}\ntype Z {}\n"))


def test_edits_that_change_the_meaning_of_the_rest_fall_back():
    text = "type A {}\ntype B {}\ntype C {}\n"
    old = parse(text)
    for new_text in [text.replace("type B", "/* type B"), text.replace("type B", "/* type B") + "*/",
                     text.replace("type B {}", "type B {"), text.replace("type A {}", "type A {} \""),
                     text.replace("{}\ntype C", "{}type C").replace("type A", "// type A")]:
        check(old, new_text)
    broken = check(old, text.replace("type B {}", "type B {"))
    assert broken.diagnostics
    check(broken, text)  # and back


def test_the_parse_cache_reuses_only_unchanged_texts(tmp_path):
    main = tmp_path / "main.abpl"
    main.write_text("import assembly;\n" + BIG)
    cache: dict = {}
    first = compile_paths([str(main)], parse_cache=cache)
    assert str(main) in cache and any(p.startswith(str(stdlib_dir())) for p in cache)
    stdlib_module = next(m for m in first.modules if m.path != str(main))
    edited = "import assembly;\n" + BIG.replace("p.arm.holding == None;", "p.arm.holdingx == None;", 1)
    again = compile_text(edited, str(main), parse_cache=cache)
    uncached = compile_text(edited, str(main))
    assert again.diagnostics == uncached.diagnostics and again.diagnostics
    assert again.modules == uncached.modules
    assert next(m for m in again.modules if m.path != str(main)) is stdlib_module  # not parsed again
    assert cache[str(main)].source.text == edited


def _change(line: int, start: int, end: int, text: str):
    from lsprotocol import types as lsp

    return lsp.TextDocumentContentChangePartial(
        range=lsp.Range(start=lsp.Position(line=line, character=start), end=lsp.Position(line=line, character=end)), text=text)


def test_workspace_snapshots_after_edits_equal_fresh_compiles(tmp_path):
    from abpl.lsp.document import analyse
    from abpl.lsp.workspace import Workspace

    path = tmp_path / "big.abpl"
    text = "import assembly;\n" + BIG
    path.write_text(text)
    uri = path.as_uri()
    ws = Workspace()
    ws.open(uri, 1, text)
    first = ws.snapshot(uri)
    line = text.splitlines().index("    p.arm.holding == None;", 200)
    edits = [_change(line, 17, 17, "x"),  # an unknown member
             _change(line, 4, 4, "}"),  # a syntax error: full parses until it is mended
             _change(line, 4, 5, ""),
             _change(line, 17, 18, ""),
             _change(0, 0, 0, "// a comment\n")]
    for version, change in enumerate(edits, start=2):
        ws.change(uri, version, [change])
        doc = ws.snapshot(uri)
        fresh = analyse(uri, str(path), version, ws.files[uri].text)
        assert doc.version == version and doc.text == ws.files[uri].text
        assert doc.result.modules == fresh.result.modules
        assert doc.result.diagnostics == fresh.result.diagnostics
        assert doc.result.program == fresh.result.program
        assert bool(doc.result.diagnostics) == (version in (2, 3, 4))
    assert [d.code for d in ws.snapshot(uri).result.diagnostics] == [d.code for d in first.result.diagnostics]
    # the standard library was parsed once, whatever the edits
    stdlib_first = next(m for m in first.result.modules if m.path != str(path))
    assert next(m for m in ws.snapshot(uri).result.modules if m.path != str(path)) is stdlib_first
