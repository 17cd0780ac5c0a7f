"""The recipe for the team it runs on: a robot's set-up step copied for the team's other robots.

A recipe written for one assembly robot starts with `undock_tool(assembler)`, and every hand-off to
it and attachment by it continues that robot's chain (dispatch.agents: they need its
`tool_coupled == True`). On a team with two assembly robots the second would never work: no step
gives it a tool. What the team would do instead — what a planner given this team would write — is
couple both tools and share the legs. So before dispatching (dispatch.core.Ledger.create, in every
mode; not with --keep-robots):

1. a *set-up step* is a singleton step that starts an agent of two or more steps and writes only
   its own robot's state (`undock_tool`: its `tool_coupled`);
2. if the team has more robots that may take that step's robot argument (its type and role) than
   the recipe has such set-up steps, each spare robot gets a copy of it, inserted right after it;
3. the rest of the set-up's agent falls into *units* (the chains through something consumed: the
   hand-off of a leg and its attachment), which are shared round robin, in recipe order, between
   the original and its copies (the unit's robot arguments are rebound to the copy's robot); a
   unit that undoes the set-up (`dock_tool`) is copied for every copy instead;
4. `after` references are renumbered; a unit given to a copy waits for the copy instead of the
   original, a copied tear-down for the units of its robot (a recipe without `after` gets none:
   its order comes from the list, where the copies stand right after what they copy).

Robot arguments stay interchangeable: the copies only make more agents, so at run time each robot
that couples a tool does the units of its agent (preconditions re-checked as always). Step numbers
in the output count the inserted steps. Whatever `widen` did is said in one `team` event.
"""
from __future__ import annotations

from dataclasses import replace

from abpl.ir.model import Const, Program, Step

from .agents import agents as find_agents
from .bind import _var
from .order import possible_accesses, robot_owners


def widen(program: Program, steps, alloc) -> tuple[tuple[Step, ...], str | None]:
    """(steps for the team, a sentence saying what was added, or None when nothing was)."""
    steps = tuple(steps)
    if alloc.keep_robots or not steps:
        return steps, None
    ag = find_agents(program, steps, alloc.robot_roots)
    owners = robot_owners(program, alloc.all_robots)
    setups = [s for s in (_setup(program, steps, alloc, ag, owners, k) for k in range(len(steps))) if s]
    if not setups:
        return steps, None
    team = set(alloc.robots)
    copies: dict[int, list[int]] = {}  # setup position -> the robots its copies are for
    taken: set[int] = set()
    for pos, root, robot, writes in setups:
        action = program.action(steps[pos].action)
        cands = alloc.candidates(action, root, robot, team)
        same = [p for p, _, _, _ in setups if steps[p].action == steps[pos].action]
        if pos != min(same):
            continue  # one set-up of each kind is widened (the first); the others count as taken places
        named = {o for p, _, o, _ in setups if p in same}
        spare = [r for r in cands if r not in named and r not in taken]
        extra = len(cands) - len(same)
        if extra > 0:
            copies[pos] = spare[-extra:] if extra <= len(spare) else spare
            taken.update(copies[pos])
    if not copies:
        return steps, None
    moved: dict[tuple, int] = {}  # (position, root) -> new robot
    unit_of_copy: dict[tuple[int, int], list[int]] = {}  # (setup position, robot) -> unit step positions
    teardowns: dict[int, list[int]] = {}  # position of a tear-down unit step -> the robots it is copied for
    for pos, root, robot, writes in setups:
        if pos not in copies:
            continue
        robots = [robot] + copies[pos]
        units = _units(program, steps, alloc, ag, pos, root)
        j = 0
        for unit in units:
            if any(_undoes(program, steps[p], r, writes) for p, r in unit):
                for p, r in unit:
                    teardowns.setdefault(p, []).extend(copies[pos])
                continue
            who = robots[j % len(robots)]
            j += 1
            if who != robot:
                for p, r in unit:
                    moved[(p, r)] = who
                unit_of_copy.setdefault((pos, who), []).extend(p for p, _ in unit)
    out: list[Step] = []
    new_index: dict[int, int] = {}
    copy_index: dict[tuple[int, int], int] = {}  # (setup or tear-down position, robot) -> new index
    plan: list[tuple[int, int | None]] = []  # (original position, robot of a copy or None)
    for k in range(len(steps)):
        plan.append((k, None))
        for r in copies.get(k, ()):
            plan.append((k, r))
        for r in teardowns.get(k, ()):
            plan.append((k, r))
    for n, (k, r) in enumerate(plan):
        if r is None:
            new_index[k] = n
        else:
            copy_index[(k, r)] = n
    setup_of_robot = {r: pos for pos, rs in copies.items() for r in rs}
    widened = {robot for pos, _, robot, _ in setups if pos in copies}
    setup_writes = {pos: writes for pos, _, _, writes in setups}
    explicit = any(st.after for st in steps)  # without any `after` the order comes from the list (copies in place)
    acc = [possible_accesses(program, program.action(s.action), s) for s in steps]

    def robot_only(a: int, k: int) -> bool:
        """The recipe's `a` before `k` is explained only by a widened robot's own state (its arm must
        be free again): no longer an ordering once one of the two steps went to another robot."""
        (ra, wa), (rk, wk) = acc[a], acc[k]
        shared = (wa & rk) | (wk & ra) | (wa & wk)
        return bool(shared) and all(owners.get(v) in widened for v in shared)

    def robot_of(k: int):
        return next((moved[(k, r)] for r in alloc.robot_roots(program.action(steps[k].action)) if (k, r) in moved),
                    None)
    for n, (k, r) in enumerate(plan):
        step = steps[k]
        action = program.action(step.action)
        if r is None:
            rebound = {root: moved[(k, root)] for root in alloc.robot_roots(action) if (k, root) in moved}
            binding = tuple((root, rebound.get(root, o)) for root, o in step.binding)
            waits = []
            for a in step.after:
                who = next(iter(rebound.values()), None)
                if who is not None and a in copies and (a, who) in copy_index:
                    waits.append(copy_index[(a, who)])
                elif robot_of(a) != robot_of(k) and robot_only(a, k):
                    continue  # (the two steps' robots differ now)
                else:
                    waits.append(new_index[a])
            who = robot_of(k)
            if who is not None and explicit:  # a step given to a copy's robot that needs what the set-up gives waits for the copy
                pos = setup_of_robot[who]
                if acc[k][0] & setup_writes[pos]:
                    waits.append(copy_index[(pos, who)])
            text = _rename(program, step.text, dict(step.binding), rebound)
            out.append(replace(step, index=n, binding=binding, after=tuple(sorted(set(waits))), text=text))
            continue
        (root,) = [x for x in alloc.robot_roots(action) if x in dict(step.binding)][:1] or [None]
        binding = tuple((x, r if x == root else o) for x, o in step.binding)
        waits = {new_index[a] for a in step.after}
        if k not in copies and explicit:  # a tear-down copy: after the units of its robot too
            waits |= {new_index[p] for p in unit_of_copy.get((setup_of_robot[r], r), ())}
        text = _rename(program, step.text, dict(step.binding), {root: r})
        out.append(replace(step, index=n, label=None, binding=binding, after=tuple(sorted(waits)), text=text))
    names = ", ".join(f"{alloc.name(r)} gets its own `{program.action(steps[p].action).name}` "
                      f"(step {copy_index[(p, r)] + 1}) and {len(set(unit_of_copy.get((p, r), ())))} of the "
                      f"steps of {alloc.name(_named(steps[p], alloc))}'s chain"
                      for p, rs in copies.items() for r in rs)
    return tuple(out), f"the recipe widened for the team: {names}"


