"""Building the PDDL variables, preconditions and effects of one ABPL schema (as syntax.py data).

A `SchemaBuilder` walks a schema's conditions and effects and produces formulas over
its variables (`AuxVar`s, see naming.py). The parameter analyses (facts.py) decide
which roots get a variable: unused roots get none, a parameter whose type has one
object and a fixed symbol of a known owner are constants, a fixed symbol of a bound
owner is the member at its position (`nth_GROUP_K owner member`), and a root used
only through one sub-object is bound through that sub-object (`subof_M_TYPE`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ...analysis.consumed_targets import ConsumedTargets, consumed_targets
from ...analysis.holder_writes import HolderWrites, denotation, holder_writes
from ...analysis.none_only import none_only
from ...ir.evaluate import eval_obj
from ...ir.model import Action, Const, ObjTerm, Program, PropTerm, Root, Schema
from .facts import SchemaFacts, schema_facts
from .naming import NONE, AuxVar, Names, PddlUnsupported, case_key, root_var_name, sanitize
from .syntax import And, Atom, Equal, Exists, Forall, Not, Or, TypedVar, When, conj

FALSE = Atom("abpl_false")


def nth_pred(group: str, k: int) -> str:
    return f"nth_{sanitize(group)}_{k}"


def subof_pred(member: str, type_name: str) -> str:
    return f"subof_{sanitize(member)}_{type_name}"


def by_pred(pred: str) -> str:
    """`(abpl_P_by x w v)`: writer w (a holder, or abpl_none for a first write) wrote v into x.P
    (v = abpl_none: not yet; every such record is in the initial state)."""
    return f"abpl_{pred}_by"


def last_pred(pred: str) -> str:
    """`(abpl_P_last x w)`: w made the last write of x.P."""
    return f"abpl_{pred}_last"


def set_pred(pred: str) -> str:
    """`(abpl_P_set x)`: x.P is not None, for x of a consumed-targets class (added by a write, never
    deleted: an add, unlike deleting `(P x abpl_none)` whose truth the write does not know, is no
    conditional effect for Fast Downward, so LM-cut accepts the task)."""
    return f"abpl_{pred}_set"


def at_pred(pred: str) -> str:
    """`(abpl_P_at x v)`: x.P = v for x of a consumed-targets class (its own predicate, apart from
    the None flag `(P x abpl_none)`, so that Fast Downward's invariant synthesis finds
    {`abpl_P_clean x`, `abpl_P_at x _`} as one variable)."""
    return f"abpl_{pred}_at"


def clean_pred(pred: str) -> str:
    """`(abpl_P_clean x)`: x.P points at nothing live (None, or unlinked before a write)."""
    return f"abpl_{pred}_clean"


def pointed_pred(pred: str) -> str:
    """`(abpl_P_pointed v)`: some object of the class points at v (analysis/consumed_targets.py)."""
    return f"abpl_{pred}_pointed"


def unlink_name(pred: str) -> str:
    """The cost-0 action `abpl_unlink_P x v` that forgets x.P = v before x is written again."""
    return f"abpl_unlink_{pred}"


def is_pred(pred: str) -> str:
    """`(abpl_P_is x v)`, derived: x.P = v (the last writer of x wrote v)."""
    return f"abpl_{pred}_is"


@dataclass(frozen=True)
class ValueFacts:
    """How the profile encodes reference properties beyond one atom per value: those written
    at most once per holder (analysis/holder_writes.py: by their writers) and the objects whose
    property is only compared with None (analysis/none_only.py: a flag). Both adl only."""
    holders: tuple[HolderWrites, ...] = ()
    none_only: dict = field(default_factory=dict)  # P -> objects
    targets: tuple[ConsumedTargets, ...] = ()  # pointing into targets pointed at once: unlinked, not named


def value_facts(program: Program, profile: str) -> ValueFacts:
    if profile != "adl":  # (the encodings need negation and universal effects)
        return ValueFacts()
    targets = consumed_targets(program)
    taken = {t.prop for t in targets}
    holders = tuple(h for h in holder_writes(program) if h.prop not in taken)
    exclude = {h.prop: h.objects for h in holders} | {t.prop: t.objects for t in targets}
    return ValueFacts(holders, none_only(program, exclude), targets)


class SchemaBuilder:
    """Builds the variables, preconditions and effects of one schema (one variant)."""

    def __init__(self, program: Program, names: Names, schema: Schema, profile: str, statics: "Statics",
                 binding: dict | None = None, cases: dict | None = None, facts: SchemaFacts | None = None,
                 values: ValueFacts | None = None):
        self.p, self.n, self.schema, self.profile = program, names, schema, profile
        values = value_facts(program, profile) if values is None else values
        self.holders = {h.prop: h for h in values.holders}
        self.targets = {t.prop: t for t in values.targets}
        self.none_only = values.none_only
        self.cases = cases  # case_key -> bool: the values of the case terms in this variant
        self.feasible = True  # False: the case values contradict a condition (no such action)
        self.ground = binding is not None  # roots fixed to objects: every object term is a constant
        self.strips = profile == "strips"
        self.statics = statics
        self.vars: list[AuxVar] = []
        self.memo: dict = {}
        self.pre: list = []
        self.eff: list = []
        self.eff_vars: set[int] = set()
        self.constants: set[int] = set()
        self.abpl_type: dict[int, str] = {}
        if binding is not None:
            for r in schema.roots():
                self.memo[(r, ())] = self._const(binding[r], r)
            self.facts = None
            return  # symbol membership and distinctness hold by construction
        self.facts = facts = facts or schema_facts(program, schema)
        if not facts.satisfiable:
            self.feasible = False
        consts, fixed, replaced = dict(facts.const_params), facts.fixed_map(), dict(facts.replaced)
        partial: dict = dict(consts)
        for r in schema.roots():
            if r in facts.unused:
                continue
            if r in consts:
                self.memo[(r, ())] = self._const(consts[r], r)
                continue
            if r in replaced:
                continue  # bound through its sub-object (obj_index creates the variable)
            if r in fixed:
                fam, k = fixed[r]
                if fam.owner.root.kind == "world" or fam.owner.root in partial:
                    owner = eval_obj(program, fam.owner, partial)
                    oid = program.objects[owner].member(fam.group).objects[k]
                    partial[r] = oid
                    self.memo[(r, ())] = self._const(oid, r)
                    continue
            t = schema.symbols[r.index].type if r.kind == "symbol" else schema.params[r.index].type
            self.memo[(r, ())] = len(self.vars)
            self.abpl_type[len(self.vars)] = t
            self.vars.append(AuxVar(root_var_name(schema, r), "root", root=r, type=names.type(t)))
        for r in schema.roots():  # symbols: membership in their owner's group
            if r.kind != "symbol" or (r, ()) not in self.memo or self.vars[self.memo[(r, ())]].kind == "const":
                continue
            s = schema.symbols[r.index]
            var = self.vars[self.memo[(r, ())]].name
            if r in fixed:
                self.pre.append(Atom(nth_pred(s.group, fixed[r][1]), (self.obj(s.owner), var)))
                self.statics.nth.add((s.group, fixed[r][1]))
            elif s.owner.root.kind == "world" and not s.owner.path:
                self.pre.append(Atom(f"top_{sanitize(s.group)}", (var,)))
            else:
                self.pre.append(Atom(f"grp_{sanitize(s.group)}", (self.obj(s.owner), var)))
        for a, b in schema.distinct:
            if frozenset((a, b)) in facts.dropped_distinct:
                continue
            ia, ib = self._distinct_vars(a, b, replaced)
            self.pre.append(self.neq(self.vars[ia].name, self.vars[ib].name, self.vars[ia].type, self.vars[ib].type))

    def _distinct_vars(self, a: Root, b: Root, replaced: dict) -> tuple[int, int]:
        """The variables whose difference says a != b: the roots themselves, or, when one is bound
        through its sub-object `m`, both roots' `m` (one sub-object per parent, so the parents
        differ exactly when their sub-objects do)."""
        m = replaced.get(a) or replaced.get(b)
        if m is None:
            return self.memo[(a, ())], self.memo[(b, ())]
        return self.obj_index(ObjTerm(a, (m,), "", "")), self.obj_index(ObjTerm(b, (m,), "", ""))

    def _const(self, oid: int, root: Root | None = None) -> int:
        key = ("const", oid, root)
        if key not in self.memo:
            self.memo[key] = len(self.vars)
            self.abpl_type[len(self.vars)] = self.p.objects[oid].type
            self.vars.append(AuxVar(self.n.obj(oid), "const", root=root, parent=oid))
            self.constants.add(oid)
        return self.memo[key]

    def neq(self, a: str, b: str, ta: str = "object", tb: str = "object"):
        if self.strips:
            self.statics.ne_types.add((ta, tb))
            return Atom("ne", (a, b))
        return Not(Equal(a, b))

    def eq(self, a: str, b: str):
        if self.strips:
            self.statics.eq = True
            return Atom("eq", (a, b))
        return Equal(a, b)

    # -- object terms
    def obj_index(self, term: ObjTerm) -> int:
        if term.root.kind == "world":
            return self._const(eval_obj(self.p, term, {}))
        key = (term.root, term.path)
        if key in self.memo:
            return self.memo[key]
        if not term.path:
            raise KeyError(f"no variable for root {term.root}")  # an unused root is never mentioned
        if len(term.path) == 1 and self.facts is not None and term.root in dict(self.facts.replaced):
            return self._subroot(term)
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
        self.pre.append(Atom(f"sub_{sanitize(term.path[-1])}", (self.vars[parent].name, name)))
        return idx

    def _subroot(self, term: ObjTerm) -> int:
        r, m = term.root, term.path[0]
        t = self.schema.params[r.index].type
        sub = self.p.type(t).subobject(m)
        name = f"{root_var_name(self.schema, r)}_{sanitize(m)}"
        idx = len(self.vars)
        self.vars.append(AuxVar(name, "subroot", root=r, member=m, type=self.n.type(sub.type)))
        self.abpl_type[idx] = sub.type
        self.memo[(r, term.path)] = idx
        pred = subof_pred(m, self.n.type(t))
        self.statics.subof[pred] = (m, t)
        self.pre.append(Atom(pred, (name,)))
        return idx

    def obj(self, term: ObjTerm) -> str:
        return self.vars[self.obj_index(term)].name

    def value_index(self, prop: PropTerm) -> int:
        """A variable standing for the current value of a reference property."""
        key = ("val", prop.obj.root, prop.obj.path, prop.prop)
        if key not in self.memo:
            parent = self.obj_index(prop.obj)
            name = f"?{self.vars[parent].name.lstrip('?')}_{sanitize(prop.prop)}"  # a constant's name has no `?`
            self.vars.append(AuxVar(name, "val", parent=parent, prop=prop.prop))
            self.memo[key] = len(self.vars) - 1
            self.pre.append(Atom(self.n.pred(prop.prop, False), (self.vars[parent].name, name)))
        return self.memo[key]

    def value_var(self, prop: PropTerm) -> str:
        return self.vars[self.value_index(prop)].name

    # -- conditions
    def bool_lit(self, prop: PropTerm, positive: bool):
        pred = self.n.pred(prop.prop, True)
        o = self.obj(prop.obj)
        if positive:
            return Atom(pred, (o,))
        return Atom(f"not_{pred}", (o,)) if self.strips else Not(Atom(pred, (o,)))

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
                na, nb = Not(a), Not(b)
                self.pre.append(Or((conj([a, b]), conj([na, nb]))) if eq else Or((conj([a, nb]), conj([na, b]))))
                return
            va = self.value_var(left)
            if eq:
                self.pre.append(Atom(self.n.pred(right.prop, False), (self.obj(right.obj), va)))
            else:
                self.pre.append(self.neq(va, self.value_var(right)))
            return
        if isinstance(left, PropTerm):
            if left.type.is_bool:
                self.pre.append(self.bool_lit(left, bool(right.value) == eq))
                return
            ct = self._consumed(left)
            if ct is not None:
                self._consumed_condition(ct, left, right, eq)
                return
            pred, o, v = self.n.pred(left.prop, False), self.obj(left.obj), self.value_text(right)
            hw = self._holder_writes(left)
            if hw is not None:
                self._versioned_condition(hw, pred, o, v, right, eq)
                return
            if self._none_only(left):  # compared with None only: the flag `(P x abpl_none)`
                self.pre.append(Atom(pred, (o, NONE)) if eq else Not(Atom(pred, (o, NONE))))
                return
            if eq:
                self.pre.append(Atom(pred, (o, v)))
            elif self.strips or self.ground:
                # ground goals too: Fast Downward multiplies a negated multi-valued fact out
                # into the disjunction of its other values, one factor per goal condition
                self.pre.append(self.neq(self.value_var(left), v))
            else:
                self.pre.append(Not(Atom(pred, (o, v))))
            return
        # static: objects and constants
        if isinstance(left, Const) or isinstance(right, Const):
            lv = left.value if isinstance(left, Const) else "obj"
            rv = right.value if isinstance(right, Const) else "obj"
            if (lv == rv) != eq:
                self.pre.append(FALSE)
            return
        ia, ib = self.obj_index(left), self.obj_index(right)
        if self.vars[ia].kind == "const" and self.vars[ib].kind == "const":  # static: decided here
            if (self.vars[ia].parent == self.vars[ib].parent) != eq:
                self.pre.append(FALSE)
            return
        a, b = self.vars[ia].name, self.vars[ib].name
        self.pre.append(self.eq(a, b) if eq else self.neq(a, b))

    def _none_only(self, prop: PropTerm) -> bool:
        xs = self.none_only.get(prop.prop)
        return bool(xs) and not prop.type.is_bool and bool(denotation(self.p, self.schema, prop.obj) & xs)

    def _consumed(self, prop: PropTerm) -> ConsumedTargets | None:
        ct = self.targets.get(prop.prop)
        return ct if ct is not None and not prop.type.is_bool and ct.covers(self.p, self.schema, prop.obj) else None

    def _consumed_condition(self, ct: ConsumedTargets, left: PropTerm, right, eq: bool) -> None:
        """A read of P on a class pointing into consumed targets (analysis/consumed_targets.py):
        None is `(not (abpl_P_set x))`, which no write deletes; `x.P == v` is the value atom
        `(abpl_P_at x v)` (positive only: an unlinked x has none, which only forbids more); an existential
        `R.π.P == v` (R mentioned nowhere else, no distinctness of R left to test) is
        `(abpl_P_pointed v)`."""
        pred = self.n.pred(left.prop, False)
        self.statics.consumed[pred] = ct
        if isinstance(right, Const):
            o = self.obj(left.obj)
            self.pre.append(Not(Atom(set_pred(pred), (o,))) if eq else Atom(set_pred(pred), (o,)))
            return
        r = left.obj.root
        if (not self.ground and self.facts is not None and ct.exists_root(self.schema, r)
                and (r, ()) not in self.memo and (r, left.obj.path) not in self.memo
                and all(frozenset(p) in self.facts.dropped_distinct for p in self.schema.distinct if r in p)):
            self.pre.append(Atom(pointed_pred(pred), (self.obj(right),)))
            return
        self.pre.append(Atom(at_pred(pred), (self.obj(left.obj), self.value_text(right))))

    def _consumed_effect(self, ct: ConsumedTargets, eff, pred: str, o: str) -> None:
        """`x.P = v` (analysis/consumed_targets.py): x must point at nothing live (`clean`: None,
        or unlinked by `abpl_unlink_P`), so no old value is named; v is now pointed at."""
        self.statics.consumed[pred] = ct
        new = self.value_text(eff.value)
        self.eff_vars.add(self.obj_index(eff.value))
        self.pre.append(Atom(clean_pred(pred), (o,)))
        self.eff.extend([Not(Atom(clean_pred(pred), (o,))), Atom(set_pred(pred), (o,)), Atom(at_pred(pred), (o, new))])
        if ct.exists_reads:
            self.eff.append(Atom(pointed_pred(pred), (new,)))

    def _holder_writes(self, prop: PropTerm) -> HolderWrites | None:
        hw = self.holders.get(prop.prop)
        return hw if hw is not None and not prop.type.is_bool and hw.covers(self.p, self.schema, prop.obj) else None

    def _writer_type(self, hw: HolderWrites) -> str:
        return self.writer_type(self.n, hw)

    @staticmethod
    def writer_type(names: Names, hw: HolderWrites) -> str:
        """The PDDL type of the writers of a HolderWrites property: its holders' type, or object
        when first writes (writer abpl_none) or several holder types are mixed in."""
        if hw.first_writes or len(hw.holder_types) != 1:
            return "object"
        return names.type(hw.holder_types[0])

    def _versioned_condition(self, hw: HolderWrites, pred: str, o: str, v: str, right, eq: bool) -> None:
        """`x.P == v` for x written at most once per holder: None is `(P x abpl_none)`, which no
        write adds back; an object is "the last writer wrote v" (write-once records)."""
        if isinstance(right, Const):
            self.pre.append(Atom(pred, (o, NONE)) if eq else Not(Atom(pred, (o, NONE))))
            return
        self.statics.versioned[pred] = hw
        if eq and isinstance(self.schema, Action):
            # the last writer is an existential variable (no effect needs it, so never a parameter
            # of an action): quantify() may make it part of a derived predicate
            w = f"?{o.lstrip('?')}_{sanitize(hw.prop)}_w{len(self.vars)}"
            self.vars.append(AuxVar(w, "writer", type=self._writer_type(hw)))
            self.pre.extend([Atom(by_pred(pred), (o, w, v)), Atom(last_pred(pred), (o, w))])
            return
        # a negated read, or a goal's (whose reach actions take every variable as a parameter):
        # the derived `(abpl_P_is x v)` (a negated or goal existential would be one anyway)
        self.statics.value_is.add(pred)
        self.pre.append(Atom(is_pred(pred), (o, v)) if eq else Not(Atom(is_pred(pred), (o, v))))

    def _versioned_effect(self, hw: HolderWrites, eff, schema: Schema, pred: str, o: str) -> None:
        """`x.P = v` for x written at most once per holder (analysis/holder_writes.py): no old
        value is named. `(P x abpl_none)` goes (it is the only value atom of x); with value
        reads, the writer's record `(abpl_P_by x w v)` is added and w becomes the last writer
        (every other writer's `abpl_P_last` deleted by a universal effect over the writers' type,
        the add of w's own winning: PDDL deletes before it adds)."""
        new = self.value_text(eff.value)
        self.eff_vars.add(self.obj_index(eff.value))
        self.eff.append(Not(Atom(pred, (o, NONE))))
        if not hw.value_read:
            return
        self.statics.versioned[pred] = hw
        holder = hw.holder(schema.name, schema.post.index(eff))
        if holder is None:  # a first write: no writer before it
            w = NONE
        else:
            w = self.obj(holder)
            self.eff_vars.add(self.obj_index(holder))
            self.eff.append(Forall((TypedVar("?abpl_w", self._writer_type(hw)),),
                                   Not(Atom(last_pred(pred), (o, "?abpl_w")))))
            if hw.first_writes and self._writer_type(hw) != "object":
                self.eff.append(Not(Atom(last_pred(pred), (o, NONE))))
        # w writes x at most once (the analysis' claim), so its record is still empty: required,
        # which lets Fast Downward's invariant synthesis see `abpl_P_by x w _` as one variable
        self.pre.append(Atom(by_pred(pred), (o, w, NONE)))
        self.eff.append(Not(Atom(by_pred(pred), (o, w, NONE))))
        self.eff.append(Atom(by_pred(pred), (o, w, new)))
        self.eff.append(Atom(last_pred(pred), (o, w)))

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
                    self.eff.append(Atom(pred, (o,)))
                    if self.strips:
                        self.eff.append(Not(Atom(f"not_{pred}", (o,))))
                else:
                    self.eff.append(Not(Atom(pred, (o,))))
                    if self.strips:
                        self.eff.append(Atom(f"not_{pred}", (o,)))
                return
            if self.strips:
                raise PddlUnsupported(f"copying a bool (`{target.text} = {value.text}`) needs the adl profile")
            src = self.bool_lit(value, True)
            self.eff.append(When(src, Atom(pred, (o,))))
            self.eff.append(When(Not(src), Not(Atom(pred, (o,)))))
            return
        pred = self.n.pred(target.prop, False)
        ct = self._consumed(target)
        if ct is not None:
            self._consumed_effect(ct, eff, pred, o)
            return
        hw = self._holder_writes(target)
        if hw is not None:
            self._versioned_effect(hw, eff, schema, pred, o)
            return
        if self._none_only(target):  # only "is it None" is ever read: no value atom, no old value
            if isinstance(value, ObjTerm):
                self.eff_vars.add(self.obj_index(value))
            self.eff.append(Atom(pred, (o, NONE)) if isinstance(value, Const) else Not(Atom(pred, (o, NONE))))
            return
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
        self.eff.append(Not(Atom(pred, (o, old))))
        self.eff.append(Atom(pred, (o, new)))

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

    def effect_vars(self) -> set[int]:
        """Variables an effect mentions, and the ones they hang from."""
        out: set[int] = set()
        stack = list(self.eff_vars)
        while stack:
            i = stack.pop()
            if i in out:
                continue
            out.add(i)
            if self.vars[i].parent is not None and self.vars[i].kind in ("sub", "val"):
                stack.append(self.vars[i].parent)
        return out


class Statics:
    """The static relations the builders asked for, filled in while the domain is built."""

    def __init__(self):
        self.ne_types: set = set()  # (type, type): strips `ne` facts between their objects
        self.eq = False  # strips `eq` facts
        self.nth: set = set()  # (group, k): `nth_GROUP_K owner member`
        self.subof: dict = {}  # predicate -> (member, ABPL type): `subof_M_T x` for x = o.M, o of type T
        self.versioned: dict = {}  # P -> HolderWrites: `abpl_P_by x w v` and `abpl_P_last x w`
        self.value_is: set = set()  # P: the derived `abpl_P_is x v` is used
        self.consumed: dict = {}  # P -> ConsumedTargets: `abpl_P_clean x`, `abpl_P_pointed v`, `abpl_unlink_P`
