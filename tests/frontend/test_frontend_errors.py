"""Error cases as data: each tests/frontend/errors/*.abpl (or directory with main.abpl)
states the diagnostics it must produce in `// expect: CODE [FILE:]LINE:COL` header
lines; nothing else may be reported. The rendered diagnostics (text and JSON) are
golden files in tests/frontend/goldens/errors/."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from abpl.diagnostics import codes
from abpl.diagnostics.render_json import render_json
from abpl.diagnostics.render_text import render_all
from abpl.driver import compile_paths

from .helpers import ERRORS, GOLDENS, ROOT, error_cases, rel

CASES = error_cases()


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def _actual(case):
    result = compile_paths([rel(case.entry)])
    got = []
    for d in result.diagnostics:
        file = os.path.relpath(d.span.file, rel(case.base))
        got.append((d.code.code, file, d.span.line, d.span.col))
    return result, tuple(sorted(got))


def test_there_are_enough_error_cases():
    assert len(CASES) >= 40
    assert all(case.expected for case in CASES), [c.name for c in CASES if not c.expected]


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_error_case(case):
    result, got = _actual(case)
    assert got == case.expected, "\n" + render_all(result.diagnostics, result.sources)
    assert not result.ok


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_error_case_goldens(case, golden):
    result, _ = _actual(case)
    golden(GOLDENS / "errors" / f"{case.name}.txt", render_all(result.diagnostics, result.sources) + "\n")
    golden(GOLDENS / "errors" / f"{case.name}.json", render_json(result.diagnostics) + "\n")


def _front_end_codes() -> set[str]:
    """Every code the front end's own source refers to (syntax, semantics, driver)."""
    names = set()
    for sub in ("syntax", "semantics"):
        for path in (ROOT / "abpl" / sub).glob("*.py"):
            names |= set(re.findall(r"codes\.([A-Z_0-9]+)\b", path.read_text(encoding="utf-8")))
    return {getattr(codes, n).code for n in names}


def test_every_front_end_code_has_an_error_case():
    covered = {code for case in CASES for code, *_ in case.expected}
    # E0603 (a file named on the command line cannot be read) is covered by the CLI tests,
    # E0604 (a file over the size limit) by tests/hardening (a case would be 32 MiB).
    missing = _front_end_codes() - covered - {codes.FILE_UNREADABLE.code, codes.FILE_TOO_LARGE.code}
    assert not missing, f"codes without an error case in {ERRORS}: {sorted(missing)}"


def test_expectation_headers_parse():
    for case in CASES:
        text = case.entry.read_text(encoding="utf-8")
        declared = sum(1 for line in text.splitlines() if line.startswith("// expect:"))
        assert declared == len(case.expected), case.name
