"""The real Lack flip (Section VIII) in the kit scene: the upside-down table, its four legs welded
to the top by the scene's set-up (before the world is sealed), turned onto its legs by the two
youBots of the blueprint through the dispatcher and the physics executor; verified from physics.
Plus the grip geometry of the first segment, which needs no physics."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ikeabot.sim.executor import PhysicsExecutor
from ikeabot.sim.skills.flip import hinge
from ikeabot.sim.skills.flip_grips import H_MAX, H_MIN, side_grips

from ..helpers import DATA, kit_of, program_of

FLIP = "step flip_table_top([delivery_robot[0], assembly_robot[0]], table_top);\n"


def assembled(kit):
    """prepare(world): every leg at its place in assembly.json relative to the top, welded to it (set-up,
    before the world is sealed: the writes go through World.write_state and are not teleports)."""
    def prepare(world):
        base = kit.base
        frame = world.scene.start_poses[base] @ np.linalg.inv(kit.poses[base])
        for inst in kit.instances:
            if inst == base:
                continue
            T = frame @ kit.poses[inst]
            q = np.zeros(4)
            mujoco.mju_mat2Quat(q, T[:3, :3].reshape(9))
            world.write_state(world.scene.part_body[inst], qpos=np.concatenate([T[:3, 3], q]))
            world.join(inst, base)
    return prepare


def lack_program():
    path = DATA / "lack_table" / "blueprint.abpl"
    return program_of(path, text=path.read_text() + FLIP)


@pytest.fixture(scope="module")
def flipped():
    from ikeabot.dispatch import dispatch
    from ikeabot.dispatch.team import Team
    from ikeabot.sim.verify import Tolerances, verify

    kit, program = kit_of("lack_table"), lack_program()
    # the robots wait beside the table (the scene's default starts), the dispatcher allocates by the blueprint
    ex = PhysicsExecutor(program, kit, None, prepare=assembled(kit))
    team = Team.from_program(program)
    assert ex.world.teleports == 0
    result = dispatch(program, team=team, executor=ex, max_attempts=1, max_replans=0)
    verdict = verify(program, ex.mapping, kit, ex.world, ex.crew, result.final_state, Tolerances(), settle=ex.settle)
    return ex, verdict


def test_the_upside_down_table_is_flipped_onto_its_legs(flipped):
    ex, verdict = flipped
    (record,) = ex.records
    assert record.ok, (record.cause, record.detail)
    assert ex.teleports == 0 and not ex.world.guard.events
    checks = {c.name: c for c in verdict.checks}
    assert checks["upright"].ok, checks["upright"].detail
    assert checks["on its feet"].ok, checks["on its feet"].detail
    assert checks["nothing dropped"].ok and checks["stable"].ok
    assert verdict.goal_met  # upside_down is False and every leg is still joined, read from physics
    top = ex.world.corners(["table_top"])  # the top on the legs: 0.40 to 0.45 m up, level
    assert top[:, 2].min() == pytest.approx(0.40, abs=0.01) and top[:, 2].max() == pytest.approx(0.451, abs=0.01)
    for k in range(4):  # every leg's free end on the floor
        leg = ex.world.corners([f"leg_{k}"])
        assert leg[:, 2].min() == pytest.approx(0.0, abs=0.005)
    assert 20.0 < record.end_s - record.start_s < 150.0


def test_first_segment_grips_the_legs_beside_the_hinge():
    """Before anything moves: the hinge is the top's far bottom edge; each side's best grip is the leg
    next to it, high up (the near legs would rise above the arm's reach), tracked past the tipping
    point (the COM passes over the hinge at about 63 deg) but not to 90 deg (the hand would have to
    go under the arm's lowest horizontal reach)."""
    kit, program = kit_of("lack_table"), lack_program()
    ex = PhysicsExecutor(program, kit, None, prepare=assembled(kit))
    w = ex.world
    bodies = [w.body[i] for i in ["table_top"] + [f"leg_{k}" for k in range(4)]]
    d = np.array([1.0, 0.0, 0.0])
    point, axis = hinge(w.model, w.data, bodies, d)
    corners = w.corners(["table_top"])
    assert point[0] == pytest.approx(corners[:, 0].max(), abs=1e-3) and point[2] == pytest.approx(0.0, abs=1e-3)
    grips = side_grips(w.model, w.data, bodies, d, (point, axis))
    inst_of = {b: i for i, b in w.body.items()}
    for side in (1, -1):
        best = grips[side][0]
        leg = w.corners([inst_of[best.body]])
        assert inst_of[best.body].startswith("leg_")
        assert leg[:, 0].mean() > 0.2  # the leg next to the hinge, not the one 0.5 m from it
        assert side * leg[:, 1].mean() > 0  # on the robot's own side
        assert 65.0 < best.stop_deg < 90.0
        assert H_MIN <= best.peak_m <= H_MAX
        assert np.allclose(best.approach, (0.0, -side, 0.0), atol=1e-6)  # along the hinge axis, into the table
    assert ex.teleports == 0


def test_one_robot_cannot_flip():
    from ikeabot.sim.actions import make_action
    from ikeabot.sim.tasks import Task

    kit, program = kit_of("lack_table"), lack_program()
    ex = PhysicsExecutor(program, kit, None, prepare=assembled(kit))
    action = make_action(Task("flip", ("assembly_robot[0]",), "table_top", flip_prop="upside_down"), ex)
    st = action.tick(0.0)
    assert st.failed and st.cause == "no skill" and "two robots" in st.detail


def _chair_legs_joined(kit):
    """prepare(world): the chair's four round legs welded at their places in the seat lying upside
    down (the build's first phase done; the back still waits on the floor)."""
    legs = [i for i in kit.instances if i.startswith("leg_")]

    def prepare(world):
        frame = world.scene.start_poses[kit.base] @ np.linalg.inv(kit.poses[kit.base])
        for inst in legs:
            T = frame @ kit.poses[inst]
            q = np.zeros(4)
            mujoco.mju_mat2Quat(q, T[:3, :3].reshape(9))
            world.write_state(world.scene.part_body[inst], qpos=np.concatenate([T[:3, 3], q]))
            world.join(inst, kit.base)
    return prepare, legs


def test_round_legs_are_gripped_for_the_chairs_flip():
    """The chair after its first phase (legs into the seat lying upside down): its legs are meshes
    (round, 40 mm across); each side's best grip of the first segment is a leg beside the hinge,
    gripped across its diameter with the tcp at its middle (a box's tcp is 25 mm inside the face)."""
    kit = kit_of("chair")
    prepare, legs = _chair_legs_joined(kit)
    ex = PhysicsExecutor(program_of(DATA / "chair" / "blueprint.abpl"), kit, None, prepare=prepare)
    w = ex.world
    bodies = [w.body[i] for i in ["seat"] + legs]
    d = np.array([1.0, 0.0, 0.0])
    point, axis = hinge(w.model, w.data, bodies, d)
    grips = side_grips(w.model, w.data, bodies, d, (point, axis))
    inst_of = {b: i for i, b in w.body.items()}
    for side in (1, -1):
        assert grips[side], side
        best = grips[side][0]
        assert inst_of[best.body].startswith("leg_")
        assert best.width_m == pytest.approx(0.04, abs=1e-3)             # across the round leg's diameter
        leg = inst_of[best.body]                                          # the tcp on the leg's axis
        hole = kit.part(leg).holes[0]
        T = w.pose(leg)
        tcp = T[:3, :3] @ np.asarray(best.point) + T[:3, 3]
        o, u = T[:3, :3] @ hole.position + T[:3, 3], T[:3, :3] @ hole.direction
        assert np.linalg.norm(np.cross(tcp - o, u)) < 0.002
        assert 45.0 <= best.stop_deg <= 90.0
    assert ex.teleports == 0


def test_the_chair_on_its_side_hinges_at_its_legs_ends():
    """The chair after its first 90°: on its side, the seat upright and the round legs (meshes) level. The
    hinge of the second segment is the bottom edge furthest along the flip, at the legs' free ends 0.45 m
    from the seat; with only box geoms counted (the seat) it was the seat's own edge, and the second
    segment's arcs were tracked about the wrong axis (`blocked`, 40 mm off at 15°). (At exactly 90° the
    legs, 40 mm across in holes 40 mm from the seat's edge, are 20 mm up: it rests a little past 90°.)"""
    kit = kit_of("chair")
    _, legs = _chair_legs_joined(kit)

    def on_its_side(world, deg):
        """Poses turned `deg` about y (90: the legs, up at the start, point +x), resting on the floor."""
        a = np.radians(deg)
        turn = np.eye(4)
        turn[:3, :3] = [[np.cos(a), 0.0, np.sin(a)], [0.0, 1.0, 0.0], [-np.sin(a), 0.0, np.cos(a)]]
        frame = turn @ world.scene.start_poses[kit.base] @ np.linalg.inv(kit.poses[kit.base])
        poses = {i: frame @ kit.poses[i] for i in ["seat"] + legs}
        low = {i: float((kit.part(i).corners() @ T[:3, :3].T + T[:3, 3])[:, 2].min()) for i, T in poses.items()}
        return poses, low

    def prepare(world):
        lo, hi = 90.0, 95.0  # a little past 90°, as it comes to rest: on the seat's edge and the legs' ends
        for _ in range(40):
            mid = (lo + hi) / 2
            _, low = on_its_side(world, mid)
            lo, hi = (mid, hi) if min(low[i] for i in legs) > low["seat"] else (lo, mid)
        poses, low = on_its_side(world, lo)
        for inst, T in poses.items():
            T = T.copy()
            T[2, 3] += 0.001 - min(low.values())
            q = np.zeros(4)
            mujoco.mju_mat2Quat(q, T[:3, :3].reshape(9))
            world.write_state(world.scene.part_body[inst], qpos=np.concatenate([T[:3, 3], q]))
            if inst != "seat":
                world.join(inst, "seat")

    ex = PhysicsExecutor(program_of(DATA / "chair" / "blueprint.abpl"), kit, None, prepare=prepare)
    w = ex.world
    bodies = [w.body[i] for i in ["seat"] + legs]
    point, axis = hinge(w.model, w.data, bodies, np.array([1.0, 0.0, 0.0]))
    pts = {i: kit.part(i).corners() @ w.pose(i)[:3, :3].T + w.pose(i)[:3, 3] for i in ["seat"] + legs}
    ends = np.vstack([pts[i] for i in legs if pts[i][:, 2].min() < 0.01])  # the two legs on the floor
    seat = pts["seat"]
    assert len(ends) and point[0] == pytest.approx(ends[:, 0].max(), abs=0.003)  # at their free ends
    assert point[0] - seat[:, 0].max() > 0.40  # not the seat's own edge
    assert point[2] == pytest.approx(0.001, abs=0.002)
    assert np.allclose(np.abs(axis), (0.0, 1.0, 0.0), atol=1e-6)
    assert ex.teleports == 0


def _stool_tilted(kit, deg):
    """prepare(world): the stool's four legs welded at their places in the shelf lying on the floor (the
    build's first phase done), the whole turned `deg` about the shelf's +x bottom edge (0: flat)."""
    legs = [i for i in kit.instances if i.startswith("leg_")]

    def prepare(world):
        frame = world.scene.start_poses[kit.base] @ np.linalg.inv(kit.poses[kit.base])
        edge = float((kit.part(kit.base).corners() @ world.scene.start_poses[kit.base][:3, :3].T
                      + world.scene.start_poses[kit.base][:3, 3])[:, 0].max())
        a = np.radians(deg)
        turn = np.eye(4)
        turn[:3, :3] = [[np.cos(a), 0.0, np.sin(a)], [0.0, 1.0, 0.0], [-np.sin(a), 0.0, np.cos(a)]]
        turn[:3, 3] = [edge, 0.0, 0.0] - turn[:3, :3] @ [edge, 0.0, 0.0]
        for inst in [kit.base] + legs:
            T = turn @ frame @ kit.poses[inst]
            T[2, 3] += 0.0005
            q = np.zeros(4)
            mujoco.mju_mat2Quat(q, T[:3, :3].reshape(9))
            world.write_state(world.scene.part_body[inst], qpos=np.concatenate([T[:3, 3], q]))
            if inst != kit.base:
                world.join(inst, kit.base)
    return prepare, legs


def test_the_stools_leg_grips_stop_before_it_tips_and_the_tilted_shelf_is_gripped_on():
    """No physics. The stool's shelf with its 0.2 m legs, flat: its centre of mass passes over the hinge
    at 76° (69 mm over the shelf's lower face, 0.276 m from the edge); the best grips (far legs) reach
    only 59° (a level hand above 0.16 m, its pre-grasp within the arm's reach), so the flip re-grasps
    partway. Turned 58°, each side has a grip on the shelf itself, closing across its 50 mm thickness,
    that tracks the rest of the turn to 90°."""
    from ikeabot.sim.skills.flip_grips import PRE_GRASP, reach_band
    from ikeabot.sim.skills.flip_team import TIP_MARGIN, tipping_deg

    kit = kit_of("lack_stool")
    d = np.array([1.0, 0.0, 0.0])
    for deg in (0.0, 58.0):
        prepare, legs = _stool_tilted(kit, deg)
        ex = PhysicsExecutor(program_of(DATA / "lack_stool" / "blueprint.abpl"), kit, None, prepare=prepare)
        w = ex.world
        bodies = [w.body[i] for i in ["shelf"] + legs]
        inst_of = {b: i for i, b in w.body.items()}
        h = hinge(w.model, w.data, bodies, d)
        if deg == 0.0:
            tip = tipping_deg(w.model, w.data, bodies, h)
            assert tip == pytest.approx(76.0, abs=1.0)
            grips = side_grips(w.model, w.data, bodies, d, h)
            for side in (1, -1):
                best = grips[side][0]
                assert inst_of[best.body].startswith("leg_") and best.stop_deg < tip + TIP_MARGIN
                assert all(g.stop_deg < tip for g in grips[side])  # no grip of the flat stool passes the tip
                heights = []
                for g in grips[side]:  # every pre-grasp (8 cm back) within what a level hand reaches from the stance
                    T = w.pose(inst_of[g.body])
                    p = T[:3, :3] @ np.asarray(g.point) + T[:3, 3]
                    reach = float(np.hypot(p[0] - g.stance[0], p[1] - g.stance[1]))
                    near, far = reach_band(float(p[2]))
                    assert near <= reach - PRE_GRASP and reach <= far + 1e-9, (p, reach, near, far)
                    heights.append(float(p[2]))
                assert min(heights) > 0.15  # a grip 0.14 m up had failed 'unreachable' (its pre-grasp too near)
        else:
            assert h[0][2] == pytest.approx(0.0005, abs=0.002)  # still the shelf's edge on the floor
            grips = side_grips(w.model, w.data, bodies, d, h, turn_deg=90.0 - deg, min_deg=1.0)
            R = w.pose("shelf")[:3, :3]
            for side in (1, -1):
                assert grips[side][0].stop_deg == pytest.approx(90.0 - deg, abs=1.0)  # the best reaches 90°
                on = [g for g in grips[side] if inst_of[g.body] == "shelf"]
                assert on and on[0].stop_deg == pytest.approx(90.0 - deg, abs=1.0)
                assert on[0].width_m == pytest.approx(0.05, abs=1e-3)  # across the shelf's thickness
                assert abs(float(np.asarray(on[0].closing) @ R[:, 2])) > 0.99  # along the shelf's normal
                assert np.allclose(on[0].approach, (0.0, -side, 0.0), atol=1e-6)
        assert ex.teleports == 0


def test_the_stool_is_flipped_with_a_regrasp_partway():
    """The stool's shelf with its legs (welded by the set-up), flipped by the blueprint's two youBots:
    the first 90° is turned in two parts (leg grips to 58°, then each robot in turn lets go and takes a
    grip for the rest of the turn while the other holds, the assembly not falling back), the second as
    the Lack's;
    it ends on its four legs, the shelf level 0.20-0.25 m up, zero teleports."""
    from ikeabot.sim.actions import make_action
    from ikeabot.sim.robot.handle import eq_id
    from ikeabot.sim.tasks import Task

    kit = kit_of("lack_stool")
    prepare, legs = _stool_tilted(kit, 0.0)
    ex = PhysicsExecutor(program_of(DATA / "lack_stool" / "blueprint.abpl"), kit, None, prepare=prepare)
    w = ex.world
    robots = ("delivery_robot[0]", "assembly_robot[0]")
    welds = [[eq_id(w.model, ex.crew.holds[r].grip[ex.scene.part_body[i]]) for i in ["shelf"] + legs] for r in robots]
    action = make_action(Task("flip", robots, "shelf", flip_prop="upside_down"), ex)
    start, tilts, both_held = ex.now, [], 0.0
    st = action.tick(ex.now)
    while st.running and ex.now - start < 200.0:
        w.step()
        st = action.tick(ex.now)
        tilt = float(np.degrees(np.arccos(np.clip(w.pose("shelf")[2, 2], -1.0, 1.0))))
        tilts.append(tilt)
        if tilt < 88.0 and all(any(w.data.eq_active[e] for e in mine) for mine in welds):
            both_held = max(both_held, tilt)
    assert st.done, st
    tilts = np.asarray(tilts)
    first = tilts[tilts < 90.0]
    assert np.all(np.maximum.accumulate(first) - first < 4.0)  # never fell back while one robot held it
    assert both_held > 70.0  # both robots held it past where the first grips stop (59°), past the tip (76°)
    for leg in legs:
        assert w.corners([leg])[:, 2].min() == pytest.approx(0.0, abs=0.005)
    shelf = w.corners(["shelf"])
    assert shelf[:, 2].min() == pytest.approx(0.20, abs=0.01) and shelf[:, 2].max() == pytest.approx(0.25, abs=0.01)
    assert ex.teleports == 0 and not w.guard.events
