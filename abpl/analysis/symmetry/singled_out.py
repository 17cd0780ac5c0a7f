"""The W0002 analysis: members of a group that the initial state singles out."""

from __future__ import annotations

from dataclasses import dataclass

from ...diagnostics import codes
from ...diagnostics.diagnostic import Diagnostic, Label
from ...diagnostics.span import Span
from ...ir.model import Program
from .canonical import Canonicalizer


@dataclass(frozen=True)
class GroupSymmetry:
    owner: str  # path of the owner ("" for the top level)
    name: str
    members: tuple[int, ...]
    classes: tuple[tuple[int, ...], ...]  # members interchangeable in the initial state
    permutable: bool

    @property
    def text(self) -> str:
        return f"{self.owner}.{self.name}" if self.owner else self.name


@dataclass(frozen=True)
class SymmetryInfo:
    groups: tuple[GroupSymmetry, ...]
    diagnostics: tuple[Diagnostic, ...]

    def interchangeable(self, a: int, b: int) -> bool:
        return any(a in c and b in c for g in self.groups for c in g.classes)


def analyse(program: Program) -> SymmetryInfo:
    canon = Canonicalizer(program)
    init = program.initial_state()
    colour = canon.colours(init)
    groups, diags = [], []
    for gi, g in enumerate(canon.st.instances):
        by_colour: dict[int, list[int]] = {}
        for m in g.members:
            by_colour.setdefault(colour[m], []).append(m)
        classes = tuple(tuple(c) for c in sorted(by_colour.values()))
        owner_path = program.objects[g.owner].path
        gs = GroupSymmetry(owner_path, g.name, g.members, classes, canon.permutable[gi])
        groups.append(gs)
        if len(classes) > 1:
            diags.extend(_singled_out(program, canon, gs, init))
    diags.sort(key=lambda d: d.sort_key())
    return SymmetryInfo(tuple(groups), tuple(diags))


def _singled_out(program: Program, canon: Canonicalizer, gs: GroupSymmetry, init: tuple) -> list[Diagnostic]:
    """One warning per member outside the largest class, at the assignment that sets it apart."""
    largest = max(gs.classes, key=lambda c: (len(c), -c[0]))
    ref = largest[0]
    out = []
    ref_layout = canon.st.layout[ref]
    for cls in gs.classes:
        if cls is largest:
            continue
        for m in cls:
            var, other = _differing_var(program, canon, m, ref, ref_layout, init)
            sv = program.variables[var] if var is not None else None
            span = (sv.initial_span if sv is not None and sv.initial_span is not None else None) \
                or (other.initial_span if other is not None and other.initial_span is not None else None) \
                or program.objects[m].span or _fallback_span(program)
            path = program.objects[m].path
            what = f"`{sv.name}`" if sv is not None else "a reference to it"
            msg = (f"`{path}` is no longer interchangeable with the other members of `{gs.text}`: "
                   f"the initial state singles it out ({what})")
            siblings = ", ".join(program.objects[x].path for x in largest[:4])
            out.append(Diagnostic(
                codes.SYMMETRY_BROKEN, msg, Label(span, "literal index breaks the group's symmetry"),
                notes=(f"it differs from {siblings}{', …' if len(largest) > 4 else ''}; the planner "
                       f"treats it separately",),
                help="set the same initial value for every member (in the group body) if they are interchangeable"))
    return out


def _differing_var(program: Program, canon: Canonicalizer, m: int, ref: int, ref_layout, init):
    for a, b in zip(canon.st.layout[m], ref_layout):
        for (pa, va), (_, vb) in zip(canon.st.vars_of[a], canon.st.vars_of[b]):
            x, y = init[va], init[vb]
            if (x is None) != (y is None) or (isinstance(x, bool) and x != y):
                return va, program.variables[vb]
    # values look alike: something outside refers to this member (or a value differs by target)
    for v in program.variables:
        val = init[v.id]
        if not v.type.is_bool and val is not None and val in canon.st.layout[m]:
            return v.id, None
    for a, b in zip(canon.st.layout[m], ref_layout):
        for (_, va), (_, vb) in zip(canon.st.vars_of[a], canon.st.vars_of[b]):
            if init[va] != init[vb]:
                return va, program.variables[vb]
    return None, None


def _fallback_span(program: Program) -> Span:
    f = program.files[0] if program.files else "<input>"
    return Span(f, 0, 0, 1, 1, 1, 1)
