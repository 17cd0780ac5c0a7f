"""What the other example kits need physically: grasps chosen from a part's geometry (an edge grasp
of a standing panel), the fasten skill (a screw into a joint between two installed parts), and the
honest refusals (a part too heavy, a panel lying flat, a place in the floor)."""
from __future__ import annotations

import numpy as np
import pytest

from ikeabot.sim import grasps
from ikeabot.sim.actions import pick_up_side, screw_entry
from ikeabot.sim.execute import Options, simulate
from ikeabot.sim.kit import Geom, SimPartType
from ikeabot.sim.robot import workcell
from ikeabot.sim.robot.handle import body_pose, eq_id, weld_now
from ikeabot.sim.scene import Layout, start_layout
from ikeabot.sim.skills import tool
from ikeabot.sim.skills.actions import park
from ikeabot.sim.skills.fasten import Fasten
from ikeabot.sim.skills.status import Sequence

from ..helpers import DATA, kit_of, program_of
from .scenes import P, relative

PANEL = (0.018, 0.30, 0.40)  # an 18 mm board standing on its 300 mm edge, thickness along x


def _box_type(name, size, mass) -> SimPartType:
    return SimPartType(name, (Geom("box", tuple(size)),), (), mass)


def _lying(kit, inst):
    return start_layout(kit, Layout(), -1)[inst]


def test_grasps_follow_the_geometry():
    """The Lack leg as before (across its 50 mm, 30 % from its hole, tcp x at the hole's end); a round
    leg across its diameter; a panel lying flat has none, and says why."""
    g = grasps.Gripper.youbot()
    kit = kit_of("lack_table")
    leg = kit.part("leg_0")
    grasp = grasps.choose(leg, _lying(kit, "leg_0"), g, leg.holes[0])
    assert grasp.kind == "top" and grasp.width == pytest.approx(0.05)
    assert np.allclose(grasp.point, (0.12, 0.025, 0.03)) and np.allclose(grasp.x_axis, (-1, 0, 0))
    chair = kit_of("chair")
    round_leg = grasps.choose(chair.part("leg_0"), _lying(chair, "leg_0"), g, chair.part("leg_0").holes[0])
    assert round_leg.kind == "top" and 0.035 < round_leg.width < 0.041
    flat = grasps.choose(chair.part("seat"), _lying(chair, "seat"), g, chair.part("seat").holes[0])
    assert isinstance(flat, grasps.NoGrasp)
    assert "450 mm" in flat.reason and "30 mm" in flat.reason and "through the floor" in flat.reason
    standing = grasps.choose(_box_type("panel", PANEL, 0.2), _at((0, 0, 0.2)), g)
    assert standing.kind == "side" and standing.width == pytest.approx(0.018)
    assert abs(standing.closing[0]) == pytest.approx(1.0)  # across its thickness


