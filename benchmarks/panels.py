"""The wrist's load holding a panel by an edge: every edge grasp the gripper spans (the panel's thickness,
level or slanted in its plane) at the panel's pick (standing on its edge on the floor, as the kit layout
puts it) and at its place (the chair's back on the seat standing on its legs; the bench's trestle on the
top lying upside down), for the example kits' panels.

    .venv/bin/python benchmarks/panels.py

For each grasp: whether the arm reaches it (reach.plan_arm from the stance pick_up_side drives to, within
2 mm / 1 deg) and the static torque on A4 (N·m; its effort is 2 N·m): the gravity moment about the A4 axis
of everything past A4 (the hand's own links, reported alone as `hand`) plus the panel at its centre of
mass; `two hands`: with a second hand on the other upright edge, each hand carrying half the panel's weight
at its own grip (the tcp; the panel's moment taken by the pair, no couple between the grips); `rule` (one hand / two hands): ikeabot.preplan.two_hands.load's figures for the same grasp
without the Torq tool (the preplanner's analytic model; the rule adds the tool's 0.31 N·m × cos slant).
Kinematics only (mj_kinematics, mj_comPos); no physics is stepped. The physics at the pick (a
pick_up_side run: `physics`) is benchmarks/panels.py --physics (about 5 CPU s a grasp).

`--support`: the chair's back taken from a support by grips slanted 30 deg up (actions.team_support_height): for
support heights 0.12-0.20 m and grip heights 3-15 cm above the back's bottom edge, whether the arm reaches the
grip with the back on the support (reach.plan_arm, 2 mm / 1 deg, no contact of the arm with the back or the
support, the wrist `WA` 0.20, 0.22 or 0.24 m ahead of the shoulder) and 3 cm over its place on a chair-like
seat 0.48 m up (legs and seat as fixed boxes, the wrist anywhere from 0 to 0.24 m ahead), and the rule's
window (the wrists 0.14-0.50 m up at both). Kinematics only.

`--team`: two robots carry a panel of the chair's back's size and mass (0.45 x 0.03 x 0.50 m, 0.49 kg) from
the floor onto a 0.10 m support together (actions.place_together: level grips 0.25 m above its bottom
edge, skills.place_team), and A4's actuator force of each robot is sampled while both hold it off the
floor and the support (median and largest), beside the static two-hand figure for that grasp.
"""
from __future__ import annotations

import argparse
import math
import os
import resource
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ikeabot.preplan.two_hands import load as rule_load  # noqa: E402
from ikeabot.sim import grasps  # noqa: E402
from ikeabot.sim.actions import side_reach, slanted  # noqa: E402
from ikeabot.sim.kit import Geom, SimPartType, kit_from_spec  # noqa: E402
from ikeabot.sim.robot import workcell  # noqa: E402
from ikeabot.sim.robot.handle import body_pose  # noqa: E402
from ikeabot.sim.skills.actions import _facing  # noqa: E402
from ikeabot.sim.skills.reach import Frame, Goal, plan_arm  # noqa: E402

G = 9.81
TILTS = (-45, -30, -15, 0, 15, 30, 45, 60)
# (kit, part, height of the panel's bottom edge at its place, m): the chair's seat top on its 0.45 m legs;
# the bench's top (40 mm) lying upside down
PANELS = (("chair", "back", 0.48), ("bench", "trestle", 0.04))


def box_of(kit: str, name: str):
    t = kit_from_spec(ROOT / "examples" / kit / "parts.yaml").types[name]
    (g,) = [g for g in t.geoms if g.kind == "box"]
    return tuple(float(v) for v in g.size), float(t.mass)


def a4_load(cell, r, panel_com, panel_mass) -> tuple[float, float, float]:
    """(hand, total, two hands) static torque about A4 (N·m, magnitudes): the gravity moment of A4's subtree, plus
    the panel at its centre of mass; or plus half its weight at the tcp (a second hand on the other edge)."""
    m, d = cell.model, cell.data
    link4 = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, r.names.arm_bodies[3])
    jnt = m.body_jntadr[link4]
    axis, anchor = d.xaxis[jnt], d.xanchor[jnt]
    down = np.array([0.0, 0.0, -G])
    hand = float(np.cross(d.subtree_com[link4] - anchor, m.body_subtreemass[link4] * down) @ axis)
    part = float(np.cross(np.asarray(panel_com) - anchor, panel_mass * down) @ axis)
    half = float(np.cross(r.tcp_pos() - anchor, panel_mass / 2 * down) @ axis)
    return abs(hand), abs(hand + part), abs(hand + half)


