"""One robot's dispatcher in distributed mode: a ledger replica kept in step with the others by messages.

Every robot runs a `Node`: its own copy of the ledger (dispatch.core), the
same policy (dispatch.policy) and its own executor for the jobs it leads. The
robots agree on who does what only through messages:

- `claim`  — a robot proposes that it (and, for a team action, its partners)
  take a step under a complete binding; it proposes only claims it leads (it
  is their first robot);
- `confirm` — every robot acknowledges every claim, done, failed and stopped
  message it receives;
- `done` / `failed` — the leader of a job reports its end;
- `stopped` — a robot that finds a peer gone reports it: the transport says its
  process is gone (Zenoh: its liveliness token vanished, which happens when the
  process dies or is killed and its links close); a peer that is only slow
  (silent for a while: busy, swapped out, paused) is waited for, never declared
  stopped, unless `timeout` (schedule seconds of silence) is set;
- `beat`, `resend` and `bye` — heartbeats (with the sender's next sequence
  number), a request to send again the messages from a sequence number on (a
  receiver that sees a gap asks; a lost message is sent again, a duplicate is
  dropped), and a robot leaving at the end.

Agreement is a total order (Lamport's): every ordered message (claim, done,
failed, stopped) carries a Lamport timestamp; messages from one sender are put
back in sending order by a sequence number (the bus may reorder and delay
them); a node applies the ordered message with the smallest (timestamp,
sender) once every live peer has sent it something later (a confirm, a beat
or its own message). Every replica therefore applies the same messages in the
same order, and the ledger decides each claim the same way everywhere: the
first valid claim for a step wins, a later one for the same step (or for a
robot already claimed) is rejected. No step runs twice or by two teams, and
none is lost: a step leaves `pending` only through an accepted claim, and a
failed or stopped job puts it back. The assumption is that a robot declared
stopped is really gone (its messages stop), which is true of a killed process.
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass, field

from ..core import Claim, Ledger
from ..executor import Job
from ..policy import propose

ORDERED = ("claim", "done", "failed", "stopped")
RESEND_WINDOW = 16  # messages sent again per request (the asker asks again for the rest)


@dataclass
class Node:
    me: str  # robot name
    peers: tuple[str, ...]  # every robot of the team, me included, in team order
    ledger: Ledger
    executor: object  # dispatch.executor contract, in schedule time
    send: object  # send(message: dict) to every other node
    replanner: object = None
    timeout: float | None = None  # schedule seconds of silence before a peer is declared stopped (None: never)
    beat_every: float = 5.0
    lamport: int = 0
    seq: int = 0
    expected: dict = field(default_factory=dict)  # sender → next seq
    held: dict = field(default_factory=dict)  # sender → {seq: message}
    queue: list = field(default_factory=list)  # heap of (ts, sender, n, message)
    latest: dict = field(default_factory=dict)  # sender → latest ts received in order
    heard: dict = field(default_factory=dict)  # sender → schedule time last heard
    gone: set = field(default_factory=set)  # peers that left or are declared stopped
    reported: set = field(default_factory=set)
    outstanding: set = field(default_factory=set)  # ids of my claims not yet applied
    my_jobs: dict = field(default_factory=dict)  # job id → claim id, for the jobs I lead
    delivered: list = field(default_factory=list)  # the ordered messages applied, in order
    proposals: int = 0
    last_beat: float = -1e9
    sent: list = field(default_factory=list)  # every message I sent, by seq (for resends)
    asked: dict = field(default_factory=dict)  # sender → when I last asked it to resend
    answered: set = field(default_factory=set)  # (sender, seq) of the resend requests I answered
    dirty: bool = True
    finished: bool = False
    _n: int = 0

    def __post_init__(self) -> None:
        for p in self.peers:
            self.expected.setdefault(p, 0)
            self.held.setdefault(p, {})
            self.latest.setdefault(p, 0)
            self.heard.setdefault(p, 0.0)

    # ------------------------------------------------------------ sending
    def broadcast(self, kind: str, now: float, **body) -> dict:
        self.lamport += 1
        msg = {"kind": kind, "from": self.me, "seq": self.seq, "ts": self.lamport, "t": now, **body}
        self.seq += 1
        self.sent.append(msg)
        self.send(msg)
        if kind in ORDERED:
            self._enqueue(msg)
        return msg

    def _enqueue(self, msg: dict) -> None:
        self._n += 1
        heapq.heappush(self.queue, (msg["ts"], msg["from"], self._n, msg))

    # ------------------------------------------------------------ receiving
    def receive(self, msg: dict, now: float) -> None:
        """A message from the bus, in any order: held back until its sender's earlier ones arrived."""
        sender = msg["from"]
        if sender == self.me or sender not in self.expected:
            return
        self.heard[sender] = now
        if msg["kind"] == "resend" and msg.get("to") == self.me and (sender, msg["seq"]) not in self.answered:
            self.answered.add((sender, msg["seq"]))
            start = msg["from_seq"]
            for old in self.sent[start:start + RESEND_WINDOW]:
                self.send(old)  # out of band: the asker may be missing my messages
        if msg["seq"] < self.expected[sender]:
            return  # a duplicate
        self.held[sender][msg["seq"]] = msg
        if msg["seq"] > self.expected[sender] or (msg["kind"] == "beat" and msg.get("next", 0) > self.expected[sender] + 1):
            self._ask(sender, now)
        while self.expected[sender] in self.held[sender]:
            m = self.held[sender].pop(self.expected[sender])
            self.expected[sender] += 1
            self._in_order(m, now)

    def _in_order(self, msg: dict, now: float) -> None:
        sender = msg["from"]
        self.lamport = max(self.lamport, msg["ts"]) + 1
        self.latest[sender] = msg["ts"]
        if msg["kind"] == "bye":
            self.gone.add(sender)
        if msg["kind"] in ORDERED:
            self._enqueue(msg)
            self.broadcast("confirm", now, of=[msg["from"], msg["seq"]])

    def _ask(self, sender: str, now: float) -> None:
        """A gap in a sender's messages (one was lost or is late): ask it to send them again, at most
        once per beat period; duplicates are dropped by sequence number."""
        if now - self.asked.get(sender, -1e9) >= self.beat_every:
            self.asked[sender] = now
            self.broadcast("resend", now, to=sender, from_seq=self.expected[sender])

    def peer_lost(self, peer: str, now: float) -> None:
        """The transport says a peer is gone (its liveliness token vanished)."""
        if peer in self.peers and peer != self.me and peer not in self.gone:
            self.gone.add(peer)
            if peer not in self.reported:
                self.reported.add(peer)
                self.broadcast("stopped", now, robot=peer)

    # ------------------------------------------------------------ the total order
    def _deliverable(self) -> bool:
        if not self.queue:
            return False
        ts, sender, _, _ = self.queue[0]
        for p in self.peers:
            if p == self.me or p in self.gone:
                continue
            if p == sender:
                continue
            if (self.latest[p], p) <= (ts, sender):
                return False
        return True

    def _apply(self, msg: dict, now: float) -> None:
        self.delivered.append(msg)
        apply_message(self.ledger, msg, self.on_start, self.replanner)
        if msg["kind"] == "claim":
            self.outstanding.discard(msg["claim"]["id"])
        if msg["kind"] == "stopped":
            self.gone.add(msg["robot"])
        self.dirty = True

    def on_start(self, claim: Claim, job_id: int, t: float) -> None:
        """The ledger started a claim; the leader runs the job on its executor."""
        if self.ledger.alloc.name(claim.robots[0]) != self.me:
            return
        self._sync(self.now_hint)
        self.my_jobs[job_id] = (claim.id, self.executor.now)
        action = self.ledger.program.action(self.ledger.steps[claim.step].action)
        from ..bind import grounded_text
        self.executor.start(Job(job_id, claim.step, action.name, claim.binding, self.ledger.robot_names(claim),
                                grounded_text(self.ledger.program, action, dict(claim.binding)), claim.attempt),
                            self.ledger.state)

    now_hint: float = 0.0

    def _sync(self, now: float) -> list:
        """Advance the executor to `now`, reporting the jobs that ended meanwhile."""
        out = []
        while True:
            got = self.executor.advance(now)
            if not got:
                return out
            for o in got:
                mine = self.my_jobs.pop(o.job, None)
                if mine is None:
                    continue
                cid, start = mine
                self.broadcast("done" if o.ok else "failed", o.time, claim_id=cid, ok=o.ok, cause=o.cause,
                               detail=o.detail, start=start,
                               state=None if o.state_kept or o.state is None else list(o.state))

    # ------------------------------------------------------------ the loop
    def tick(self, now: float) -> None:
        """Advance to schedule time `now`: run my jobs, detect silent peers, apply ordered messages, propose."""
        self.now_hint = now
        if self.finished:
            return
        self._sync(now)
        if now - self.last_beat >= self.beat_every:
            self.last_beat = now
            self.broadcast("beat", now, next=self.seq + 1)
        for p in self.peers:
            if p != self.me and p not in self.gone and self.held[p]:
                self._ask(p, now)
        if self.timeout is not None:
            for p in self.peers:
                if p != self.me and p not in self.gone and now - self.heard[p] > self.timeout:
                    self.peer_lost(p, now)
        while self._deliverable():
            _, _, _, msg = heapq.heappop(self.queue)
            self._apply(msg, now)
        if self.dirty and not self.outstanding:
            self.dirty = False
            me = self.ledger.program.object_by_path(self.me)
            for claim in propose(self.ledger, self.me, self.proposals):
                self.proposals += 1
                if claim.robots[0] != me:
                    continue
                self.outstanding.add(claim.id)
                self.broadcast("claim", now, claim=claim.to_json())
        if self.outstanding or self.queue or self.my_jobs:
            return
        if self.ledger.active:
            return
        if self.ledger.finished() or not propose(self.ledger, self.me, self.proposals) and \
                not self.ledger.needs_replan():
            self.finished = True
            self.broadcast("bye", now)


