"""What to claim next (Section VIII's greedy allocation), computed from a ledger.

`propose(ledger)` returns the claims the team should make now, in the order
they should be applied: eligible steps by priority (team actions first, then
recipe order); for each, the first completion of its binding (dispatch.bind)
whose robots may do it — robots of the role of the robot the recipe named
first, idle before busy, then that robot, then team order; the robot of its agent if the agent
already has one (dispatch.agents) — and that does not conflict with what is claimed or running
or with the claims proposed before it in the same round. A team action whose
preconditions hold claims its robots even when they are still busy (they
finish first). Every robot process in distributed mode computes the same
proposals from the same ledger and sends those it leads (its robot is the
claim's first robot).
"""
from __future__ import annotations

from abpl.ir.model import Root

from .bind import complete
from .core import Claim, Ledger


def propose(ledger: Ledger, proposer: str = "d", first_id: int = 0, skip_steps=(), skip_robots=()) -> list[Claim]:
    program, alloc = ledger.program, ledger.alloc
    live = ledger.live() - set(skip_robots)
    taken: set[int] = set(skip_robots)  # robots claimed in this round
    extra: list[tuple[frozenset, frozenset]] = []  # accesses of this round's claims
    out: list[Claim] = []
    eligible = [k for k in ledger.eligible() if k not in skip_steps]
    eligible.sort(key=lambda k: alloc.priority(alloc.action(ledger.steps[k].action), k, ledger.urgency.get(k, 0.0)))
    for k in eligible:
        step = ledger.steps[k]
        action = alloc.action(step.action)
        team = alloc.is_team(action)
        roots = alloc.robot_roots(action)
        if not roots:
            continue
        _, named = alloc.open_step(step)
        # robots that may and can take the root now: the search below only tries those
        free = {r for r in live if r not in taken and r not in ledger.reserved and (team or r not in ledger.busy)}
        allowed = {r: set(alloc.candidates(action, r, ledger.role_of_arg(k, r), live)) & free for r in roots}
        for r in roots:  # an argument whose agent already has a robot (dispatch.agents) gets that robot
            must = ledger.agent_robot(k, r)
            if must is not None:
                allowed[r] &= {must}
        if any(not allowed[r] for r in roots) or len(set().union(*allowed.values())) < len(roots):
            continue
        open_step, _ = alloc.open_step(step, set().union(*allowed.values()))

        def accept(b, action=action, team=team) -> bool:
            robots = alloc.robots_of(action, b)
            for root, r in zip(roots, robots):
                if r not in allowed[root] or r in taken or r in ledger.reserved:
                    return False
                if not team and r in ledger.busy:
                    return False
            if not alloc.role_ok(action, robots):
                return False
            reads, writes = ledger.accesses(action, b)
            if ledger.conflicts(reads, writes):
                return False
            return not any((writes & (r2 | w2)) or (reads & w2) for r2, w2 in extra)

        def rank(root: Root, obj: int):
            if root in allowed:
                want = named.get(root)
                other_role = want is not None and alloc.role(obj) != alloc.role(want)
                return (obj in ledger.busy, other_role, obj != want, alloc.robots.index(obj) if obj in alloc.robots else obj)
            return (0, 0, obj)

        binding = next(complete(program, action, open_step, ledger.state, accept=accept, rank=rank, late=roots), None)
        if binding is None:
            continue
        robots = alloc.robots_of(action, binding)
        taken.update(robots)
        extra.append(ledger.accesses(action, binding))
        out.append(Claim(f"{proposer}:{first_id + len(out)}", k, tuple(sorted(binding.items())), robots,
                         ledger.attempt_of(k)))
    return out