def static_row(size, mass, bottom_z, tilt):
    """(reached, hand N·m, total N·m, grasp) for the edge grasp slanted `tilt` deg down, the panel's
    thickness along x, standing with its bottom edge `bottom_z` up."""
    centre = (0.0, 0.0, bottom_z + size[2] / 2)
    part = SimPartType("panel", (Geom("box", size),), (), mass)
    T = np.eye(4)
    T[:3, 3] = centre
    g = grasps.choose(part, T, grasps.Gripper.youbot(), tilt_deg=tilt)
    if isinstance(g, grasps.NoGrasp) or g.kind != "side":
        return None
    p = np.asarray(g.point) + centre
    a = np.asarray(g.approach)
    h = math.atan2(a[1], a[0])
    reach = side_reach(float(p[2]), math.radians(tilt))
    base = (p[0] - reach * math.cos(h), p[1] - reach * math.sin(h), math.degrees(h))
    cell = workcell.build(parts=[workcell.Part("panel", size, centre, mass=mass, fixed=True)], robots=[base])
    r = cell.robots[0]
    R = slanted(_facing(r, p), math.radians(tilt))
    q, ep, er = plan_arm(r, Frame.tcp(r), Goal(p, rot=R))
    cell.data.qpos[r.arm_qadr] = q
    mujoco.mj_kinematics(cell.model, cell.data)
    mujoco.mj_comPos(cell.model, cell.data)
    hand, total, two = a4_load(cell, r, centre, mass)
    return ep < 0.002 and er < math.radians(1.0), hand, total, two, g


def physics_row(size, mass, tilt):
    """The pick itself in physics (pick_up_side from the floor): (status, A4's force after 0.5 s held)."""
    from ikeabot.sim.actions import pick_up_side

    cell = workcell.build(parts=[workcell.Part("panel", size, (0.9, 0.4, size[2] / 2), mass=mass)],
                          robots=[(0.0, 0.0, 0.0)])
    r, panel = cell.robots[0], cell.body("panel")
    part = SimPartType("panel", (Geom("box", size),), (), mass)
    g = grasps.choose(part, body_pose(cell.data, panel), grasps.Gripper.youbot(), tilt_deg=tilt)
    (st,) = cell.run([pick_up_side(r, panel, g, cell.holds[0].grip["panel"], [panel], [])], 60.0)
    for _ in range(25):
        cell.step()
    a4 = mujoco.mj_name2id(cell.model, mujoco.mjtObj.mjOBJ_ACTUATOR, r.names.arm_actuators[3])
    return st, float(cell.data.actuator_force[a4])


def team_row(mass: float = 0.49, h: float = 0.25):
    """The team place in physics: (status, simulated s, [(median, max) A4 N·m per robot] while it hangs)."""
    from ikeabot.sim.actions import place_together
    from ikeabot.sim.skills.place_team import Seat

    size, support = (0.45, 0.03, 0.50), (0.50, 0.20, 0.10)
    cell = workcell.build(parts=[workcell.Part("panel", size, (0.0, 0.115, 0.25), mass=mass),
                                 workcell.Part("support", support, (0.0, -0.05, 0.05), fixed=True)],
                          robots=[(-0.9, 0.1, 0.0), (0.9, 0.1, 180.0)], joints=[("panel", "support")])
    panel, sup = cell.body("panel"), cell.body("support")
    part = SimPartType("panel", (Geom("box", size),), (), mass)
    end = np.eye(4)
    end[:3, 3] = (0.0, 0.03, 0.351)
    seat = Seat(cell.robots[0], panel, ((0.0, 0.0, -0.25), (0.0, 0.0, 1.0)), sup, ((0.0, 0.08, 0.05), (0.0, 0.0, -1.0)),
                "joint__panel__support")
    welds = [cell.holds[k].grip["panel"] for k in (0, 1)]
    skill = place_together(cell.robots, panel, part, None, h, welds, end, seat, [panel, sup])
    a4 = [mujoco.mj_name2id(cell.model, mujoco.mjtObj.mjOBJ_ACTUATOR, r.names.arm_actuators[3]) for r in cell.robots]
    eqs = [mujoco.mj_name2id(cell.model, mujoco.mjtObj.mjOBJ_EQUALITY, w) for w in welds]
    samples = [[], []]
    t0 = cell.t
    while cell.t < t0 + 150.0:
        st = skill.tick(cell.t)
        if not st.running:
            break
        z = float(body_pose(cell.data, panel)[2, 3])
        if all(cell.data.eq_active[e] for e in eqs) and z > 0.25 + 0.03 and z < 0.351 + 0.04:  # off both, not seated
            for k in (0, 1):
                samples[k].append(abs(float(cell.data.actuator_force[a4[k]])))
        cell.step()
    stats = [(float(np.median(v)), float(np.max(v))) if v else (math.nan, math.nan) for v in samples]
    return st, cell.t - t0, stats


