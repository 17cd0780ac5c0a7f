"""PDDL plans in and out: native plans written as PDDL, external plans read back as ABPL steps.

Writing: a step's binding is first renamed into the fixed form of its action (symbols of a
fixed family on their canonical members, analysis/forced_symbols.canonical_binding; the
same ground action), then each parameter is evaluated (layout, naming.Layout.values).

Writing also puts an `abpl_unlink_P x v` before a step that writes x.P when x points at v
and P is encoded by analysis/consumed_targets.py; reading drops those steps. A step of an
action split into two stages (split.py) is written as its two steps, stage 1's parameters
then stage 2's; reading joins a stage-1 step with the stage-2 step that follows it.

Reading: the arguments give the roots in the action's parameters, a sub-object standing
for its root gives that root (its parent), constants give theirs; the roots the PDDL
action leaves out (unused ones, adl's existential ones) are completed, in the state the
plan has reached, with the first binding that satisfies the action's preconditions. No
such completion means the step does not apply there: the plan is reported as not fitting.
"""

from __future__ import annotations

import re

from ...analysis.forced_symbols import canonical_binding
from ...analysis.structure import Structure
from ...ir.evaluate import apply_effects, eval_obj
from ...ir.model import Program, Root
from ...planner.task import PlanStep
from .builder import Statics, unlink_name, value_facts
from .emit import action_splits, build_variants, ground_goal, layouts, reach_name, variant_of
from .facts import schema_facts
from .naming import Layout, Names


class PlanFileError(Exception):
    """An external plan that does not fit the program."""


def _canonical(program: Program, schema, binding: dict, cache: dict | None = None) -> dict:
    cache = {} if cache is None else cache  # schema name -> its fixable families
    if schema.name not in cache:
        cache[schema.name] = schema_facts(program, schema).families
    return canonical_binding(program, cache[schema.name], binding)


def write_pddl_plan(program: Program, plan, profile: str = "adl") -> str:
    """A native plan as a PDDL plan (one `(action args)` per line), for external validators."""
    names = Names(program)
    structure = Structure.of(program)
    lays = layouts(program, profile)
    state = program.initial_state()
    lines = []
    families: dict = {}
    targets = value_facts(program, profile).targets
    splits = action_splits(program, profile)
    for step in plan:
        action = program.action(step.action)
        b = _canonical(program, action, step.as_dict(), families)
        lines.extend(_unlinks(program, names, targets, action, b, state))
        args = lays[action.name].values(program, structure, b, state, names)
        aname = names.action(action.name, variant_of(program, action, b, state))
        sp = splits.get(aname)
        if sp is None:
            lines.append(f"({aname}{''.join(' ' + a for a in args)})")
        else:  # (split.py: the two stages, each with its parameters)
            value = dict(zip(sp.params, args))
            lines.append(f"({aname}{''.join(' ' + value[v] for v in sp.first)})")
            lines.append(f"({sp.finish}{''.join(' ' + value[v] for v in sp.second)})")
        state = apply_effects(program, action, b, state)
    lines.extend(_goal_steps(program, names, state, profile))
    return "\n".join(lines) + ("\n" if lines else "")


def _unlinks(program: Program, names: Names, targets, action, binding: dict, state: tuple) -> list[str]:
    """The `abpl_unlink_P x v` steps a step needs first: one per object it writes of a
    consumed-targets class (analysis/consumed_targets.py) that points at something."""
    out = []
    for e in action.post:
        for ct in targets:
            if e.target.prop != ct.prop:
                continue
            x = eval_obj(program, e.target.obj, binding)
            if x not in ct.objects:
                continue
            old = state[program.var_of(x, ct.prop)]
            if old is not None:
                out.append(f"({unlink_name(names.pred(ct.prop, False))} {names.obj(x)} {names.obj(old)})")
    return out