def _at(pos, yaw_deg=0.0):
    T = np.eye(4)
    a = np.radians(yaw_deg)
    T[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    T[:3, 3] = pos
    return T


def test_edge_grasp_lifts_a_standing_panel_with_zero_teleports():
    cell = workcell.build(parts=[P("panel", PANEL, (0.9, 0.4, PANEL[2] / 2), mass=0.2)], robots=[(0.0, 0.0, 0.0)])
    r = cell.robots[0]
    panel = cell.body("panel")
    grasp = grasps.choose(_box_type("panel", PANEL, 0.2), body_pose(cell.data, panel), grasps.Gripper.youbot())
    assert grasp.kind == "side"
    weld = cell.holds[0].grip["panel"]
    (st,) = cell.run([pick_up_side(r, panel, grasp, weld, [panel], [])], 60.0)
    assert st.done, st
    assert cell.data.eq_active[eq_id(cell.model, weld)] and all(r.finger_contacts(panel))
    T = body_pose(cell.data, panel)
    assert T[2, 3] - PANEL[2] / 2 > 0.1  # off the floor
    assert T[2, 2] > 0.99  # still upright in the hand
    assert cell.guard.writes == 0


TRESTLE = (0.04, 0.35, 0.45)  # the bench's trestle (0.45 kg), thickness along x


def test_a_slanted_edge_grasp_lifts_a_panel_the_level_one_cannot():
    """The bench's 0.45 kg trestle standing on its edge: held level by its upright edge its weight is more
    than the wrist's (A4) 2 N·m (benchmarks/panels.py: 2.41 N·m static); the grasp chosen without a slant
    given is the steepest the pads hold (60° down, the wrist over the panel by 0.10 m more), and with it
    the panel is lifted, A4 within its effort, zero teleports."""
    import mujoco

    part = _box_type("panel", TRESTLE, 0.45)
    cell = workcell.build(parts=[P("panel", TRESTLE, (0.9, 0.4, TRESTLE[2] / 2), mass=0.45)], robots=[(0.0, 0.0, 0.0)])
    r, panel = cell.robots[0], cell.body("panel")
    grasp = grasps.choose(part, body_pose(cell.data, panel), grasps.Gripper.youbot(), tilt_deg=None)
    assert grasp.kind == "side" and grasp.tilt_deg == 60.0
    assert grasp.approach[2] == pytest.approx(-np.sin(np.radians(60.0)))
    assert abs(float(np.dot(grasp.x_axis, grasp.approach))) < 1e-9 and abs(grasp.closing[0]) == pytest.approx(1.0)
    weld = cell.holds[0].grip["panel"]
    a4 = mujoco.mj_name2id(cell.model, mujoco.mjtObj.mjOBJ_ACTUATOR, r.names.arm_actuators[3])
    (st,) = cell.run([pick_up_side(r, panel, grasp, weld, [panel], [])], 60.0)
    assert st.done, st
    assert cell.data.eq_active[eq_id(cell.model, weld)] and all(r.finger_contacts(panel))
    T = body_pose(cell.data, panel)
    assert T[2, 3] - TRESTLE[2] / 2 > 0.04 and T[2, 2] > 0.99  # off the floor, upright
    assert abs(cell.data.actuator_force[a4]) < 0.95 * cell.model.actuator_forcerange[a4, 1]
    assert cell.guard.writes == 0


@pytest.fixture(scope="module")
def screw_cell():
    """A fixed upright board, a block standing against it held by a stand it is welded to (installed),
    and a youBot that has taken its Torq tool: the block is fastened to the board through its 60 mm."""
    x = 0.55
    cell = workcell.build(parts=[P("board", (0.02, 0.3, 0.4), (x + 0.05, 0.0, 0.2), fixed=True),
                                 P("stand", (0.06, 0.1, 0.15), (x + 0.01, 0.0, 0.075), fixed=True),
                                 P("block", (0.06, 0.1, 0.1), (x + 0.01, 0.0, 0.2))],
                          robots=[(0.0, 0.0, 0.0)], joints=[("block", "board"), ("block", "stand")])
    weld_now(cell.model, cell.data, eq_id(cell.model, cell.joints[("block", "stand")]))
    r = cell.robots[0]
    (st,) = cell.run([Sequence(tool.ToolUndock(r), park(r))], 30.0)
    assert st.done, st
    return cell


BLOCK_HOLE = ((0.03, 0.0, 0.0), (-1.0, 0.0, 0.0))  # on the face against the board, into the block
BOARD_HOLE = ((-0.01, 0.0, 0.0), (1.0, 0.0, 0.0))  # on the board's face toward the robot
ENTRY = ((-0.03, 0.0, 0.0), (1.0, 0.0, 0.0))  # the block's outer face, the screw going away from the robot


def _fasten(cell, **kw):
    block, board = cell.body("block"), cell.body("board")
    return Fasten(cell.robots[0], (block, *ENTRY), block, BLOCK_HOLE, board, BOARD_HOLE,
                  cell.joints[("block", "board")], **kw)


def test_fasten_joins_two_installed_parts(screw_cell):
    cell = screw_cell.fork()
    before = relative(cell, "board", "block")
    f = _fasten(cell)
    (st,) = cell.run([f], 60.0)
    assert st.done, st
    assert cell.data.eq_active[eq_id(cell.model, cell.joints[("block", "board")])]
    assert f.result["turns"] == pytest.approx(12.0, abs=0.05)  # 12 mm at 1 mm per turn
    assert f.result["tool_lateral_m"] < 0.002
    after = relative(cell, "board", "block")
    assert np.linalg.norm(after[:3, 3] - before[:3, 3]) < 1e-3  # welded where the parts were
    assert cell.guard.writes == 0


def test_fasten_misses_when_the_holes_disagree(screw_cell):
    cell = screw_cell.fork()
    true_block_hole = ((0.03, 0.008, 0.0), (-1.0, 0.0, 0.0))  # 8 mm off where the robot believes it is
    (st,) = cell.run([_fasten(cell, true_part_hole=true_block_hole)], 60.0)
    assert st.failed and st.cause == "missed hole", st
    assert "8.0 mm" in st.detail
    assert not cell.data.eq_active[eq_id(cell.model, cell.joints[("block", "board")])]
    assert cell.guard.writes == 0


def _run_steps(kit: str, steps: str):
    bp = DATA / kit / "blueprint.abpl"
    return simulate(program_of(bp, text=bp.read_text() + steps), kit_of(kit), None, Options())


def test_a_part_too_heavy_for_the_team_fails_with_too_heavy():
    report = _run_steps("lack_stool", "step pick_up_seat(delivery_robot[0], seat);\n")
    (step,) = report.steps
    assert not step["ok"] and step["cause"] == "too heavy"
    assert "seat weighs 1.09 kg; delivery_robot[0] can carry 0.50 kg" in step["detail"]
    assert not report.success and report.teleports == 0


def test_a_trestle_is_picked_handed_off_by_its_edges_and_placed_on_the_top():
    """The bench's first trestle (0.45 kg) in the kit's own scene (standing as it stands in the build,
    `layout.as_built`): the delivery robot takes it by one upright edge slanted down, the assembly robot
    by the other, and places it on the top lying upside down (skills.place): within 2 mm and 1 deg of
    its place, joined to the top, zero teleports."""
    report = _run_steps("bench", "step s1: undock_tool(assembly_robot[0]);\n"
                                 "step s2: pick_up_trestle(delivery_robot[0], trestle[0]);\n"
                                 "step s3: hand_off(delivery_robot[0], assembly_robot[0], trestle[0]) after s1, s2;\n"
                                 "step s5: attach_trestle_to_top(assembly_robot[0], trestle[0], top) with "
                                 "{ top.hole[0] = top.hole[0]; trestle.top_hole[0] = trestle[0].top_hole[0]; } after s3;\n")
    assert [s["ok"] for s in report.steps] == [True] * 4, report.steps
    err = report.parts["trestle_0"]
    assert err["pos_error_m"] < 0.002 and err["angle_error_deg"] < 1.0, err
    assert report.teleports == 0 and not report.goal_met


def test_a_panel_lying_flat_cannot_be_grasped():
    report = _run_steps("bookshelf", "step pick_up_shelf(delivery_robot[0], shelf[0]);\n")
    (step,) = report.steps
    assert not step["ok"] and step["cause"] == "cannot grasp"
    assert "through the floor" in step["detail"]


def test_the_screw_goes_through_the_thinner_part():
    """The stool's seat bolted to a post: through the 50 mm seat, not the 200 mm post."""
    from types import SimpleNamespace

    kit = kit_of("lack_stool")
    ex = SimpleNamespace(kit=kit)
    (seat, sh), (post, ph) = ("seat", 1), ("post_1", 1)
    outer, entry, d, through = screw_entry(ex, post, ph, seat, sh)
    assert outer == "seat" and through == pytest.approx(0.05)
    hole = kit.part("seat").holes[sh]
    assert np.allclose(d, -np.asarray(hole.direction))  # toward the joint, out of the seat's mating face
    assert np.allclose(np.asarray(entry) + through * np.asarray(d), hole.position)


def _executor(kit: str):
    from ikeabot.sim.executor import PhysicsExecutor

    return PhysicsExecutor(program_of(DATA / kit / "blueprint.abpl"), kit_of(kit))


def test_a_fasten_step_is_the_fasten_skill_and_a_screw_or_place_from_under_the_floor_is_refused():
    from ikeabot.sim.actions import Refusal, make_action
    from ikeabot.sim.tasks import Task

    from ikeabot.sim.executor import PhysicsExecutor

    kit = kit_of("bench")
    ex = PhysicsExecutor(program_of(DATA / "bench" / "blueprint.abpl"), kit, prepare=_bench_standing(kit))
    ((t, th), (s, sh)), = [m for m in kit.matings if {m[0][0], m[1][0]} == {"stretcher", "trestle_1"}]
    action = make_action(Task("fasten", ("assembly_robot[0]",), "stretcher", "trestle_1", (("stretcher", sh), (t, th))), ex)
    assert any(isinstance(p, Fasten) for p in action.parts)
    # the bench's top lying upside down: a trestle's second screw would go in through the top from its face
    # on the floor (and the trestle's 450 mm are longer than a screw)
    ex = _executor("bench")
    ((a, ah), (b, bh)), = [m for m in kit.matings if {m[0][0], m[1][0]} == {"trestle_0", "top"} and
                           (m[0][1] if m[0][0] == "top" else m[1][1]) == 1]
    holes = {a: ah, b: bh}
    refused = make_action(Task("fasten", ("assembly_robot[0]",), "trestle_0", "top",
                               (("trestle_0", holes["trestle_0"]), ("top", holes["top"]))), ex)
    assert isinstance(refused, Refusal) and refused.cause == "blocked", refused
    assert "40 mm of top" in refused.detail and "450 mm of trestle_0" in refused.detail
    assert "from top's face on the floor" in refused.detail
    ex = _executor("chair")  # the seat lies upside down until the flip; the back's place is under it
    refused = make_action(Task("attach", ("assembly_robot[0]",), "back", "seat", (("back", 0), ("seat", 4))), ex)
    assert isinstance(refused, Refusal) and refused.cause == "blocked"
    assert "back's place on seat is 500 mm below the floor" in refused.detail


def _bench_standing(kit):
    """prepare(world): the bench as it stands at the end (the top 0.45 m up on its trestles), the trestles
    joined to the top and the stretcher to trestle_0 only (set-up before sealing: no teleports)."""
    import mujoco

    def prepare(world):
        # as it rests: the top as in its own frame (the blueprint builds it upside down), over the base's
        # start, its lowest point 1 mm up
        frame = np.eye(4)
        frame[:3, :3] = kit.poses[kit.base][:3, :3].T
        assert np.allclose(frame[:3, :3] @ kit.rest_up, [0, 0, 1])
        pts = np.vstack([kit.part(i).corners() @ (frame[:3, :3] @ kit.poses[i][:3, :3]).T
                         + frame[:3, :3] @ kit.poses[i][:3, 3] for i in kit.instances])
        frame[:2, 3] = world.scene.start_poses[kit.base][:2, 3] - (pts[:, :2].max(0) + pts[:, :2].min(0)) / 2
        frame[2, 3] = 0.001 - pts[:, 2].min()
        for inst in kit.instances:
            T = frame @ kit.poses[inst]
            q = np.zeros(4)
            mujoco.mju_mat2Quat(q, T[:3, :3].reshape(9))
            world.write_state(world.scene.part_body[inst], qpos=np.concatenate([T[:3, 3], q]))
        for a, b in (("trestle_0", "top"), ("trestle_1", "top"), ("stretcher", "trestle_0")):
            world.join(a, b)
    return prepare


def test_fasten_in_the_bench_aligns_and_captures_by_the_true_holes():
    """The bench's last step in its own scene, through the executor's action: the assembly robot takes
    its tool, drives to face trestle_1's outer face, aligns the ring on the stretcher joint's axis (the
    screw through the 40 mm trestle); whether the screw is captured is decided by where the two holes
    really are: the stretcher, held by its one joint at trestle_0, sags at this end."""
    from ikeabot.sim.actions import make_action
    from ikeabot.sim.executor import PhysicsExecutor
    from ikeabot.sim.tasks import Task

    kit = kit_of("bench")
    ex = PhysicsExecutor(program_of(DATA / "bench" / "blueprint.abpl"), kit, prepare=_bench_standing(kit))
    ((t, th), (s, sh)), = [m for m in kit.matings if {m[0][0], m[1][0]} == {"stretcher", "trestle_1"}]
    if t == "stretcher":
        (t, th), (s, sh) = (s, sh), (t, th)
    robot = "assembly_robot[0]"
    action = make_action(Task("fasten", (robot,), "stretcher", "trestle_1", (("stretcher", sh), ("trestle_1", th))), ex)
    (fasten,) = [p for p in action.parts if isinstance(p, Fasten)]
    st = action.tick(ex.now)
    while st.running and ex.now < 120.0:
        ex.crew.hold_idle({robot})
        ex.world.step()
        st = action.tick(ex.now)
    err = fasten.result
    assert err["tool_lateral_m"] < 0.001 and err["tool_angle_deg"] < 1.0, (st, err)  # the ring on the joint's axis
    captured = err["hole_lateral_m"] <= 0.004 and err["hole_angle_deg"] <= 4.0
    if captured:
        assert st.done and ex.world.weld_active("stretcher", "trestle_1"), st
    else:
        assert st.failed and st.cause == "missed hole" and "two holes" in st.detail, st
        assert not ex.world.weld_active("stretcher", "trestle_1")
    assert ex.world.teleports == 0


SHORT_LEG = (0.2, 0.05, 0.05)  # the stool's leg: frame at its centre, the hole end at -x, axis +x
SHORT_LEG_HOLE = ((-0.1, 0.0, 0.0), (1.0, 0.0, 0.0))
BOARD_CORNER_HOLE = ((-0.2495, -0.2495, 0.025), (0.0, 0.0, -1.0))  # a corner hole on a 0.551 m board's upper face


def test_a_short_leg_is_screwed_in_with_the_ring_along_it():
    """The stool's 0.2 m leg into a board on the floor: held 0.17 m up in the ring, the ring is 0.22 m
    up, too low for its axis to be vertical with the wrist under it, so the taker takes the leg from
    above with the ring's axis along the leg (the wrist above the ring, the arm turned back over the
    base), and screws it in vertically; the giver grips it near its far end so its hole end hangs low."""
    from ikeabot.sim.skills import actions

    cell = workcell.build(parts=[P("leg", SHORT_LEG, (0.5, 0.0, 0.025)),
                                 P("top", (0.551, 0.551, 0.05), (1.3, 1.3, 0.025), fixed=True)],
                          robots=[(0.0, 0.0, 0.0), (1.2, -0.4, 90.0)], joints=[("leg", "top")])
    g, k = cell.robots
    leg, top = cell.body("leg"), cell.body("top")
    grasp = actions.GraspSpec((-0.1 + 0.13, 0.0, 0.005), x_axis=(-1.0, 0.0, 0.0))  # 65 % of the way up
    (st,) = cell.run([actions.pick_up(g, leg, grasp, cell.holds[0].grip["leg"], [leg, top], [k])], 60.0)
    assert st.done, st
    station = (0.1 - 0.03, 0.0, 0.0)
    (st,) = cell.run([actions.hand_off(g, k, leg, cell.holds[0].grip["leg"], cell.holds[1].ring["leg"], station,
                                       obstacles=[leg, top], ring_along=True)], 60.0)
    assert st.done, st
    assert cell.data.xmat[k.ring_body].reshape(3, 3)[:, 0] @ [0, 0, 1] > 0.99  # the ring's axis up, along the leg
    assert cell.data.xpos[k.ring_body][2] < 0.3  # lower than a vertical ring goes with the wrist under it
    def twist():  # the leg's turn about its axis from square with the board's edges (its quarter turns alike)
        y = relative(cell, "top", "leg")[:3, 1]
        return (float(np.arctan2(y[1], y[0])) + np.pi / 4) % (np.pi / 2) - np.pi / 4

    at = actions.attach(k, leg, SHORT_LEG_HOLE, top, BOARD_CORNER_HOLE, cell.joints[("leg", "top")],
                        cell.holds[1].ring["leg"], [leg, top], [g], ring_along=True, clear_end=0.23, approach=0.025,
                        twist=twist)
    (st,) = cell.run([at], 60.0)
    assert st.done, st
    T = relative(cell, "top", "leg")
    assert np.linalg.norm(T[:3, 3] - (np.asarray(BOARD_CORNER_HOLE[0]) + [0, 0, 0.1])) < 0.002
    assert T[2, 0] > np.cos(np.radians(1.0))  # standing vertical on the board
    from ikeabot.sim.skills.screw import Screw

    (screw,) = [p for p in at.parts if isinstance(p, Screw)]
    assert 12.0 <= screw.result["turns"] <= 12.3  # the whole turns, then on until the faces are square
    assert abs(np.degrees(twist())) < 1.0, screw.result  # its faces along the board's edges
    assert cell.data.eq_active[eq_id(cell.model, cell.joints[("leg", "top")])]
    assert not cell.data.eq_active[eq_id(cell.model, cell.holds[1].ring["leg"])]
    assert cell.guard.writes == 0


def test_a_legs_twist_is_measured_from_its_place_up_to_its_own_quarter_turns():
    """What the screw squares (sim/actions.twist_from_place): the stool's leg at its place in the shelf,
    turned about its axis by 30 deg, reads 30 deg either way round; turned a quarter turn it is square."""
    import mujoco

    from ikeabot.sim.actions import twist_from_place
    from ikeabot.sim.executor import PhysicsExecutor

    kit = kit_of("lack_stool")
    (leg, lh), (shelf, sh) = next((a, b) if a[0] == "leg_0" else (b, a) for a, b in kit.matings
                                  if "leg_0" in (a[0], b[0]))
    axis = kit.poses[leg][:3, :3] @ np.asarray(kit.part(leg).holes[lh].direction, float)
    hole = kit.poses[leg][:3, :3] @ np.asarray(kit.part(leg).holes[lh].position, float) + kit.poses[leg][:3, 3]
    readings = {}
    for deg in (30.0, -30.0, 90.0):
        def prepare(world, deg=deg):
            frame = world.scene.start_poses[kit.base] @ np.linalg.inv(kit.poses[kit.base])
            turn = np.eye(4)
            R, q = np.zeros(9), np.zeros(4)
            mujoco.mju_axisAngle2Quat(q, axis, np.radians(deg))
            mujoco.mju_quat2Mat(R, q)
            turn[:3, :3] = R.reshape(3, 3)
            turn[:3, 3] = hole - turn[:3, :3] @ hole  # about the leg's own axis through its hole
            T = frame @ turn @ kit.poses[leg]
            mujoco.mju_mat2Quat(q, T[:3, :3].reshape(9))
            world.write_state(world.scene.part_body[leg], qpos=np.concatenate([T[:3, 3], q]))
        ex = PhysicsExecutor(program_of(DATA / "lack_stool" / "blueprint.abpl"), kit, prepare=prepare)
        readings[deg] = np.degrees(twist_from_place(ex, leg, lh, shelf)())
    assert abs(readings[30.0]) == pytest.approx(30.0, abs=0.1) and abs(readings[-30.0]) == pytest.approx(30.0, abs=0.1)
    assert readings[30.0] == pytest.approx(-readings[-30.0], abs=0.1)
    assert abs(readings[90.0]) < 0.1


def test_a_mesh_leg_is_an_obstacle_as_long_as_the_leg():
    """The chair's round leg (an OBJ mesh, 0.45 m along x) is avoided by its whole length: its footprint
    once came from the mesh geom's sizes read as a cylinder's, a 40 mm square, and a pick-up stance
    stood on the leg's end and pushed it 0.1 m away."""
    import mujoco

    from ikeabot.sim.scene import build_scene
    from ikeabot.sim.skills.navigate import footprint

    kit = kit_of("chair")
    scene = build_scene(kit, [])
    m = scene.spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    poly = footprint(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, scene.part_body["leg_0"]))
    T = scene.start_poses["leg_0"]
    pts = kit.part("leg_0").corners() @ T[:3, :3].T + T[:3, 3]
    assert np.allclose(np.ptp(poly, axis=0), np.ptp(pts[:, :2], axis=0), atol=0.005)
    assert np.ptp(poly, axis=0).max() == pytest.approx(0.45, abs=0.005)



