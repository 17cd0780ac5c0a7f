"""Two robots place a panel together (skills.place_team): each takes one upright edge of a light panel
standing on the floor, they carry it up, across and down onto a raised support, the hole is captured and
the joint welded; both let go and back out. Nothing writes a pose (teleports 0)."""
from __future__ import annotations

import numpy as np
import pytest

from ikeabot.sim import grasps
from ikeabot.sim.actions import onto_edge, team_grip
from ikeabot.sim.kit import Geom, SimPartType
from ikeabot.sim.robot import workcell
from ikeabot.sim.robot.handle import body_pose
from ikeabot.sim.skills.place_team import Seat, team_place

SIZE = (0.30, 0.02, 0.40)  # the panel: 0.3 m wide, 20 mm thick, 0.4 m tall (too tall to grasp from above)
SUPPORT = (0.40, 0.20, 0.10)  # fixed box, its top 0.10 m up, its near edge at y = 0.05
PART_HOLE = (np.array([0.0, 0.0, -0.20]), np.array([0.0, 0.0, 1.0]))  # the panel's bottom, into it
TARGET_HOLE = (np.array([0.0, 0.08, 0.05]), np.array([0.0, 0.0, -1.0]))  # the support's top, into it
PLACE = np.array([0.0, 0.03, 0.30])  # the panel's centre at its place


def _panel_scene():
    """The 0.2 kg panel standing on the floor beside the support, a robot at each side, and each robot's
    skill onto the upright edge nearer it (with its grasp weld): (cell, panel, support, robots, grips)."""
    cell = workcell.build(parts=[workcell.Part("panel", SIZE, (0.0, 0.12, 0.20), mass=0.2),
                                 workcell.Part("support", SUPPORT, (0.0, -0.05, 0.05), fixed=True)],
                          robots=[(-0.9, 0.1, 0.0), (0.9, 0.1, 180.0)], joints=[("panel", "support")])
    panel, support = cell.body("panel"), cell.body("support")
    part = SimPartType("panel", (Geom("box", SIZE),), (), 0.2)
    robots = cell.robots
    T = body_pose(cell.data, panel)
    grips = []
    edges = [team_grip(part, T, None, e, 0.16) for e in (0, 1)]
    for k, r in enumerate(robots):  # each robot the edge nearer it
        g = min(edges, key=lambda g: np.linalg.norm(T[:3, :3] @ np.asarray(g.point) + T[:3, 3] - r.tcp_pos()))
        weld = cell.holds[k].grip["panel"]
        grips.append((onto_edge(r, panel, g, weld, [panel, support], [o for o in robots if o is not r]), weld))
    return cell, panel, support, robots, grips


@pytest.fixture(scope="module")
def placed():
    cell, panel, support, robots, grips = _panel_scene()
    gap = 0.001
    path = lambda: [np.array([0.0, 0.12, 0.35]), np.array([0.0, 0.03, 0.35]), PLACE + [0.0, 0.0, gap]]  # noqa: E731
    seat = Seat(robots[0], panel, PART_HOLE, support, TARGET_HOLE, "joint__panel__support")
    skill = team_place(robots, panel, grips, path, lambda: np.eye(3), seat)
    (st,) = cell.run([skill], 150.0)
    for _ in range(50):  # 1 s: the panel rests on its weld and the support
        cell.step()
    return cell, st, seat


def test_two_robots_put_the_panel_on_its_place(placed):
    cell, st, seat = placed
    assert st.done, (st.cause, st.detail)
    T = body_pose(cell.data, cell.body("panel"))
    assert np.linalg.norm(T[:3, 3] - PLACE) < 0.004, T[:3, 3]
    assert np.degrees(np.arccos(np.clip((np.trace(T[:3, :3]) - 1) / 2, -1, 1))) < 2.0
    assert seat.result["capture_lateral_m"] < 0.004
    assert cell.guard.writes == 0  # nothing wrote a pose


def test_both_let_go(placed):
    cell, st, _ = placed
    panel = cell.body("panel")
    for k, r in enumerate(cell.robots):
        left, right = r.finger_contacts(panel)
        assert not (left or right)
        assert not cell.data.eq_active[__import__("ikeabot.sim.robot.handle", fromlist=["eq_id"]).eq_id(
            cell.model, cell.holds[k].grip["panel"])]
    joint = __import__("ikeabot.sim.robot.handle", fromlist=["eq_id"]).eq_id(cell.model, "joint__panel__support")
    assert cell.data.eq_active[joint]


