"""A robot's process in distributed mode: `python -m ikeabot.dispatch.distributed.node_main CONFIG.json`.

It compiles the program itself, joins the Zenoh bus, waits until every robot
is there (they agree on a start time from the `hello` messages), then runs
its Node in schedule time (wall seconds / time_scale) until the run ends, and
writes the ordered messages it applied to its output file. With a kill time
it exits abruptly at that schedule time, like a robot that dies.
"""
from __future__ import annotations

import json
import os
import queue
import sys
import time


def main(path: str) -> int:
    with open(path) as fh:
        cfg = json.load(fh)
    from ..command import compile_program
    from ..durations import DurationTable
    from ..execute import Allocator, Roles
    from ..core import Ledger
    from ..replan import replan
    from ..team import Team, load_team
    from ..timed import Fault, FaultModel, TimedExecutor
    from .protocol import Node
    from .zenoh_bus import ZenohBus

    me, scale = cfg["me"], cfg["time_scale"]
    team = load_team(cfg["team"]) if cfg["team"] else None
    program, problems = compile_program(cfg["blueprint"], cfg["recipe"], team)
    if program is None:
        print("\n".join(problems), file=sys.stderr)
        return 1
    team = team or Team.from_program(program)
    durations = DurationTable(tuple(tuple(r) for r in cfg["durations"]["rules"]), cfg["durations"]["default"])
    faults = None
    if cfg["faults"] is not None:
        f = cfg["faults"]
        faults = FaultModel(tuple(Fault(a, tuple(tuple(o) for o in outs)) for a, outs in f["faults"]), f["seed"],
                            tuple(tuple(s) for s in f["script"]))
    names = tuple(r.name for r in team.robots)
    bus = ZenohBus(cfg["run"], me, cfg["ports"][me], list(cfg["ports"].values()))
    # everyone there: agree on the start time
    ready = {me: time.time()}
    deadline = time.time() + cfg["join_timeout"]
    start_at = None
    while start_at is None or time.time() < start_at:
        bus.send({"kind": "hello", "from": me, "ready": ready[me]})
        end = time.time() + 0.05
        while time.time() < end:
            try:
                kind, item = bus.inbox.get(timeout=0.01)
            except queue.Empty:
                continue
            if kind == "msg" and item.get("kind") == "hello":
                ready.setdefault(item["from"], item["ready"])
        if start_at is None and set(ready) >= set(names):
            start_at = max(ready.values()) + 0.5
        if start_at is None and time.time() > deadline:
            print(f"{me}: not every robot joined within {cfg['join_timeout']} s", file=sys.stderr)
            bus.close()
            return 3
    from ..execute import estimates
    alloc = Allocator(program, Roles(), team, cfg["keep_robots"], cfg.get("priority", "critical"))
    ledger = Ledger.create(program, program.steps, alloc, None, cfg["max_attempts"], cfg["max_replans"],
                           estimate=estimates(durations, team).duration)
    executor = TimedExecutor.for_team(program, team, durations, faults)
    silence = cfg.get("timeout_s")
    node = Node(me, names, ledger, executor, bus.send, replan,
                timeout=None if silence is None else silence / scale, beat_every=cfg["beat_s"] / scale)
    clock = lambda: (time.time() - start_at) / scale  # noqa: E731
    kill = cfg.get("kill")
    stall = cfg.get("stall")  # [schedule seconds, wall seconds]: the process stops answering for a while
    limit = time.time() + cfg["run_timeout"]
    debug = bool(os.environ.get("IKEABOT_DEBUG"))
    next_report = time.time()
    while not node.finished:
        if debug and time.time() >= next_report:
            next_report = time.time() + 2.0
            print(f"{me}: t={clock():.1f} queue={len(node.queue)} outstanding={sorted(node.outstanding)} "
                  f"jobs={node.my_jobs} running={list(executor._running)} latest={node.latest} "
                  f"lamport={node.lamport} gone={sorted(node.gone)} inbox={bus.inbox.qsize()}", file=sys.stderr, flush=True)
        now = clock()
        if kill is not None and now >= kill:
            os._exit(0)  # a robot that dies: no goodbye
        if stall is not None and now >= stall[0]:
            time.sleep(stall[1])  # a slow robot: alive (its Zenoh session still answers) but silent
            stall = None
        try:
            kind, item = bus.inbox.get(timeout=0.002)
            while True:
                if kind == "msg" and item.get("kind") != "hello":
                    node.receive(item, clock())
                elif kind == "lost":
                    node.peer_lost(item, clock())
                kind, item = bus.inbox.get_nowait()
        except queue.Empty:
            pass
        node.tick(clock())
        if time.time() > limit:
            print(f"{me}: the run did not end within {cfg['run_timeout']} s", file=sys.stderr)
            break
    with open(cfg["out"] + ".tmp", "w") as fh:
        json.dump({"robot": me, "delivered": node.delivered, "finished": node.finished}, fh)
    os.replace(cfg["out"] + ".tmp", cfg["out"])
    time.sleep(0.2)  # let the goodbye go out
    bus.close()
    return 0 if node.finished else 3


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