PLACE_PANEL_HOLE = ((0.0, 0.10, -0.20), (0.0, 0.0, 1.0))  # on the standing panel's bottom edge, axis up into it
PLACE_BOARD_HOLE = ((0.0, 0.0, 0.025), (0.0, 0.0, -1.0))  # on the fixed board's upper face


def _place_panel(true_target_hole=None):
    """A 0.2 kg panel picked by its upright edge (pick_up_side) and placed, held in the gripper, with its
    bottom-edge hole on a board's hole 5 cm along and 5 cm up from where it stood (skills.place)."""
    from ikeabot.sim.skills.place import Place

    cell = workcell.build(parts=[P("panel", PANEL, (0.9, 0.4, PANEL[2] / 2), mass=0.2),
                                 P("board", (0.3, 0.3, 0.05), (0.9, 0.55, 0.025), fixed=True)],
                          robots=[(0.0, 0.0, 0.0)], joints=[("panel", "board")])
    r = cell.robots[0]
    panel, board = cell.body("panel"), cell.body("board")
    grasp = grasps.choose(_box_type("panel", PANEL, 0.2), body_pose(cell.data, panel), grasps.Gripper.youbot())
    weld = cell.holds[0].grip["panel"]
    (st,) = cell.run([pick_up_side(r, panel, grasp, weld, [panel], [])], 60.0)
    assert st.done, st
    place = Place(r, panel, PLACE_PANEL_HOLE, board, PLACE_BOARD_HOLE, cell.joints[("panel", "board")], weld,
                  true_target_hole=true_target_hole, rot=lambda: np.eye(3))
    (st,) = cell.run([place], 60.0)
    return cell, place, st


