"""Shared by the front-end tests: paths, and the `// expect:` headers of error cases."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
ERRORS = HERE / "errors"
GOLDENS = HERE / "goldens"
PROGRAMS = HERE / "programs"
EXAMPLES = ROOT / "examples" / "lack_table"

EXPECT = re.compile(r"^//\s*expect:\s*(?P<code>[EW]\d{4})\s+(?:(?P<file>[^\s:]+):)?(?P<line>\d+):(?P<col>\d+)\s*$")


@dataclass(frozen=True)
class ErrorCase:
    name: str
    entry: Path  # the file compiled (a directory case compiles its main.abpl)
    base: Path  # expectation file names are relative to this directory
    expected: tuple[tuple[str, str, int, int], ...]  # (code, file, line, column)


def error_cases() -> list[ErrorCase]:
    cases = []
    for path in sorted(ERRORS.iterdir()):
        if path.is_dir():
            entry, base = path / "main.abpl", path
        elif path.suffix == ".abpl":
            entry, base = path, path.parent
        else:
            continue
        expected = []
        for line in entry.read_text(encoding="utf-8").splitlines():
            m = EXPECT.match(line)
            if m:
                expected.append((m["code"], m["file"] or entry.name, int(m["line"]), int(m["col"])))
            elif line.strip() and not line.startswith("//"):
                break
        cases.append(ErrorCase(path.stem if path.is_file() else path.name, entry, base, tuple(sorted(expected))))
    return cases


def rel(path: Path) -> str:
    """A path as the tests pass it to the compiler: relative to the repository (stable in goldens)."""
    return str(Path(path).resolve().relative_to(ROOT))
