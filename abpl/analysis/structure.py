"""The fixed object tree of a program, precomputed for fast lookups.

Everything here depends on the IR only (never on the planner). `Structure`
answers: which slot of which parent holds an object, which object a path
walked from an object reaches (and back), which group instances exist, and
the variables of every object's subtree laid out by relative path, so that
two members of one group can be matched position by position.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..ir.model import Program


@dataclass(frozen=True)
class GroupInstance:
    """One declared group of one concrete owner: `owner.name[0..n-1]`."""

    owner: int
    name: str
    members: tuple[int, ...]


@dataclass(frozen=True)
class Structure:
    slot: tuple  # obj -> (parent, member name, is_group) or None for the world
    instances: tuple[GroupInstance, ...]  # outer groups first (declaration order)
    instance_of: tuple  # obj -> index into instances, or None when not a group member
    layout: tuple  # obj -> tuple of descendants (self first) in a fixed relative order
    vars_of: tuple  # obj -> tuple of (prop, var id) of the object itself
    role: tuple  # obj -> its path with group indices removed ("leg[].hole")
    fixed: tuple  # obj -> {member name: child} for its fixed single sub-objects
    groups: tuple  # obj -> {group name: members}

    @staticmethod
    def of(program: Program) -> "Structure":
        n = len(program.objects)
        slot: list = [None] * n
        for obj in program.objects:
            for m in obj.members:
                for child in m.objects:
                    slot[child] = (obj.id, m.name, m.is_group)
        instances: list[GroupInstance] = []
        instance_of: list = [None] * n
        for obj in program.objects:  # objects are numbered depth first: owners precede members
            for m in obj.members:
                if m.is_group:
                    for child in m.objects:
                        instance_of[child] = len(instances)
                    instances.append(GroupInstance(obj.id, m.name, m.objects))
        layout: list = [()] * n
        for obj in reversed(program.objects):
            out = [obj.id]
            for m in obj.members:
                for child in m.objects:
                    out.extend(layout[child])
            layout[obj.id] = tuple(out)
        vars_of = tuple(
            tuple((p, program.var_of(o.id, p)) for p in o.properties) for o in program.objects
        )
        role: list = [""] * n
        for obj in program.objects[1:]:
            parent, name, is_group = slot[obj.id]
            base = role[parent]
            step = name + ("[]" if is_group else "")
            role[obj.id] = f"{base}.{step}" if base else step
        fixed = tuple({m.name: m.objects[0] for m in o.members if not m.is_group} for o in program.objects)
        groups = tuple({m.name: m.objects for m in o.members if m.is_group} for o in program.objects)
        return Structure(tuple(slot), tuple(instances), tuple(instance_of), tuple(layout), vars_of,
                         tuple(role), fixed, groups)

    def up(self, obj: int, path: tuple[str, ...]) -> int | None:
        """The object X with X.path == obj (walking fixed sub-objects), or None."""
        for name in reversed(path):
            s = self.slot[obj]
            if s is None or s[1] != name or s[2]:
                return None
            obj = s[0]
        return obj

    def down(self, obj: int, path: tuple[str, ...]) -> int | None:
        for name in path:
            obj = self.fixed[obj].get(name)
            if obj is None:
                return None
        return obj