def test_a_panel_held_in_the_gripper_is_placed_on_its_hole_and_fixed():
    cell, place, st = _place_panel()
    assert st.done, st
    joint = eq_id(cell.model, cell.joints[("panel", "board")])
    assert cell.data.eq_active[joint] and not cell.data.eq_active[eq_id(cell.model, cell.holds[0].grip["panel"])]
    T = relative(cell, "board", "panel")  # the panel's hole on the board's, the panel upright
    hole = T[:3, :3] @ np.asarray(PLACE_PANEL_HOLE[0]) + T[:3, 3]
    assert np.linalg.norm(hole - np.asarray(PLACE_BOARD_HOLE[0])) < 0.002
    assert T[2, 2] > np.cos(np.radians(1.0))
    assert place.result["capture_lateral_m"] < 0.002
    assert cell.guard.writes == 0


def test_a_panel_placed_beside_the_true_hole_misses_it():
    true = ((0.008, 0.0, 0.025), (0.0, 0.0, -1.0))  # the board's hole really 8 mm off where the robot aims
    cell, place, st = _place_panel(true_target_hole=true)
    assert st.failed and st.cause == "missed hole" and "8.0 mm" in st.detail, st
    assert not cell.data.eq_active[eq_id(cell.model, cell.joints[("panel", "board")])]
    assert cell.data.eq_active[eq_id(cell.model, cell.holds[0].grip["panel"])]  # still held
    assert cell.guard.writes == 0