def support_check(bottom, tilt, h, support=None, chair=False, wa=None):
    """(reached, contacts): the back-sized panel standing with its bottom `bottom` m up (on `support` = (height,
    length) or at its place on a chair-like seat), the grip `h` m above its bottom slanted `tilt` deg, the base
    facing along the approach with the wrist `wa` m ahead of the shoulder (horizontally)."""
    from ikeabot.sim.robot import youbot
    from ikeabot.sim.skills.actions import A1_AHEAD

    size, mass = (0.03, 0.45, 0.50), 0.49
    centre = (0.0, 0.0, bottom + size[2] / 2)
    part = SimPartType("panel", (Geom("box", size),), (), mass)
    T = np.eye(4)
    T[:3, 3] = centre
    g = grasps.choose(part, T, grasps.Gripper.youbot(), tilt_deg=tilt)
    p = np.asarray(g.point) + centre
    p[2] = bottom + h
    a = np.asarray(g.approach)
    hd = math.atan2(a[1], a[0])
    reach = A1_AHEAD + youbot.A2_OFFSET[0] + wa + youbot.TCP_PAST_A4 * math.cos(math.radians(tilt))
    base = (p[0] - reach * math.cos(hd), p[1] - reach * math.sin(hd), math.degrees(hd))
    parts = [workcell.Part("panel", size, centre, mass=mass, fixed=True)]
    if support:
        parts.append(workcell.Part("support", (0.10, support[1], support[0]), (0, 0, support[0] / 2), fixed=True))
    if chair:
        parts.append(workcell.Part("seat", (0.45, 0.45, 0.03), (-0.21, 0, 0.465), fixed=True))
        parts += [workcell.Part(f"leg{k}", (0.04, 0.04, 0.45), (x, y, 0.225), fixed=True)
                  for k, (x, y) in enumerate([(-0.395, -0.185), (-0.025, -0.185), (-0.395, 0.185), (-0.025, 0.185)])]
    cell = workcell.build(parts=parts, robots=[base])
    r = cell.robots[0]
    q, ep, er = plan_arm(r, Frame.tcp(r), Goal(p, rot=slanted(_facing(r, p), math.radians(tilt))))
    m, d = cell.model, cell.data
    d.qpos[r.arm_qadr] = q
    mujoco.mj_forward(m, d)
    fingers = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in r.names.finger_bodies}
    touch = [c for c in d.contact[:d.ncon] if c.dist < 0 and not (
        {m.body(m.geom_bodyid[c.geom1]).name, m.body(m.geom_bodyid[c.geom2]).name} & {"panel"}
        and {m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]} & fingers)]
    return ep < 0.002 and er < math.radians(1.0), len(touch)


