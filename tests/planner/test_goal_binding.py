"""forced_binding (distinctness checked on numbered roots) against its reference twin."""
from __future__ import annotations

import dataclasses

import pytest

from abpl.analysis.goal_binding import forced_binding, reference_forced_binding
from abpl.analysis.structure import Structure
from abpl.driver import compile_text
from abpl.testing.generate import generate
from test_quotient import scaled


def _schemas(program):
    return list(program.goals) + list(program.actions)


def _agree(program):
    st = Structure.of(program)
    for schema in _schemas(program):
        assert forced_binding(program, schema, st) == reference_forced_binding(program, schema, st), schema.name
        # one distinctness pair fewer: a family that is no longer pairwise distinct is not forced
        if schema.distinct:
            fewer = dataclasses.replace(schema, distinct=schema.distinct[1:])
            assert forced_binding(program, fewer, st) == reference_forced_binding(program, fewer, st)


@pytest.mark.parametrize("name,k", [("lack", 1), ("lack", 3), ("gripper", 4), ("shelf", 3)])
def test_forced_binding_is_the_reference_on_the_benchmark_domains(name, k):
    program = scaled(name, k)
    _agree(program)
    assert forced_binding(program, program.goals[0], Structure.of(program)) is not None or name == "gripper"


@pytest.mark.parametrize("seed", range(60))
def test_forced_binding_is_the_reference_on_generated_programs(seed):
    result = compile_text(generate(seed).text(), f"gen{seed}.abpl")
    assert result.ok, [d.message for d in result.errors]
    _agree(result.program)
