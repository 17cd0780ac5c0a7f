"""Types: the table of declared and inline types, inheritance, members and defaults.

An object body that declares members (`object arm { property(Object) holding; }`,
or `object hole(AttachmentSpot) { property(bool) glued = False; }`) gets an
anonymous type of its own, named after where it stands ("Robot.arm"; at the top
level "<world>.bench"), which extends the declared type. These names contain a
dot, so they are never those of declared types and cannot be written. Assignments in a type's body set defaults for
every object of that type (`Assignments`, applied by objects.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..diagnostics import codes
from ..diagnostics.diagnostic import DiagnosticSink, Label
from ..ir.model import BOOL, OBJECT, PropertyInfo, SubObjectInfo, TypeInfo, ValueType
from ..syntax import ast
from .index import Decl, IndexBuilder
from .stdlib_names import unknown_name_help

WORLD_TYPE = "<world>"
# The type of whatever names an unknown type: it has no members, and every
# check involving it is silent, so that one misspelt type name gives one error
# (not one per use). It appears in the IR only when the program has errors.
ERROR_TYPE = "<error>"
RESERVED_TYPES = (BOOL, OBJECT)


@dataclass
class TypeDraft:
    name: str
    base: str | None
    anonymous: bool
    decl: ast.Node | None
    body: ast.Block | None
    module: ast.Module | None
    own_properties: list[PropertyInfo] = field(default_factory=list)
    own_subobjects: list[SubObjectInfo] = field(default_factory=list)
    # assignments in this type's body, relative to an instance, with the slot bodies
    own_assignments: list[ast.Assign] = field(default_factory=list)
    # body assignments of sub-object declarations: slot name → assignments for each member
    slot_assignments: dict[str, list[ast.Assign]] = field(default_factory=dict)
    # object-valued defaults of own properties: property name → the path written
    object_defaults: dict[str, ast.Path] = field(default_factory=dict)
    decl_entry: Decl | None = None


@dataclass(frozen=True)
class TypeTable:
    types: dict[str, TypeInfo]
    assignments: dict[str, tuple[ast.Assign, ...]]  # per type, own body (bases applied separately)
    slot_assignments: dict[tuple[str, str], tuple[ast.Assign, ...]]
    decls: dict[str, Decl]  # type name → its declaration entry
    member_decls: dict[tuple[str, str], Decl]  # (type, member) → declaration entry
    # groups declared with an invalid size, as (declared_in, name): indices into them are not checked
    invalid_groups: frozenset = frozenset()
    # object-valued property defaults, (declared_in, property) → the path written, resolved per object
    object_defaults: dict[tuple[str, str], ast.Path] = field(default_factory=dict)
    _lookup: dict = field(default_factory=dict, compare=False, repr=False)

    def get(self, name: str) -> TypeInfo | None:
        return self.types.get(name)

    def _members(self, type_name: str) -> tuple[dict, dict]:
        cached = self._lookup.get(type_name)
        if cached is None:
            info = self.types[type_name]
            props: dict = {}
            subs: dict = {}
            for p in info.properties:
                props.setdefault(p.name, p)
            for s in info.subobjects:
                subs.setdefault(s.name, s)
            cached = self._lookup[type_name] = (props, subs)
        return cached

    def prop(self, type_name: str, name: str) -> PropertyInfo | None:
        """The property `name` of a type (a dict lookup: TypeInfo.property is a linear scan)."""
        return self._members(type_name)[0].get(name) if type_name in self.types else None

    def sub(self, type_name: str, name: str) -> SubObjectInfo | None:
        return self._members(type_name)[1].get(name) if type_name in self.types else None

    def size_invalid(self, type_name: str, member: str) -> bool:
        """Whether group `member` of `type_name` had an invalid size (already reported)."""
        sub = self.sub(type_name, member)
        return sub is not None and (sub.declared_in, sub.name) in self.invalid_groups

    def is_subtype(self, sub: str, sup: str) -> bool:
        if sup == OBJECT or self.is_poisoned(sub) or self.is_poisoned(sup):
            return True
        info = self.types.get(sub)
        return info is not None and sup in info.ancestors

    def related(self, a: str, b: str) -> bool:
        return self.is_subtype(a, b) or self.is_subtype(b, a)

    def is_poisoned(self, name: str | None) -> bool:
        """A type that is, or extends, an unknown type: errors about it were already reported."""
        if name is None:
            return False
        if name == ERROR_TYPE:
            return True
        info = self.types.get(name)
        return info is not None and ERROR_TYPE in info.ancestors

    def named_types(self) -> list[str]:
        return sorted(n for n, t in self.types.items() if not t.anonymous)


def _value_text(value: ast.Node | None) -> str:
    if value is None:
        return ""
    if isinstance(value, ast.Literal):
        return value.value
    return value.text()


def property_detail(decl: ast.PropertyDecl) -> str:
    default = f" = {_value_text(decl.default)}" if decl.default is not None else ""
    return f"property({decl.type.name}) {decl.name.name}{default}"


def build_types(
    type_decls: list[tuple[ast.Module, ast.TypeDecl]],
    world_items: list[tuple[ast.Module, ast.Node]],
    sink: DiagnosticSink,
    index: IndexBuilder,
) -> TypeTable:
    drafts: dict[str, TypeDraft] = {}
    order: list[str] = []

    # 1. names of declared types (duplicates are errors; the first one wins)
    for module, decl in type_decls:
        name = decl.name.name
        if name in RESERVED_TYPES or name == WORLD_TYPE:
            sink.error(codes.RESERVED_NAME, f"`{name}` is a built-in type and cannot be declared", decl.name.span, "built-in type")
            continue
        if name in drafts:
            first = drafts[name].decl
            sink.error(
                codes.DUPLICATE_DECLARATION,
                f"type `{name}` is declared twice",
                decl.name.span,
                "declared again here",
                secondary=[Label(first.name.span, "first declared here")],
            )
            continue
        entry = index.decl(Decl("type", name, decl.name.span, decl.span, f"type {name}" + (f" : {decl.base.name}" if decl.base else ""), None, ast.doc_comment(module, decl)))
        drafts[name] = TypeDraft(name, decl.base.name if decl.base else None, False, decl, decl.body, module, decl_entry=entry)
        order.append(name)

    known = set(drafts) | {OBJECT}

    # 2. bases
    for name in list(order):
        draft = drafts[name]
        decl = draft.decl
        if decl.base is None:
            continue
        base = decl.base.name
        if base == BOOL:
            sink.error(codes.BAD_BASE_TYPE, "a type cannot extend `bool`", decl.base.span, "not an object type")
            draft.base = None
        elif base == OBJECT:
            draft.base = None
        elif base not in drafts:
            sink.error(codes.UNKNOWN_TYPE, f"unknown type `{base}`", decl.base.span, "no type of this name",
                       help=unknown_name_help("type", base, known))
            draft.base = ERROR_TYPE
        else:
            index.ref(decl.base.span, drafts[base].decl_entry)

    # cycles
    drafts[ERROR_TYPE] = TypeDraft(ERROR_TYPE, None, True, None, None, None)
    for name in order:
        seen = [name]
        current = drafts[name].base
        while current is not None and current in drafts:
            if current == name:
                decl = drafts[name].decl
                sink.error(
                    codes.INHERITANCE_CYCLE,
                    f"type `{name}` inherits from itself",
                    decl.base.span,
                    "cycle: " + " : ".join(seen + [name]),
                )
                drafts[name].base = None
                break
            if current in seen:
                break
            seen.append(current)
            current = drafts[current].base

    # 3. members (anonymous types are created on the way)
    builder = _MemberBuilder(drafts, known, sink, index)
    for name in order:
        draft = drafts[name]
        builder.members(draft, draft.body, draft.module)
    world = TypeDraft(WORLD_TYPE, None, True, None, None, None)
    drafts[WORLD_TYPE] = world
    builder.world_members(world, world_items)

    # 4. freeze, bases first
    infos: dict[str, TypeInfo] = {}

    def freeze(name: str, stack: tuple = ()) -> TypeInfo:
        if name in infos:
            return infos[name]
        draft = drafts[name]
        base_info = freeze(draft.base, stack + (name,)) if draft.base and draft.base not in stack else None
        props = list(base_info.properties) if base_info else []
        subs = list(base_info.subobjects) if base_info else []
        inherited = {m: base_info.name for m in base_info.member_names()} if base_info else {}
        for p in draft.own_properties:
            if p.name in inherited:
                _shadow_error(sink, p.span, p.name, inherited[p.name], builder.member_decls.get((inherited[p.name], p.name)))
                continue
            props.append(p)
        for s in draft.own_subobjects:
            if s.name in inherited:
                _shadow_error(sink, s.span, s.name, inherited[s.name], builder.member_decls.get((inherited[s.name], s.name)))
                continue
            subs.append(s)
        ancestors = (name,) + (base_info.ancestors if base_info else (OBJECT,))
        doc = draft.decl_entry.doc if draft.decl_entry else None
        info = TypeInfo(name, draft.base, draft.anonymous, tuple(props), tuple(subs), ancestors,
                        draft.decl.name.span if isinstance(draft.decl, ast.TypeDecl) else None, doc)
        infos[name] = info
        return info

    for name in sorted(drafts):
        freeze(name)

    return TypeTable(
        types=dict(sorted(infos.items())),
        assignments={n: tuple(d.own_assignments) for n, d in drafts.items()},
        slot_assignments={(n, slot): tuple(a) for n, d in drafts.items() for slot, a in d.slot_assignments.items()},
        decls={n: d.decl_entry for n, d in drafts.items() if d.decl_entry is not None},
        member_decls=dict(builder.member_decls),
        invalid_groups=frozenset(builder.invalid_groups),
        object_defaults={(n, p): path for n, d in drafts.items() for p, path in d.object_defaults.items()},
    )


def _shadow_error(sink: DiagnosticSink, span, name: str, base: str, first: Decl | None) -> None:
    sink.error(
        codes.MEMBER_SHADOWS_INHERITED,
        f"`{name}` is already a member of `{base}`, which this type extends",
        span,
        "redeclared here",
        secondary=[Label(first.span, "inherited from here")] if first else [],
        help="give the member another name; an inherited member cannot be redeclared",
    )


class _MemberBuilder:
    def __init__(self, drafts: dict[str, TypeDraft], known: set[str], sink: DiagnosticSink, index: IndexBuilder) -> None:
        self.drafts = drafts
        self.known = known
        self.sink = sink
        self.index = index
        self.member_decls: dict[tuple[str, str], Decl] = {}
        self.invalid_groups: set[tuple[str, str]] = set()

    def resolve_type(self, ident: ast.Ident, allow_bool: bool) -> str | None:
        name = ident.name
        if name == BOOL:
            if allow_bool:
                return BOOL
            self.sink.error(codes.BAD_PROPERTY_TYPE, "`bool` is not an object type", ident.span,
                            "sub-objects and parameters need an object type",
                            help="for a true/false value, declare `property(bool) name = False;`")
            return None
        if name == OBJECT:
            return OBJECT
        if name in self.drafts and not self.drafts[name].anonymous:
            self.index.ref(ident.span, self.drafts[name].decl_entry)
            return name
        self.sink.error(codes.UNKNOWN_TYPE, f"unknown type `{name}`", ident.span, "no type of this name",
                        help=unknown_name_help("type", name, self.known | ({BOOL} if allow_bool else set())))
        return ERROR_TYPE

    def members(self, draft: TypeDraft, body: ast.Block, module: ast.Module) -> None:
        seen: dict[str, ast.Node] = {}
        for item in body.items:
            if isinstance(item, ast.Assign):
                draft.own_assignments.append(item)
                continue
            name_ident = item.name
            if name_ident.name in seen:
                self.sink.error(
                    codes.DUPLICATE_DECLARATION,
                    f"`{name_ident.name}` is declared twice in `{_display(draft.name)}`",
                    name_ident.span,
                    "declared again here",
                    secondary=[Label(seen[name_ident.name].span, "first declared here")],
                )
                continue
            seen[name_ident.name] = name_ident
            doc = ast.doc_comment(module, item) if module else None
            if isinstance(item, ast.PropertyDecl):
                self.property(draft, item, doc)
            else:
                self.subobject(draft, item, module, doc)

    def property(self, draft: TypeDraft, item: ast.PropertyDecl, doc: str | None) -> None:
        tname = self.resolve_type(item.type, allow_bool=True)
        if tname is None:
            return
        vtype = ValueType.boolean() if tname == BOOL else ValueType.reference(tname)
        default = item.default
        value: bool | None | str
        if default is None:
            if vtype.is_bool:
                self.sink.error(
                    codes.MISSING_BOOL_DEFAULT,
                    f"bool property `{item.name.name}` has no default",
                    item.name.span,
                    "needs `= True` or `= False`",
                    help=f"write `property(bool) {item.name.name} = False;`",
                )
            value = False if vtype.is_bool else None
        elif isinstance(default, ast.Literal):
            if vtype.is_bool and not default.is_bool:
                self.sink.error(codes.TYPE_MISMATCH, f"a bool property cannot default to `{default.value}`", default.span,
                                "expected `True` or `False`")
                value = False
            elif not vtype.is_bool and default.is_bool:
                self.sink.error(codes.TYPE_MISMATCH, f"a reference to `{tname}` cannot default to `{default.value}`",
                                default.span, f"expected `None` or an object of type `{tname}`")
                value = None
            else:
                value = {"True": True, "False": False, "None": None}[default.value]
        else:
            if vtype.is_bool:
                self.sink.error(codes.TYPE_MISMATCH, "a bool property cannot default to an object", default.span,
                                "expected `True` or `False`", help=literal_hint(default))
                value = False
            else:
                value = default.text()  # the text, for the IR; the path is resolved per object (objects.py)
                draft.object_defaults[item.name.name] = default
        info = PropertyInfo(item.name.name, vtype, value, draft.name, item.name.span, doc)
        draft.own_properties.append(info)
        self._member_decl(draft, item, "property", property_detail(item), doc)

    def subobject(self, draft: TypeDraft, item: ast.ObjectDecl | ast.GroupDecl, module: ast.Module, doc: str | None) -> None:
        is_group = isinstance(item, ast.GroupDecl)
        size = None
        if is_group:
            size = item.size.value
            if size <= 0:
                self.sink.error(codes.ZERO_SIZE_GROUP, f"group `{item.name.name}` has no members", item.size.span,
                                "a group needs at least one member",
                                help=f"write `group {item.name.name}(…) [1]` or more, or `object {item.name.name}(…)` for a single sub-object")
                size = 1
                self.invalid_groups.add((draft.name, item.name.name))
            elif size > 100_000:
                self.sink.error(codes.SYNTAX_BAD_INTEGER, f"group `{item.name.name}` is too large", item.size.span,
                                "at most 100000 members")
                size = 1
                self.invalid_groups.add((draft.name, item.name.name))
        declared = self.resolve_type(item.type, allow_bool=False) if item.type is not None else OBJECT
        if declared is None:
            declared = ERROR_TYPE
        has_members = any(not isinstance(m, ast.Assign) for m in item.body.items)
        tname = declared
        if item.type is None or has_members:
            # an inline type, or an extension of the declared type for this slot only
            tname = f"{draft.name}.{item.name.name}"  # "Robot.arm", "<world>.bench": never a declared name
            assert tname not in self.drafts, tname
            anon = TypeDraft(tname, None if declared == OBJECT else declared, True, item, item.body, module)
            self.drafts[tname] = anon
            self.members(anon, item.body, module)
            anon.own_assignments = []  # body assignments belong to the slot, below
        slot_assigns = [m for m in item.body.items if isinstance(m, ast.Assign)]
        if slot_assigns:
            draft.slot_assignments[item.name.name] = slot_assigns
        info = SubObjectInfo(item.name.name, tname, size, draft.name, item.name.span, doc)
        draft.own_subobjects.append(info)
        type_text = f"({item.type.name})" if item.type is not None else ""
        kind = "group" if is_group else "object"
        detail = f"{kind} {item.name.name}{type_text}" + (f" [{size}]" if is_group else "")
        self._member_decl(draft, item, kind, detail, doc)

    def _member_decl(self, draft: TypeDraft, item, kind: str, detail: str, doc: str | None) -> None:
        container = None if draft.name == WORLD_TYPE else draft.name
        entry = self.index.decl(Decl(kind, item.name.name, item.name.span, item.span, detail, container, doc))
        self.member_decls[(draft.name, item.name.name)] = entry

    def world_members(self, world: TypeDraft, items: list[tuple[ast.Module, ast.Node]]) -> None:
        seen: dict[str, ast.Node] = {}
        for module, item in items:
            if isinstance(item, ast.Assign):
                world.own_assignments.append(item)
                continue
            name = item.name.name
            if name in seen:
                self.sink.error(
                    codes.DUPLICATE_DECLARATION,
                    f"`{name}` is declared twice",
                    item.name.span,
                    "declared again here",
                    secondary=[Label(seen[name].span, "first declared here")],
                )
                continue
            seen[name] = item.name
            doc = ast.doc_comment(module, item)
            if isinstance(item, ast.PropertyDecl):
                self.property(world, item, doc)
            else:
                self.subobject(world, item, module, doc)


def literal_hint(path: ast.Node) -> str | None:
    """`true` for `True` and the like: a name that is a literal in the wrong case."""
    if isinstance(path, ast.Path) and len(path.segments) == 1 and path.segments[0].index is None:
        name = path.segments[0].name.name
        for literal in ("True", "False", "None"):
            if name.lower() == literal.lower():
                return f"did you mean `{literal}`? (the literals are `True`, `False` and `None`)"
    return None


def _display(type_name: str) -> str:
    return "the top level" if type_name == WORLD_TYPE else type_name
