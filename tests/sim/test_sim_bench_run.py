"""The bench's whole recipe in physics (issue #9 item 6, docs/sim.md, Every kit): how far it goes."""
from __future__ import annotations

import json

import pytest

from ikeabot.cli import main

from .helpers import DATA, ROOT

BENCH = DATA / "bench"


def test_the_bench_recipe_fastens_the_top_after_the_flip():
    """The stored recipe (tests/sim/data/bench, regenerated): each trestle's second screw, which goes in
    through the top from its seat face, comes after the flip (the top lies on that face until then),
    with the tool taken again after the flip docked it; the stretcher's second screw (level, through the
    40 mm trestle) before it."""
    steps = [l for l in (BENCH / "recipe.abpl").read_text().splitlines() if l.startswith("step ")]
    flip = next(i for i, l in enumerate(steps) if "flip_top(" in l)
    after = steps[flip + 1:]
    assert "undock_tool(assembly_robot[0])" in after[0]
    assert [l.split(": ")[1].split("(")[0] for l in after[1:]] == ["fasten_trestle_to_top"] * 2
    assert any("fasten_stretcher_to_trestle" in l for l in steps[:flip])
    # the stretcher (0.69 kg: more than one youBot carries, within two) is placed by the two robots together
    # (ikeabot.preplan.two_hands's weight rule): no hand-off of it, its attach a team action
    assert any("attach_stretcher_to_trestle([delivery_robot[0], assembly_robot[0]]" in l for l in steps[:flip])
    assert not any("hand_off(delivery_robot[0], assembly_robot[0], stretcher)" in l for l in steps)
    text = (BENCH / "blueprint.abpl").read_text()
    fasten = text[text.index("action fasten_trestle_to_top"):]
    assert "top.upside_down == False;" in fasten[:fasten.index("\n}\n")]


@pytest.mark.slow
def test_the_bench_in_physics_fails_first_at_the_stretcher_too_heavy(tmp_path):
    """Both trestles are picked, handed off and placed on the top lying upside down, each at its own place
    (the recipe's `top.hole[1]` for trestle[1] is mapped by the group's symmetry to the top hole trestle_1
    mates, ikeabot.sim.mapping; literally it was trestle_0's, and trestle_1 went into trestle_0's place);
    the stretcher (0.69 kg)
    is `too heavy` for one youBot (0.5 kg) at its pick-up, the first and only step that fails: its attach is
    the two robots' (ikeabot.preplan.two_hands) but its pick and carry are still one robot's, as for every
    team-placed part (the blueprint has no two-robot pick); the steps that depend on it (its team attach, its
    screw, the flip, the trestles' screws after the flip) do not run."""
    out = tmp_path / "out"
    code = main(["simulate", str(BENCH / "blueprint.abpl"), str(BENCH / "recipe.abpl"),
                 "--assembly", str(BENCH / "assembly.json"),
                 "--spec", str(ROOT / "examples" / "bench" / "parts.yaml"), "-o", str(out)])
    data = json.loads((out / "sim.json").read_text())
    assert code == 1 and not data["success"] and not data["goal_met"]
    failed = [(s["action"], s["cause"]) for s in data["steps"] if not s["ok"]]
    assert failed == [("pick_up_stretcher", "too heavy")], data["causes"]
    assert "stretcher weighs 0.69 kg" in data["causes"][0]
    ran = [s["action"] for s in data["steps"] if s["ok"]]
    assert ran.count("attach_trestle_to_top") == 2 and ran.count("hand_off") == 2
    assert not {"flip_top", "fasten_trestle_to_top", "fasten_stretcher_to_trestle"} & set(ran)
    for trestle in ("trestle_0", "trestle_1"):
        err = data["parts"][trestle]
        assert err["place"] == trestle and err["pos_error_m"] < 0.002 and err["angle_error_deg"] < 1.0, (trestle, err)
    assert data["teleports"] == 0