def test_an_attach_of_a_part_held_in_the_gripper_is_the_place_skill():
    """The bench's trestle in the assembly robot's gripper (a panel: the ring does not go over it): its
    attach into the top lying upside down drives to the top's hole and places the trestle (skills.place)
    turned as at its place, instead of having no skill."""
    from ikeabot.sim.actions import make_action
    from ikeabot.sim.skills.place import Place
    from ikeabot.sim.tasks import Task

    ex = _executor("bench")
    robot = "assembly_robot[0]"
    ex.crew.held_parts = lambda: {robot: "trestle_0"}  # (as the read-back says once it holds it)
    action = make_action(Task("attach", (robot,), "trestle_0", "top", (("trestle_0", 0), ("top", 0))), ex)
    (place,) = [p for p in action.parts if isinstance(p, Place)]
    kit, w = ex.kit, ex.world
    want = w.pose("top")[:3, :3] @ (np.linalg.inv(kit.poses["top"]) @ kit.poses["trestle_0"])[:3, :3]
    assert np.allclose(place.rot(), want)
    assert place.grip_weld == ex.crew.holds[robot].grip[ex.scene.part_body["trestle_0"]]


def _stool_standing(kit):
    """prepare(world): the stool's shelf standing on its four legs (welded), as it rests after the flip,
    over the base's start, its lowest point 1 mm up; the posts and the seat wait in the layout."""
    import mujoco

    legs = [i for i in kit.instances if i.startswith("leg_")]

    def prepare(world):
        up = np.asarray(kit.rest_up, float)
        R = np.eye(3) if up[2] > 0.99 else np.diag([1.0, -1.0, -1.0])  # half a turn about x
        assert np.allclose(R @ up, [0, 0, 1])
        frame = np.eye(4)
        frame[:3, :3] = R
        insts = [kit.base] + legs
        pts = np.vstack([kit.part(i).corners() @ (R @ kit.poses[i][:3, :3]).T + R @ kit.poses[i][:3, 3] for i in insts])
        frame[:2, 3] = world.scene.start_poses[kit.base][:2, 3] - (pts[:, :2].max(0) + pts[:, :2].min(0)) / 2
        frame[2, 3] = 0.001 - pts[:, 2].min()
        for inst in insts:
            T = frame @ kit.poses[inst]
            q = np.zeros(4)
            mujoco.mju_mat2Quat(q, T[:3, :3].reshape(9))
            world.write_state(world.scene.part_body[inst], qpos=np.concatenate([T[:3, 3], q]))
        for leg in legs:
            world.join(leg, kit.base)
    return prepare


