"""The compiler driver: one pipeline, read top to bottom.

    load    files named together, and their imports     (semantics.imports)
    parse   text → AST with spans, recovering from errors (syntax.parser)
    check   names, types, groups → typed IR              (semantics.check)
    analyse the IR: group symmetry                       (analysis)
    backend PDDL, recipes, plans                         (backends, planner)

Each stage hands an immutable value to the next; options are passed in, never
read from globals. The CLI and the language server both call `compile_*`; the
CLI reaches the back end through `emit_pddl`, `plan`, `read_plan` and `render_plan`
(the back ends are imported when first used: checking a file never loads them).
"""

from __future__ import annotations

import gc
from collections.abc import Mapping
from dataclasses import dataclass

from .analysis import analyse
from .diagnostics.diagnostic import Diagnostic, DiagnosticSink
from .diagnostics.codes import Severity
from .diagnostics.span import SourceFile
from .ir.model import Program
from .planner.request import PlanRequest
from .semantics.check import check_modules
from .semantics.imports import ParseCache, Reader, load_program, read_disk
from .semantics.index import SymbolIndex
from .syntax import ast


@dataclass(frozen=True)
class CompileResult:
    modules: tuple[ast.Module, ...]
    sources: Mapping[str, SourceFile]
    program: Program | None  # None only when nothing could be loaded
    index: SymbolIndex | None
    diagnostics: tuple[Diagnostic, ...]

    @property
    def ok(self) -> bool:
        return not any(d.severity is Severity.ERROR for d in self.diagnostics)

    @property
    def errors(self) -> tuple[Diagnostic, ...]:
        return tuple(d for d in self.diagnostics if d.severity is Severity.ERROR)


def compile_paths(paths, read: Reader = read_disk, analyse: bool = True,
                  parse_cache: ParseCache | None = None) -> CompileResult:
    """Compile the files named together as one program (e.g. a blueprint and its recipe).

    `parse_cache` (path → last parse of the file, updated in place) spares parsing the
    files whose text did not change, and parses the others incrementally (the language
    server keeps one per workspace); entries put in beforehand act as already-parsed files,
    used only if their text is what `read` returns. None: every file is parsed in full."""
    # The front end allocates many small acyclic objects (tokens, tree nodes, spans);
    # the cyclic garbage collector would rescan the growing heap again and again,
    # making compilation superlinear in the program's size. Pause it meanwhile.
    paused = gc.isenabled()
    gc.disable()
    try:
        return _compile_paths(paths, read, analyse, parse_cache)
    finally:
        if paused:
            gc.enable()


def _compile_paths(paths, read: Reader, analyse: bool, parse_cache: ParseCache | None) -> CompileResult:
    sink = DiagnosticSink()
    loaded = load_program([str(p) for p in paths], sink, read, parse_cache)
    if not loaded.modules:
        return CompileResult((), loaded.sources, None, None, sink.sorted())
    if sink.has_errors:
        # The text could not be read as a whole (syntax errors, missing imports):
        # a checked program is still built (the language server uses it), but its
        # diagnostics would mostly be echoes of what is missing, so they are not
        # reported until the file parses.
        checked = check_modules(list(loaded.modules), DiagnosticSink())
        return CompileResult(loaded.modules, loaded.sources, checked.program, checked.index, sink.sorted())
    checked = check_modules(list(loaded.modules), sink)
    if analyse and not sink.has_errors:
        sink.extend(_analyse(checked.program))
    return CompileResult(loaded.modules, loaded.sources, checked.program, checked.index, sink.sorted())


def compile_text(text: str, path: str = "<input>", overlay: Mapping[str, str] | None = None,
                 parse_cache: ParseCache | None = None) -> CompileResult:
    """Compile one document given as text (imports read from `overlay` first, then disk)."""
    files = dict(overlay or {})
    files[path] = text

    def read(p: str) -> str:
        if p in files:
            return files[p]
        return read_disk(p)

    return compile_paths([path], read=read, parse_cache=parse_cache)


def _analyse(program: Program) -> tuple[Diagnostic, ...]:
    """Warnings from the analyses of the IR (group symmetry, W0002)."""
    return tuple(analyse(program).diagnostics)


# ------------------------------------------------------------------ backend
def emit_pddl(program: Program, profile: str = "adl") -> tuple[str, str]:
    """The PDDL domain and problem texts (raises backends.pddl.PddlUnsupported when the
    profile cannot express the program)."""
    from .backends.pddl import emit_pddl as emit

    return emit(program, profile)


def plan(program: Program, request: PlanRequest = PlanRequest()):
    """A plan by the requested planner, executed against the program: (summary dict,
    steps or None), or an error message string (planner.request)."""
    from .planner.request import plan_program

    return plan_program(program, request)


def read_plan(program: Program, text: str, profile: str = "adl"):
    """An external planner's PDDL plan as ABPL steps (raises backends.pddl.PlanFileError)."""
    from .backends.pddl import read_pddl_plan

    return read_pddl_plan(program, text, profile)


def render_plan(program: Program, steps, emit: str = "recipe", header: str | None = None) -> str:
    """A plan as an ABPL recipe (deordered into a partial order) or as a PDDL plan."""
    if emit == "pddl-plan":
        from .backends.pddl import write_pddl_plan

        return write_pddl_plan(program, steps)
    from .backends.recipe import emit_recipe
    from .planner.partial_order import deorder

    return emit_recipe(program, steps, deorder(program, steps), header=header)
