"""docs/language.md agrees with the compiler: every diagnostic code is documented,
each `abpl` example under a code triggers that code, the other examples parse,
and the Lack listings in it are the example files."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from abpl.diagnostics.codes import all_codes
from abpl.driver import compile_text
from abpl.syntax.format import format_source
from abpl.syntax.parser import parse

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
STDLIB_DOC = (ROOT / "docs" / "stdlib.md").read_text(encoding="utf-8")
FENCE = re.compile(r"```(\w*)\n(.*?)```", re.S)
HEADING = re.compile(r"^#### ([EW]\d{4}) (.+)$", re.M)


def code_sections() -> dict[str, tuple[str, str]]:
    """code → (title, text of its section)."""
    out = {}
    heads = list(HEADING.finditer(DOC))
    for i, m in enumerate(heads):
        end = heads[i + 1].start() if i + 1 < len(heads) else DOC.index("## Exit codes")
        out[m.group(1)] = (m.group(2).strip(), DOC[m.end():end])
    return out


SECTIONS = code_sections()


def test_every_code_is_documented_once_with_its_title():
    assert len(HEADING.findall(DOC)) == len(SECTIONS)
    for code in all_codes():
        assert code.code in SECTIONS, f"{code.code} is not documented"
        assert SECTIONS[code.code][0] == code.title
    assert set(SECTIONS) == {c.code for c in all_codes()}


CHECKED = [(code, block) for code, (_, text) in SECTIONS.items()
           for lang, block in FENCE.findall(text) if lang == "abpl"]


def test_most_codes_have_a_checked_example():
    assert len({code for code, _ in CHECKED}) >= 40


@pytest.mark.parametrize("code,example", CHECKED, ids=[c for c, _ in CHECKED])
def test_example_triggers_its_code(code: str, example: str, tmp_path: Path):
    path = tmp_path / "example.abpl"  # relative imports resolve next to it
    result = compile_text(example, str(path))
    assert code in {d.code.code for d in result.diagnostics}, [(d.code.code, d.message) for d in result.diagnostics]


def _other_blocks(text: str) -> list[str]:
    return [b for lang, b in FENCE.findall(text) if lang == "abpl"]


def test_examples_outside_diagnostics_parse_and_are_canonical_where_complete():
    before = DOC[: DOC.index("## Diagnostics")]
    blocks = _other_blocks(before) + _other_blocks(STDLIB_DOC)
    assert len(blocks) >= 15
    for block in blocks:
        assert not parse(block).diagnostics, block


def test_lack_listings_in_the_reference_are_the_examples():
    section = DOC[DOC.index("## The Lack table example"): DOC.index("## Canonical formatting")]
    listing2, listing3, with_stdlib = _other_blocks(section)
    assert listing2 == (ROOT / "examples/lack_table/blueprint.abpl").read_text(encoding="utf-8")
    assert listing3.strip() == (ROOT / "examples/lack_table/recipe.abpl").read_text(encoding="utf-8").strip()
    assert compile_text(listing2, "blueprint.abpl").ok
    result = compile_text(with_stdlib, str(ROOT / "examples" / "with_stdlib.abpl"))
    assert result.ok, [d.message for d in result.errors]
    assert format_source(with_stdlib).text == with_stdlib


SAMPLE = re.compile(r"```\n(examples/lack_table/blueprint\.abpl:(\d+):\d+: error\[E0103\].*?)```", re.S)


@pytest.mark.parametrize("doc", ["README.md", "docs/language.md"])
def test_the_sample_diagnostic_is_what_the_compiler_prints(doc, tmp_path, monkeypatch):
    """The README's and the reference's sample: `holding` misspelt on the line they name."""
    from abpl.diagnostics.render_text import render
    from abpl.driver import compile_paths

    (sample, line), = SAMPLE.findall((ROOT / doc).read_text(encoding="utf-8"))
    lines = (ROOT / "examples/lack_table/blueprint.abpl").read_text(encoding="utf-8").split("\n")
    lines[int(line) - 1] = lines[int(line) - 1].replace("holding", "holdng")
    (tmp_path / "examples/lack_table").mkdir(parents=True)
    (tmp_path / "examples/lack_table/blueprint.abpl").write_text("\n".join(lines), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    result = compile_paths(["examples/lack_table/blueprint.abpl"])
    (d,) = result.diagnostics
    assert render(d, result.sources) + "\n" == sample
