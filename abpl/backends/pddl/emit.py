"""The PDDL domain and problem of a program, built as data (syntax.py) and printed (printer.py).

Profiles:
- "adl": negative preconditions, equality, existential quantification (variables that no
  effect needs, roots included: they need no action parameter, and a plan read back
  completes them), derived predicates for independent existential components (`quantify`),
  conditional effects only for copied bools.
- "strips": what pyperplan accepts: typed STRIPS. Negation becomes a complement predicate
  `not_p`, inequality a static `ne` relation, equality a static `eq` relation.
Goals (both profiles): a goal with parameters whose binding is forced and exact
(analysis/goal_binding.py) is stated ground in `(:goal …)` (see `ground_goal`); any
other becomes an action `reach_GOAL` adding `(goal_GOAL)`, which keeps the goal free of
axioms, so optimal planners such as LM-cut accept it; `read_pddl_plan` drops these steps.
Output is deterministic: sorted declarations, objects in program order.
"""

from __future__ import annotations

from ...analysis.goal_binding import ground_binding
from ...analysis.structure import Structure
from ...ir.evaluate import eval_obj, eval_term
from ...ir.model import Action, Program
from .builder import (FALSE, SchemaBuilder, Statics, at_pred, by_pred, clean_pred, is_pred, last_pred, nth_pred, pointed_pred,
                      set_pred, unlink_name, value_facts)
from .facts import schema_facts
from .naming import (NONE, NONE_TYPE, Layout, Names, PddlUnsupported, alias_pairs, case_key, case_suffix, case_terms, sanitize,
                     variant_keys)
from .printer import print_domain, print_problem
from .split import Split, split_actions
from .syntax import (ActionDef, And, Atom, Derived, Domain, Exists, Not, Or, Predicate, Problem, TypedVar,
                     atoms, conj, constants, variables)

PROFILES = ("adl", "strips")
ACTING = Atom("abpl_acting")
TRUE = Atom("abpl_true")


def build_variants(program: Program, names: Names, schema, profile: str, statics: Statics, vf=None):
    """One builder per variant of an action (or of a goal's reach action): (case values,
    builder, layout) for every combination of the values of its case terms (`case_terms`,
    one variant without case terms). Every variant has the same layout."""
    terms = case_terms(schema)
    pairs = alias_pairs(program, schema)
    effs = getattr(schema, "post", ())
    facts = schema_facts(program, schema)
    out = []
    for values in variant_keys(program, schema):
        cases, same = values[:len(terms)], dict(zip(pairs, values[len(terms):]))
        b = SchemaBuilder(program, names, schema, profile, statics, cases=dict(zip(map(case_key, terms), cases)),
                          facts=facts, values=vf)
        for c in schema.pre:
            b.condition(c)
        dropped = {i for (i, _), s in same.items() if s}  # a later effect on the same object wins
        for k, e in enumerate(effs):
            n = len(b.eff)
            b.effect(e, schema)  # also when dropped: every variant has the same variables
            if k in dropped:
                del b.eff[n:]
        b.case_literals(terms)
        for (i, j), s in same.items():
            ia, ib = b.obj_index(effs[i].target.obj), b.obj_index(effs[j].target.obj)
            x, y = b.vars[ia].name, b.vars[ib].name
            b.pre.append(b.eq(x, y) if s else b.neq(x, y, b.vars[ia].type, b.vars[ib].type))
        out.append((values, b, _layout(b, profile == "adl" and isinstance(schema, Action))))
    return out


def _layout(b: SchemaBuilder, existential: bool) -> Layout:
    header = [i for i, v in enumerate(b.vars) if v.kind != "const"]
    if existential:
        keep = b.effect_vars()
        header = [i for i in header if i in keep]
    return Layout(tuple(b.vars), tuple(header))


def layouts(program: Program, profile: str) -> dict[str, Layout]:
    names, vf = Names(program), value_facts(program, profile)
    return {a.name: build_variants(program, names, a, profile, Statics(), vf)[0][2] for a in program.actions}