BACK = (0.45, 0.03, 0.50)  # the chair's back's size, 0.3 kg (the narrower panel's slanted pick failed 'joint limit')
BACK_SUPPORT = (0.50, 0.20, 0.10)
BACK_HOLE = (np.array([0.0, 0.0, -0.25]), np.array([0.0, 0.0, 1.0]))
BACK_PLACE = np.array([0.0, 0.03, 0.35])


@pytest.fixture(scope="module")
def carried():
    """The whole way of actions._place_team in a small world: robot 0 picks the panel (standing 0.9 m from the
    support) by an upright edge, slanted down as for one robot (actions.pick_up_side), sets it down standing
    beside its place (actions.set_down at actions.staging_pose), and the two place it together
    (actions.place_together)."""
    from ikeabot.sim.actions import pick_up_side, place_together, set_down, staging_pose

    cell = workcell.build(parts=[workcell.Part("panel", BACK, (0.0, 0.9, 0.25), mass=0.3),
                                 workcell.Part("support", BACK_SUPPORT, (0.0, -0.05, 0.05), fixed=True)],
                          robots=[(-0.9, 0.9, 0.0), (-0.2, -1.1, 90.0)], joints=[("panel", "support")])
    panel, support = cell.body("panel"), cell.body("support")
    part = SimPartType("panel", (Geom("box", BACK),), (), 0.3)
    r0, r1 = cell.robots
    welds = [cell.holds[k].grip["panel"] for k in (0, 1)]
    g = grasps.choose(part, body_pose(cell.data, panel), grasps.Gripper.youbot(), None, tilt_deg=None)
    end = np.eye(4)
    end[:3, 3] = BACK_PLACE + [0.0, 0.0, 0.001]
    lo, hi = -np.asarray(BACK_SUPPORT) / 2, np.asarray(BACK_SUPPORT) / 2
    box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]) + [0, -0.05, 0.05]
    stage = staging_pose(end, part.corners(), box)
    seat = Seat(r0, panel, BACK_HOLE, support, TARGET_HOLE, "joint__panel__support")
    obstacles = [panel, support]
    steps = [pick_up_side(r0, panel, g, welds[0], obstacles, [r1]), set_down(r0, panel, welds[0], lambda: stage,
                                                                              obstacles, [r1])]
    statuses = []
    for s in steps:
        (st,) = cell.run([s], 90.0)
        statuses.append(st)
        if not st.done:
            return cell, statuses, stage, None
    staged = body_pose(cell.data, panel)
    (st,) = cell.run([place_together([r0, r1], panel, part, None, 0.25, welds, end, seat, obstacles)], 150.0)
    statuses.append(st)
    for _ in range(50):
        cell.step()
    return cell, statuses, stage, staged


def test_one_robot_sets_it_down_beside_its_place_and_two_place_it(carried):
    cell, statuses, stage, staged = carried
    assert all(st.done for st in statuses), [(st.cause, st.detail) for st in statuses]
    assert stage[1, 3] == pytest.approx(0.03 + 0.035 + 0.05, abs=1e-6)  # 5 cm clear of the support's edge
    assert np.linalg.norm(staged[:3, 3] - stage[:3, 3]) < 0.03  # it stood beside its place
    T = body_pose(cell.data, cell.body("panel"))
    assert np.linalg.norm(T[:3, 3] - BACK_PLACE) < 0.004, T[:3, 3]
    assert cell.guard.writes == 0


def test_the_chairs_back_is_out_of_two_youbots_reach_on_the_standing_chair():
    """actions.team_heights on the chair standing assembled (the seat's pose as it rests, its feet on the floor;
    no physics): the back's place is 0.48 m up; carried 5 cm over it a level hand would hold it below its
    bottom edge, and standing on the floor a grip that low is under a level hand's reach: without the kit's
    support the team place is refused before anything moves, saying so and how high a support must be."""
    from types import SimpleNamespace

    from ikeabot.sim.actions import team_heights

    from ..helpers import kit_of

    kit = kit_of("chair")
    frame = np.eye(4)
    frame[:3, :3] = kit.poses[kit.base][:3, :3].T  # as it rests: the seat as in its own frame
    pts = np.vstack([kit.part(i).corners() @ (frame[:3, :3] @ kit.poses[i][:3, :3]).T + frame[:3, :3] @ kit.poses[i][:3, 3]
                     for i in kit.instances])
    frame[2, 3] = -pts[:, 2].min()
    ex = SimpleNamespace(kit=kit, world=SimpleNamespace(pose=lambda inst: frame @ kit.poses[inst]))
    h, why = team_heights(ex, "back", "seat")
    assert h is None
    assert "bottom edge 0.48 m up" in why and "under the 0.13 m a level hand reaches" in why
    assert "needs one at least 0.15 m high" in why


