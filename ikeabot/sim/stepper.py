"""Physics on a second thread: `mj_step` of one MjData, handed over once per control tick.

    s = Stepper(model, data, nstep, handover)   # a thread of its own; `model` and `data` are its alone
    s.start()                         # mj_step(model, data, nstep) begins on that thread
    ...                               # the caller's Python runs meanwhile (MuJoCo releases the GIL)
    s.exchange()                      # wait for that step; `handover()` runs on the physics thread
                                      # while the caller waits, and the next step begins at once
    s.join()                          # wait for the step in flight and start none (its exception, if
                                      # any, re-raised here, as by `exchange`)
    s.close()                         # the thread ends (also when the Stepper is garbage-collected)

The pipelined World (ikeabot.sim.world) uses it so that the physics of one tick and the
controllers of the next run on both cores at the same time; its `handover` copies the commands the
controllers wrote into `data` and the state reached out of it. Nothing else touches `data` or
`model` while a step is in flight, and the caller is blocked while `handover` runs, so the run is
the same for the same inputs whichever thread computes what.
"""
from __future__ import annotations

import threading
import weakref

import mujoco


class Stepper:
    """Three plain locks hand the tick back and forth (each released by the other thread): `go` starts
    the first step, `ready` says the caller waits for the step in flight (with `next`: and wants the
    next one, after `handover`), `done` that the handover is made (or the step is back, for `join`).

    The caller blocks once a tick, in `exchange`, and the physics thread does the hand-over itself
    and enters the next mj_step without waiting for the caller to be scheduled again: one wake-up
    each way a tick. While the physics thread runs `handover` and until it is inside mj_step (which
    releases the GIL) it holds the GIL; the caller, woken by `done`, takes it from there. The physics
    thread needs the GIL again when mj_step returns, to wait on `ready`; it gets it when the caller
    blocks in `exchange` (or at CPython's switch interval, 5 ms, in a tick of longer Python)."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, nstep: int, handover=None):
        self._go, self._ready, self._done = (threading.Lock() for _ in range(3))
        for lock in (self._go, self._ready, self._done):
            lock.acquire()
        self._box: dict = {"stop": False, "error": None, "next": False}
        self._busy = False
        thread = threading.Thread(target=_run, args=(model, data, nstep, handover or _nothing, self._go, self._ready,
                                                     self._done, self._box), name="ikeabot-physics", daemon=True)
        thread.start()
        self._finalizer = weakref.finalize(self, _stop, self._go, self._ready, self._box)

    @property
    def busy(self) -> bool:
        """A step is in flight (started and not joined)."""
        return self._busy

    def start(self) -> None:
        """Begin a step when none is in flight."""
        if self._busy:
            raise RuntimeError("Stepper.start: a step is in flight (exchange or join it)")
        self._busy = True
        self._go.release()

    def exchange(self) -> None:
        """Wait for the step in flight; `handover()` runs (on the physics thread) and the next step begins."""
        if not self._busy:
            raise RuntimeError("Stepper.exchange: no step in flight (start one)")
        self._box["next"] = True
        self._ready.release()
        self._done.acquire()
        self._raise()

    def join(self) -> None:
        """Wait for the step in flight and begin none (nothing to wait for when none is)."""
        if not self._busy:
            return
        self._box["next"] = False
        self._ready.release()
        self._done.acquire()
        self._busy = False
        self._raise()

    def _raise(self) -> None:
        error, self._box["error"] = self._box["error"], None
        if error is not None:
            self._busy = False  # (the physics thread waits for `go` again)
            raise error

    def close(self) -> None:
        self.join()
        self._finalizer()


def _nothing() -> None:
    pass


def _run(model, data, nstep, handover, go, ready, done, box) -> None:
    while True:
        go.acquire()
        if box["stop"]:
            return
        while True:
            try:
                mujoco.mj_step(model, data, nstep=nstep)
            except BaseException as exc:  # noqa: BLE001 - handed to the caller's exchange or join
                box["error"] = exc
            ready.acquire()
            if box["next"] and box["error"] is None:
                try:
                    handover()
                except BaseException as exc:  # noqa: BLE001 - the same
                    box["error"] = exc
            go_on = box["next"] and box["error"] is None
            done.release()
            if not go_on:
                break


def _stop(go, ready, box) -> None:
    """End the thread: idle, it takes `go` and sees `stop`; with a step in flight it first finishes it, takes
    `ready` with no next step and then `go`."""
    box["stop"], box["next"] = True, False
    for lock in (ready, go):
        try:
            lock.release()
        except RuntimeError:  # (already released)
            pass