def test_a_post_goes_into_the_shelf_standing_on_its_legs():
    """The stool after its flip (set up before sealing): the delivery robot picks a post from its row, the
    assembly robot's way to the far side of it is blocked among the rows, so the giver brings the post
    to it; the post, held in the Torq ring, is carried with the wrist over the shelf 0.25 m up (it had
    pushed the shelf along) and screwed in standing, square with the shelf."""
    from ikeabot.sim.actions import make_action
    from ikeabot.sim.executor import PhysicsExecutor
    from ikeabot.sim.tasks import Task

    kit = kit_of("lack_stool")
    ex = PhysicsExecutor(program_of(DATA / "lack_stool" / "blueprint.abpl"), kit, prepare=_stool_standing(kit))
    d, a = "delivery_robot[0]", "assembly_robot[0]"
    (s, sh), (p, ph) = next(m for m in kit.matings if m[1][0] == "post_0" and m[0][0] == "shelf")
    shelf_at = ex.world.pose("shelf")[:3, 3].copy()
    for task in (Task("tool_undock", (a,)), Task("pick_up", (d,), p), Task("hand_off", (d, a), p),
                 Task("attach", (a,), p, s, ((p, ph), (s, sh)))):
        action = make_action(task, ex)
        start = ex.now
        st = action.tick(ex.now)
        while st.running and ex.now - start < 120.0:
            ex.crew.hold_idle(set(task.robots))
            ex.world.step()
            st = action.tick(ex.now)
        assert st.done, (task.text(), st)
    assert ex.world.weld_active(p, s)
    T = np.linalg.inv(ex.world.pose(s)) @ ex.world.pose(p)
    place = np.linalg.inv(kit.poses[s]) @ kit.poses[p]
    assert np.linalg.norm(T[:3, 3] - place[:3, 3]) < 0.003  # at its place on the shelf
    from ikeabot.sim.symmetry import angle_error_deg, symmetries

    assert angle_error_deg(place[:3, :3], T[:3, :3], symmetries(kit.part(p))) < 2.0  # square (up to its quarter turns)
    assert np.linalg.norm(ex.world.pose(s)[:2, 3] - shelf_at[:2]) < 0.01  # the shelf was not pushed
    assert ex.world.teleports == 0


