"""The test suite runs from any environment: no test looks for the command lines in a
particular place (tests/clis.py runs them as `python -m`), goldens are never written behind
the tester's back, and hypothesis is derandomised under CI."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[2]
HARD_CODED = re.compile(r"\.venv|executable\)\.parent|/bin/(abplc|ikeabot)|which\(\s*[\"'](abplc|ikeabot)")


def test_no_test_hard_codes_where_the_clis_are_installed():
    offenders = []
    for path in sorted((ROOT / "tests").rglob("*.py")):
        if path == Path(__file__):
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if HARD_CODED.search(line):
                offenders.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not offenders, "use tests/clis.py (ABPLC, IKEABOT, run) instead:\n" + "\n".join(offenders)


def test_the_clis_run_as_modules_of_this_interpreter():
    import sys

    from clis import ABPLC, IKEABOT, run

    assert ABPLC == (sys.executable, "-m", "abpl") and IKEABOT == (sys.executable, "-m", "ikeabot")
    assert run(ABPLC, "--version").stdout.startswith("abplc ")
    assert run(IKEABOT, "--help").returncode == 0


def test_a_missing_golden_fails_and_is_not_written(golden, update_goldens, tmp_path):
    if update_goldens:
        pytest.skip("under --update-goldens every golden is written")
    missing = tmp_path / "goldens" / "new.txt"
    with pytest.raises(pytest.fail.Exception, match="does not exist"):
        golden(missing, "output\n")
    assert not missing.exists()


def test_a_golden_that_differs_fails(golden, update_goldens, tmp_path):
    if update_goldens:
        pytest.skip("under --update-goldens every golden is written")
    path = tmp_path / "old.txt"
    path.write_text("before\n")
    with pytest.raises(AssertionError):
        golden(path, "after\n")
    golden(path, "before\n")
    assert path.read_text() == "before\n"


def test_the_ci_profile_is_derandomised():
    profile = settings.get_profile("ci")
    assert profile.derandomize and profile.database is None and profile.deadline is None
