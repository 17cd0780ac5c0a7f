"""The seated screw joint (ikeabot.sim.skills.seat): the weld is anchored at the screw, so a sustained
load that turns a part a little about the joint (the flip's grip on a leg, the table standing on its
legs) leaves the two holes together. With MuJoCo's default anchor (body 2's origin) the same small
rotation swung the joint: a leg screwed within 2 mm of its hole ended 5 mm off in a physics trial."""
from __future__ import annotations

import mujoco
import numpy as np

from ikeabot.sim.scene import TIMESTEP, WELD_SOLIMP, WELD_SOLREF
from ikeabot.sim.skills.screw import capture_error
from ikeabot.sim.skills.seat import weld_seated

TOP_HOLE = ((0.25, 0.25, -0.0125), (0.0, 0.0, 1.0))  # near a corner of the top, into it from below
LEG_HOLE = ((0.0, 0.0, 0.2), (0.0, 0.0, -1.0))  # the leg's end, into the leg


def _cell():
    spec = mujoco.MjSpec()
    spec.option.timestep = TIMESTEP
    spec.option.gravity = [0.0, 0.0, 0.0]
    for name, size, pos in (("top", [0.275, 0.275, 0.0125], [0, 0, 1.0]), ("leg", [0.025, 0.025, 0.2],
                                                                           [0.252, 0.249, 1.0 - 0.0125 - 0.2])):
        b = spec.worldbody.add_body(name=name, pos=pos)
        b.add_freejoint()
        b.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=size, density=500.0, contype=0, conaffinity=0)
    spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name="mate", name1="leg", name2="top",
                      objtype=mujoco.mjtObj.mjOBJ_BODY, active=False, solref=list(WELD_SOLREF),
                      solimp=list(WELD_SOLIMP))
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d


def _ids(m):
    return (mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "leg"), mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "top"),
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, "mate"))


def test_the_weld_is_anchored_on_the_joined_holes():
    m, d = _cell()
    leg, top, eq = _ids(m)
    weld_seated(m, d, eq, leg, LEG_HOLE, top, TOP_HOLE)
    assert d.eq_active[eq]
    # MuJoCo's weld points: body 1's relpos (eq_data[3:6]) and body 2's anchor (eq_data[0:3]), in world
    b1, b2 = int(m.eq_obj1id[eq]), int(m.eq_obj2id[eq])
    p1 = d.xmat[b1].reshape(3, 3) @ m.eq_data[eq, 3:6] + d.xpos[b1]
    p2 = d.xmat[b2].reshape(3, 3) @ m.eq_data[eq, 0:3] + d.xpos[b2]
    hole = d.xmat[top].reshape(3, 3) @ np.asarray(TOP_HOLE[0]) + d.xpos[top]
    assert np.linalg.norm(p2 - hole) < 1e-9  # on the top's hole now
    # and body 1's point is where the leg's hole will be once seated (2-3 mm from where it is now)
    lateral, axial, _ = capture_error(d, leg, LEG_HOLE, top, TOP_HOLE)
    assert 0.002 < lateral < 0.004
    for _ in range(200):
        mujoco.mj_step(m, d)
    lateral, axial, angle = capture_error(d, leg, LEG_HOLE, top, TOP_HOLE)
    assert lateral < 2e-4 and abs(axial) < 2e-4 and angle < np.radians(0.2)
    p1 = d.xmat[b1].reshape(3, 3) @ m.eq_data[eq, 3:6] + d.xpos[b1]
    p2 = d.xmat[b2].reshape(3, 3) @ m.eq_data[eq, 0:3] + d.xpos[b2]
    assert np.linalg.norm(p1 - p2) < 2e-4


def test_a_sustained_torque_leaves_the_holes_together():
    m, d = _cell()
    leg, top, eq = _ids(m)
    weld_seated(m, d, eq, leg, LEG_HOLE, top, TOP_HOLE)
    for _ in range(200):
        mujoco.mj_step(m, d)
    # the leg levered about the joint, the top held back as the floor and the other legs would: the weld
    # yields a little in rotation
    for _ in range(400):
        d.xfrc_applied[leg, 3:6] = [0.0, 20.0, 0.0]  # N·m on the leg
        d.xfrc_applied[top, 3:6] = [0.0, -20.0, 0.0]
        mujoco.mj_step(m, d)
    _, _, angle = capture_error(d, leg, LEG_HOLE, top, TOP_HOLE)
    lateral, axial, _ = capture_error(d, leg, LEG_HOLE, top, TOP_HOLE)
    assert angle > np.radians(0.02)  # it did yield (the test would pass for nothing otherwise) ...
    assert lateral < 5e-4 and abs(axial) < 5e-4  # ... about the screw: the holes stay together


def test_hole_noise_is_in_the_face_plane():
    """A drilled hole is off across its face, its mouth on the face: screwed in, a leg seats flush and the
    table's four feet stay in one plane (with a depth error of 1.5 mm per hole too, the feet of a rigid
    table are out of plane by 4.2 mm (one sigma): a trial's table rocked on three feet, the fourth off the
    floor by more than verify's 6 mm)."""
    from ikeabot.sim.noise import Noise
    from ikeabot.sim.scene import build_scene

    from ..helpers import kit_of

    kit = kit_of("lack_table")
    for seed in range(5):
        scene = build_scene(kit, [], Noise.paper(), seed=seed)
        for (inst, k), off in scene.hole_offsets.items():
            axis = np.asarray(kit.part(inst).holes[k].direction, float)
            assert abs(float(off @ axis)) < 1e-12
            assert np.linalg.norm(off) > 0