def _named(step: Step, alloc) -> int:
    action = alloc.action(step.action)
    return dict(step.binding)[alloc.robot_roots(action)[0]]


def _setup(program, steps, alloc, ag, owners, k):
    """(position, root, robot, variables written) when step k is a set-up step, else None."""
    step = steps[k]
    action = program.action(step.action)
    roots = alloc.robot_roots(action)
    if len(roots) != 1 or alloc.is_team(action):
        return None
    root = roots[0]
    binding = dict(step.binding)
    robot = binding.get(root)
    g = ag.of.get((k, root))
    if robot is None or g is None or ag.members[g][0] != (k, root) or len(ag.members[g]) < 2:
        return None
    writes = set()
    for eff in action.post:
        if eff.target.obj.root != root:
            return None
        v = _var(program, eff.target, binding)
        if v is None or owners.get(v) != robot or (isinstance(eff.value, Const) and eff.value.value in (None, False)):
            return None
        writes.add(v)
    return (k, root, robot, frozenset(writes)) if writes else None


def _units(program, steps, alloc, ag, pos, root) -> list[list[tuple]]:
    """The set-up's agent without it, split into the chains that remain when it is left out."""
    rest = [s for k, s in enumerate(steps) if k != pos]
    sub = find_agents(program, rest, alloc.robot_roots)
    members = [a for a in ag.members[ag.of[(pos, root)]] if a != (pos, root)]
    groups: dict[int, list[tuple]] = {}
    for (k, r) in members:
        g = sub.of.get((k if k < pos else k - 1, r))
        groups.setdefault(g, []).append((k, r))
    return sorted(groups.values(), key=lambda u: min(u))


def _undoes(program, step: Step, root, writes) -> bool:
    """Whether the step sets one of the set-up's variables back to None/False (a tear-down)."""
    action = program.action(step.action)
    binding = dict(step.binding)
    for eff in action.post:
        if eff.target.obj.root != root:
            continue
        v = _var(program, eff.target, binding)
        if v in writes and isinstance(eff.value, Const) and eff.value.value in (None, False):
            return True
    return False


def _rename(program, text: str, binding: dict, rebound: dict) -> str:
    for root, new in rebound.items():
        old = binding.get(root)
        if old is not None and old != new:
            text = text.replace(program.objects[old].path, program.objects[new].path, 1)
    return text
