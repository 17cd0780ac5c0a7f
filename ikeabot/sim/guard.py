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
"""
from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

MAX_SPEED = 5.0  # m/s: nothing here moves faster (youBot base 0.8 m/s, arm tip < 2 m/s, a part dropped 1 m 4.4 m/s)
TOLERANCE = 0.01  # m per physics call


@dataclass
class Event:
    time: float
    kind: str  # 'write' (through the door), 'unaccounted' (behind its back), 'jump'
    what: str

    def text(self) -> str:
        return f"t={self.time:.3f} s {self.kind}: {self.what}"


@dataclass
class Guard:
    model: mujoco.MjModel
    data: mujoco.MjData
    sealed: bool = False
    writes: int = 0  # door writes after initialisation
    unaccounted: int = 0
    jumps: int = 0
    events: list[Event] = field(default_factory=list)
    _qpos: np.ndarray | None = None
    _qvel: np.ndarray | None = None
    _mpos: np.ndarray | None = None
    _mquat: np.ndarray | None = None
    _xpos: np.ndarray | None = None
    _t: float = 0.0

    MAX_EVENTS = 50

    @property
    def teleports(self) -> int:
        return self.writes + self.unaccounted

    def seal(self) -> None:
        """From now on every state write counts."""
        self.sealed = True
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
        d = self.data
        changed = []
        if not np.array_equal(d.qpos, self._qpos):
            changed += self._joints(np.nonzero(d.qpos != self._qpos)[0], self.model.jnt_qposadr, "qpos")
        if not np.array_equal(d.qvel, self._qvel):
            changed += self._joints(np.nonzero(d.qvel != self._qvel)[0], self.model.jnt_dofadr, "qvel")
        if not (np.array_equal(d.mocap_pos, self._mpos) and np.array_equal(d.mocap_quat, self._mquat)):
            changed.append("mocap")
        if changed:
            self.unaccounted += 1
            self._log("unaccounted", "state written outside World.write_state: " + ", ".join(sorted(set(changed))))
            self._snapshot()

    def after_step(self) -> None:
        if not self.sealed:
            return
        d = self.data
        dt = d.time - self._t
        moved = np.linalg.norm(d.xpos - self._xpos, axis=1)
        limit = MAX_SPEED * max(dt, 0.0) + TOLERANCE
        bad = np.nonzero(moved > limit)[0]
        if bad.size:
            self.jumps += 1
            b = int(bad[np.argmax(moved[bad])])
            name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body {b}"
            self._log("jump", f"{name} moved {moved[b]:.3f} m in {dt:.3f} s (limit {limit:.3f} m)")
        self._snapshot()

    def _joints(self, idx, adr, what) -> list[str]:
        out = []
        for i in idx[:5]:
            j = int(np.searchsorted(adr, i, side="right") - 1)
            out.append(f"{what} of {mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, j) or j}")
        return out

    def _snapshot(self) -> None:
        d = self.data
        self._qpos, self._qvel = d.qpos.copy(), d.qvel.copy()
        self._mpos, self._mquat = d.mocap_pos.copy(), d.mocap_quat.copy()
        self._xpos = d.xpos.copy()
        self._t = d.time

    def _log(self, kind: str, what: str) -> None:
        if len(self.events) < self.MAX_EVENTS:
            self.events.append(Event(float(self.data.time), kind, what))
