"""PDDL backend: `emit_pddl(program, profile)` → (domain, problem); plans in and out.

Profiles:
- "adl": negative preconditions, equality, existential quantification (goals
  auxiliary variables that only preconditions read, which
  then need no action parameter), conditional effects only for copied bools.
- "strips": what pyperplan accepts: typed STRIPS. Negation becomes a
  complement predicate `not_p`, inequality a static `ne` relation.
Goals (both profiles): a goal with parameters whose binding is forced and exact
(analysis/goal_binding.py) is stated ground in `(:goal …)` (see `ground_goal`); any
other becomes an action `reach_GOAL` adding `(goal_GOAL)`, which keeps the goal free of
axioms, so optimal planners such as LM-cut accept it; `read_pddl_plan` drops these steps.
Output is deterministic: sorted declarations, objects in program order.
See pddl_model.py for the naming and the parameter layout of actions.
"""

from __future__ import annotations

import re

from ..analysis.goal_binding import ground_binding
from ..analysis.structure import Structure
from ..ir.evaluate import apply_effects, eval_obj, eval_term
from ..ir.model import Action, Const, ObjTerm, Program, PropTerm, Root, Schema
from ..planner.task import PlanStep
from .pddl_model import (NONE, NONE_TYPE, AuxVar, Layout, Names, PddlUnsupported, alias_pairs, case_key, case_suffix,
                         case_terms, root_var_name, sanitize, variant_keys)

PROFILES = ("adl", "strips")