def variant_of(program: Program, schema, binding: dict, state: tuple) -> tuple[bool, ...]:
    """The case values of a schema's step in a state: which variant the step is."""
    effs = getattr(schema, "post", ())
    return tuple(bool(eval_term(program, t, binding, state)) for t in case_terms(schema)) + tuple(
        eval_obj(program, effs[i].target.obj, binding) == eval_obj(program, effs[j].target.obj, binding)
        for i, j in alias_pairs(program, schema))


def reach_name(goal, values: tuple = ()) -> str:
    """The PDDL action that marks a goal reached (a variant per case values, see case_terms)."""
    return f"reach_{sanitize(goal.name)}" + (f"_{case_suffix(values)}" if values else "")


def ground_goal(program: Program, names: Names, goal, profile: str, statics: Statics,
                structure: Structure | None = None, vf=None):
    """A goal whose binding is forced and exact (analysis/goal_binding.py), stated ground:
    (literals for the problem's goal, auxiliary actions), or None when it keeps `reach_GOAL`.

    The literals are the goal's preconditions with every root a constant. A condition
    that still needs a variable (the value read by a reference `!=` constant, or by a
    comparison of two properties) or that is not a literal (`or`) goes to a small action
    `reach_GOAL_i`, one per group of conditions sharing such variables, whose
    parameters are only those values: (name, builder, parameter indices, preconditions)."""
    binding = ground_binding(program, goal, structure)
    if binding is None or (profile == "strips" and case_terms(goal)):
        return None  # (strips: two bools compared need the reach action's variants, see case_terms)
    b = SchemaBuilder(program, names, goal, profile, statics, binding, values=vf)
    for c in goal.pre:
        b.condition(c)
    literals, rest = [], []
    for f in dict.fromkeys(b.pre):
        (rest if variables(f) or isinstance(f, (Or, And)) else literals).append(f)
    var_index = {v.name: i for i, v in enumerate(b.vars) if v.kind in ("val", "writer")}
    parent: dict = {}  # union-find over conditions and the variables they mention

    def find(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x
    for k, f in enumerate(rest):
        for v in variables(f):
            parent[find(v)] = find(("pre", k))
    groups: dict = {}
    for k, f in enumerate(rest):
        groups.setdefault(find(("pre", k)), []).append(f)
    aux = []
    for i, pre in enumerate(groups.values()):
        idx = tuple(sorted({var_index[v] for f in pre for v in variables(f)}))
        aux.append((f"reach_{sanitize(goal.name)}_{i}", b, idx, pre))
    return literals, aux


def quantify(pre: And, hidden: tuple[TypedVar, ...], params: tuple[TypedVar, ...], action: str, derive: bool,
             taken: set[str]) -> tuple:
    """An action's precondition with its existential variables `hidden` quantified: (formula,
    derived predicates).

    The conjuncts fall into components, two conjuncts being connected when they share a
    hidden variable; components share none, so `exists H. (c1 and c2 and ...)` is `(exists
    H1. c1) and (exists H2. c2) and ...` (miniscoping, an exact rewriting). Fast Downward's
    translator turns the existential variables of a precondition into parameters of the
    action, so with several components it grounds the product of their bindings (Lack's
    flip: one leg hole per table hole, (4k)^4 per table). With `derive` (the adl profile)
    and more than one component, each component becomes a derived predicate over the
    action parameters it mentions (`:derived`, ground per component: a sum, not a
    product); otherwise the one `exists` is kept."""
    names = {v.name for v in hidden}
    parent: dict = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x
    for f in pre.items:
        hv = [v for v in variables(f) if v in names]
        for v in hv[1:]:
            parent[find(v)] = find(hv[0])
    comps: dict = {}
    top = []
    for f in pre.items:
        hv = [v for v in variables(f) if v in names]
        if hv:
            comps.setdefault(find(hv[0]), []).append(f)
        else:
            top.append(f)
    mentioned = {v for f in pre.items for v in variables(f)}
    functional = [k for k, fs in comps.items() if _functional(fs, names)]
    if len(comps) - len(functional) < 2:  # one binding per component but one: no product to avoid
        derive = False
    if not derive or len(comps) < 2 or not names <= mentioned:
        # (a variable in no conjunct still needs its `exists`: it is false over an empty type)
        return Exists(hidden, pre), ()
    ptype = {v.name: v.type for v in params}
    parts = []
    for i, fs in enumerate(comps.values()):
        free = [v for v in variables(conj(fs)) if v not in names]
        bound = tuple(v for v in hidden if v.name in set(variables(conj(fs))))
        name = f"abpl_{action}_part{i}"
        while name in taken:
            name += "_"
        taken.add(name)
        pred = Predicate(name, tuple(TypedVar(v, ptype[v]) for v in free))
        parts.append(Derived(pred, Exists(bound, conj(fs))))
        top.append(Atom(name, tuple(free)))
    return conj(top), tuple(parts)


def _functional(fs, hidden: set[str]) -> bool:
    """Whether a component's hidden variables each have one binding given the others: the member
    of a fixed position `(nth_GROUP_K owner ?m)` of an owner that is not hidden (a static
    relation, one member per owner)."""
    bound = {f.args[1] for f in fs if isinstance(f, Atom) and f.pred.startswith("nth_") and len(f.args) == 2
             and f.args[1] in hidden and f.args[0] not in hidden}
    return {v for f in fs for v in variables(f) if v in hidden} <= bound


def _typed(vars_, idx) -> tuple[TypedVar, ...]:
    return tuple(TypedVar(vars_[i].name, vars_[i].type) for i in idx)


def emit_model(program: Program, profile: str = "adl", name: str | None = None,
               split: bool = True) -> tuple[Domain, Problem]:
    """The PDDL domain and problem of a program as data (raises PddlUnsupported if the profile cannot
    express it); `split=False`: no action split into stages (split.py), as the analyses build them."""
    domain, problem, _ = emit_split_model(program, profile, name, split)
    return domain, problem


def action_splits(program: Program, profile: str) -> dict[str, Split]:
    """The actions split into two stages (split.py) in the profile's PDDL, by stage-1 name."""
    if profile != "adl":
        return {}
    try:
        return {s.name: s for s in emit_split_model(program, profile)[2]}
    except PddlUnsupported:
        return {}


def emit_split_model(program: Program, profile: str = "adl", name: str | None = None,
                     split: bool = True) -> tuple[Domain, Problem, tuple[Split, ...]]:
    """`emit_model`, and the actions split into two stages (adl only, split.py)."""
    if profile not in PROFILES:
        raise ValueError(f"unknown PDDL profile {profile!r} (expected one of {', '.join(PROFILES)})")
    names = Names(program)
    strips = profile == "strips"
    domain_name = sanitize(name or (program.files[0].rsplit("/", 1)[-1].rsplit(".", 1)[0] if program.files else "abpl"))
    statics = Statics()
    used_consts: set[int] = set()
    goal_parts: list = []
    reach: list = []  # (goal predicate, action name, parameters, precondition)
    structure = Structure.of(program)
    vf = value_facts(program, profile)
    for g in program.goals:
        ground = ground_goal(program, names, g, profile, statics, structure, vf)
        if ground is not None:
            literals, aux = ground
            goal_parts.extend(literals)
            for aname, b, idx, pre in aux:
                pred = Atom(f"goal_{aname[len('reach_'):]}")
                used = {t for f in pre for t in constants(f)}
                used_consts |= {o for o in b.constants if names.obj(o) in used}
                reach.append((pred, aname, _typed(b.vars, idx), conj(pre)))
                goal_parts.append(pred)
            continue
        variants = build_variants(program, names, g, profile, statics, vf)
        _, b, lay = variants[0]
        if not lay.header and len(variants) == 1 and b.feasible:  # ground already: stated in the goal
            used_consts |= b.constants
            goal_parts.extend(b.pre)  # (flat: Fast Downward compiles a nested `(and)` into an axiom)
            continue
        pred = Atom(f"goal_{sanitize(g.name)}")
        for values, b, lay in variants:
            if b.feasible:
                used_consts |= b.constants
                reach.append((pred, reach_name(g, values), _typed(b.vars, lay.header), conj(b.pre)))
        goal_parts.append(pred)
    # Reach actions end the plan: once one has run, no action may change the state, so a
    # goal reached earlier and undone later never counts (the `abpl_acting` phase).
    phase = bool(reach)
    actions, derived = [], []
    steps: set[str] = set()  # the PDDL actions of ABPL actions (split.py may split them)
    taken = {p for p, _ in names.predicates()}
    for a in program.actions:
        for values, b, lay in build_variants(program, names, a, profile, statics, vf):
            if not b.feasible:
                continue
            used_consts |= b.constants
            hidden = [i for i, v in enumerate(b.vars) if v.kind != "const" and i not in lay.header]
            aname = names.action(a.name, values)
            params = _typed(b.vars, lay.header)
            pre = conj(([ACTING] if phase else []) + b.pre)
            if hidden:
                pre, parts = quantify(pre, _typed(b.vars, hidden), params, aname, profile == "adl", taken)
                derived.extend(parts)
            actions.append(ActionDef(aname, params, pre, conj(b.eff)))
            steps.add(aname)
    for pred, aname, params, pre in reach:
        actions.append(ActionDef(aname, params, pre, conj([pred, Not(ACTING)])))
    unlinks = [_unlink(program, names, pred, ct, phase) for pred, ct in sorted(statics.consumed.items())]
    if unlinks:  # every ABPL step (and reach step) costs 1, an unlink 0: plan costs are ABPL lengths
        actions = [ActionDef(a.name, a.params, a.pre, a.eff, 1) for a in actions] + unlinks
    for pred in sorted(statics.value_is):  # x.P = v for a property written once per holder
        w = TypedVar("?w", SchemaBuilder.writer_type(names, statics.versioned[pred]))
        body = And((Atom(by_pred(pred), ("?o", "?w", "?v")), Atom(last_pred(pred), ("?o", "?w"))))
        derived.append(Derived(Predicate(is_pred(pred), (TypedVar("?o", "object"), TypedVar("?v", "object"))),
                               Exists((w,), body)))
    if not goal_parts:  # a goal that always holds: Fast Downward compiles `(and)` into an axiom
        goal_parts.append(TRUE)
    goal = conj(goal_parts)
    domain = Domain(domain_name, _types(program, names), _constants(program, names, used_consts),
                    _predicates(program, names, statics, actions, goal, phase, strips) + tuple(d.pred for d in derived),
                    tuple(actions), tuple(derived))
    objects = tuple(TypedVar(names.obj(o.id), names.type(o.type)) for o in program.objects
                    if o.id not in used_consts and (o.id != 0 or o.properties))
    init = _init(program, names, statics, strips, phase, goal, vf.none_only)
    if not strips:
        domain, init = _without_unread_tree(program, domain, init, goal)
    problem = Problem(f"{domain_name}-problem", domain_name, objects, init, goal, bool(unlinks))
    if strips or not split:
        return domain, problem, ()
    return split_actions(domain, problem, frozenset(steps))


def _without_unread_tree(program: Program, domain: Domain, init: tuple[Atom, ...],
                         goal) -> tuple[Domain, tuple[Atom, ...]]:
    """adl: the object tree's static relations (`sub_M`, `grp_M`, `top_M`) that no action,
    derived predicate or goal reads, left out of the domain and the initial state (a
    relation nothing reads changes no plan; Lack's `top_leg`, `top_robot`, `sub_arm`)."""
    tree = set()
    for t in program.types:
        for m in t.subobjects:
            tree.add(("sub_" if m.size is None else "grp_") + sanitize(m.name))
    tree |= {f"top_{sanitize(m.name)}" for m in program.objects[0].members if m.is_group}
    read = {a.pred for act in domain.actions for f in (act.pre, act.eff) for a in atoms(f)}
    read |= {a.pred for d in domain.derived for a in atoms(d.body)} | {a.pred for a in atoms(goal)}
    unread = tree - read
    if not unread:
        return domain, init
    preds = tuple(p for p in domain.predicates if p.name not in unread)
    return (Domain(domain.name, domain.types, domain.constants, preds, domain.actions, domain.derived),
            tuple(a for a in init if a.pred not in unread))


def _unlink(program: Program, names: Names, pred: str, ct, phase: bool) -> ActionDef:
    """`abpl_unlink_P x v` (cost 0, analysis/consumed_targets.py): x forgets that it points at v,
    which is no longer pointed at (no other object of the class points at it), so that x can
    be written again without naming its old value."""
    x, v = "?x", "?v"
    pre = [Atom(at_pred(pred), (x, v))]  # (only writes of P on the class add `at`: no class test needed)
    xtype = names.type(program.objects[min(ct.objects)].type) if len(
        {program.objects[o].type for o in ct.objects}) == 1 else "object"
    eff = [Not(Atom(at_pred(pred), (x, v))), Atom(clean_pred(pred), (x,))]
    if ct.exists_reads:  # (true whenever `at x v` is: required, so that the delete is unconditional)
        pre.append(Atom(pointed_pred(pred), (v,)))
        eff.append(Not(Atom(pointed_pred(pred), (v,))))
    return ActionDef(unlink_name(pred), (TypedVar(x, xtype), TypedVar(v, "object")),
                     conj(([ACTING] if phase else []) + pre), conj(eff), 0)


def emit_pddl(program: Program, profile: str = "adl", name: str | None = None) -> tuple[str, str]:
    """The PDDL domain and problem texts of a program (raises PddlUnsupported if the profile cannot express it)."""
    domain, problem = emit_model(program, profile, name)
    return print_domain(domain, problem), print_problem(problem)


def _types(program: Program, names: Names) -> tuple[tuple[str, str], ...]:
    out = []
    for t in program.types:
        if t.name == "Object" or t.name.startswith("<"):
            continue
        out.append((names.type(t.name), names.type(t.base) if t.base else "object"))
    out.append((NONE_TYPE, "object"))
    return tuple(dict.fromkeys(x for x in out if x[0] != "object"))


def _constants(program: Program, names: Names, used: set[int]) -> tuple[TypedVar, ...]:
    return (TypedVar(NONE, NONE_TYPE),) + tuple(TypedVar(names.obj(o), names.type(program.objects[o].type))
                                                for o in sorted(used))


def _pred(name: str, *params: str) -> Predicate:
    return Predicate(name, tuple(TypedVar(p, "object") for p in params))


def _predicates(program: Program, names: Names, statics: Statics, actions, goal, phase: bool,
                strips: bool) -> tuple[Predicate, ...]:
    preds: dict[str, Predicate] = {}

    def add(p: Predicate) -> None:
        preds.setdefault(p.name, p)
    for pred, is_bool in names.predicates():
        if is_bool:
            add(_pred(pred, "?o"))
            if strips:
                add(_pred(f"not_{pred}", "?o"))
        else:
            add(_pred(pred, "?o", "?v"))
    for t in program.types:  # every declared member, also of types without objects
        if t.name == program.objects[0].type:
            continue
        for m in t.subobjects:
            if m.size is None:
                add(_pred(f"sub_{sanitize(m.name)}", "?p", "?c"))
            else:
                add(_pred(f"grp_{sanitize(m.name)}", "?p", "?m"))
    for m in program.objects[0].members:
        if m.is_group:
            add(_pred(f"top_{sanitize(m.name)}", "?m"))
    for group, k in statics.nth:
        add(_pred(nth_pred(group, k), "?p", "?m"))
    for pred in statics.subof:
        add(_pred(pred, "?c"))
    for pred, ct in sorted(statics.consumed.items()):
        add(_pred(clean_pred(pred), "?o"))
        add(_pred(at_pred(pred), "?o", "?v"))
        add(_pred(set_pred(pred), "?o"))
        if ct.exists_reads:
            add(_pred(pointed_pred(pred), "?v"))
    for pred in sorted(statics.versioned):
        add(_pred(by_pred(pred), "?o", "?w", "?v"))
        add(_pred(last_pred(pred), "?o", "?w"))
    if statics.ne_types:
        add(_pred("ne", "?a", "?b"))
    if statics.eq:
        add(_pred("eq", "?a", "?b"))
    used = {a for act in actions for f in (act.pre, act.eff) for a in atoms(f)} | set(atoms(goal))
    for a in used:  # the goal_ markers and the phase and truth constants, where used
        if a.pred.startswith("goal_") or a.pred in ("abpl_false", "abpl_true", "abpl_acting"):
            add(Predicate(a.pred, ()))
    return tuple(preds.values())


def _init(program: Program, names: Names, statics: Statics, strips: bool, phase: bool, goal,
          none_only: dict) -> tuple[Atom, ...]:
    init: list[Atom] = []
    consumed = {ct.prop: ct.objects for ct in statics.consumed.values()}
    for o in program.objects:
        for m in o.members:
            if o.id == 0:
                if m.is_group:
                    init.extend(Atom(f"top_{sanitize(m.name)}", (names.obj(c),)) for c in m.objects)
                continue
            pred = ("grp_" if m.is_group else "sub_") + sanitize(m.name)
            init.extend(Atom(pred, (names.obj(o.id), names.obj(c))) for c in m.objects)
    for group, k in sorted(statics.nth):
        for o in program.objects[1:]:
            m = o.member(group)
            if m is not None and m.is_group and k < len(m.objects):
                init.append(Atom(nth_pred(group, k), (names.obj(o.id), names.obj(m.objects[k]))))
    for pred, (member, type_name) in sorted(statics.subof.items()):
        for oid in program.objects_of_type(type_name):
            sub = program.objects[oid].member(member)
            if sub is not None and not sub.is_group:
                init.append(Atom(pred, (names.obj(sub.objects[0]),)))
    for v in program.variables:
        if v.type.is_bool:
            pred = names.pred(v.prop, True)
            if v.initial:
                init.append(Atom(pred, (names.obj(v.object),)))
            elif strips:
                init.append(Atom(f"not_{pred}", (names.obj(v.object),)))
        elif v.object in consumed.get(v.prop, ()):  # None (analysis): `(not (abpl_P_set x))`
            continue
        elif v.initial is None or v.object not in none_only.get(v.prop, ()):  # (a flag: None or not)
            init.append(Atom(names.pred(v.prop, False), (names.obj(v.object), names.obj(v.initial))))
    for pred, ct in sorted(statics.consumed.items()):  # every object of the class starts at None
        init.extend(Atom(clean_pred(pred), (names.obj(x),)) for x in sorted(ct.objects))
    for pred, hw in sorted(statics.versioned.items()):  # every writer's record of every object: empty
        writers = [names.obj(w) for w in sorted(hw.holders)] + ([NONE] if hw.first_writes else [])
        init.extend(Atom(by_pred(pred), (names.obj(x), w, NONE)) for x in sorted(hw.objects) for w in writers)
    if statics.ne_types:
        init.extend(_ne_facts(program, names, statics.ne_types))
    if phase:
        init.append(ACTING)
    if TRUE in atoms(goal):
        init.append(TRUE)
    if statics.eq:
        init.extend(Atom("eq", (names.obj(o.id), names.obj(o.id))) for o in program.objects[1:])
    return tuple(init)


def _ne_facts(program: Program, names: Names, ne_types: set) -> list[Atom]:
    def members(t: str) -> list:
        if t == "object":
            return [None] + [o.id for o in program.objects[1:]]
        return [o.id for o in program.objects[1:] if names.type(o.type) == t or
                any(names.type(a) == t for a in program.type(o.type).ancestors)]
    pairs = set()
    for ta, tb in sorted(ne_types):
        for a in members(ta):
            for b in members(tb):
                if a != b:
                    pairs.add((names.obj(a), names.obj(b)))
    return [Atom("ne", p) for p in sorted(pairs)]


__all__ = ["PROFILES", "FALSE", "action_splits", "emit_model", "emit_split_model", "emit_pddl", "build_variants", "ground_goal", "layouts", "reach_name",
           "variant_of"]
