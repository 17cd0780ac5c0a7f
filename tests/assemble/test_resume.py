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


@pytest.mark.parametrize("stage", STAGES[1:])
def test_resume_from_each_stage(stage, lack_copy, lack_run):
    full, _ = lack_run
    i = STAGES.index(stage)
    earlier = [n for n in _files_of(STAGES[:i]) if (lack_copy / n).exists()]
    before = {n: ((lack_copy / n).read_bytes(), (lack_copy / n).stat().st_mtime_ns) for n in earlier}
    kept = json.loads((lack_copy / "run.json").read_text())["stages"]
    run = assemble(LACK, "-o", lack_copy, "--from", stage)
    assert run.code == 0, run.err
    # the earlier stages did not run: their files are untouched, their records kept
    assert f"[1/{len(STAGES) - i}] {stage} ..." in run.err
    for other in STAGES[:i]:
        assert f"] {other} ..." not in run.err
    for n, (data, mtime) in before.items():
        assert (lack_copy / n).read_bytes() == data and (lack_copy / n).stat().st_mtime_ns == mtime, n
    record = json.loads((lack_copy / "run.json").read_text())["stages"]
    assert list(record) == list(STAGES) and all(r["status"] == "ok" for r in record.values())
    for other in STAGES[:i]:
        assert record[other] == kept[other]
    # the stages that ran again wrote what the full run wrote
    for n in DETERMINISTIC:
        assert (lack_copy / n).read_bytes() == (full / n).read_bytes(), n
    assert json.loads((lack_copy / "sim.json").read_text())["success"] is True
    assert "ASSEMBLED" in run.out
    assert leftovers(lack_copy) == []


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