class _Builder:
    """Builds the variables, preconditions and effects of one schema."""

    def __init__(self, program: Program, names: Names, schema: Schema, profile: str, ne_types: set,
                 binding: dict | None = None, cases: dict | None = None):
        self.p, self.n, self.schema, self.profile = program, names, schema, profile
        self.cases = cases  # case_key -> bool: the values of the case terms in this variant
        self.feasible = True  # False: the case values contradict a condition (no such action)
        self.ground = binding is not None  # roots fixed to objects: every object term is a constant
        self.strips = profile == "strips"
        self.ne_types = ne_types
        self.vars: list[AuxVar] = []
        self.memo: dict = {}
        self.pre: list[str] = []
        self.eff: list[str] = []
        self.eff_vars: set[int] = set()
        self.constants: set[int] = set()
        self.abpl_type: dict[int, str] = {}
        if binding is not None:
            for r in schema.roots():
                self.memo[(r, ())] = self._const(binding[r])
            self.n_roots = 0
            return  # symbol membership and distinctness hold by construction
        for r in schema.roots():
            if r.kind == "symbol":
                s = schema.symbols[r.index]
                t = s.type
            else:
                t = schema.params[r.index].type
            self.memo[(r, ())] = len(self.vars)
            self.abpl_type[len(self.vars)] = t
            self.vars.append(AuxVar(root_var_name(schema, r), "root", root=r, type=names.type(t)))
        self.n_roots = len(self.vars)
        for r in schema.roots():  # symbols: membership in their owner's group
            if r.kind == "symbol":
                s = schema.symbols[r.index]
                var = self.vars[self.memo[(r, ())]].name
                if s.owner.root.kind == "world" and not s.owner.path:
                    self.pre.append(f"(top_{sanitize(s.group)} {var})")
                else:
                    self.pre.append(f"(grp_{sanitize(s.group)} {self.obj(s.owner)} {var})")
        for a, b in schema.distinct:
            self.pre.append(self.neq(self.vars[self.memo[(a, ())]].name, self.vars[self.memo[(b, ())]].name,
                                     self._root_type(a), self._root_type(b)))

    def _const(self, oid: int) -> int:
        key = ("const", oid)
        if key not in self.memo:
            self.memo[key] = len(self.vars)
            self.abpl_type[len(self.vars)] = self.p.objects[oid].type
            self.vars.append(AuxVar(self.n.obj(oid), "const", parent=oid))
            self.constants.add(oid)
        return self.memo[key]

    def _root_type(self, r: Root) -> str:
        return self.vars[self.memo[(r, ())]].type

    def neq(self, a: str, b: str, ta: str = "object", tb: str = "object") -> str:
        if self.strips:
            self.ne_types.add((ta, tb))
            return f"(ne {a} {b})"
        return f"(not (= {a} {b}))"

    # -- object terms
    def obj_index(self, term: ObjTerm) -> int:
        if term.root.kind == "world":
            return self._const(eval_obj(self.p, term, {}))
        key = (term.root, term.path)
        if key in self.memo:
            return self.memo[key]
        parent = self.obj_index(ObjTerm(term.root, term.path[:-1], "", ""))
        if self.vars[parent].kind == "const":  # a fixed sub-object of a known object
            idx = self._const(self.p.objects[self.vars[parent].parent].member(term.path[-1]).objects[0])
            self.memo[key] = idx
            return idx
        name = f"{self.vars[parent].name}_{sanitize(term.path[-1])}"
        ptype = self.abpl_type.get(parent)
        sub = self.p.type(ptype).subobject(term.path[-1]) if ptype and self.p.has_type(ptype) else None
        if sub is not None:
            self.abpl_type[len(self.vars)] = sub.type
        self.vars.append(AuxVar(name, "sub", parent=parent, member=term.path[-1],
                                type=self.n.type(sub.type) if sub is not None else "object"))
        idx = len(self.vars) - 1
        self.memo[key] = idx
        self.pre.append(f"(sub_{sanitize(term.path[-1])} {self.vars[parent].name} {name})")
        return idx

    def obj(self, term: ObjTerm) -> str:
        return self.vars[self.obj_index(term)].name

    def value_var(self, prop: PropTerm) -> str:
        """A variable standing for the current value of a reference property."""
        key = ("val", prop.obj.root, prop.obj.path, prop.prop)
        if key not in self.memo:
            parent = self.obj_index(prop.obj)
            name = f"?{self.vars[parent].name.lstrip('?')}_{sanitize(prop.prop)}"  # a constant's name has no `?`
            self.vars.append(AuxVar(name, "val", parent=parent, prop=prop.prop))
            self.memo[key] = len(self.vars) - 1
            self.pre.append(f"({self.n.pred(prop.prop, False)} {self.vars[parent].name} {name})")
        return self.vars[self.memo[key]].name

    def value_index(self, prop: PropTerm) -> int:
        self.value_var(prop)
        return self.memo[("val", prop.obj.root, prop.obj.path, prop.prop)]

    # -- conditions
    def bool_lit(self, prop: PropTerm, positive: bool) -> str:
        pred = self.n.pred(prop.prop, True)
        o = self.obj(prop.obj)
        if positive:
            return f"({pred} {o})"
        return f"(not_{pred} {o})" if self.strips else f"(not ({pred} {o}))"

    def value_text(self, term) -> str:
        if isinstance(term, Const):
            return NONE
        return self.obj(term)

    def condition(self, cond) -> None:
        left, right, eq = cond.left, cond.right, cond.op == "=="
        if not isinstance(left, PropTerm) and isinstance(right, PropTerm):
            left, right = right, left
        if isinstance(left, PropTerm) and isinstance(right, PropTerm):
            if left.type.is_bool and self.cases is not None:  # decided by the variant (case_terms)
                self.obj(left.obj), self.obj(right.obj)
                if (self.cases[case_key(left)] == self.cases[case_key(right)]) != eq:
                    self.feasible = False
                return
            if left.type.is_bool:
                if self.strips:
                    raise PddlUnsupported(f"comparing two bool properties (`{cond.left.text} {cond.op} "
                                          f"{cond.right.text}`) needs the adl profile")
                a, b = self.bool_lit(left, True), self.bool_lit(right, True)
                na, nb = f"(not {a})", f"(not {b})"
                self.pre.append(f"(or (and {a} {b}) (and {na} {nb}))" if eq else f"(or (and {a} {nb}) (and {na} {b}))")
                return
            va = self.value_var(left)
            if eq:
                self.pre.append(f"({self.n.pred(right.prop, False)} {self.obj(right.obj)} {va})")
            else:
                self.pre.append(self.neq(va, self.value_var(right)))
            return
        if isinstance(left, PropTerm):
            if left.type.is_bool:
                self.pre.append(self.bool_lit(left, bool(right.value) == eq))
                return
            pred, o, v = self.n.pred(left.prop, False), self.obj(left.obj), self.value_text(right)
            if eq:
                self.pre.append(f"({pred} {o} {v})")
            elif self.strips or self.ground:
                # ground goals too: Fast Downward multiplies a negated multi-valued fact out
                # into the disjunction of its other values, one factor per goal condition
                self.pre.append(self.neq(self.value_var(left), v))
            else:
                self.pre.append(f"(not ({pred} {o} {v}))")
            return
        # static: objects and constants
        if isinstance(left, Const) or isinstance(right, Const):
            lv = left.value if isinstance(left, Const) else "obj"
            rv = right.value if isinstance(right, Const) else "obj"
            if (lv == rv) != eq:
                self.pre.append("(abpl_false)")
            return
        ia, ib = self.obj_index(left), self.obj_index(right)
        if self.vars[ia].kind == "const" and self.vars[ib].kind == "const":  # static: decided here
            if (ia == ib) != eq:
                self.pre.append("(abpl_false)")
            return
        a, b = self.vars[ia].name, self.vars[ib].name
        if eq:
            self.pre.append(f"(eq {a} {b})" if self.strips else f"(= {a} {b})")  # strips: a static relation
        else:
            self.pre.append(self.neq(a, b))

    # -- effects
    def effect(self, eff, schema: Schema) -> None:
        target, value = eff.target, eff.value
        o = self.obj(target.obj)
        self.eff_vars.add(self.obj_index(target.obj))
        if isinstance(value, PropTerm):
            self.eff_vars.add(self.obj_index(value.obj))
        if target.type.is_bool:
            pred = self.n.pred(target.prop, True)
            if isinstance(value, PropTerm) and self.cases is not None:  # the variant fixes the copied value
                value = Const(self.cases[case_key(value)])
            if isinstance(value, Const) and self._fixed_bool(target, schema) == value.value:
                return  # a no-op: Fast Downward takes deleting an atom whose complement is required
                # for a conditional effect, which LM-cut rejects (strips, `x.b = False` with `not_b x`)
            if isinstance(value, Const):
                if value.value:
                    self.eff.append(f"({pred} {o})")
                    if self.strips:
                        self.eff.append(f"(not (not_{pred} {o}))")
                else:
                    self.eff.append(f"(not ({pred} {o}))")
                    if self.strips:
                        self.eff.append(f"(not_{pred} {o})")
                return
            if self.strips:
                raise PddlUnsupported(f"copying a bool (`{target.text} = {value.text}`) needs the adl profile")
            src = self.bool_lit(value, True)
            self.eff.append(f"(when {src} ({pred} {o}))")
            self.eff.append(f"(when (not {src}) (not ({pred} {o})))")
            return
        pred = self.n.pred(target.prop, False)
        if isinstance(value, PropTerm):
            new = self.value_var(value)
            self.eff_vars.add(self.value_index(value))
        else:
            new = self.value_text(value)
            if isinstance(value, ObjTerm):
                self.eff_vars.add(self.obj_index(value))
        old = self._fixed_old(target, schema)
        if old is None:
            old = self.value_var(target)
            self.eff_vars.add(self.value_index(target))
        if old == new:
            return
        self.eff.append(f"(not ({pred} {o} {old}))")
        self.eff.append(f"({pred} {o} {new})")
        self.eff_vars.add(self.obj_index(target.obj))

    def case_literals(self, terms) -> None:
        """The variant's values of its case terms, as preconditions."""
        for t in terms:
            self.pre.append(self.bool_lit(t, self.cases[case_key(t)]))

    def _fixed_bool(self, target: PropTerm, schema: Schema) -> bool | None:
        """The value of a bool target that the preconditions (or the variant) fix, else None."""
        if self.cases is not None and case_key(target) in self.cases:
            return self.cases[case_key(target)]
        for c in schema.pre:
            for a, b in ((c.left, c.right), (c.right, c.left)):
                if a == target and isinstance(b, Const):
                    return bool(b.value) == (c.op == "==")
        return None

    def _fixed_old(self, target: PropTerm, schema: Schema) -> str | None:
        for c in schema.pre:
            if c.op != "==":
                continue
            for a, b in ((c.left, c.right), (c.right, c.left)):
                if a == target and not isinstance(b, PropTerm):
                    if isinstance(b, ObjTerm):  # the effect names it: a parameter, not existential
                        self.eff_vars.add(self.obj_index(b))
                    return self.value_text(b)
        return None

    def mark_effect_vars(self) -> set[int]:
        """Variables an effect mentions, and the ones they hang from."""
        out = set(range(self.n_roots))
        stack = list(self.eff_vars)
        while stack:
            i = stack.pop()
            if i in out:
                continue
            out.add(i)
            if self.vars[i].parent is not None and self.vars[i].kind in ("sub", "val"):
                stack.append(self.vars[i].parent)
        return out


