"""The running MuJoCo world of one simulation: model, data, time, and the one door for state writes.

    world = World(scene)            # compiles the scene spec
    world.write_state(...)          # set-up only (e.g. a robot's initial arm pose), then
    world.seal()                    # from here on every write counts as a teleport
    world.step()                    # one control step: CONTROL_STEPS physics steps
    world.close()                   # (pipelined) the physics thread ends
    world.pose("leg_0"); world.hole_frame("table_top", 2); world.join("leg_0", "table_top")

Controllers (ikeabot.sim.skills) read `world.data` and write only `data.ctrl` and the activity
of equality constraints (grasp welds, `join`); nothing in ikeabot.sim writes a part's or a robot's
qpos/qvel/mocap after `seal()`, and the guard (ikeabot.sim.guard) counts it if anything does. The
old kinematic operations (grasp / mate / flip by setting poses) are gone.

Two ways of stepping (`World(scene, pipelined=...)`), the same physics and controllers:

- *sequential*: the controllers read the state at tick k, write their commands, and the physics
  of tick k runs with them, one after the other on one core;
- *pipelined* (after `seal`): the physics runs on a thread of its own (ikeabot.sim.stepper) in a
  second MjData (and a copy of the model), while the controllers compute on `world.data`, a copy
  of the state at the last tick boundary. Each `step()` waits for the physics of the tick in
  flight, which then, on its own thread while the caller waits, takes the commands the controllers
  just wrote (ctrl, the weld switches and poses: MuJoCo's user state, mjSTATE_USER, and the model's
  eq_data), copies the state it reached into `world.data` (mj_copyData) and goes on with the next
  tick at once (Stepper.exchange: one thread wake-up each way a tick). A command computed from the state at tick
  k therefore takes effect from tick k + 1 to k + 2: one control period (20 ms) of sensing latency,
  as a real youBot's controllers have, and the two cores work at once. It is deterministic: the
  order of reads and writes is fixed and joined every tick. `world.data` is always a state physics
  reached; the tick in flight is not yet observed (its result is dropped by a state write, which
  re-synchronises both).
"""
from __future__ import annotations

import copy

import mujoco
import numpy as np

from .guard import Guard
from .scene import CONTROL_STEPS, Scene, quat_of


def pose_of(data: mujoco.MjData, body: int) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = data.xmat[body].reshape(3, 3)
    T[:3, 3] = data.xpos[body]
    return T


_USER_STATE = int(mujoco.mjtState.mjSTATE_USER)  # ctrl, applied forces, weld switches, mocap, userdata


