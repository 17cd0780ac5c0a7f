"""The zero-teleport guard: evidence that after initialisation only physics moved anything.

Two independent checks, both run by ikeabot.sim.world around every physics call:

1. *Unaccounted writes.* After each `mj_step` call the guard keeps a copy of the state (qpos,
   qvel, mocap poses). Before the next call the state must be exactly that copy, unless it was
   written through the world's one door (`World.write_state`, which counts every write after
   initialisation). Any other difference — a controller that wrote `data.qpos` directly — is
   counted too, with which joints changed.
2. *Continuity.* No body may move farther during a physics call than MAX_SPEED allows in the
   simulated time that passed (plus a small tolerance for contact resolution); a jump is counted
   with the body, distance and time.

`Guard.teleports` is the sum of door writes after initialisation and unaccounted writes: the
figure `sim.json` reports, which must be 0. `Guard.jumps` are reported alongside.

It also counts MuJoCo's own warnings (`data.warning`, read and cleared after every physics call,
so each is counted once per occurrence): `Guard.warnings`, by name (`BADQACC`, `CONTACTFULL`,
...), is sim.json's `"warnings"`. The ones that mean the physics can no longer be trusted
(UNSTABLE: a NaN, infinite or huge position, velocity, acceleration or control, or a full
contact / constraint buffer that drops contacts) make `Guard.unstable` the first such event,
with the physics steps and the simulated time of the call it happened in; the executor then fails
every running step with cause `unstable` and steps physics no more. (MuJoCo's auto-reset stays on:
a diverged step puts the state back at the model's start, clock included, which keeps MuJoCo
from computing on NaN (with auto-reset off, the remaining steps of the same call segfaulted in a
test); the reset is never taken for physics, since nothing runs on after it.)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

MAX_SPEED = 5.0  # m/s: nothing here moves faster (youBot base 0.8 m/s, arm tip < 2 m/s, a part dropped 1 m 4.4 m/s)
TOLERANCE = 0.01  # m per physics call
WARNINGS = tuple(mujoco.mjtWarning(i).name.removeprefix("mjWARN_") for i in range(int(mujoco.mjtWarning.mjNWARNING)))
UNSTABLE = ("BADQPOS", "BADQVEL", "BADQACC", "BADCTRL", "CONTACTFULL", "CNSTRFULL")
_WHAT = {"BADQPOS": "a NaN, infinite or huge position", "BADQVEL": "a NaN, infinite or huge velocity",
         "BADQACC": "a NaN, infinite or huge acceleration", "BADCTRL": "a NaN, infinite or huge control",
         "CONTACTFULL": "the contact buffer is full (contacts dropped)",
         "CNSTRFULL": "the constraint buffer is full (constraints dropped)", "INERTIA": "an invalid inertia"}


@dataclass
class Event:
    time: float
    kind: str  # 'write' (through the door), 'unaccounted' (behind its back), 'jump', 'warning', 'unstable'
    what: str

    def text(self) -> str:
        return f"t={self.time:.3f} s {self.kind}: {self.what}"


@dataclass
class Guard:
    """Both checks cost a few array operations per physics call (the simulator calls them 50 times a
    simulated second): the state is compared bytewise with the bytes the last call left (stricter
    than `==`: a NaN left by physics is no write, a -0.0 written over 0.0 is one), and the jump check
    first bounds every body's move by the norm of all bodies' moves together (one `mju_norm`) and
    computes distances only when that bound exceeds the limit."""

    model: mujoco.MjModel
    data: mujoco.MjData
    sealed: bool = False
    writes: int = 0  # door writes after initialisation
    unaccounted: int = 0
    jumps: int = 0
    steps: int = 0  # physics steps taken after sealing
    warnings: dict = field(default_factory=lambda: dict.fromkeys(WARNINGS, 0))  # MuJoCo's, by name
    unstable: Event | None = None  # the first warning of an UNSTABLE kind
    events: list[Event] = field(default_factory=list)
    _qpos: bytes = b""
    _qvel: bytes = b""
    _mocap: bytes = b""
    _xpos: np.ndarray | None = None  # body positions (flat) after the last physics call
    _xpos_now: np.ndarray | None = None  # data.xpos, a flat live view
    _no_warnings: bytes = b""  # data.warning.number with every count 0, as bytes
    _diff: np.ndarray | None = None
    _t: float = 0.0
    _wnum: np.ndarray | None = None  # data.warning.number (a live view), looked up once
    _q: np.ndarray | None = None  # data.qpos, qvel, mocap_pos, mocap_quat: live views, looked up once
    _v: np.ndarray | None = None
    _mp: np.ndarray | None = None
    _mq: np.ndarray | None = None

    MAX_EVENTS = 50

    @property
    def teleports(self) -> int:
        return self.writes + self.unaccounted

    def seal(self) -> None:
        """From now on every state write counts."""
        self.sealed = True
        if self.data.warning.number.any():  # left by the set-up: counted as at step 0
            self._warnings(0)
        self._snapshot()

    def door_write(self, what: str) -> None:
        if self.sealed:
            self.writes += 1
            self._log("write", what)

    def after_door_write(self) -> None:
        self._snapshot()

    def before_step(self) -> None:
        if not self.sealed:
            return
        qpos, qvel, mocap = self._q.tobytes(), self._v.tobytes(), self._mocap_bytes()
        if qpos == self._qpos and qvel == self._qvel and mocap == self._mocap:
            return
        changed = []
        if qpos != self._qpos:
            changed += self._joints(_changed(qpos, self._qpos), self.model.jnt_qposadr, "qpos")
        if qvel != self._qvel:
            changed += self._joints(_changed(qvel, self._qvel), self.model.jnt_dofadr, "qvel")
        if mocap != self._mocap:
            changed.append("mocap")
        self.unaccounted += 1
        self._log("unaccounted", "state written outside World.write_state: " + ", ".join(sorted(set(changed))))
        self._snapshot()

    def after_step(self, nstep: int = 1) -> None:
        if not self.sealed:
            return
        d = self.data
        self.steps += nstep
        if self._wnum is None:
            self._wnum = d.warning.number
            self._no_warnings = bytes(self._wnum.nbytes)
        if self._wnum.tobytes() != self._no_warnings:  # (a bytes comparison: cheaper than .any())
            self._warnings(nstep)
        t = d.time
        dt = t - self._t
        limit = MAX_SPEED * max(dt, 0.0) + TOLERANCE
        mujoco.mju_sub(self._diff, self._xpos_now, self._xpos)
        # every body's move is at most the norm of all bodies' moves together: one MuJoCo call bounds
        # them, and the distances are measured only when that bound exceeds the limit
        if mujoco.mju_norm(self._diff) * _ROUND_UP > limit:
            moved = np.linalg.norm(d.xpos - self._xpos.reshape(-1, 3), axis=1)
            bad = np.nonzero(moved > limit)[0]
            if bad.size:
                self.jumps += 1
                b = int(bad[np.argmax(moved[bad])])
                name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body {b}"
                self._log("jump", f"{name} moved {moved[b]:.3f} m in {dt:.3f} s (limit {limit:.3f} m)")
        self._snapshot(t)

    def _warnings(self, nstep: int) -> None:
        """Count and clear MuJoCo's warnings of the last physics call (nstep steps from the time of the
        last snapshot); the first UNSTABLE one is kept."""
        d = self.data
        number, info = d.warning.number.copy(), d.warning.lastinfo.copy()
        d.warning.number[:] = 0  # (not state: counted once each)
        t0, dt = self._t, float(self.model.opt.timestep)
        when = (f"at physics step {self.steps - nstep + 1}" if nstep <= 1 else
                f"in physics steps {self.steps - nstep + 1}-{self.steps}") + \
            (f" (t = {t0:.3f}-{t0 + nstep * dt:.3f} s)" if nstep > 1 else f" (t = {t0:.3f} s)")
        for k in np.flatnonzero(number):
            name = WARNINGS[k]
            self.warnings[name] += int(number[k])
            what = f"MuJoCo warning {name}: {_WHAT.get(name, name)}{self._where(name, int(info[k]))} {when}"
            if name in UNSTABLE and self.unstable is None:
                self.unstable = Event(t0, "unstable", what)
                self.events.append(self.unstable)  # (always kept, past MAX_EVENTS too)
            else:
                self._log("warning", what)

    def _where(self, name: str, info: int) -> str:
        m, O = self.model, mujoco.mjtObj
        if name in ("BADQVEL", "BADQACC") and 0 <= info < m.nv:
            return f" at DOF {info} (joint {mujoco.mj_id2name(m, O.mjOBJ_JOINT, int(m.dof_jntid[info])) or '?'})"
        if name == "BADQPOS" and 0 <= info < m.nq:
            j = int(np.searchsorted(m.jnt_qposadr, info, side="right") - 1)
            return f" at qpos {info} (joint {mujoco.mj_id2name(m, O.mjOBJ_JOINT, j) or '?'})"
        if name == "BADCTRL" and 0 <= info < m.nu:
            return f" at actuator {mujoco.mj_id2name(m, O.mjOBJ_ACTUATOR, info) or info}"
        return ""

    def _joints(self, idx, adr, what) -> list[str]:
        out = []
        for i in idx[:5]:
            j = int(np.searchsorted(adr, i, side="right") - 1)
            out.append(f"{what} of {mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, j) or j}")
        return out

    def _mocap_bytes(self) -> bytes:
        return self._mp.tobytes() + self._mq.tobytes() if self._mp is not None else b""

    def _snapshot(self, t: float | None = None) -> None:
        """Keep the state as physics left it (`t`: data.time, when the caller has read it)."""
        d = self.data
        if self._xpos is None:  # live views of the state, looked up once (each look-up builds an array);
            # flat float64 buffers for MuJoCo's vector functions
            self._q, self._v = d.qpos, d.qvel
            self._mp, self._mq = (d.mocap_pos, d.mocap_quat) if self.model.nmocap else (None, None)
            self._xpos_now = d.xpos.reshape(-1)
            self._xpos, self._diff = self._xpos_now.copy(), np.empty(self._xpos_now.size)
        else:
            mujoco.mju_copy(self._xpos, self._xpos_now)
        self._qpos, self._qvel, self._mocap = self._q.tobytes(), self._v.tobytes(), self._mocap_bytes()
        self._t = d.time if t is None else t

    def _log(self, kind: str, what: str) -> None:
        if len(self.events) < self.MAX_EVENTS:
            self.events.append(Event(float(self.data.time), kind, what))


_ROUND_UP = 1 + 1e-12  # (the bound must not undercut the distance by a rounding)


def _changed(now: bytes, before: bytes) -> np.ndarray:
    """Indices of the float64 entries that differ bytewise."""
    a = np.frombuffer(now, np.uint64)
    b = np.frombuffer(before, np.uint64)
    return np.nonzero(a != b)[0]
