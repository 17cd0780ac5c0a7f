"""Differential testing of every planning route (issue #14).

- Generated programs (abpl.testing.generate) compile cleanly, and on a few dozen
  seeds every route agrees with the reference breadth-first search
  (abpl.testing.differential): native --optimal (ground and lazy, with and without
  symmetry), satisficing quotient / ground / lazy search, Fast Downward
  seq-opt-lmcut on the adl and strips profiles (plans read back and executed),
  and the PDDL plan round trip. benchmarks/differential.py runs thousands.
- The regression cases (tests/differential/cases/*.abpl, each a shrunk
  reproduction of one class of disagreement, its cause in its header comment)
  agree on every route too.
- The checker and the shrinker themselves find and keep a planted fault.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from abpl.driver import compile_paths, compile_text
from abpl.planner.external import fast_downward_script
from abpl.testing.differential import Report, check_program, reference_search, uses
from abpl.testing.generate import generate
from abpl.testing.shrink import shrink

CASES = sorted((Path(__file__).parent / "cases").glob("*.abpl"))
CI_SEEDS = range(24)
HAS_FD = fast_downward_script() is not None


def _compile(text: str, name: str):
    result = compile_text(text, name)
    assert result.ok, [f"{d.code.code}: {d.message}" for d in result.errors]
    return result.program


def _assert_agree(report: Report) -> None:
    assert report.reference_complete
    assert not report.unsupported
    assert not report.timeouts
    assert report.ok, "\n".join(f"{d.kind}: {d.detail}" for d in report.disagreements)


def test_generated_programs_compile_cleanly_and_cover_the_language():
    seen = set()
    for seed in range(300):
        program = _compile(generate(seed).text(), f"gen{seed}.abpl")
        seen |= uses(program)
    assert generate(7) == generate(7)  # deterministic in the seed
    expected = {"inheritance", "group", "sub-object", "inline type", "bool property", "reference property",
                "initial assignment", "action with parameters", "goal with parameters",
                "group parameter in action", "group parameter in goal", "symbolic index in action",
                "symbolic index in goal", "`==`", "`!=`", "None", "top-level object in a schema",
                "several goals", "object default"}
    assert expected <= seen, expected - seen


@pytest.mark.skipif(not HAS_FD, reason="up-fast-downward is not installed")
@pytest.mark.parametrize("seed", CI_SEEDS)
def test_every_route_agrees_on_generated_program(seed):
    _assert_agree(check_program(_compile(generate(seed).text(), f"gen{seed}.abpl")))


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_regression_case_agrees(path):
    result = compile_paths([str(path)])
    assert result.ok, [d.message for d in result.errors]
    _assert_agree(check_program(result.program, fd=HAS_FD))


def test_reference_search_finds_the_optimum():
    text = (CASES[0].parent / "false_unsolvable_self_reference.abpl").read_text()
    assert reference_search(_compile(text, "case.abpl")) == (1, True)


def test_checker_reports_and_shrinker_keeps_a_planted_fault(monkeypatch):
    """A planner that never finds a plan is caught on every solvable program, and the
    shrinker reduces such a program while it still fails."""
    import abpl.planner.planner as planner_module
    from abpl.planner.search import SearchResult

    def never(program, config=None, max_operators=2000, mode="auto"):
        return SearchResult("unsolvable", None, 0, 0, 0, 0.0, mode, "planted")

    monkeypatch.setattr(planner_module, "plan", never)
    seed = next(s for s in range(100) if reference_search(_compile(generate(s).text(), "g.abpl"))[0])
    g = generate(seed)
    report = check_program(_compile(g.text(), "g.abpl"), fd=False)
    assert "native-opt-ground-sym: unsolvable" in report.kinds()
    small = shrink(g, lambda p: "native-lazy: unsolvable" in check_program(p, fd=False).kinds())
    assert len(small.text()) <= len(g.text())
    assert "native-lazy: unsolvable" in check_program(_compile(small.text(), "s.abpl"), fd=False).kinds()


@pytest.mark.skipif(not HAS_FD, reason="up-fast-downward is not installed")
@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_plan_command_with_fast_downward_on_regression_case(path, capsys):
    """`abplc plan --planner fd --optimal` (the command's own route: emit, run, read back,
    execute) gives the reference's optimal length, or says there is no plan."""
    import json

    from abpl.cli import main

    optimal, _ = reference_search(compile_paths([str(path)]).program)
    assert main(["plan", str(path), "--planner", "fd", "--optimal", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["solved"] == (optimal is not None), out
    assert out["length"] == optimal
