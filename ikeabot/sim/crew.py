"""The robots of a run in the scene: one robot model per team entry (adapter to ikeabot.sim.robot).

`add_robot(spec, prefix, start, part_bodies)` adds one youBot with its Torq tool docked
(ikeabot.sim.robot.youbot.add_robot), its inactive grasp welds on every part body (`add_holds`)
and no self-collision (`exclude_self`), and returns `(RobotNames, Holds)`: the names the skills
use. Kept apart from the scene builder so the scene depends on this one adapter only.
"""
from __future__ import annotations


def add_robot(spec, prefix: str, start, part_bodies):
    from .robot.youbot import add_holds, add_robot as add_youbot, exclude_self

    names = add_youbot(spec, prefix, tuple(start))
    holds = add_holds(spec, names, list(part_bodies))
    exclude_self(spec, names)
    return names, holds


def payload_kg() -> float:
    """What one robot can carry (YOUBOT.md: 0.5 kg; two youBots together 1 kg, Section IX)."""
    try:
        from .robot.youbot import PAYLOAD_KG  # type: ignore[attr-defined]
    except ImportError:
        return 0.5
    return float(PAYLOAD_KG)


class Crew:
    """The team in a compiled world: a RobotHandle per robot name, its grasp welds, what it holds,
    and the collisions robots have (contact onsets robot-robot, or a robot's base or arm links with
    a part; fingers, pads and the Torq tool touching parts is their job)."""

    def __init__(self, world, scene, team=None):
        import mujoco

        from .robot.handle import RobotHandle

        self.world = world
        m = world.model
        self.handles, self.names, self.holds = {}, {}, {}
        self.speed, self.roles = {}, {}
        for name, _, _, names, holds in scene.robots:
            self.handles[name] = RobotHandle(m, world.data, names)
            self.names[name], self.holds[name] = names, holds
            spec = team.robot(name) if team is not None else None
            self.speed[name] = spec.speed if spec is not None else 1.0
            self.roles[name] = spec.role if spec is not None else "assembly"
        self._part_of_body = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b): i for i, b in scene.part_body.items()}
        self._part_body_id = {i: b for b, i in self._part_of_body.items()}
        self._welds = {}  # weld id -> (robot, instance)
        for name, holds in self.holds.items():
            for table in (holds.grip, holds.ring):
                for body_name, weld in table.items():
                    inst = next(i for i, b in scene.part_body.items() if b == body_name)
                    self._welds[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, weld)] = (name, inst)
        self._robot_of_body = {}
        self._gripper_bodies = set()
        for name, names in self.names.items():
            for b in names.bodies:
                self._robot_of_body[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b)] = name
            for b in tuple(names.finger_bodies) + (names.palm, names.tool, names.ring):
                self._gripper_bodies.add(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b))
            for b in (names.tool, names.ring):
                self._robot_of_body[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b)] = name
        for h in self.handles.values():  # servo setpoints where the joints are: nothing moves at t = 0
            h.set_arm(h.arm_q())
        self._idle = frozenset()  # robots whose base hold_idle has stopped and that have stayed idle since
        self.collisions = 0
        self.collision_log: list[str] = []
        self._touching: set = set()
        self._counts = None  # (ngeom x ngeom) which contacts are collisions, built on first use
        self._last_contacts = None  # (the contacts' geom pairs, the welds switched on) of the last count

    def handle(self, robot: str):
        return self.handles[robot]

    def held_parts(self) -> dict[str, str]:
        """robot -> the part its gripper or Torq ring holds (active grasp welds)."""
        d = self.world.data
        out = {}
        for e, (robot, inst) in self._welds.items():
            if d.eq_active[e]:
                out[robot] = inst
        return out

    def role(self, robot: str) -> str:
        return self.roles.get(robot, "assembly")

    def strength(self, robot: str) -> float:
        return 1.0

    def halt(self, robot: str) -> None:
        h = self.handles.get(robot)
        if h is not None:
            h.stop_base()

    def hold_idle(self, busy) -> None:
        """Stop the base of every robot that has become idle (not in `busy`) since the last call; an
        idle robot is then skipped (its zero velocity command stays in ctrl: no skill writes it)."""
        idle = frozenset(self.handles) - frozenset(busy)
        for name in idle - self._idle:
            self.handles[name].stop_base()
        self._idle = idle

    def count_collisions(self) -> None:
        """Count contact onsets robot-robot and robot (not its gripper or tool) - part.

        Which geom pairs count is decided once (`_counts`, ngeom x ngeom), so a control step with no
        such contact costs one table look-up over the contacts. The pairs touching follow from the
        contacts' geom pairs and the grasp welds switched on (what is held) alone: a step whose
        contacts are the same geom pairs, in the same order, with the same welds on as the last one's
        touches the same pairs, so it has no onset and is not looked at again (exact: the same
        comparisons as the full count would make)."""
        import numpy as np

        m, d = self.world.model, self.world.data
        if self._counts is None:
            self._counts = self._pair_table(m)
            self._flat_counts = self._counts.ravel()  # indexed by geom1 * ngeom + geom2
            self._pair_index = np.array([m.ngeom, 1])
            self._eq_active = d.eq_active  # (live views, looked up once)
        if d.ncon == 0:
            if self._touching:
                self._touching = set()
            self._last_contacts = None
            return
        g = d.contact.geom
        key = (g.tobytes(), self._eq_active.tobytes())
        if key == self._last_contacts:
            return
        self._last_contacts = key
        sel = self._flat_counts.take(g @ self._pair_index)
        if not sel.any():
            self._touching = set()
            return
        b1 = m.geom_bodyid[g[sel, 0]]
        b2 = m.geom_bodyid[g[sel, 1]]
        now = {(int(min(x, y)), int(max(x, y))) for x, y in zip(b1, b2)}
        if now:  # a robot touching the part it holds (its own arm against a carried leg) is no collision
            held = {(r, self._part_body_id[i]) for r, i in self.held_parts().items()}
            now = {(x, y) for x, y in now if not any(
                (self._robot_of_body.get(a) == r and b == pb) for r, pb in held for a, b in ((x, y), (y, x)))}
        for pair in now - self._touching:
            self.collisions += 1
            if len(self.collision_log) < 50:
                import mujoco

                a, b = (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, x) for x in pair)
                self.collision_log.append(f"t={d.time:.2f} s: {a} touches {b}")
        self._touching = now

    def _pair_table(self, m):
        """(ngeom x ngeom) bool: a contact between these geoms is a collision (two robots, or a robot's
        base or arm link and a part)."""
        import numpy as np

        names = sorted(set(self._robot_of_body.values()))
        robot = np.full(m.nbody, -1)
        for b, r in self._robot_of_body.items():
            robot[b] = names.index(r)
        part = np.zeros(m.nbody, bool)
        part[list(self._part_of_body)] = True
        grip = np.zeros(m.nbody, bool)
        grip[list(self._gripper_bodies)] = True
        body = np.asarray(m.geom_bodyid)
        r1, r2 = robot[body][:, None], robot[body][None, :]
        robots = (r1 >= 0) & (r2 >= 0) & (r1 != r2)
        hit1 = (r1 >= 0) & ~grip[body][:, None] & part[body][None, :]
        hit2 = (r2 >= 0) & ~grip[body][None, :] & part[body][:, None]
        return robots | hit1 | hit2