def _layout(b: _Builder, existential: bool) -> Layout:
    header = [i for i, v in enumerate(b.vars) if v.kind != "const"]
    if existential:
        keep = b.mark_effect_vars()
        header = [i for i in header if i in keep]
    return Layout(b.vars, header)


def build_variants(program: Program, names: Names, schema, profile: str, ne_types: set):
    """One builder per variant of an action (or of a goal's reach action): (case values,
    builder, layout) for every combination of the values of its case terms (`case_terms`,
    one variant without case terms). Every variant has the same layout."""
    terms = case_terms(schema)
    pairs = alias_pairs(program, schema)
    effs = getattr(schema, "post", ())
    out = []
    for values in variant_keys(program, schema):
        cases, same = values[:len(terms)], dict(zip(pairs, values[len(terms):]))
        b = _Builder(program, names, schema, profile, ne_types, cases=dict(zip(map(case_key, terms), cases)))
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
            x, y = b.obj(effs[i].target.obj), b.obj(effs[j].target.obj)
            ta, tb = b.vars[b.obj_index(effs[i].target.obj)].type, b.vars[b.obj_index(effs[j].target.obj)].type
            if s:
                b.pre.append(f"(eq {x} {y})" if b.strips else f"(= {x} {y})")
            else:
                b.pre.append(b.neq(x, y, ta, tb))
        out.append((values, b, _layout(b, profile == "adl" and isinstance(schema, Action))))
    return out


