"""The partial order that decides when a step becomes eligible (paper, Section VI).

If the recipe says `after`, that is the order: a step waits for the steps it
names, and steps without `after` wait for nothing. A recipe without any
`after` is a totally ordered list; we deorder it from the causal links and
threats between its steps: step j waits for an earlier step i when i writes a
state variable j may read (a causal link), j writes one i may read (j would
clobber i's precondition) or both write the same variable. "May" is taken
over every binding the step can get, so every linearisation of the order
presents each step with the same values as the recipe's own order.

`abpl.planner.partial_order(program, steps)` is used instead when the planner
provides it.

With dynamic allocation (robots interchangeable) `relax` drops the edges that
only sequence one robot's work: those whose shared variables all belong to
robots (an arm that must be free again), unless the earlier step gives a robot
something the later one needs (a precondition comparing that variable with
something other than None: a pick-up before the hand-off of that part), or
the two steps' robot arguments on that robot are one *agent*
(dispatch.agents: the same robot will do both, so the order its own state
implies stays: `undock_tool` before the hand-off to that robot, its
attachments before its `dock_tool`). Which robot does a step is then decided
at run time, with its preconditions re-checked.

One more kind of edge stays, so that dropping the others cannot deadlock the
team: i → j where i is a team action that wants the hands of two or more of
its robots free and j takes a robot's hand (puts a part into a variable that i
wants None) for a chain of hand-overs (j, then the steps it gives the part to)
that can only end after i. (A one-robot step is left to the run time: another
robot of the team may do it.) Without it a robot may pick up the stool's post
before the flip, hand it on, and every hand the flip needs stays full until
the post is attached, which waits for the flip.
"""
from __future__ import annotations

import networkx as nx

from abpl.ir.model import Program

from .bind import possible_accesses


def has_after(steps) -> bool:
    return any(s.after for s in steps)


def partial_order(program: Program, steps) -> nx.DiGraph:
    """A DAG on step positions 0..n-1 (edge i → j: j waits for i), transitively reduced."""
    steps = list(steps)
    graph = nx.DiGraph()
    graph.add_nodes_from(range(len(steps)))
    if has_after(steps):
        position = {s.index: k for k, s in enumerate(steps)}
        for k, s in enumerate(steps):
            for dep in s.after:
                if dep in position:
                    graph.add_edge(position[dep], k, reason="after")
        return graph
    planner = _planner_order()
    if planner is not None:
        try:
            given = planner(program, steps)
            g = nx.DiGraph()
            g.add_nodes_from(range(len(steps)))
            g.add_edges_from((int(a), int(b)) for a, b in (given.edges() if hasattr(given, "edges") else given))
            if nx.is_directed_acyclic_graph(g):
                return g
        except Exception:  # noqa: BLE001 - fall back to our own deordering
            pass
    access = [possible_accesses(program, program.action(s.action), s) for s in steps]
    for j in range(len(steps)):
        rj, wj = access[j]
        for i in range(j):
            ri, wi = access[i]
            if wi & rj:
                graph.add_edge(i, j, reason="causal")
            elif (wj & ri) or (wi & wj):
                graph.add_edge(i, j, reason="threat")
    reduced = nx.transitive_reduction(graph)
    reduced.add_edges_from((a, b, graph.edges[a, b]) for a, b in reduced.edges)
    return reduced


def _planner_order():
    try:
        from abpl.planner import partial_order as fn  # type: ignore[attr-defined]
    except ImportError:
        return None
    return fn if callable(fn) else getattr(fn, "partial_order", None)


def robot_owners(program: Program, robots) -> dict[int, int]:
    """State variable -> the robot it belongs to, for the robots' variables and their sub-objects'
    (an arm's `holding`)."""
    robots = set(robots)

    def owner(obj: int | None) -> int | None:
        while obj is not None:
            if obj in robots:
                return obj
            obj = program.objects[obj].parent
        return None

    out = {}
    for v in program.variables:
        r = owner(v.object)
        if r is not None:
            out[v.id] = r
    return out


def robot_variables(program: Program, robots) -> frozenset[int]:
    """The state variables of the robots and their sub-objects (an arm's `holding`)."""
    return frozenset(robot_owners(program, robots))


ANY = "any"  # a value not known before the run (copied from another variable)


def _values(program: Program, term, poss) -> set:
    """The values a term may have under the step's possible bindings (ANY when copied from the state)."""
    from abpl.ir.evaluate import eval_obj
    from abpl.ir.model import Const, ObjTerm

    if isinstance(term, Const):
        return {term.value}
    if not isinstance(term, ObjTerm):
        return {ANY}
    root = term.root
    objs = [None] if root.kind == "world" else sorted(poss.get(root, ()))
    out = set()
    for o in objs:
        v = eval_obj(program, term, {} if o is None else {root: o})
        out.add(ANY if v is None else v)
    return out


def _var_values(program: Program, step, pairs) -> dict[int, set]:
    from .bind import _var, root_possibilities

    action = program.action(step.action)
    poss = root_possibilities(program, action, step)
    out: dict[int, set] = {}
    for target, value in pairs(action):
        root = target.obj.root
        objs = [None] if root.kind == "world" else sorted(poss.get(root, ()))
        vals = _values(program, value, poss) - {None, False}
        if not vals:
            continue
        for o in objs:
            v = _var(program, target, {} if o is None else {root: o})
            if v is not None:
                out.setdefault(v, set()).update(vals)
    return out