class World:
    def __init__(self, scene: Scene, pipelined: bool = False):
        """`pipelined`: step the physics on a second thread once sealed (the module docstring)."""
        self.scene = scene
        self.pipelined = pipelined
        self._stepper = None  # (pipelined, after seal) ikeabot.sim.stepper.Stepper of _phys
        self._phys_model = self._phys = None
        self.model = scene.spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.body = {i: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for i, b in scene.part_body.items()}
        self.instance_of_body = {b: i for i, b in self.body.items()}
        self.site = {k: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s) for k, s in scene.hole_sites.items()}
        self.weld = {pair: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, n) for pair, n in scene.mate_welds.items()}
        self.guard = Guard(m, self.data)
        self.control_dt = CONTROL_STEPS * m.opt.timestep
        self.joined: dict[frozenset, float] = {}  # pair -> time the weld was switched on
        mujoco.mj_forward(m, self.data)

    # ------------------------------------------------------------ time and stepping
    @property
    def time(self) -> float:
        return float(self.data.time)

    def seal(self) -> None:
        mujoco.mj_forward(self.model, self.data)
        self.guard.seal()
        if self.pipelined and self._stepper is None:
            from .stepper import Stepper

            self._phys_model = copy.copy(self.model)  # (mj_copyModel: physics never reads a model being edited)
            self._phys = mujoco.MjData(self._phys_model)
            mujoco.mj_copyData(self._phys, self.model, self.data)
            self._stepper = Stepper(self._phys_model, self._phys, CONTROL_STEPS,
                                    _handover(self.model, self.data, self._phys_model, self._phys))

    def step(self, n: int = 1) -> None:
        """n control steps of physics."""
        for _ in range(n):
            self.guard.before_step()
            if self._stepper is None:
                mujoco.mj_step(self.model, self.data, nstep=CONTROL_STEPS)
            else:
                self._step_pipelined()
            self.guard.after_step(CONTROL_STEPS)

    def _step_pipelined(self) -> None:
        """Wait for the tick in flight; it hands over (the new commands in, its state out) and the next begins."""
        s = self._stepper
        if not s.busy:  # nothing in flight (the first tick, or after a state write): this tick now
            self._push_commands()
            s.start()
        s.exchange()

    def _push_commands(self) -> None:
        mujoco.mj_copyState(self.model, self.data, self._phys, _USER_STATE)
        np.copyto(self._phys_model.eq_data, self.model.eq_data)  # weld poses (weld_now, join)

    def _resync(self) -> None:
        """(pipelined) Drop the tick in flight; physics goes on from world.data as it is now."""
        if self._stepper is not None:
            self._stepper.join()
            mujoco.mj_copyData(self._phys, self.model, self.data)
            np.copyto(self._phys_model.eq_data, self.model.eq_data)

    def close(self) -> None:
        """End the physics thread (pipelined); the world can still be read, and stepped sequentially."""
        if self._stepper is not None:
            self._stepper.close()
            self._stepper = None

    @property
    def teleports(self) -> int:
        return self.guard.teleports

    @property
    def unstable(self):
        """The guard's first instability event (a MuJoCo warning of an UNSTABLE kind), or None."""
        return self.guard.unstable

    # ------------------------------------------------------------ the one door for state writes
    def write_state(self, joint: str, qpos=None, qvel=None) -> None:
        """Set a joint's position and/or velocity (set-up before `seal`; counted after it)."""
        j = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        if j < 0:
            raise KeyError(f"no joint {joint!r}")
        self.guard.door_write(f"joint {joint}")
        kind = int(self.model.jnt_type[j])
        n_q = {int(mujoco.mjtJoint.mjJNT_FREE): 7, int(mujoco.mjtJoint.mjJNT_BALL): 4}.get(kind, 1)
        n_v = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}.get(kind, 1)
        if qpos is not None:
            a = self.model.jnt_qposadr[j]
            self.data.qpos[a:a + n_q] = np.asarray(qpos, float).reshape(n_q)
        if qvel is not None:
            a = self.model.jnt_dofadr[j]
            self.data.qvel[a:a + n_v] = np.asarray(qvel, float).reshape(n_v)
        mujoco.mj_forward(self.model, self.data)
        self._resync()
        self.guard.after_door_write()

    # ------------------------------------------------------------ reading the state
    def pose(self, inst: str) -> np.ndarray:
        return pose_of(self.data, self.body[inst])

    def hole_frame(self, inst: str, hole: int) -> tuple[np.ndarray, np.ndarray]:
        """The true hole (noise included) in world coordinates: (position, inward axis)."""
        s = self.site[(inst, hole)]
        R = self.data.site_xmat[s].reshape(3, 3)
        return self.data.site_xpos[s].copy(), R[:, 2].copy()

    def corners(self, insts) -> np.ndarray:
        kit_points = self.scene_points
        return np.vstack([kit_points[i] @ self.pose(i)[:3, :3].T + self.pose(i)[:3, 3] for i in insts])

    @property
    def scene_points(self) -> dict:
        if not hasattr(self, "_points"):
            pts = {}
            m = self.model
            for inst, b in self.body.items():
                out = []
                for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b]):
                    out.append(_geom_points(m, g))
                pts[inst] = np.vstack(out)
            self._points = pts
        return self._points

    def mass(self, inst: str) -> float:
        return float(self.model.body_mass[self.body[inst]])

    def contacts(self) -> list[tuple[int, int, float]]:
        """(body 1, body 2, distance) of every active contact."""
        m, d = self.model, self.data
        return [(int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2]), float(c.dist)) for c in d.contact[:d.ncon]]

    # ------------------------------------------------------------ joints between parts
    def join(self, a: str, b: str) -> None:
        """Fix two parts together with their weld at the relative pose they have now (screwing's end)."""
        pair = frozenset((a, b))
        e = self.weld.get(pair)
        if e is None:
            raise KeyError(f"no weld between {a} and {b}: their types do not mate in the target assembly")
        n1 = self.model.eq_obj1id[e]
        n2 = self.model.eq_obj2id[e]
        rel = np.linalg.inv(pose_of(self.data, n1)) @ pose_of(self.data, n2)
        self.model.eq_data[e, 0:3] = 0.0
        self.model.eq_data[e, 3:6] = rel[:3, 3]
        self.model.eq_data[e, 6:10] = quat_of(rel[:3, :3])
        self.model.eq_data[e, 10] = 1.0
        self.data.eq_active[e] = 1
        self.joined[pair] = self.time

    def weld_active(self, a: str, b: str) -> bool:
        e = self.weld.get(frozenset((a, b)))
        return e is not None and bool(self.data.eq_active[e])

    def active_joins(self) -> list[tuple[str, str]]:
        return sorted(tuple(sorted(p)) for p, e in self.weld.items() if self.data.eq_active[e])

    def cluster(self, inst: str) -> set[str]:
        """The parts welded to `inst`, directly or through others."""
        pairs = self.active_joins()
        seen, todo = {inst}, [inst]
        while todo:
            x = todo.pop()
            for a, b in pairs:
                y = b if a == x else a if b == x else None
                if y is not None and y not in seen:
                    seen.add(y)
                    todo.append(y)
        return seen


def _handover(model, data, phys_model, phys):
    """(pipelined) What the physics thread does between two ticks while the caller waits: the commands the
    controllers wrote in `data` into `phys`, the state `phys` reached into `data`. (A closure over the
    four objects, not the World: the thread keeps no World alive.)"""
    eq_to, eq_from, warnings = phys_model.eq_data, model.eq_data, phys.warning.number  # (live views, once)

    def handover() -> None:
        mujoco.mj_copyState(model, data, phys, _USER_STATE)
        np.copyto(eq_to, eq_from)  # weld poses (weld_now, join)
        mujoco.mj_copyData(data, model, phys)
        warnings[:] = 0  # (now in world.data, where the guard counts and clears them)
    return handover


def _geom_points(m: mujoco.MjModel, g: int) -> np.ndarray:
    """Points spanning a geom, in its body's frame."""
    size = m.geom_size[g]
    t = m.geom_type[g]
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size
    elif t == mujoco.mjtGeom.mjGEOM_CYLINDER:
        a = np.linspace(0, 2 * np.pi, 12, endpoint=False)
        ring = np.stack([size[0] * np.cos(a), size[0] * np.sin(a), np.zeros_like(a)], axis=1)
        local = np.vstack([ring - [0, 0, size[1]], ring + [0, 0, size[1]]])
    elif t == mujoco.mjtGeom.mjGEOM_MESH:
        mid = m.geom_dataid[g]
        adr, n = m.mesh_vertadr[mid], m.mesh_vertnum[mid]
        local = m.mesh_vert[adr:adr + n].astype(float)
    else:
        local = np.zeros((1, 3))
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, m.geom_quat[g])
    return local @ R.reshape(3, 3).T + m.geom_pos[g]
