"""`--time-limit` and `--memory-limit` for the whole command: compiling, grounding and search.

`check_limits(args)` validates the values given on the command line (a positive, finite
number; argparse already refused what is not a number); `enforced(time_s, memory_mb)` is
a context manager that runs its body under both limits, and raises `LimitExceeded` (a
BaseException, so that no `except Exception` in the code it interrupts swallows it)
when one is passed:

- time: a watchdog thread interrupts the main thread (SIGUSR1, whose handler raises)
  once the wall-clock limit has passed;
- memory: the same thread polls the process's peak resident size (the measure the
  native planner's own memory limit uses) every POLL_S seconds, and an address-space
  limit (RLIMIT_AS) somewhat above the limit stops a single allocation that would run
  far past it (Python then raises MemoryError, reported the same way).

The planner checks the same limits itself and stops with its own message ("time limit
reached" and the best it found); the process-wide limits are the backstop for the
stages that do not check (compiling, grounding) and fire a moment later (GRACE_S).
"""

from __future__ import annotations

import contextlib
import math
import resource
import signal
import threading
import time

POLL_S = 0.01
GRACE_S = 0.2
ADDRESS_SPACE_HEADROOM = 4.0
"""RLIMIT_AS is set to the address space in use when the limits start plus this many
times the memory limit: a backstop against one huge allocation, well above the limit
itself (virtual size is not resident size)."""


class LimitExceeded(BaseException):
    """A --time-limit or --memory-limit was passed; `str()` says which."""


def check_limits(args) -> str | None:
    """The problem with `args.time_limit` / `args.memory_limit`, or None if both are fine (or absent)."""
    for option, attr, what in (("--time-limit", "time_limit", "seconds"), ("--memory-limit", "memory_limit", "MB")):
        value = getattr(args, attr, None)
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            return f"{option}: expected a positive number of {what}, got {value!r}"
    return None


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _address_space_mb() -> float | None:
    try:
        with open("/proc/self/statm", encoding="ascii") as handle:
            pages = int(handle.read().split()[0])
    except (OSError, ValueError, IndexError):
        return None
    return pages * resource.getpagesize() / (1024.0 * 1024.0)


@contextlib.contextmanager
def enforced(time_s: float | None, memory_mb: float | None):
    """Run the body under the limits (None: no limit). Must be entered in the main thread."""
    if time_s is None and memory_mb is None:
        yield
        return
    if threading.current_thread() is not threading.main_thread():
        raise RuntimeError("process limits can only be enforced from the main thread")
    reason: list[str] = []

    def on_signal(signum, frame):
        raise LimitExceeded(reason[0] if reason else "a limit was exceeded")

    previous_handler = signal.signal(signal.SIGUSR1, on_signal)
    previous_rlimit = _limit_address_space(memory_mb)
    stop = threading.Event()
    main_ident = threading.main_thread().ident
    start = time.monotonic()

    def watch() -> None:
        while not stop.wait(POLL_S):
            if time_s is not None and time.monotonic() - start > time_s + GRACE_S:
                reason.append(f"time limit of {time_s:g} s exceeded")
            elif memory_mb is not None and peak_mb() > memory_mb:
                reason.append(f"memory limit of {memory_mb:g} MB exceeded (peak {peak_mb():.0f} MB)")
            else:
                continue
            signal.pthread_kill(main_ident, signal.SIGUSR1)
            return

    watcher = threading.Thread(target=watch, name="abplc-limits", daemon=True)
    watcher.start()
    try:
        try:
            yield
        except MemoryError:
            if memory_mb is None:
                raise
            raise LimitExceeded(f"memory limit of {memory_mb:g} MB exceeded") from None
    finally:
        stop.set()
        watcher.join()
        if previous_rlimit is not None:
            resource.setrlimit(resource.RLIMIT_AS, previous_rlimit)
        signal.signal(signal.SIGUSR1, previous_handler)


def _limit_address_space(memory_mb: float | None):
    """Set RLIMIT_AS as a backstop; the previous limits, to restore (None if unchanged)."""
    if memory_mb is None:
        return None
    in_use = _address_space_mb()
    if in_use is None:
        return None
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    wanted = int((in_use + ADDRESS_SPACE_HEADROOM * memory_mb) * 1024 * 1024)
    if hard != resource.RLIM_INFINITY:
        wanted = min(wanted, hard)
    if soft != resource.RLIM_INFINITY and soft <= wanted:
        return None
    try:
        resource.setrlimit(resource.RLIMIT_AS, (wanted, hard))
    except (ValueError, OSError):
        return None
    return soft, hard