def _gives(program: Program, step) -> dict[int, set]:
    """Variable -> the objects the step may put there (not None/False): what it gives a robot."""
    return _var_values(program, step, lambda a: [(e.target, e.value) for e in a.post])


def _needs(program: Program, step) -> dict[int, set]:
    """Variable -> the values the step's preconditions want there other than None/False (a part it must hold)."""
    from abpl.ir.model import PropTerm

    def pairs(action):
        out = []
        for cond in action.pre:
            if cond.op != "==":
                continue
            for term, other in ((cond.left, cond.right), (cond.right, cond.left)):
                if isinstance(term, PropTerm):
                    out.append((term, other))
        return out
    return _var_values(program, step, pairs)


def _needs_free(program: Program, step) -> dict:
    """Root of the action -> the variables a precondition wants None under some binding (a hand that must
    be free)."""
    from abpl.ir.model import Const, PropTerm

    from .bind import _var, root_possibilities

    action = program.action(step.action)
    poss = root_possibilities(program, action, step)
    out: dict = {}
    for cond in action.pre:
        if cond.op != "==":
            continue
        for term, other in ((cond.left, cond.right), (cond.right, cond.left)):
            if not (isinstance(term, PropTerm) and isinstance(other, Const) and other.value is None):
                continue
            root = term.obj.root
            for o in [None] if root.kind == "world" else sorted(poss.get(root, ())):
                v = _var(program, term, {} if o is None else {root: o})
                if v is not None:
                    out.setdefault(root, set()).add(v)
    return out


def _hand_chain(graph: nx.DiGraph, j: int, hand_edge) -> set[int]:
    """j and the steps a part it takes is handed on to, following hand-over edges."""
    chain, todo = {j}, [j]
    while todo:
        a = todo.pop()
        for b in graph.successors(a):
            if b not in chain and hand_edge(a, b):
                chain.add(b)
                todo.append(b)
    return chain


def _hands_over(gives: dict, needs: dict, shared) -> bool:
    """The earlier step may put into a shared variable a value the later one needs there."""
    for v in shared:
        g, n = gives.get(v), needs.get(v)
        if g and n and (ANY in g or ANY in n or g & n):
            return True
    return False


def _one_agent(steps, i: int, j: int, robots: set, agents) -> bool:
    """Some robot in `robots` is named by a robot argument of step i and one of step j of one agent."""
    if agents is None:
        return False
    args_i = [(i, r) for r, o in steps[i].binding if o in robots and (i, r) in agents.of]
    args_j = [(j, r) for r, o in steps[j].binding if o in robots and (j, r) in agents.of]
    return any(agents.same(a, b) for a in args_i for b in args_j)


def relax(program: Program, steps, order: nx.DiGraph, robot_vars, agents=None) -> nx.DiGraph:
    """`order` without the edges that only sequence robots (see the module doc), transitively reduced.

    `robot_vars`: the robots' state variables, as a set or as robot_owners' map (variable -> robot;
    needed with `agents`, dispatch.agents.Agents, to keep the orderings within one agent)."""
    steps = list(steps)
    owners = robot_vars if isinstance(robot_vars, dict) else {}
    robot_vars = frozenset(robot_vars)
    access = [possible_accesses(program, program.action(s.action), s) for s in steps]
    gives = [_gives(program, s) for s in steps]
    needs = [_needs(program, s) for s in steps]
    closure = nx.transitive_closure_dag(order)
    graph = nx.DiGraph()
    graph.add_nodes_from(range(len(steps)))
    for i, j in closure.edges:
        ri, wi = access[i]
        rj, wj = access[j]
        shared = (wi & rj) | (wj & ri) | (wi & wj)
        direct_unexplained = not shared and order.has_edge(i, j)  # an `after` the data does not explain: kept
        if direct_unexplained or (shared - robot_vars) or _hands_over(gives[i], needs[j], wi & rj & robot_vars) \
                or _one_agent(steps, i, j, {owners[v] for v in shared if v in owners}, agents):
            graph.add_edge(i, j, **order.edges[i, j]) if order.has_edge(i, j) else graph.add_edge(i, j, reason="implied")
    _keep_hands_free(program, steps, closure, graph, access, gives, needs, robot_vars)
    reduced = nx.transitive_reduction(graph)
    reduced.add_nodes_from(graph.nodes)
    for u, v in reduced.edges:
        reduced.edges[u, v].update(graph.edges[u, v])
    return reduced


def _keep_hands_free(program, steps, closure, graph, access, gives, needs, robot_vars) -> None:
    """Adds the edges i → j of the module doc's last paragraph to `graph` (in place)."""
    def hand_edge(a: int, b: int) -> bool:
        return _hands_over(gives[a], needs[b], access[a][1] & access[b][0] & robot_vars)

    free = {}
    for i, j in sorted(closure.edges):
        if graph.has_edge(i, j):
            continue
        if i not in free:
            hands = [vs & robot_vars for vs in _needs_free(program, steps[i]).values()]
            hands = [vs for vs in hands if vs]
            free[i] = frozenset().union(*hands) if len(hands) >= 2 else frozenset()
        if not free[i] or not (set(gives[j]) & free[i]):
            continue
        chain = _hand_chain(graph, j, hand_edge)
        if any(k != j and nx.has_path(graph, i, k) for k in chain):
            graph.add_edge(i, j, reason="hands")