def build_action(program: Program, names: Names, action, profile: str, ne_types: set):
    """The builder and layout of an action's first variant (the layout every variant shares)."""
    _, b, lay = build_variants(program, names, action, profile, ne_types)[0]
    return b, lay


def variant_of(program: Program, schema, binding: dict, state: tuple) -> tuple[bool, ...]:
    """The case values of a schema's step in a state: which variant the step is."""
    effs = getattr(schema, "post", ())
    return tuple(bool(eval_term(program, t, binding, state)) for t in case_terms(schema)) + tuple(
        eval_obj(program, effs[i].target.obj, binding) == eval_obj(program, effs[j].target.obj, binding)
        for i, j in alias_pairs(program, schema))


def ground_goal(program: Program, names: Names, goal, profile: str, ne_types: set,
                structure: Structure | None = None):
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
    b = _Builder(program, names, goal, profile, ne_types, binding)
    for c in goal.pre:
        b.condition(c)
    literals, rest = [], []
    for text in dict.fromkeys(b.pre):
        if "?" in text or text.startswith("(or ") or text.startswith("(and "):
            rest.append(text)
        else:
            literals.append(text)
    var_index = {v.name: i for i, v in enumerate(b.vars) if v.kind == "val"}
    parent: dict = {}  # union-find over conditions and the variables they mention

    def find(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x
    for k, text in enumerate(rest):
        for v in re.findall(r"\?[^\s()]+", text):
            parent[find(v)] = find(("pre", k))
    groups: dict = {}
    for k, text in enumerate(rest):
        groups.setdefault(find(("pre", k)), []).append(text)
    aux = []
    for i, pre in enumerate(groups.values()):
        idx = sorted({var_index[t] for text in pre for t in re.findall(r"\?[^\s()]+", text)})
        aux.append((f"reach_{sanitize(goal.name)}_{i}", b, idx, pre))
    return literals, aux


def layouts(program: Program, profile: str) -> dict[str, Layout]:
    names = Names(program)
    return {a.name: build_action(program, names, a, profile, set())[1] for a in program.actions}


def _action_text(name: str, params: str, pre: str, eff: str) -> str:
    return (f"  (:action {name}\n"
            f"    :parameters ({params})\n"
            f"    :precondition {pre}\n"
            f"    :effect {eff})")


def reach_name(goal, values: tuple = ()) -> str:
    """The PDDL action that marks a goal reached (a variant per case values, see case_terms)."""
    return f"reach_{sanitize(goal.name)}" + (f"_{case_suffix(values)}" if values else "")


def _typed(vars_: list[AuxVar], idx: list[int]) -> str:
    return " ".join(f"{vars_[i].name} - {vars_[i].type}" for i in idx)


def _conj(items: list[str]) -> str:
    items = list(dict.fromkeys(items))
    if not items:
        return "(and)"
    return "(and " + " ".join(items) + ")"


def emit_pddl(program: Program, profile: str = "adl", name: str | None = None) -> tuple[str, str]:
    """The PDDL domain and problem of a program (raises PddlUnsupported if the profile cannot express it)."""
    if profile not in PROFILES:
        raise ValueError(f"unknown PDDL profile {profile!r} (expected one of {', '.join(PROFILES)})")
    names = Names(program)
    strips = profile == "strips"
    domain_name = sanitize(name or (program.files[0].rsplit("/", 1)[-1].rsplit(".", 1)[0] if program.files else "abpl"))
    ne_types: set = set()
    constants: set[int] = set()
    goal_parts, reach_texts = [], []
    structure = Structure.of(program)
    for g in program.goals:
        ground = ground_goal(program, names, g, profile, ne_types, structure)
        if ground is not None:
            literals, aux = ground
            goal_parts.extend(literals)
            for aname, b, idx, pre in aux:
                pred = f"goal_{aname[len('reach_'):]}"
                used = {t for text in pre for t in re.findall(r"[^\s()]+", text)}
                constants |= {o for o in b.constants if names.obj(o) in used}
                reach_texts.append((pred, aname, _typed(b.vars, idx), _conj(pre)))
                goal_parts.append(f"({pred})")
            continue
        variants = build_variants(program, names, g, profile, ne_types)
        _, b, lay = variants[0]
        if not lay.header and len(variants) == 1:  # ground already: stated in the goal
            constants |= b.constants
            goal_parts.extend(b.pre)  # (flat: Fast Downward compiles a nested `(and)` into an axiom)
            continue
        pred = f"goal_{sanitize(g.name)}"
        for values, b, lay in variants:
            if b.feasible:
                constants |= b.constants
                reach_texts.append((pred, reach_name(g, values), _typed(b.vars, lay.header), _conj(b.pre)))
        goal_parts.append(f"({pred})")
    # Reach actions end the plan: once one has run, no action may change the state, so a
    # goal reached earlier and undone later never counts (the `abpl_acting` phase).
    phase = bool(reach_texts)
    action_texts = []
    for a in program.actions:
        for values, b, lay in build_variants(program, names, a, profile, ne_types):
            if not b.feasible:
                continue
            constants |= b.constants
            hidden = [i for i, v in enumerate(b.vars) if v.kind != "const" and i not in lay.header]
            pre = _conj((["(abpl_acting)"] if phase else []) + b.pre)
            if hidden:
                pre = f"(exists ({_typed(b.vars, hidden)}) {pre})"
            action_texts.append(_action_text(names.action(a.name, values), _typed(b.vars, lay.header), pre,
                                             _conj(b.eff)))
    goal_preds = sorted({f"({pred})" for pred, *_ in reach_texts})
    for pred, aname, params, pre in reach_texts:
        action_texts.append(_action_text(aname, params, pre, f"(and ({pred}) (not (abpl_acting)))"))
    # predicates
    preds = set()
    for pred, is_bool in names.predicates():
        if is_bool:
            preds.add(f"({pred} ?o - object)")
            if strips:
                preds.add(f"(not_{pred} ?o - object)")
        else:
            preds.add(f"({pred} ?o - object ?v - object)")
    subs, grps = set(), set()  # every declared member, also of types without objects
    for t in program.types:
        if t.name == program.objects[0].type:
            continue
        for m in t.subobjects:
            (grps if m.size is not None else subs).add(sanitize(m.name))
    preds |= {f"(sub_{s} ?p - object ?c - object)" for s in subs}
    preds |= {f"(top_{sanitize(m.name)} ?m - object)" for m in program.objects[0].members if m.is_group}
    preds |= {f"(grp_{s} ?p - object ?m - object)" for s in grps}
    if ne_types:
        preds.add("(ne ?a - object ?b - object)")
    preds |= {p[:-1].strip() + ")" for p in goal_preds}
    if not goal_parts:  # a goal that always holds: Fast Downward compiles `(and)` into an axiom
        goal_parts.append("(abpl_true)")
    if any("abpl_false" in t for t in action_texts + goal_parts):
        preds.add("(abpl_false)")
    if "(abpl_true)" in goal_parts:
        preds.add("(abpl_true)")
    if phase:
        preds.add("(abpl_acting)")
    equality = any("(eq " in t for t in action_texts)
    if equality:
        preds.add("(eq ?a - object ?b - object)")
    # types
    type_lines = []
    for t in program.types:
        if t.name == "Object" or t.name.startswith("<"):
            continue
        base = names.type(t.base) if t.base else "object"
        type_lines.append(f"{names.type(t.name)} - {base}")
    type_lines.append(f"{NONE_TYPE} - object")
    const_lines = [f"{NONE} - {NONE_TYPE}"] + [f"{names.obj(o)} - {names.type(program.objects[o].type)}"
                                               for o in sorted(constants)]
    reqs = "(:requirements :strips :typing)" if strips else \
        "(:requirements :strips :typing :negative-preconditions :equality :existential-preconditions" + \
        (" :conditional-effects" if any("(when " in t for t in action_texts) else "") + ")"
    domain = (
        f"(define (domain {domain_name})\n"
        f"  {reqs}\n"
        f"  (:types\n    " + "\n    ".join(sorted(type_lines)) + ")\n"
        f"  (:constants\n    " + "\n    ".join(const_lines) + ")\n"
        f"  (:predicates\n    " + "\n    ".join(sorted(preds)) + ")\n"
        + "\n".join(sorted(action_texts)) + "\n)\n")
    # problem
    objects = [f"{names.obj(o.id)} - {names.type(o.type)}" for o in program.objects
               if o.id not in constants and (o.id != 0 or o.properties)]
    init = []
    for o in program.objects:
        for m in o.members:
            pred = ("grp_" if m.is_group else "sub_") + sanitize(m.name)
            if o.id == 0:
                if m.is_group:
                    init.extend(f"(top_{sanitize(m.name)} {names.obj(c)})" for c in m.objects)
                continue
            for c in m.objects:
                init.append(f"({pred} {names.obj(o.id)} {names.obj(c)})")
    for v in program.variables:
        if v.type.is_bool:
            pred = names.pred(v.prop, True)
            if v.initial:
                init.append(f"({pred} {names.obj(v.object)})")
            elif strips:
                init.append(f"(not_{pred} {names.obj(v.object)})")
        else:
            init.append(f"({names.pred(v.prop, False)} {names.obj(v.object)} {names.obj(v.initial)})")
    if ne_types:
        init.extend(_ne_facts(program, names, ne_types))
    if phase:
        init.append("(abpl_acting)")
    if "(abpl_true)" in goal_parts:
        init.append("(abpl_true)")
    if equality:
        init.extend(f"(eq {names.obj(o.id)} {names.obj(o.id)})" for o in program.objects[1:])
    problem = (
        f"(define (problem {domain_name}-problem)\n"
        f"  (:domain {domain_name})\n"
        f"  (:objects\n    " + "\n    ".join(objects) + ")\n"
        f"  (:init\n    " + "\n    ".join(init) + ")\n"
        f"  (:goal {_conj(goal_parts)})\n)\n")
    return domain, problem


def _ne_facts(program: Program, names: Names, ne_types: set) -> list[str]:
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
    return [f"(ne {a} {b})" for a, b in sorted(pairs)]


# ------------------------------------------------------------------ plans
def write_pddl_plan(program: Program, plan, profile: str = "adl") -> str:
    """A native plan as a PDDL plan (one `(action args)` per line), for external validators."""
    names = Names(program)
    structure = Structure.of(program)
    lays = layouts(program, profile)
    state = program.initial_state()
    lines = []
    for step in plan:
        action = program.action(step.action)
        b = step.as_dict()
        args = lays[action.name].values(program, structure, b, state, names)
        lines.append(f"({names.action(action.name, variant_of(program, action, b, state))}"
                     f"{''.join(' ' + a for a in args)})")
        state = apply_effects(program, action, b, state)
    lines.extend(_goal_steps(program, names, state, profile))
    return "\n".join(lines) + ("\n" if lines else "")


def _goal_steps(program: Program, names: Names, state: tuple, profile: str) -> list[str]:
    from ..planner.bind import Binder, StateView
    from ..planner.ground import compile_action

    structure = Structure.of(program)
    binder = Binder(program, structure)
    out = []
    for g in program.goals:
        ground = ground_goal(program, names, g, profile, set(), structure)
        if ground is not None:
            for aname, bb, idx, _ in ground[1]:
                args = Layout(bb.vars, idx).values(program, structure, {}, state, names)
                out.append(f"({aname}{''.join(' ' + a for a in args)})")
            continue
        variants = build_variants(program, names, g, profile, set())
        lay = variants[0][2]
        if not lay.header and len(variants) == 1:  # stated in the problem's goal
            continue
        ca = compile_action(program, g)
        b = next(binder.bindings(ca.cs, StateView(program, state)), None)
        if b is None:
            continue
        binding = dict(zip(ca.cs.roots, b))
        args = lay.values(program, structure, binding, state, names)
        out.append(f"({reach_name(g, variant_of(program, g, binding, state))}{''.join(' ' + a for a in args)})")
    return out


class PlanFileError(Exception):
    """An external plan that does not fit the program."""


def read_pddl_plan(program: Program, text: str, profile: str = "adl") -> tuple[PlanStep, ...]:
    """Map a PDDL plan (FD / pyperplan / VAL format; `;` comments) back to ABPL steps.

    The roots lead every action's parameters in both profiles, so a plan of either profile
    is read (a strips plan, with the extra value arguments such as `abpl_none`, also when
    `profile` says adl); `profile` decides only which layout is tried first."""
    names = Names(program)
    other = "strips" if profile == "adl" else "adl"
    lays, other_lays = layouts(program, profile), layouts(program, other)
    steps = []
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
        if words[0].startswith("reach_") and words[0] not in names.action_by_name:
            continue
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
        binding = []
        for i, arg in zip(lay.header, words[1:]):
            v = lay.vars[i]
            if v.kind != "root":
                continue
            oid = names.by_name.get(arg)
            if oid is None:
                raise PlanFileError(f"line {lineno}: unknown object `{arg}`")
            binding.append((v.root, oid))
        action = program.action(aname)
        order = {r: k for k, r in enumerate(action.roots())}
        steps.append(PlanStep(aname, tuple(sorted(binding, key=lambda rb: order[rb[0]]))))
    return tuple(steps)
