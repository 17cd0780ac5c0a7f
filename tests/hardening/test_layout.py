"""The package layout (issue #13, item 6) stays as it is: imports run one way only.

- the analyses of the IR (abpl/analysis) never import the planner, the back ends, the
  driver, the commands or the language server;
- the language server (abpl/lsp) never imports the commands (the CLI);
- nothing under abpl/ imports ikeabot (the robot side builds on the compiler, not back);
- the commands reach the back ends through abpl.driver: of the planner they import only
  the planning request and the plan executor, of the back ends only their error types.

Imports are read from the source (every `import` and `from … import`, also inside
functions), so a lazy import cannot hide a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ABPL = ROOT / "abpl"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path: Path) -> list[tuple[str, tuple[str, ...], int]]:
    """(imported module, names imported from it, line) for every import in the file."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out.extend((a.name, (), node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            names = tuple(a.name for a in node.names)
            out.append((target, names, node.lineno))
            # `from . import x` imports the module x of that package
            out.extend((f"{target}.{n}", (), node.lineno) for n in names if not node.module)
    return out


def modules_under(folder: Path) -> list[Path]:
    return sorted(folder.rglob("*.py"))


def offending(folder: Path, forbidden: tuple[str, ...]) -> list[str]:
    bad = []
    for path in modules_under(folder):
        for target, _, line in imports(path):
            if any(target == f or target.startswith(f + ".") for f in forbidden):
                bad.append(f"{path.relative_to(ROOT)}:{line}: imports {target}")
    return bad


def test_the_import_reader_resolves_relative_imports(tmp_path):
    """The reader itself: a relative import inside a function is found and resolved."""
    pkg = ABPL / "analysis" / "symmetry" / "canonical.py"
    found = {t for t, _, _ in imports(pkg)}
    assert "abpl.analysis.structure" in found and "abpl.analysis.symmetry.cells" in found
    assert "abpl.ir.model" in found


@pytest.mark.parametrize("folder,forbidden", [
    ("analysis", ("abpl.planner", "abpl.backends", "abpl.driver", "abpl.commands", "abpl.lsp", "abpl.cli")),
    ("lsp", ("abpl.commands", "abpl.cli")),
    (".", ("ikeabot",)),
])
def test_imports_run_one_way(folder, forbidden):
    assert offending(ABPL / folder, forbidden) == []


def test_the_guard_sees_a_forbidden_import(tmp_path, monkeypatch):
    """A module that breaks a rule is reported (the rules are not vacuous)."""
    fake = tmp_path / "abpl" / "analysis"
    fake.mkdir(parents=True)
    (fake / "bad.py").write_text("def f():\n    from ..planner.search import search\n")
    monkeypatch.setitem(globals(), "ROOT", tmp_path)
    assert offending(fake, ("abpl.planner",)) == ["abpl/analysis/bad.py:2: imports abpl.planner.search"]


ALLOWED_FROM_COMMANDS = {
    "abpl.planner.request": None,  # the planning request (what `plan` asks of driver.plan)
    "abpl.planner.validate": None,  # the plan executor (`check --execute`, `--plan-file`)
    "abpl.backends.pddl": {"PddlUnsupported", "PlanFileError"},  # the back end's error types
}


def test_the_commands_reach_the_back_ends_through_the_driver():
    bad = []
    for path in modules_under(ABPL / "commands"):
        for target, names, line in imports(path):
            if not (target.startswith("abpl.planner") or target.startswith("abpl.backends")):
                continue
            allowed = ALLOWED_FROM_COMMANDS.get(target, ())
            if allowed is None or (allowed and set(names) <= allowed):
                continue
            bad.append(f"{path.relative_to(ROOT)}:{line}: imports {target} ({', '.join(names)})")
    assert bad == []


def test_the_driver_has_every_stage():
    """Every stage of the pipeline is one call from abpl.driver."""
    from abpl import driver

    for stage in ("compile_paths", "compile_text", "emit_pddl", "plan", "read_plan", "render_plan"):
        assert callable(getattr(driver, stage)), stage
