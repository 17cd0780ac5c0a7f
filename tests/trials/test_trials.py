"""`ikeabot trials`: the table, trials.json as the issue specifies, local processes and Ray."""
from __future__ import annotations

import json

import pytest

from ikeabot.cli import main
from ikeabot.trials.pool import run_local, run_ray
from ikeabot.trials.run import TrialConfig, counts, summary

from tests.dispatch.helpers import TEAM2, TEAM_BLUEPRINT, TEAM_RECIPE

CONFIG = TrialConfig(str(TEAM_BLUEPRINT), str(TEAM_RECIPE), str(TEAM2), noise="paper", executor="timed")


def check_shape(data, n):
    assert set(data) == {"n", "without_recovery", "with_recovery", "trials"}
    assert data["n"] == n and len(data["trials"]) == n
    for key in ("without_recovery", "with_recovery"):
        side = data[key]
        assert set(side) == {"complete", "pickups", "placements", "attachments"}
        assert 0 <= side["complete"] <= n
        for kind in ("pickups", "placements", "attachments"):
            ok, total = side[kind]
            assert 0 <= ok <= total
    for t in data["trials"]:
        assert set(t) == {"seed", "success", "causes"}


def test_trials_command_writes_the_table_and_json(tmp_path, capsys):
    code = main(["trials", str(TEAM_BLUEPRINT), str(TEAM_RECIPE), "--team", str(TEAM2), "--n", "6",
                 "--noise", "paper", "--seed", "3", "--executor", "timed", "--workers", "2", "-o", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "without recovery" in out and "with recovery" in out and "pickups" in out
    data = json.loads((tmp_path / "trials.json").read_text())
    check_shape(data, 6)
    assert [t["seed"] for t in data["trials"]] == list(range(3, 9))
    # four legs per trial: every pick-up is counted once without recovery
    assert data["without_recovery"]["pickups"][1] == 24
    # recovery never completes fewer trials
    assert data["with_recovery"]["complete"] >= data["without_recovery"]["complete"]


def test_noise_none_completes_every_trial(tmp_path):
    results = run_local(CONFIG.__class__(**{**CONFIG.__dict__, "noise": "none"}), [0, 1], workers=1)
    data = summary(results)
    assert data["without_recovery"]["complete"] == 2
    assert data["with_recovery"]["placements"] == [4 * 2, 4 * 2]


def test_high_noise_fails_without_recovery_and_recovers(tmp_path):
    noise = tmp_path / "noise.yaml"
    noise.write_text("hole_pos_m: 0.006\ngrasp_offset_m: 0.012\n")  # four times the paper's
    cfg = TrialConfig(**{**CONFIG.__dict__, "noise": str(noise)})
    data = summary(run_local(cfg, list(range(8)), workers=1))
    assert data["without_recovery"]["complete"] < 8
    assert data["with_recovery"]["complete"] > data["without_recovery"]["complete"]
    failed = [t for t in data["trials"] if t["causes"]]
    assert failed and all(set(t["causes"]) <= {"missed hole", "screwing failed"} for t in failed)


def test_local_processes_and_one_process_agree():
    seeds = [10, 11, 12]
    assert summary(run_local(CONFIG, seeds, workers=2)) == summary(run_local(CONFIG, seeds, workers=1))


def test_counts_by_kind():
    events = [{"event": "done", "action_name": "pick_up_leg"},
              {"event": "failed", "action_name": "attach_leg_to_top", "cause": "missed hole"},
              {"event": "failed", "action_name": "attach_leg_to_top", "cause": "screwing failed"},
              {"event": "done", "action_name": "attach_leg_to_top"},
              {"event": "failed", "action_name": "pick_up_leg", "cause": "robot stopped"}]
    assert counts(events) == {"pickups": [1, 1], "placements": [2, 3], "attachments": [2, 3]}


def test_bad_inputs(tmp_path, capsys):
    base = ["trials", str(TEAM_BLUEPRINT), str(TEAM_RECIPE), "-o", str(tmp_path)]
    assert main(base + ["--n", "0"]) == 1
    assert main(base + ["--noise", str(tmp_path / "nope.yaml")]) == 1
    bad = tmp_path / "bad.yaml"
    bad.write_text("hole_pos: 1\n")
    assert main(base + ["--noise", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "cannot read" in err and "unknown field 'hole_pos'" in err and "Traceback" not in err
    assert main(base + ["--executor", "physics"]) == 1
    assert "--assembly and --spec" in capsys.readouterr().err


def test_trials_on_a_local_ray_instance():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        on_ray = run_ray(CONFIG, [0, 1, 2], "auto")
    finally:
        ray.shutdown()
    assert summary(on_ray) == summary(run_local(CONFIG, [0, 1, 2], workers=1))
