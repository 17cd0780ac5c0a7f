"""Derived predicates of the adl profile (emit.quantify): an action's independent existential
components become axioms, an exact rewriting, checked here on generated programs.

- Every generated program (abpl.testing.generate) whose adl domain has derived predicates:
  Fast Downward's optimal plan on it (A* blind: LM-cut has no axioms) is as long as the
  reference breadth-first search's optimum, and executes against the program; an
  unsolvable one stays unsolvable.
- The inlined domain (syntax.inline_derived) has no derived predicate left, and its
  preconditions mention the same atoms of the program's predicates.
- Lack: every table hole gets one derived predicate, and Fast Downward lama-first solves
  two tables through them with a plan that executes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import importlib.util

import pytest

from abpl.backends.pddl import emit_model, emit_pddl, read_pddl_plan
from abpl.backends.pddl.printer import print_domain
from abpl.backends.pddl.syntax import Atom, atoms, inline_derived
from abpl.driver import compile_text
from abpl.planner.external import fast_downward_script, run_fast_downward
from abpl.planner.validate import execute_plan
from abpl.testing.differential import reference_search
from abpl.testing.generate import program_text

from planner_cases import ROOT

_spec = importlib.util.spec_from_file_location("abpl_bench_planner", ROOT / "benchmarks" / "planner.py")
_bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_bench)
lack_text = _bench.lack_text

needs_fd = pytest.mark.skipif(fast_downward_script() is None, reason="up-fast-downward is not installed")


def _program(text: str):
    result = compile_text(text, "g.abpl")
    assert result.ok
    return result.program


def _derived_seeds(seeds) -> list[int]:
    out = []
    for s in seeds:
        result = compile_text(program_text(s), "g.abpl")
        if result.ok and emit_model(result.program, "adl")[0].derived:
            out.append(s)
    return out


SEEDS = _derived_seeds(range(60))


def test_some_generated_programs_have_derived_predicates():
    assert len(SEEDS) >= 4, SEEDS  # else the equivalence test below checks nothing


@needs_fd
@pytest.mark.parametrize("seed", SEEDS)
def test_fast_downward_optimum_on_derived_predicates_is_the_reference_optimum(seed):
    program = _program(program_text(seed))
    optimum, complete = reference_search(program)
    assert complete
    domain, problem = emit_pddl(program, "adl")
    assert ":derived-predicates" in domain
    fd = run_fast_downward(domain, problem, "seq-opt-lmcut", timeout=120)
    assert fd.planner == "fd:seq-opt-blind"
    if optimum is None:
        assert fd.status == "unsolvable", fd.message
        return
    assert fd.status == "solved", fd.message
    steps = read_pddl_plan(program, fd.plan_text, "adl")
    assert len(steps) == optimum
    assert execute_plan(program, steps).ok


@pytest.mark.parametrize("seed", SEEDS)
def test_inlining_removes_every_derived_predicate_and_keeps_the_atoms(seed):
    domain, problem = emit_model(_program(program_text(seed)), "adl")
    flat = inline_derived(domain)
    derived = {d.pred.name for d in domain.derived}
    assert not flat.derived and ":derived" not in print_domain(flat, problem)
    for a, b in zip(domain.actions, flat.actions):
        used = {x.pred for x in atoms(b.pre)}
        assert not used & derived
        named = {x.pred for x in atoms(a.pre)}
        expected = (named - derived) | {x.pred for d in domain.derived if d.pred.name in named for x in atoms(d.body)}
        assert used == expected


def test_flip_has_one_derived_predicate_per_hole_under_the_holder_encoding():
    # Lack's own flip reads `pointed` facts (analysis/consumed_targets.py, no derived predicate);
    # the family member whose attach does not fill the top's hole keeps the holder encoding,
    # where each hole's read is an existential over a part and its last writer: one part each
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from test_pddl_holder_writes import Family
    domain, _ = emit_model(Family(top_write=False, holes=2, parts=2, tops=2).program(), "adl")
    finish = next(a for a in domain.actions if a.name == "finish")
    parts = [d for d in domain.derived if d.pred.name.startswith("abpl_finish_part")]
    assert [v.name for v in finish.params] == ["?top"]
    assert len(parts) == 2 and all([v.name for v in d.pred.params] == ["?top"] for d in parts)
    assert {Atom(d.pred.name, ("?top",)) for d in parts} <= set(finish.pre.items)


@needs_fd
def test_fast_downward_solves_two_lack_tables_through_the_derived_predicates():
    program = _program(lack_text(2))
    domain, problem = emit_pddl(program, "adl")
    fd = run_fast_downward(domain, problem, "lama-first", timeout=300, memory_mb=3000)
    assert fd.status == "solved", fd.message
    steps = read_pddl_plan(program, fd.plan_text, "adl")
    assert execute_plan(program, steps).ok
