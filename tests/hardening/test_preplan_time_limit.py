"""A kit whose precheck finds problems, relaxed search allowed, and a time limit used up
before the relaxed search starts: a clear InfeasibleError, not an internal error (the
result of the search that never ran was read)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from ikeabot.preplan.errors import InfeasibleError
from ikeabot.preplan.score import DEFAULT_PARAMS
from ikeabot.preplan.search import plan_assembly
from ikeabot.preplan.spec import load_kit

LACK = Path(__file__).resolve().parents[2] / "examples" / "lack_table"


def test_no_time_left_for_the_relaxed_search_is_reported(tmp_path):
    kit_dir = tmp_path / "lack"
    shutil.copytree(LACK, kit_dir)
    spec = kit_dir / "parts.yaml"
    spec.write_text(spec.read_text().replace("attach_parts: {double_screw: 4}", "attach_parts: {double_screw: 1}"))
    kit = load_kit(spec)
    params = DEFAULT_PARAMS.with_(relax_unfilled_holes=True, time_limit_s=1e-9)
    with pytest.raises(InfeasibleError) as info:
        plan_assembly(kit, params)
    problems = info.value.problems
    assert any("1 fasteners cannot fill 8 holes" in p for p in problems), problems
    assert "no relaxed search ran: the time limit" in problems[-1]
