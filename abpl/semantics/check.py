"""Semantic analysis: from the parsed modules of one program to the typed IR.

    types   → the type table (declared and inline types, members, defaults)
    objects → every concrete object and the initial state
    actions → action and goal schemas (parameters, symbols, conditions, effects)
    recipe  → recipe steps checked against actions and objects
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from ..diagnostics import codes
from ..diagnostics.diagnostic import DiagnosticSink, Label
from ..ir.model import Program
from ..syntax import ast
from .actions import check_action, check_goal, schema_detail
from .index import Decl, IndexBuilder, SymbolIndex
from .objects import instantiate
from .recipe import check_steps
from .types import ERROR_TYPE, build_types


@dataclass(frozen=True)
class Checked:
    program: Program
    index: SymbolIndex


def check_modules(modules: list[ast.Module], sink: DiagnosticSink) -> Checked:
    index = IndexBuilder()
    type_decls, world_items, action_decls, goal_decls, step_decls = [], [], [], [], []
    for module in modules:
        for item in module.items:
            if isinstance(item, ast.TypeDecl):
                type_decls.append((module, item))
            elif isinstance(item, (ast.ObjectDecl, ast.GroupDecl, ast.PropertyDecl, ast.Assign)):
                world_items.append((module, item))
            elif isinstance(item, ast.ActionDecl):
                action_decls.append((module, item))
            elif isinstance(item, ast.GoalDecl):
                goal_decls.append((module, item))
            elif isinstance(item, ast.StepDecl):
                step_decls.append((module, item))

    table = build_types(type_decls, world_items, sink, index)
    world = instantiate(table, sink, index)
    # objects of each type, subtypes included (for the sizes of group parameters)
    type_counts: Counter = Counter()
    for t, n in Counter(o.type for o in world.objects[1:]).items():
        for ancestor in table.types[t].ancestors:
            type_counts[ancestor] += n

    def available(type_name: str) -> int | None:
        if not type_counts:
            return None  # a library (no objects at all): group parameters are checked where it is used
        return type_counts[type_name]

    def declare(kind: str, items, check) -> tuple[list, dict[str, Decl]]:
        """Check each action (or goal); a second declaration of a name is an error."""
        checked, entries = [], {}
        for module, decl in items:
            name = decl.name.name
            if name in entries:
                sink.error(codes.DUPLICATE_DECLARATION, f"{kind} `{name}` is declared twice", decl.name.span,
                           "declared again here", secondary=[Label(entries[name].span, "first declared here")])
                continue
            entries[name] = index.decl(Decl(kind, name, decl.name.span, decl.span, schema_detail(decl), None,
                                            ast.doc_comment(module, decl)))
            checked.append(check(table, module, decl, sink, index, available))
        return checked, entries

    actions, decls = declare("action", action_decls, check_action)
    goals, _ = declare("goal", goal_decls, check_goal)

    files = tuple(m.path for m in modules)
    types = tuple(t for t in table.types.values() if t.name != ERROR_TYPE or sink.has_errors)
    program = Program(types, world.objects, world.variables, tuple(actions), tuple(goals), (), files)
    steps = check_steps(program, table, step_decls, decls, sink, index)
    if steps:
        program = Program(program.types, program.objects, program.variables, program.actions, program.goals, steps, files)
    return Checked(program, index.build())
