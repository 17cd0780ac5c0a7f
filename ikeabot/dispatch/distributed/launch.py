"""`ikeabot dispatch --distributed`: one OS process per robot, each with its own dispatcher, over Zenoh.

The launcher only starts the processes and reads back what each applied:
every robot's ordered log must be a prefix of the longest (they agreed), and
the result is that log replayed on a fresh ledger (the same code the robots
ran). A robot killed with `--kill ROBOT@SECONDS` exits at that schedule time;
the others see its liveliness token vanish and re-offer its step.
"""
from __future__ import annotations

import dataclasses
import json
import os
import socket
import subprocess
import sys
import tempfile
import uuid
from pathlib import Path

from ..execute import result_of
from ..replan import replan
from .memory import replay


def free_ports(n: int) -> list[int]:
    socks, ports = [], []
    for _ in range(n):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        socks.append(s)
        ports.append(s.getsockname()[1])
    for s in socks:
        s.close()
    return ports


def dispatch_distributed(blueprint, recipe, team_path, program, team, durations, kills, faults, keep_robots,
                         max_attempts, max_replans, time_scale, seed=0, timeout_s: float | None = None,
                         beat_s: float = 0.2, run_timeout: float = 300.0, priority: str = "critical", stalls=()):
    """Run one process per robot; the agreed result. `timeout_s`: wall seconds of silence after which a
    peer is declared stopped (None, the default: only when its process is gone, by its Zenoh liveliness
    token). `stalls`: (robot, schedule seconds, wall seconds) — that robot's process stops answering for
    that long (a slow robot, for tests)."""
    names = [r.name for r in team.robots]
    kill_at = {}
    for name, t in kills:
        if name not in names:
            raise ValueError(f"--kill {name}@{t:g}: {name!r} is not a robot on the team")
        kill_at[name] = t
    stall_at = {}
    for name, t, wall in stalls:
        if name not in names:
            raise ValueError(f"stall {name}: not a robot on the team")
        stall_at[name] = [float(t), float(wall)]
    ports = dict(zip(names, free_ports(len(names))))
    run = uuid.uuid4().hex[:12]
    with tempfile.TemporaryDirectory(prefix="ikeabot-dist-") as tmp:
        procs = {}
        for name in names:
            cfg = {"me": name, "run": run, "ports": ports, "blueprint": str(blueprint), "recipe": str(recipe),
                   "team": str(team_path) if team_path else None, "time_scale": time_scale,
                   "durations": {"rules": [list(r) for r in durations.rules], "default": durations.default},
                   "faults": None if faults is None else dataclasses.asdict(faults),
                   "keep_robots": keep_robots, "max_attempts": max_attempts, "max_replans": max_replans,
                   "kill": kill_at.get(name), "timeout_s": timeout_s, "beat_s": beat_s, "priority": priority,
                   "stall": stall_at.get(name),
                   "join_timeout": 120.0, "run_timeout": run_timeout,
                   "out": str(Path(tmp) / f"{len(procs)}.json")}
            if faults is not None:
                cfg["faults"] = {"faults": [[f["action"], f["outcomes"]] for f in cfg["faults"]["faults"]],
                                 "seed": faults.seed, "script": [list(s) for s in faults.script]}
            path = Path(tmp) / f"{len(procs)}.cfg.json"
            path.write_text(json.dumps(cfg))
            procs[name] = (subprocess.Popen([sys.executable, "-m", "ikeabot.dispatch.distributed.node_main",
                                             str(path)], stderr=subprocess.PIPE, text=True,
                                            env=dict(os.environ, PYTHONHASHSEED="0")), cfg["out"])
        logs = {}
        problems = []
        for name, (proc, out) in procs.items():
            _, err = proc.communicate(timeout=run_timeout + 180)
            if os.environ.get("IKEABOT_DEBUG") and err:
                print(err, file=sys.stderr)
            if os.path.exists(out):
                logs[name] = json.loads(Path(out).read_text())["delivered"]
            elif name not in kill_at:
                problems.append(f"{name}: exit {proc.returncode}: {err.strip()[-500:]}")
        if problems:
            raise RuntimeError("distributed dispatch: " + "; ".join(problems))
    return agreed_result(program, team, logs, keep_robots, max_attempts, max_replans)


def agreed_result(program, team, logs: dict, keep_robots, max_attempts, max_replans):
    """Check that every robot applied the same messages in the same order; the replayed result."""
    def key(m):
        return (m["from"], m["seq"])
    longest = max(logs.values(), key=len)
    for name, log in logs.items():
        if [key(m) for m in log] != [key(m) for m in longest[:len(log)]]:
            raise RuntimeError(f"distributed dispatch: {name} applied the messages in another order")
    ledger = replay(program, team, tuple(program.steps), longest, keep_robots, max_attempts, max_replans, replan)
    return result_of(ledger, mode="distributed (zenoh)")
