"""The driver and the command line: `abpl.cli.main([...])` in process, and `python -m abpl` as a subprocess."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from abpl.cli import main
from abpl.driver import compile_paths, compile_text

from clis import ABPLC

from .helpers import ERRORS, EXAMPLES, ROOT, rel

BLUEPRINT = rel(EXAMPLES / "blueprint.abpl")
RECIPE = rel(EXAMPLES / "recipe.abpl")


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


# ----------------------------------------------------------------------- driver
def test_compile_paths_blueprint_and_recipe_together():
    result = compile_paths([BLUEPRINT, RECIPE])
    assert result.ok and [m.path for m in result.modules] == [BLUEPRINT, RECIPE]
    assert len(result.program.steps) == 9 and set(result.sources) == {BLUEPRINT, RECIPE}


def test_recipe_alone_reports_unknown_actions():
    result = compile_paths([RECIPE])
    assert not result.ok and {d.code.code for d in result.diagnostics} == {"E0106"}


def test_compile_text_reads_imports_from_the_overlay_first():
    result = compile_text('import "parts.abpl";\nobject leg(Leg) {}\n', "dir/main.abpl",
                          overlay={os.path.normpath("dir/parts.abpl"): "type Leg {}\n"})
    assert result.ok, result.diagnostics
    assert [m.path for m in result.modules][-1] == "dir/main.abpl"


def test_each_file_is_loaded_once():
    text = 'import assembly;\nimport assembly;\ntype Table : Part {}\n'
    result = compile_text(text, "t.abpl")
    assert result.ok and len(result.modules) == 2


def test_unreadable_file():
    result = compile_paths(["no/such/file.abpl"])
    assert [d.code.code for d in result.diagnostics] == ["E0603"]
    assert result.program is None


def test_diagnostics_are_sorted_and_deduplicated():
    text = "type T { property(bool) a; property(bool) b; }\ntype T {}\n"
    result = compile_text(text, "t.abpl")
    keys = [d.sort_key() for d in result.diagnostics]
    assert keys == sorted(keys) and len(set(keys)) == len(keys) == 3


# ------------------------------------------------------------------ in process
def test_cli_check_ok(capsys):
    assert main(["check", BLUEPRINT, RECIPE]) == 0
    err = capsys.readouterr().err
    assert err.startswith("ok: 2 files, 6 types, 17 objects, 11 state variables, 3 actions, 1 goal, 9 steps")


def test_cli_check_errors_text(capsys):
    path = rel(ERRORS / "unknown_member_did_you_mean.abpl")
    assert main(["check", path, "--color", "never"]) == 1
    err = capsys.readouterr().err
    assert f"{path}:4:34: error[E0103]: no member `holdng` in type `Arm`" in err
    assert "= help: did you mean `holding`?" in err and err.rstrip().endswith("1 error found")


def test_cli_check_errors_json(capsys):
    path = rel(ERRORS / "several_semantic_errors.abpl")
    assert main(["check", path, "--format", "json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["errors"] == 5 and data["warnings"] == 0
    first = data["diagnostics"][0]
    assert first["code"] == "E0103" and first["primary"]["span"]["line"] == 10 and first["primary"]["span"]["column"] == 15


def test_cli_check_json_when_clean(capsys):
    assert main(["check", BLUEPRINT, "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"diagnostics": [], "errors": 0, "warnings": 0}


def test_cli_emit_ast_and_ir(capsys):
    assert main([BLUEPRINT, "--emit", "ast"]) == 0
    ast_dump = json.loads(capsys.readouterr().out)
    assert ast_dump[0]["node"] == "Module" and ast_dump[0]["path"] == BLUEPRINT
    assert main([BLUEPRINT, RECIPE, "--emit", "ir"]) == 0
    ir = json.loads(capsys.readouterr().out)
    assert ir["_kind"] == "Program" and len(ir["steps"]) == 9


def test_cli_emit_to_a_file(tmp_path, capsys):
    out = tmp_path / "ir.json"
    assert main([BLUEPRINT, "--emit", "ir", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["_kind"] == "Program"
    assert capsys.readouterr().out == ""


def test_cli_emit_refuses_programs_with_errors(capsys):
    assert main([rel(ERRORS / "duplicate_type.abpl"), "--emit", "ir"]) == 1
    captured = capsys.readouterr()
    assert captured.out == "" and "E0104" in captured.err


def test_cli_bad_command_lines(capsys):
    assert main([]) == 2
    assert main(["check"]) == 2
    assert main([BLUEPRINT, "--emit", "nonsense"]) == 2
    assert main(["check", BLUEPRINT, "--format", "xml"]) == 2
    capsys.readouterr()


def test_cli_explain(capsys):
    assert main(["explain"]) == 0
    listing = capsys.readouterr().out
    assert "E0103" in listing and "E0602" in listing
    assert main(["explain", "e0202"]) == 0
    assert "bool property without a default" in capsys.readouterr().out
    assert main(["explain", "E9999"]) == 2


def test_cli_unreadable_file(capsys):
    assert main(["check", "missing.abpl"]) == 1
    assert "error[E0603]: cannot read `missing.abpl`" in capsys.readouterr().err


def test_cli_execute_with_a_broken_executor_is_an_internal_error(monkeypatch, capsys):
    # the executor is part of the package: a failing import is a bug, reported as one (not a usage error)
    monkeypatch.setitem(sys.modules, "abpl.planner.validate", None)
    assert main(["check", BLUEPRINT, RECIPE, "--execute"]) == 3
    err = capsys.readouterr().err
    assert "internal compiler error" in err and "Traceback" not in err


def test_cli_internal_errors_exit_3(monkeypatch, capsys):
    import abpl.commands.common as common

    def boom(paths, *a, **k):
        raise RuntimeError("simulated bug")

    monkeypatch.setattr(common, "compile_paths", boom)
    assert main(["check", BLUEPRINT]) == 3
    err = capsys.readouterr().err
    assert "internal compiler error: RuntimeError: simulated bug" in err and "Traceback" not in err


# ------------------------------------------------------------------ subprocess
def _abplc(*args, env=None):
    return subprocess.run([*ABPLC, *args], cwd=ROOT, capture_output=True, text=True, env=env, timeout=60)


def test_abplc_subprocess_exit_codes():
    ok = _abplc("check", BLUEPRINT, RECIPE)
    assert ok.returncode == 0 and ok.stderr.startswith("ok:")
    bad = _abplc("check", rel(ERRORS / "syntax_several_errors.abpl"), "--color", "never")
    assert bad.returncode == 1 and bad.stderr.count("error[E0") == 4 and bad.stdout == ""
    usage = _abplc("check", "--no-such-option", BLUEPRINT)
    assert usage.returncode == 2


def test_abplc_color():
    colored = _abplc("check", rel(ERRORS / "duplicate_type.abpl"), "--color", "always")
    assert "\x1b[1;31merror[E0104]" in colored.stderr
    plain = _abplc("check", rel(ERRORS / "duplicate_type.abpl"))  # not a terminal: no colour by default
    assert "\x1b[" not in plain.stderr


def test_ir_dump_is_identical_across_hash_seeds():
    dumps = set()
    for seed in ("0", "1", "12345", "random"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        proc = _abplc(BLUEPRINT, RECIPE, "--emit", "ir", env=env)
        assert proc.returncode == 0, proc.stderr
        ast_proc = _abplc(BLUEPRINT, "--emit", "ast", env=env)
        dumps.add((proc.stdout, ast_proc.stdout))
    assert len(dumps) == 1


def test_diagnostics_identical_across_hash_seeds():
    outs = set()
    for seed in ("0", "7", "999"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        proc = _abplc("check", rel(ERRORS / "several_semantic_errors.abpl"), "--format", "json", env=env)
        outs.add(proc.stdout)
    assert len(outs) == 1


def test_file_that_is_not_utf8(tmp_path):
    path = tmp_path / "latin1.abpl"
    path.write_bytes("type Pi\xe8ce {}\n".encode("latin-1"))
    (d,) = compile_paths([str(path)]).diagnostics
    assert d.code.code == "E0603" and "not UTF-8 text: byte 0xe8" in d.message
    assert (d.span.line, d.span.col) == (1, 8)  # at the byte itself


def test_directory_named_as_a_file(capsys):
    assert main(["check", "examples"]) == 1
    assert "E0603" in capsys.readouterr().err