def _goal_steps(program: Program, names: Names, state: tuple, profile: str) -> list[str]:
    from ...planner.bind import Binder, StateView
    from ...planner.ground import compile_action

    structure = Structure.of(program)
    binder = Binder(program, structure)
    out = []
    for g in program.goals:
        ground = ground_goal(program, names, g, profile, Statics(), structure)
        if ground is not None:
            for aname, bb, idx, _ in ground[1]:
                args = Layout(tuple(bb.vars), idx).values(program, structure, {}, state, names)
                out.append(f"({aname}{''.join(' ' + a for a in args)})")
            continue
        variants = build_variants(program, names, g, profile, Statics())
        lay = variants[0][2]
        if not lay.header and len(variants) == 1:  # stated in the problem's goal
            continue
        ca = compile_action(program, g)
        b = next(binder.bindings(ca.cs, StateView(program, state)), None)
        if b is None:
            continue
        binding = _canonical(program, g, dict(zip(ca.cs.roots, b)))
        args = lay.values(program, structure, binding, state, names)
        out.append(f"({reach_name(g, variant_of(program, g, binding, state))}{''.join(' ' + a for a in args)})")
    return out


def _partial(program: Program, structure: Structure, lay: Layout, words: list[str], names: Names,
             lineno: int) -> dict[Root, int]:
    partial: dict[Root, int] = {}
    for v in lay.vars:
        if v.kind == "const" and v.root is not None:
            partial[v.root] = v.parent
    for i, arg in zip(lay.header, words):
        v = lay.vars[i]
        if v.kind not in ("root", "subroot"):
            continue
        oid = names.by_name.get(arg)
        if oid is None:
            raise PlanFileError(f"line {lineno}: unknown object `{arg}`")
        if v.kind == "subroot":
            slot = structure.slot[oid]
            if slot is None or slot[1] != v.member or slot[2]:
                raise PlanFileError(f"line {lineno}: `{arg}` is not the `{v.member}` of an object")
            oid = slot[0]
        partial[v.root] = oid
    return partial


def read_pddl_plan(program: Program, text: str, profile: str = "adl") -> tuple[PlanStep, ...]:
    """Map a PDDL plan (FD / pyperplan / VAL format; `;` comments) back to ABPL steps.

    The plan is read in either profile's layout (the one whose parameter count fits,
    `profile`'s first), and the roots it leaves out are completed in the state reached."""
    from ...planner.bind import Binder, Query, StateView
    from ...planner.ground import compile_action

    names = Names(program)
    structure = Structure.of(program)
    binder = Binder(program, structure)
    other = "strips" if profile == "adl" else "adl"
    lays, other_lays = layouts(program, profile), layouts(program, other)
    state = program.initial_state()
    steps = []
    compiled: dict = {}  # action name -> compiled schema, for completing bindings
    for lineno, raw, words in _joined(list(_lines(text)), action_splits(program, "adl")):
        if words[0].startswith(("reach_", "abpl_unlink_")) and words[0] not in names.action_by_name:
            continue  # (a goal marked reached; an unlink, which changes no ABPL state)
        aname = names.action_by_name.get(words[0])
        if aname is None:
            raise PlanFileError(f"line {lineno}: unknown action `{words[0]}`")
        lay = lays[aname]
        if len(words) - 1 != len(lay.header):
            lay = other_lays[aname]
            if len(words) - 1 != len(lay.header):
                counts = sorted({len(lays[aname].header), len(lay.header)})
                raise PlanFileError(f"line {lineno}: `{words[0]}` takes {' or '.join(map(str, counts))} arguments "
                                    f"({profile} or {other} profile), found {len(words) - 1}")
        for arg in words[1:]:
            if arg not in names.by_name and arg != "abpl_none":
                raise PlanFileError(f"line {lineno}: unknown object `{arg}`")
        partial = _partial(program, structure, lay, words[1:], names, lineno)
        action = program.action(aname)
        roots = action.roots()
        if set(partial) != set(roots):
            if aname not in compiled:
                compiled[aname] = compile_action(program, action)
            ca = compiled[aname]
            found = next(binder.bindings(ca.cs, StateView(program, state), Query.extending(partial)), None)
            if found is None:
                raise PlanFileError(f"line {lineno}: `{raw.strip()}` does not apply in the state the plan reaches "
                                    f"(no binding of `{aname}` with these arguments satisfies its preconditions)")
            partial = dict(zip(ca.cs.roots, found))
        step = PlanStep(aname, tuple((r, partial[r]) for r in roots))
        steps.append(step)
        state = apply_effects(program, action, partial, state)
    return tuple(steps)