def test_the_chairs_support_gives_the_team_grips_that_reach_both():
    """actions.team_support_height on the chair standing assembled: from the kit's 0.16 m support, grips slanted
    30 deg up 87.5 mm above the back's bottom edge put the wrists 0.145 m up there and 0.495 m up 3 cm over its
    place (within 0.14-0.50 m); a 0.12 m support leaves no such height and says how high one must be."""
    import dataclasses
    from types import SimpleNamespace

    from ikeabot.sim.actions import team_support_height

    from ..helpers import kit_of

    kit = kit_of("chair")
    frame = np.eye(4)
    frame[:3, :3] = kit.poses[kit.base][:3, :3].T
    pts = np.vstack([kit.part(i).corners() @ (frame[:3, :3] @ kit.poses[i][:3, :3]).T + frame[:3, :3] @ kit.poses[i][:3, 3]
                     for i in kit.instances])
    frame[2, 3] = -pts[:, 2].min()
    ex = SimpleNamespace(kit=kit, world=SimpleNamespace(pose=lambda inst: frame @ kit.poses[inst]))
    sup = dict(kit.layout)["support"]
    h, why = team_support_height(ex, "back", "seat", sup)
    assert why is None and h == pytest.approx(0.0875, abs=1e-3)
    low = dataclasses.replace(sup, size=(0.35, 0.10, 0.12))
    h, why = team_support_height(ex, "back", "seat", low)
    assert h is None and "the support would have to be at least 0.15 m high" in why


def test_the_chairs_recipe_gives_the_backs_place_to_both_robots_holder_first():
    """ikeabot.sim.tasks: the blueprint's two-robot attach (robot[0] holds the back) is a `place_team` task
    with the holder first; every other step keeps its single-robot reading."""
    from ..helpers import recipe_tasks

    tasks = recipe_tasks("chair")
    (team,) = [t for t in tasks if t.kind == "place_team"]
    assert team.robots == ("delivery_robot[0]", "assembly_robot[0]") and team.part == "back" and team.onto == "seat"
    assert [t.kind for t in tasks].count("attach") == 4 and [t.kind for t in tasks][-1] == "fasten"


CHAIR_SEAT_TOP = 0.48  # m: the chair's seat standing on its legs


@pytest.fixture(scope="module")
def from_support():
    """The chair's back's way in actions._place_team with the kit's support, in a small world: robot 0 picks the
    0.49 kg back-sized panel off the floor by an upright edge (slanted 60 deg down, low on the edge as grasp_spec
    takes a part the support serves), sets it down on a 0.16 m support (actions.set_down at actions.on_support),
    and the two take it by its upright edges slanted 30 deg up (actions.team_support_height's rule) and carry it
    over to beside a chair-like seat, up, over and down onto it (actions.place_together)."""
    import dataclasses

    import mujoco

    from ikeabot.sim.actions import (SET_CLEAR, SET_WRIST, TEAM_LIFT, TEAM_TILT, TEAM_WRIST_HIGH, TEAM_WRIST_LOW,
                                     on_support, pick_up_side, place_together, set_down, staging_pose)
    from ikeabot.sim.robot import youbot
    from ikeabot.sim.scene import Support

    sup = Support((0.0, -1.2), 0.0, (0.35, 0.10, 0.16), ("panel",))
    parts = [workcell.Part("panel", BACK, (0.0, -2.1, 0.25), mass=0.49),
             workcell.Part("support", sup.size, (0.0, -1.2, 0.08), fixed=True),
             workcell.Part("seat", (0.45, 0.45, 0.03), (0.0, 0.21, 0.465), fixed=True)]
    parts += [workcell.Part(f"leg{k}", (0.04, 0.04, 0.45), (x, y, 0.225), fixed=True)
              for k, (x, y) in enumerate([(-0.185, 0.025), (0.185, 0.025), (-0.185, 0.395), (0.185, 0.395)])]
    cell = workcell.build(parts=parts, robots=[(0.9, -2.1, 180.0), (-0.95, -1.2, 0.0)], joints=[("panel", "seat")])
    m = cell.model
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "support")
    m.geom_contype[g], m.geom_conaffinity[g] = 2, 1  # a fixture: the panel rests on it as on the floor (scene.py)
    m.body_contype[m.geom_bodyid[g]], m.body_conaffinity[m.geom_bodyid[g]] = 2, 1
    panel, seat_body = cell.body("panel"), cell.body("seat")
    part = SimPartType("panel", (Geom("box", BACK),), (), 0.49)
    r0, r1 = cell.robots
    welds = [cell.holds[k].grip["panel"] for k in (0, 1)]
    low = dataclasses.replace(grasps.Gripper.youbot(), side_wrist_z=SET_WRIST - sup.height - SET_CLEAR)
    g = grasps.choose(part, body_pose(cell.data, panel), low, None, tilt_deg=None)
    end = np.eye(4)
    end[:3, 3] = (0.0, 0.0, CHAIR_SEAT_TOP + BACK[2] / 2 + 0.001)
    seat_box = np.array([[x, y, z] for x in (-0.225, 0.225) for y in (-0.015, 0.435) for z in (0.45, 0.48)])
    beside = staging_pose(end, part.corners(), seat_box)
    drop = youbot.TCP_PAST_A4 * np.sin(np.radians(-TEAM_TILT))
    h = (max(TEAM_WRIST_LOW + drop - sup.height, 0.03) + TEAM_WRIST_HIGH + drop - CHAIR_SEAT_TOP - TEAM_LIFT) / 2
    seat = Seat(r0, panel, BACK_HOLE, seat_body, (np.array([0.0, -0.21, 0.015]), np.array([0.0, 0.0, -1.0])),
                "joint__panel__seat")
    obstacles = [cell.body(p.name) for p in parts]
    statuses = []
    for s in (pick_up_side(r0, panel, g, welds[0], obstacles, [r1]),
              set_down(r0, panel, welds[0], lambda: on_support(end, part.corners(), sup), obstacles, [r1])):
        (st,) = cell.run([s], 90.0)
        statuses.append(st)
        if not st.done:
            return cell, statuses, None
    staged = body_pose(cell.data, panel)
    (st,) = cell.run([place_together([r0, r1], panel, part, None, h, welds, end, seat, obstacles, tilt_deg=TEAM_TILT,
                                     via=tuple(beside[:2, 3]), lift=TEAM_LIFT)], 150.0)
    statuses.append(st)
    for _ in range(50):
        cell.step()
    return cell, statuses, staged


