"""Physics on a second thread: `mj_step` of one MjData, started and joined once per control tick.

    s = Stepper(model, data, nstep)   # a thread of its own; `model` and `data` are its alone
    s.launch()                        # mj_step(model, data, nstep) begins on that thread
    ...                               # the caller's Python runs meanwhile (MuJoCo releases the GIL)
    s.join()                          # back: the step is done (its exception, if any, re-raised here)
    s.close()                         # the thread ends (also when the Stepper is garbage-collected)

The pipelined World (ikeabot.sim.world) uses it so that the physics of one tick and the
controllers of the next run on both cores at the same time. Nothing else touches `data` or
`model` between `launch` and `join`; the caller copies commands in and the state out between them,
so the run is the same for the same inputs whichever thread computes it.
"""
from __future__ import annotations

import threading
import weakref

import mujoco


class Stepper:
    """Three plain locks hand the step back and forth (each released by the other thread): `go` starts
    it, `started` says the thread is about to enter mj_step, `done` that it has returned.

    `launch` waits for `started`: until the physics thread is inside mj_step (which releases the GIL)
    it needs the GIL for a few bytecodes, and a caller going on with its Python at once would keep it
    for up to CPython's switch interval (5 ms, far longer than a tick's Python) before the thread could
    even begin. Blocking on `started` lets it in at once. At the end the thread needs the GIL again to
    release `done`; it gets it when the caller blocks in `join` (or at the switch interval), which
    costs nothing: the caller waits for the step then anyway."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, nstep: int):
        self._go, self._started, self._done = (threading.Lock() for _ in range(3))
        for lock in (self._go, self._started, self._done):
            lock.acquire()
        self._box: dict = {"stop": False, "error": None}
        self._busy = False
        thread = threading.Thread(target=_run, args=(model, data, nstep, self._go, self._started, self._done,
                                                     self._box), name="ikeabot-physics", daemon=True)
        thread.start()
        self._finalizer = weakref.finalize(self, _stop, self._go, self._box)

    @property
    def busy(self) -> bool:
        """A step has been launched and not joined yet."""
        return self._busy

    def launch(self) -> None:
        if self._busy:
            raise RuntimeError("Stepper.launch: the previous step has not been joined")
        self._busy = True
        self._go.release()
        self._started.acquire()

    def join(self) -> None:
        """Wait for the launched step (nothing to wait for when none is)."""
        if not self._busy:
            return
        self._done.acquire()
        self._busy = False
        error, self._box["error"] = self._box["error"], None
        if error is not None:
            raise error

    def close(self) -> None:
        self.join()
        self._finalizer()


def _run(model, data, nstep, go, started, done, box) -> None:
    while True:
        go.acquire()
        if box["stop"]:
            return
        started.release()
        try:
            mujoco.mj_step(model, data, nstep=nstep)
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's join
            box["error"] = exc
        done.release()


def _stop(go, box) -> None:
    box["stop"] = True
    try:
        go.release()
    except RuntimeError:  # (already released: a step launched that the thread has not taken yet)
        pass