def test_a_waiting_robot_stands_out_of_the_way_of_every_stance_at_the_assembly():
    """skills.parking (no physics): the delivery robot, beside the stool's shelf, is sent to the nearest
    pose at reach + navigation's robot spacing from the shelf's footprint, clear of the parts lying in
    the layout and of the other robot; one that stands that far already stays where it is."""
    from ikeabot.sim.skills.navigate import base_rect, footprint, poly_distance, polys_overlap
    from ikeabot.sim.skills.parking import CLEAR, wait_distance, wait_pose

    ex = _executor("lack_stool")
    giver, taker = ex.crew.handle("delivery_robot[0]"), ex.crew.handle("assembly_robot[0]")
    m, d = ex.world.model, ex.world.data
    shelf = ex.world.body["shelf"]
    reach = 0.64
    x, y, yaw = wait_pose(giver, [shelf], reach, list(ex.world.body.values()), [taker])
    assert poly_distance(footprint(m, d, shelf), np.array([[x, y]]))[0] == pytest.approx(wait_distance(reach), abs=0.002)
    assert yaw == pytest.approx(giver.base_pose()[2])
    rect = base_rect(x, y, yaw, CLEAR)
    assert not any(polys_overlap(rect, footprint(m, d, b)) for b in ex.world.body.values() if b != shelf)
    assert not polys_overlap(rect, base_rect(*taker.base_pose()))
    # a robot that stands that far already stays where it is (the seat, waiting in the layout, far off)
    seat = ex.world.body["seat"]
    here = poly_distance(footprint(m, d, seat), np.array([giver.base_pose()[:2]]))[0]
    short = here - wait_distance(0.0) - 0.05  # a reach whose wait distance it is beyond
    assert short > 0
    assert wait_pose(giver, [seat], short, list(ex.world.body.values()), [taker]) == pytest.approx(giver.base_pose())