def test_one_robot_sets_it_on_the_support_and_two_take_it_from_there_onto_the_seat(from_support):
    cell, statuses, staged = from_support
    assert all(st.done for st in statuses), [(st.cause, st.detail) for st in statuses]
    assert np.linalg.norm(staged[:2, 3] - [0.0, -1.2]) < 0.02 and abs(staged[2, 3] - (0.16 + BACK[2] / 2)) < 0.005
    T = body_pose(cell.data, cell.body("panel"))
    assert np.linalg.norm(T[:3, 3] - [0.0, 0.0, CHAIR_SEAT_TOP + BACK[2] / 2]) < 0.004, T[:3, 3]
    assert np.degrees(np.arccos(np.clip((np.trace(T[:3, :3]) - 1) / 2, -1, 1))) < 2.0
    assert cell.data.eq_active[__import__("ikeabot.sim.robot.handle", fromlist=["eq_id"]).eq_id(cell.model,
                                                                                                 "joint__panel__seat")]
    assert cell.guard.writes == 0


def test_a_team_that_misses_the_hole_feels_about_it_and_captures_it():
    """skills.place_team.FeelAbout: the support's true hole 6 mm off where the team believes it (the 0.2 kg panel
    onto the 0.10 m support): the aligned try misses (capture 4 mm), the spiral's probes about the believed hole
    find it, the joint is made there; only the capture of each probe was read."""
    from ikeabot.sim.skills.search import Search

    cell, panel, support, robots, grips = _panel_scene()
    true_target = (TARGET_HOLE[0] + [0.006, 0.0, 0.0], TARGET_HOLE[1])
    path = lambda: [np.array([0.0, 0.12, 0.35]), np.array([0.0, 0.03, 0.35]), PLACE + [0.0, 0.0, 0.001]]  # noqa: E731
    seat = Seat(robots[0], panel, PART_HOLE, support, true_target, "joint__panel__support")
    skill = team_place(robots, panel, grips, path, lambda: np.eye(3), seat, search=Search.spiral(),
                       axis_fn=lambda: np.array([0.0, 0.0, -1.0]))
    (st,) = cell.run([skill], 200.0)
    assert st.done, (st.cause, st.detail)
    assert "captured at probe" in st.detail or "captured at probe" in (skill.status.detail or ""), st.detail
    T = body_pose(cell.data, panel)
    assert abs(T[0, 3] - 0.006) < 0.004 and seat.result["capture_lateral_m"] < 0.004, (T[:3, 3], seat.result)
    assert cell.guard.writes == 0
