"""Running the robots' nodes in one process over an in-memory bus that delays and reorders messages.

Time is simulated: the harness advances every node to the next interesting
moment (a message arriving, a job ending, a heartbeat), so a run is
deterministic for a seed, and the bus's delays (uniform in [0, max_delay]
schedule seconds, drawn per message and per receiver) reorder messages
freely; `loss` drops that fraction of deliveries (the nodes ask for them
again). `kills` stop a node at a time: it sends nothing more and its
messages still in flight arrive; like Zenoh's liveliness token, its death is
told to every other node after a delay (uniform in [0, max_delay]).
`stalls` make a node slow: for a while it neither runs nor reads messages
(they wait for it), though its robot's job goes on; it is not declared
stopped. `timeout` (schedule seconds of silence) declares silent peers
stopped as well; None (the default) only dead ones.
"""
from __future__ import annotations

import heapq
import random
from dataclasses import dataclass, field

from ..allocate import Allocator, Roles
from ..core import Ledger
from ..execute import estimates, result_of
from ..timed import TimedExecutor
from .protocol import Node, apply_message


@dataclass
class MemoryRun:
    result: object  # DispatchResult rebuilt from the agreed order
    logs: dict  # robot → the ordered messages it applied
    messages: int  # messages sent


def replay(program, team, steps, delivered, keep_robots=False, max_attempts=3, max_replans=2, replanner=None,
           order=None):
    """A fresh ledger fed the ordered messages: what every replica holds."""
    alloc = Allocator(program, Roles(), team, keep_robots)
    ledger = Ledger.create(program, steps, alloc, order, max_attempts, max_replans)
    for msg in delivered:
        apply_message(ledger, msg, None, replanner)
    return ledger


def run_in_memory(program, team, durations=None, faults=None, seed: int = 0, max_delay: float = 5.0,
                  kills=(), keep_robots: bool = False, max_attempts: int = 3, max_replans: int = 2,
                  replanner=None, timeout: float | None = None, horizon: float = 1e6, loss: float = 0.0,
                  priority: str = "critical", stalls=()) -> MemoryRun:
    rng = random.Random(seed)
    steps = tuple(program.steps)
    names = tuple(r.name for r in team.robots)
    flight: list = []  # (arrival, n, receiver, message)
    counter = [0]
    nodes: dict[str, Node] = {}

    def sender(me):
        def send(msg):
            for other in names:
                if other != me:
                    counter[0] += 1
                    if loss and rng.random() < loss:
                        continue  # lost on the way
                    heapq.heappush(flight, (now[0] + rng.uniform(0, max_delay), counter[0], other, dict(msg)))
        return send

    now = [0.0]
    for name in names:
        alloc = Allocator(program, Roles(), team, keep_robots, priority)
        ledger = Ledger.create(program, steps, alloc, None, max_attempts, max_replans,
                               estimate=estimates(durations, team).duration)
        executor = TimedExecutor.for_team(program, team, durations, faults)
        nodes[name] = Node(name, names, ledger, executor, sender(name), replanner, timeout=timeout,
                           beat_every=max(1.0, max_delay))
    kill_at = {name: float(t) for name, t in kills}
    stall_until = {name: (float(t), float(t) + float(d)) for name, t, d in stalls}
    told: list = []  # (when, n, receiver, dead robot): the death of a node reaches the others
    dead: set[str] = set()

    def stalled(name: str) -> bool:
        a, b = stall_until.get(name, (0.0, 0.0))
        return a <= now[0] < b

    while now[0] < horizon:
        for name, node in nodes.items():
            if name in dead:
                continue
            if name in kill_at and now[0] >= kill_at[name]:
                dead.add(name)
                for other in names:
                    if other != name:
                        counter[0] += 1
                        heapq.heappush(told, (now[0] + rng.uniform(0, max_delay), counter[0], other, name))
                continue
            if not stalled(name):
                node.tick(now[0])
        if all(n.finished for k, n in nodes.items() if k not in dead):
            break
        # the next moment: a message, a job's end, a heartbeat, a kill
        moments = [flight[0][0]] if flight else []
        if told:
            moments.append(told[0][0])
        moments.extend(x for ab in stall_until.values() for x in ab if x > now[0])
        for name, node in nodes.items():
            if name in dead or node.finished or stalled(name):
                continue  # a stalled node's next moment is the end of its stall
            ends = [r.end for r in node.executor._running.values()]
            moments.extend(ends)
            moments.append(node.last_beat + node.beat_every)
            if name in kill_at:
                moments.append(kill_at[name])
        nxt = max(now[0], min(moments)) if moments else now[0] + 1.0
        now[0] = nxt
        while told and told[0][0] <= now[0]:
            _, _, receiver, gone = heapq.heappop(told)
            if receiver not in dead:
                nodes[receiver].peer_lost(gone, now[0])
        later = []
        while flight and flight[0][0] <= now[0]:
            arrival, n, receiver, msg = heapq.heappop(flight)
            if receiver in dead:
                continue
            if stalled(receiver):
                later.append((stall_until[receiver][1], n, receiver, msg))  # read when it wakes up
                continue
            nodes[receiver].receive(msg, now[0])
        for item in later:
            heapq.heappush(flight, item)
    logs = {name: node.delivered for name, node in nodes.items()}
    longest = max((node.delivered for k, node in nodes.items() if k not in dead), key=len, default=[])
    ledger = replay(program, team, steps, longest, keep_robots, max_attempts, max_replans, replanner)
    result = result_of(ledger, mode="distributed (in-memory bus)")
    return MemoryRun(result, logs, counter[0])
