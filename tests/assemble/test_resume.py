"""`--from STAGE` resumes from the files on disk; `--until` and `--from` forget nothing they should keep."""
from __future__ import annotations

import json

import pytest

from ikeabot.assemble.stages import PRODUCES, STAGES

from .helpers import LACK, assemble, leftovers

# files whose bytes do not depend on timing: a resumed run must write them exactly as the full run did
DETERMINISTIC = ("assembly.json", "blueprint.abpl", "domain.pddl", "problem.pddl", "recipe.abpl", "schedule.json")


def _files_of(stages):
    return [n for s in stages for n in PRODUCES[s] if "." in n]


def _resume(stage, out, full, full_run, until):
    i = STAGES.index(stage)
    earlier = [n for n in _files_of(STAGES[:i]) if (out / n).exists()]
    before = {n: ((out / n).read_bytes(), (out / n).stat().st_mtime_ns) for n in earlier}
    kept = json.loads((out / "run.json").read_text())["stages"]
    run = assemble(LACK, "-o", out, "--from", stage, "--until", until)
    # the earlier stages did not run: their files are untouched, their records kept
    assert f"[1/{STAGES.index(until) - i + 1}] {stage} ..." in run.err
    for other in STAGES[:i]:
        assert f"] {other} ..." not in run.err
    for n, (data, mtime) in before.items():
        assert (out / n).read_bytes() == data and (out / n).stat().st_mtime_ns == mtime, n
    record = json.loads((out / "run.json").read_text())["stages"]
    assert list(record) == list(STAGES[:STAGES.index(until) + 1])
    for other in STAGES[:i]:
        assert record[other] == kept[other]
    # the stages that ran again wrote what the full run wrote
    for n in DETERMINISTIC:
        if n in _files_of(STAGES[:STAGES.index(until) + 1]):
            assert (out / n).read_bytes() == (full / n).read_bytes(), n
    assert leftovers(out) == []
    return run, record


@pytest.mark.parametrize("stage", ["blueprint", "compile", "plan", "dispatch"])
def test_resume_from_each_stage(stage, lack_copy, lack_run):
    full, _ = lack_run
    run, record = _resume(stage, lack_copy, full, lack_run, "dispatch")
    assert run.code == 0, run.err
    assert all(r["status"] == "ok" for r in record.values())
    assert "stopped after stage dispatch" in run.out


def test_resume_from_simulate(lack_copy, lack_run):
    """The simulation again from the files on disk: the same verdict as the full run."""
    full, full_run = lack_run
    run, record = _resume("simulate", lack_copy, full, lack_run, "simulate")
    assert run.code == full_run.code, run.err
    before, after = (json.loads((d / "sim.json").read_text()) for d in (full, lack_copy))
    assert after["success"] == before["success"] and after["goal_met"] == before["goal_met"]
    assert [(s["step"], s["ok"]) for s in after["steps"]] == [(s["step"], s["ok"]) for s in before["steps"]]
    assert record["simulate"]["status"] == json.loads((full / "run.json").read_text())["stages"]["simulate"]["status"]


def test_resume_needs_the_earlier_files(tmp_path):
    run = assemble(LACK, "-o", tmp_path, "--from", "dispatch")
    assert run.code == 1
    lines = [line for line in run.err.splitlines() if line.startswith("error:")]
    assert lines == [f"error: stage dispatch: {tmp_path / 'blueprint.abpl'}: missing (written by the blueprint "
                     f"stage; run from it, or without --from)"]


def test_rerun_forgets_later_stages(lack_copy):
    """Re-running the plan stage alone drops the schedule and the simulation of the previous run."""
    run = assemble(LACK, "-o", lack_copy, "--from", "plan", "--until", "plan", "-q")
    assert run.code == 0, run.err
    assert not (lack_copy / "schedule.json").exists() and not (lack_copy / "sim.json").exists()
    assert list(json.loads((lack_copy / "run.json").read_text())["stages"]) == list(STAGES[:4])
    assert "stopped after stage plan" in run.out
