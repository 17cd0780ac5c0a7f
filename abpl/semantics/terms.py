"""Resolving paths inside actions and goals into IR terms, with symbolic group indices."""

from __future__ import annotations

from ..diagnostics import codes
from ..diagnostics.diagnostic import DiagnosticSink
from ..diagnostics.suggest import did_you_mean
from ..ir.model import Const, ObjTerm, Param, PropTerm, Root, Symbol
from ..syntax import ast
from .index import Decl, IndexBuilder
from .types import WORLD_TYPE, TypeTable


class SchemaScope:
    """Names visible in one action or goal: its parameters, then the top level."""

    def __init__(self, table: TypeTable, params: list[Param], param_decls: list[Decl], sink: DiagnosticSink,
                 index: IndexBuilder, owner: str) -> None:
        self.table = table
        self.params = params
        self.param_decls = param_decls
        self.sink = sink
        self.index = index
        self.owner = owner
        self.symbols: list[Symbol] = []
        self._symbol_keys: dict[tuple, int] = {}
        self.bad_sizes: set[str] = set()  # group parameters declared with an invalid size

    # ------------------------------------------------------------------ paths
    def resolve(self, path: ast.Path):
        """A path → ObjTerm or PropTerm, or None after reporting an error."""
        segs = path.segments
        first = segs[0]
        name = first.name.name
        pidx = next((i for i, p in enumerate(self.params) if p.name == name), None)
        if pidx is not None:
            param = self.params[pidx]
            self.index.ref(first.name.span, self.param_decls[pidx])
            if param.size is not None:
                if first.index is None:
                    if len(segs) == 1:
                        self.sink.error(codes.GROUP_NEEDS_INDEX, f"`{name}` is a group parameter of {param.size}; say which member",
                                        first.span, "group used without an index",
                                        help=f"write `{name}[0]` … `{name}[{param.size - 1}]`")
                    else:
                        self.sink.error(codes.GROUP_NEEDS_INDEX, f"`{name}` is a group parameter of {param.size}; say which member",
                                        first.span, "group used without an index", help=f"write `{name}[0].{segs[1].name.name}`")
                    return None
                if first.index.value >= param.size:
                    if param.name in self.bad_sizes:
                        return None
                    self.sink.error(codes.INDEX_OUT_OF_BOUNDS,
                                    f"index {first.index.value} is out of bounds for group parameter `{name}` of size {param.size}",
                                    first.index.span, f"valid indices are 0 to {param.size - 1}")
                    return None
                term = ObjTerm(Root.param(pidx, first.index.value), (), param.type, f"{name}[{first.index.value}]")
            else:
                if first.index is not None:
                    self.sink.error(codes.INDEX_NOT_GROUP, f"parameter `{name}` is a single object, not a group",
                                    first.index.span, "cannot be indexed",
                                    help=f"declare it as `{name}({param.type}) [N]` to take a group")
                    return None
                term = ObjTerm(Root.param(pidx), (), param.type, name)
            return self._walk(term, segs[1:])
        world = ObjTerm(Root.world(), (), WORLD_TYPE, "")
        info = self.table.types[WORLD_TYPE]
        if self.table.sub(WORLD_TYPE, name) or self.table.prop(WORLD_TYPE, name):
            return self._walk(world, segs)
        candidates = [p.name for p in self.params] + [s.name for s in info.subobjects] + [p.name for p in info.properties]
        candidates += ["True", "False", "None"]
        self.sink.error(codes.UNKNOWN_NAME, f"unknown name `{name}`", first.name.span,
                        f"not a parameter of `{self.owner}` or a top-level object",
                        help=did_you_mean(name, candidates))
        return None

    def _walk(self, term: ObjTerm, segs):
        for i, seg in enumerate(segs):
            info = self.table.types.get(term.type)
            name = seg.name.name
            last = i == len(segs) - 1
            sub = self.table.sub(term.type, name) if info else None
            self.index.ref(seg.name.span, self._member_decl(term.type, name))
            if sub is not None:
                text = f"{term.text}.{name}" if term.text else name
                if sub.size is None:
                    if seg.index is not None:
                        self.sink.error(codes.INDEX_NOT_GROUP, f"`{name}` is a single object, not a group", seg.index.span,
                                        "cannot be indexed")
                        return None
                    term = ObjTerm(term.root, term.path + (name,), sub.type, text)
                    continue
                if seg.index is None:
                    self.sink.error(codes.GROUP_NEEDS_INDEX, f"`{name}` is a group of {sub.size}; say which member", seg.span,
                                    "group used without an index",
                                    help=f"write `{name}[0]` for some member, `{name}[1]` for another one")
                    return None
                if seg.index.value >= sub.size:
                    if self.table.size_invalid(term.type, name):
                        return None
                    self.sink.error(codes.INDEX_OUT_OF_BOUNDS,
                                    f"index {seg.index.value} is out of bounds for group `{name}` of size {sub.size}",
                                    seg.index.span, f"valid indices are 0 to {sub.size - 1}")
                    return None
                symbol = self._symbol(term, name, seg.index.value, sub.type, f"{text}[{seg.index.value}]", seg.span)
                term = ObjTerm(Root.symbol(symbol.id), (), sub.type, symbol.text)
                continue
            prop = self.table.prop(term.type, name) if info else None
            if prop is not None:
                if seg.index is not None:
                    self.sink.error(codes.INDEX_NOT_GROUP, f"`{name}` is a property, not a group", seg.index.span, "cannot be indexed")
                    return None
                if not last:
                    self.sink.error(codes.TRAVERSE_PROPERTY, f"`{name}` is a property; a path cannot go through it",
                                    segs[i + 1].span, "a property's value cannot be followed",
                                    help="compare the property with an object instead, e.g. `robot.arm.holding == leg`")
                    return None
                text = f"{term.text}.{name}" if term.text else name
                return PropTerm(term, name, prop.type, text)
            if self.table.is_poisoned(term.type):
                return None  # its type is unknown: already reported
            tdesc = f"type `{term.type}`" if term.type != WORLD_TYPE else "the top level"
            self.sink.error(codes.UNKNOWN_MEMBER, f"no member `{name}` in {tdesc}", seg.name.span,
                            f"`{term.text}` has no member `{name}`" if term.text else "not found",
                            help=did_you_mean(name, info.member_names() if info else ()))
            return None
        return term

    def _member_decl(self, type_name: str, member: str):
        info = self.table.types.get(type_name)
        if info is None:
            return None
        for tname in info.ancestors[:-1]:
            d = self.table.member_decls.get((tname, member))
            if d is not None:
                return d
        return None

    def _symbol(self, owner: ObjTerm, group: str, index: int, type_name: str, text: str, span) -> Symbol:
        key = (owner.root, owner.path, group, index)
        if key in self._symbol_keys:
            return self.symbols[self._symbol_keys[key]]
        symbol = Symbol(len(self.symbols), owner, group, index, type_name, text, span)
        self._symbol_keys[key] = symbol.id
        self.symbols.append(symbol)
        return symbol

    def distinct_pairs(self) -> tuple:
        pairs = []
        for i, p in enumerate(self.params):
            if p.size is not None:
                for a in range(p.size):
                    for b in range(a + 1, p.size):
                        pairs.append((Root.param(i, a), Root.param(i, b)))
        for s in self.symbols:
            for t in self.symbols:
                if s.id < t.id and s.owner.root == t.owner.root and s.owner.path == t.owner.path and s.group == t.group:
                    pairs.append((Root.symbol(s.id), Root.symbol(t.id)))
        return tuple(pairs)

    # ----------------------------------------------------------------- values
    def value(self, node):
        if isinstance(node, ast.Literal):
            return Const({"True": True, "False": False, "None": None}[node.value])
        return self.resolve(node)


def term_type(term) -> tuple[str, str | None]:
    """('bool'|'ref'|'none'|'object', type name)."""
    if isinstance(term, Const):
        return ("none", None) if term.value is None else ("bool", None)
    if isinstance(term, ObjTerm):
        return ("object", term.type)
    if term.type.is_bool:
        return ("bool", None)
    return ("ref", term.type.ref)


def describe(term) -> str:
    kind, tname = term_type(term)
    return {"bool": "a bool", "none": "`None`", "object": f"an object of type `{tname}`", "ref": f"a reference to `{tname}`"}[kind]

