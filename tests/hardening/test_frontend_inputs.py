"""`abplc` on hostile inputs: no depth of nesting, line length, encoding or size makes an
internal error, unbounded output or unbounded memory."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from abpl.cli import main
from abpl.driver import compile_paths, compile_text
from abpl.syntax.parser import MAX_NESTING
from clis import ABPLC, run

ROOT = Path(__file__).resolve().parents[2]
LACK = ROOT / "examples" / "lack_table"


def nested(depth: int, closed: bool = True) -> str:
    opening = "object a0 {" + "".join(f" object a{i} {{" for i in range(1, depth))
    return "type T {}\n" + opening + (" property(bool) p = True;" + " }" * depth if closed else "") + "\n"


@pytest.mark.parametrize("depth", [MAX_NESTING, MAX_NESTING + 1, 300, 5000])
@pytest.mark.parametrize("closed", [True, False])
def test_no_depth_of_nesting_is_an_internal_error(tmp_path, capsys, depth, closed):
    path = tmp_path / "deep.abpl"
    path.write_text(nested(depth, closed))
    code = main(["check", str(path)])
    err = capsys.readouterr().err
    assert "internal compiler error" not in err
    codes = {d.code.code for d in compile_paths([str(path)]).diagnostics}
    if depth > MAX_NESTING:
        assert code == 1 and "E0008" in codes
    elif closed:
        assert code == 0, err
    else:
        assert code == 1 and codes == {"E0003"}


def test_deep_nesting_in_the_language_server_path_and_formatter():
    from abpl.syntax.format import format_source

    text = nested(2000)
    assert "E0008" in {d.code.code for d in compile_text(text, "deep.abpl").diagnostics}
    assert format_source(text).text is None  # not formatted, and no RecursionError


def test_a_diagnostic_on_a_very_long_line_shows_a_window(tmp_path, capsys):
    path = tmp_path / "long.abpl"
    line = "object a(A) { " + "x = True; " * 12_000 + "y = True; }"
    path.write_text("type A { property(bool) x = True; }\n" + line + "\n")
    assert main(["check", str(path)]) == 1
    err = capsys.readouterr().err
    assert "no member `y`" in err
    assert len(err) < 2_000, len(err)  # was twice the line's length (126 KB of source: 567 MB of output)
    shown = [l for l in err.splitlines() if l.startswith("2 | ")][0]
    assert shown.startswith("2 | ...") and "y = True; }" in shown


def test_max_errors_caps_what_is_printed_and_counts_the_rest(tmp_path, capsys):
    path = tmp_path / "many.abpl"
    path.write_text("type A { property(bool) x = True; }\n" + "".join(f"object o{i}(A) {{ y = True; }}\n" for i in range(30)))
    assert main(["check", str(path), "--max-errors", "5"]) == 1
    err = capsys.readouterr().err
    assert err.count("error[E0103]") == 5
    assert "... and 25 more (25 errors) not shown" in err
    assert "30 errors found" in err
    assert main(["check", str(path), "--max-errors", "0"]) == 1
    assert capsys.readouterr().err.count("error[E0103]") == 30
    assert main(["check", str(path)]) == 1  # the default caps too
    assert capsys.readouterr().err.count("error[E0103]") == 30  # (50 by default)
    assert main(["check", str(path), "--max-errors", "-1"]) == 2


def test_a_byte_order_mark_is_accepted(tmp_path, capsys):
    path = tmp_path / "bom.abpl"
    from abpl.syntax.format import format_source

    canonical = format_source((LACK / "blueprint.abpl").read_text(encoding="utf-8")).text
    path.write_bytes(b"\xef\xbb\xbf" + canonical.encode("utf-8"))
    assert main(["check", str(path)]) == 0, capsys.readouterr().err
    assert main(["fmt", "--check", str(path)]) == 0, capsys.readouterr()


def test_fmt_keeps_a_byte_order_mark(tmp_path, capsys):
    path = tmp_path / "bom.abpl"
    path.write_bytes(b"\xef\xbb\xbftype A {   }\n")
    assert main(["fmt", str(path)]) == 0
    assert path.read_bytes() == b"\xef\xbb\xbftype A {}\n"


def test_a_byte_that_is_not_utf8_is_reported_at_its_line_and_column(tmp_path, capsys):
    path = tmp_path / "latin1.abpl"
    path.write_bytes(b"type A {}\n// caf\xe9\ntype B {}\n")
    assert main(["check", str(path)]) == 1
    err = capsys.readouterr().err
    assert f"{path}:2:7: error[E0603]" in err and "0xe9" in err
    assert "// caf" in err  # the line is shown
    assert main(["fmt", "--check", str(path)]) == 1
    assert f"{path}:2:7: error[E0603]" in capsys.readouterr().err


def test_an_import_that_is_not_utf8_is_reported_in_the_imported_file(tmp_path, capsys):
    (tmp_path / "parts.abpl").write_bytes(b"type A {}\ntype B\xff {}\n")
    (tmp_path / "main.abpl").write_text('import "parts.abpl";\n')
    assert main(["check", str(tmp_path / "main.abpl")]) == 1
    assert f"{tmp_path / 'parts.abpl'}:2:7: error[E0603]" in capsys.readouterr().err


def test_dev_zero_is_refused_at_the_size_limit():
    p = run(ABPLC, "check", "/dev/zero", timeout=120)
    assert p.returncode == 1, p.stderr
    assert "error[E0604]" in p.stderr and "larger than" in p.stderr


def test_fmt_dev_zero_is_refused_too():
    p = run(ABPLC, "fmt", "--check", "/dev/zero", timeout=120)
    assert p.returncode == 1 and "E0604" in p.stderr, p.stderr


def test_a_directory_is_said_to_be_one(tmp_path, capsys):
    assert main(["check", str(tmp_path)]) == 1
    assert "is a directory" in capsys.readouterr().err


def test_json_output_even_for_an_internal_error(tmp_path, capsys, monkeypatch):
    from abpl.commands import common

    def broken(*args, **kwargs):
        raise RuntimeError("simulated bug")

    monkeypatch.setattr(common, "compile_paths", broken)
    assert main(["check", str(LACK / "blueprint.abpl"), "--format", "json"]) == 3
    out = json.loads(capsys.readouterr().out)
    assert out["internal_error"] == {"exception": "RuntimeError", "message": "simulated bug"}
    assert main([str(LACK / "blueprint.abpl"), "--format=json"]) == 3
    assert json.loads(capsys.readouterr().out)["internal_error"]["message"] == "simulated bug"


def test_unterminated_string_says_so(capsys):
    result = compile_text('import "assembly;\ntype A {}\n', "x.abpl")
    assert [d.code.code for d in result.diagnostics if d.code.code.startswith("E00")] == ["E0007"]


def test_a_byte_order_mark_in_a_text_given_directly_is_accepted():
    # the language server passes the editor's text as it is
    result = compile_text("\ufefftype A {}\nobject a(A) {}\n", "bom.abpl")
    assert result.ok and not result.diagnostics


def test_an_import_path_with_a_nul_character(tmp_path):
    result = compile_text('import "a\x00b.abpl";\n', str(tmp_path / "x.abpl"))
    assert [d.code.code for d in result.diagnostics] == ["E0601"]
    assert "NUL" in result.diagnostics[0].message