def _lines(text: str):
    """(line number, text, lower-case words) of each step of a plan file."""
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"(?:\d+(?:\.\d+)?\s*:\s*)?\(\s*([^()]*?)\s*\)(?:\s*\[[^\]]*\])?", line)
        if not m:
            raise PlanFileError(f"line {lineno}: expected `(action arg …)`, found `{raw.strip()}`")
        words = m.group(1).lower().split()
        if not words:
            raise PlanFileError(f"line {lineno}: empty step")
        yield lineno, raw, words


def _joined(lines, splits: dict):
    """The steps with each split action's two stages (split.py) joined into one step whose
    arguments are in the unsplit action's order; the lock-free steps a planner put between
    the two stages come first (they commute with stage 1: the same states after the pair).
    A stage without its partner, or a step between the stages that must wait for the lock,
    is an error. A plan with no second stage is not a split plan (a strips plan, or one that
    never takes a split action): its steps are as they are."""
    finish = {s.finish: s for s in splits.values()}
    if not any(words[0] in finish for _, _, words in lines):
        yield from lines
        return
    pending = None  # (line number, text, split, stage-1 words)
    between: list = []  # the lock-free steps after a stage 1
    for lineno, raw, words in lines:
        if pending is not None:
            plineno, praw, sp, first = pending
            if words[0] != sp.finish:
                if words[0] not in sp.between:
                    raise PlanFileError(f"line {plineno}: `{praw.strip()}` is the first stage of `{sp.name}`; "
                                        f"the next step must be `{sp.finish}`, found `{raw.strip()}` (line {lineno})")
                between.append((lineno, raw, words))
                continue
            if len(first) != len(sp.first) or len(words) - 1 != len(sp.second):
                raise PlanFileError(f"line {lineno}: `{sp.name}` takes {len(sp.first)} arguments and "
                                    f"`{sp.finish}` {len(sp.second)} (lines {plineno} and {lineno})")
            value = dict(zip(sp.first, first))
            for v, a in zip(sp.second, words[1:]):
                if value.setdefault(v, a) != a:
                    raise PlanFileError(f"line {lineno}: `{sp.finish}` has {v[1:]} = {a}, its first stage "
                                        f"(line {plineno}) {value[v]}")
            yield from between
            pending, between = None, []
            yield plineno, praw, [sp.name] + [value[v] for v in sp.params]
        elif words[0] in splits:
            pending = (lineno, raw, splits[words[0]], words[1:])
        elif words[0] in finish:
            raise PlanFileError(f"line {lineno}: `{raw.strip()}` is the second stage of `{finish[words[0]].name}` "
                                f"without its first")
        else:
            yield lineno, raw, words
    if pending is not None:
        raise PlanFileError(f"line {pending[0]}: `{pending[1].strip()}` is the first stage of `{pending[2].name}`; "
                            f"the plan ends before `{pending[2].finish}`")


def equivalent_plans(program: Program, a, b) -> bool:
    """Whether two plans are the same steps up to the roots a step's effects do not depend on:
    the same actions, visiting the same states (a plan read back completes the roots its PDDL
    action leaves out, and may choose other objects for them than the plan written)."""
    if len(a) != len(b) or any(x.action != y.action for x, y in zip(a, b)):
        return False
    sa = sb = program.initial_state()
    for x, y in zip(a, b):
        action = program.action(x.action)
        sa, sb = apply_effects(program, action, x.as_dict(), sa), apply_effects(program, action, y.as_dict(), sb)
        if sa != sb:
            return False
    return True