def replan_ledger(ledger: Ledger, replanner, now: float) -> None:
    result = replanner(ledger.program, ledger.state)
    if result.steps is None:
        ledger.log("replan_failed", now, cause=result.message)
        ledger.replans = ledger.max_replans
    else:
        ledger.replace_recipe(result.steps, now, result.message)


def apply_message(ledger: Ledger, msg: dict, on_start=None, replanner=None) -> None:
    """Apply one ordered message to a ledger, then start the claims whose robots are free, and re-plan
    when nothing is claimed and the ledger needs it (deterministic: every replica, and a replay of the
    delivered log, makes the same changes at the same point of the order)."""
    kind, t = msg["kind"], msg["t"]
    if kind == "claim":
        ledger.accept(Claim.from_json(msg["claim"]), t)
    elif kind in ("done", "failed"):
        state = tuple(msg["state"]) if msg.get("state") is not None else None
        ledger.finish(msg["claim_id"], t, msg["ok"], msg.get("cause"), msg.get("detail", ""), state, msg.get("start"))
    elif kind == "stopped":
        robot = ledger.program.object_by_path(msg["robot"])
        if robot is not None and robot not in ledger.stopped:
            running = ledger.busy.get(robot)
            ledger.stop(robot, t)
            if running is not None:
                ledger.finish(running, t, False, "robot stopped", f"{msg['robot']} stopped")
    for claim in ledger.startable():
        job = ledger.start(claim.id, t)
        if job is not None and on_start is not None:
            on_start(claim, job, t)
    if replanner is not None and not ledger.active and ledger.needs_replan():
        replan_ledger(ledger, replanner, t)