def support_table():
    from ikeabot.sim.actions import TEAM_LIFT, TEAM_TILT, TEAM_WRIST_HIGH, TEAM_WRIST_LOW
    from ikeabot.sim.robot import youbot

    drop = youbot.TCP_PAST_A4 * math.sin(math.radians(-TEAM_TILT))
    place = 0.48 + TEAM_LIFT
    heights = [round(0.03 + 0.01 * k, 2) for k in range(13)]
    top = {h: any(support_check(place, TEAM_TILT, h, None, True, wa)[0] and not support_check(place, TEAM_TILT, h, None,
                                                                                              True, wa)[1]
                  for wa in (0.0, 0.05, 0.10, 0.15, 0.20, 0.24)) for h in heights}
    print(f"\n| support (m) | rule's window, grip above the bottom edge (mm) | grips reached on the support: wrist "
          f"0.20 / 0.22 / 0.24 m ahead (mm above the bottom edge) | reached {TEAM_LIFT * 100:.0f} cm over the place (mm) "
          f"| both |")
    print("|---|---|---|---|---|")
    for s_h in (0.12, 0.14, 0.16, 0.18, 0.20):
        lo, hi = max(TEAM_WRIST_LOW + drop - s_h, 0.03), TEAM_WRIST_HIGH + drop - place
        window = f"{lo * 1000:.0f}-{hi * 1000:.0f}" if lo <= hi else "none"
        on = {}
        for wa in (0.20, 0.22, 0.24):
            on[wa] = [h for h in heights if (lambda r: r[0] and not r[1])(support_check(s_h, TEAM_TILT, h, (s_h, 0.35),
                                                                                          False, wa))]
        any_on = sorted(set().union(*on.values()))
        both = [h for h in any_on if top[h]]
        fmt = lambda v: f"{v[0] * 1000:.0f}-{v[-1] * 1000:.0f}" if v else "none"  # noqa: E731
        print(f"| {s_h:.2f} | {window} | {' / '.join(fmt(on[w]) for w in (0.20, 0.22, 0.24))} | "
              f"{fmt([h for h in heights if top[h]])} | {fmt(both)} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--physics", action="store_true", help="also run each pick in physics")
    ap.add_argument("--team", action="store_true", help="also the two robots' place of the back-sized panel in physics")
    ap.add_argument("--support", action="store_true", help="only the back's grips from a support (kinematics)")
    args = ap.parse_args(argv)
    w0, c0 = time.perf_counter(), time.process_time()
    print(f"load average {os.getloadavg()[0]:.1f}")
    if args.support:
        support_table()
        print(f"\nwall {time.perf_counter() - w0:.1f} s, CPU {time.process_time() - c0:.1f} s, "
              f"load average {os.getloadavg()[0]:.1f}")
        return 0
    print("| panel | kg | where | tilt (deg, + down) | tcp depth in the edge (mm) | reached | A4 hand (N·m) | "
          "A4 total (N·m) | A4 two hands (N·m) | rule one / two (N·m) | physics at the pick |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for kit, name, place_z in PANELS:
        size, mass = box_of(kit, name)
        s = (min(size[:2]), max(size[:2]), size[2])  # standing as in its file (z up), its thickness along x
        for where, bottom in (("pick", 0.0), ("place", place_z)):
            for tilt in TILTS:
                row = static_row(s, mass, bottom, tilt)
                if row is None:
                    continue
                ok, hand, total, two, g = row
                depth = (s[1] / 2 - abs(g.point[1])) * 1000
                phys = ""
                if args.physics and where == "pick" and ok:
                    st, f = physics_row(s, mass, tilt)
                    phys = f"{'lifted' if st.done else st.cause}, A4 {abs(f):.2f}"
                rule = f"{rule_load(s[1], mass, tilt, 1, tool=False):.2f} / {rule_load(s[1], mass, tilt, 2, tool=False):.2f}"
                print(f"| {kit} {name} | {mass:.2f} | {where} | {tilt} | {depth:.1f} | {'yes' if ok else 'no'} | "
                      f"{hand:.2f} | {total:.2f} | {two:.2f} | {rule} | {phys} |")
    if args.team:
        from ikeabot.preplan.two_hands import load as rule
        st, t, stats = team_row()
        print("\n| team place, 0.49 kg panel 0.45 m wide, level grips | outcome | simulated s | A4 robot 0 median / max "
              "(N·m) | A4 robot 1 median / max (N·m) | static two hands, level (N·m) |")
        print("|---|---|---|---|---|---|")
        print(f"| onto a 0.10 m support | {'placed' if st.done else st.cause + ': ' + st.detail} | {t:.1f} | "
              f"{stats[0][0]:.2f} / {stats[0][1]:.2f} | {stats[1][0]:.2f} / {stats[1][1]:.2f} | "
              f"{rule(0.45, 0.49, 0, 2, tool=False):.2f} |")
    ru = resource.getrusage(resource.RUSAGE_SELF)
    print(f"\nwall {time.perf_counter() - w0:.1f} s, CPU {time.process_time() - c0:.1f} s "
          f"(user {ru.ru_utime:.1f} s), load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
