"""reach.plan_arm's seeds after the first SEQUENTIAL_SEEDS run together (`_descend_batch`): each seed's
result must be the one-by-one descent's (`_descend`), for a full orientation goal, an axis goal and a
position goal, reachable or not, and plan_arm must pick what taking the seeds one by one picks."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ikeabot.sim.robot import workcell
from ikeabot.sim.skills import reach
from ikeabot.sim.skills.reach import Frame, Goal, _descend, _descend_batch, plan_arm, rot_vectors, seeds


def _cell():
    return workcell.build(parts=[workcell.Part("leg", (0.4, 0.05, 0.05), (0.6, 0.0, 0.025))], robots=[(0, 0, 0)])


def _goals():
    down = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])
    return {
        "rot reachable": Goal(np.array([0.45, 0.05, 0.12]), rot=down),
        "rot out of reach": Goal(np.array([0.9, 0.3, 0.6]), rot=Rotation.from_euler("xyz", [40, -70, 10], degrees=True).as_matrix()),
        "axis": Goal(np.array([0.40, -0.10, 0.20]), axis=np.array([0.0, 0.3, -1.0])),
        "axis out of reach": Goal(np.array([0.2, 0.8, 0.9]), axis=np.array([1.0, 0.0, 0.0])),
        "position": Goal(np.array([0.35, 0.12, 0.30])),
    }


@pytest.mark.parametrize("kind", list(_goals()))
def test_batched_descent_is_each_seeds_own(kind):
    cell = _cell()
    robot = cell.robots[0]
    goal = _goals()[kind]
    frame = Frame.tcp(robot)
    d = robot.scratch()
    d.qpos[:] = robot.data.qpos
    lo, hi = robot.arm_range[:, 0] + 0.01, robot.arm_range[:, 1] - 0.01
    hand = Frame(robot.palm_body, frame.point, frame.rot, frame.axis)  # (the tcp frame is on the palm)
    Q = np.clip(np.array(seeds(robot, goal)), lo, hi)
    Qb, ep_b, er_b = _descend_batch(robot, d, hand, goal, Q, 40, lo, hi)
    for k, q0 in enumerate(Q):
        q, ep, er = _descend(robot, d, hand, goal, q0, 40, lo, hi)
        assert np.abs(Qb[k] - q).max() < 1e-9, (kind, k)
        assert abs(ep_b[k] - ep) < 1e-9 and abs(er_b[k] - er) < 1e-9, (kind, k)


@pytest.mark.parametrize("kind", list(_goals()))
def test_plan_arm_picks_as_one_by_one(kind, monkeypatch):
    goal = _goals()[kind]
    robot = _cell().robots[0]
    got = plan_arm(robot, Frame.tcp(robot), goal)
    monkeypatch.setattr(reach, "SEQUENTIAL_SEEDS", 10 ** 6)  # every seed one by one
    robot = _cell().robots[0]
    ref = plan_arm(robot, Frame.tcp(robot), goal)
    assert np.abs(got[0] - ref[0]).max() < 1e-9
    assert abs(got[1] - ref[1]) < 1e-9 and abs(got[2] - ref[2]) < 1e-9


def test_rot_vectors_are_mujocos():
    Rs = Rotation.random(300, random_state=4).as_matrix()
    Rs = np.concatenate([Rs, np.eye(3)[None], Rotation.from_rotvec([[np.pi - 1e-6, 0, 0], [0, 0.3, 2.9]]).as_matrix()])
    for R, v in zip(Rs, rot_vectors(Rs)):
        assert np.abs(reach.rot_error(R.T, np.eye(3)) - v).max() < 1e-9  # rot_error(R, R_des): R_des R^T's vector
