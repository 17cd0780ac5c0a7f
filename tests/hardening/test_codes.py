"""Every registered diagnostic code is produced by some case: the front end's by the error
cases in tests/frontend/errors (checked there, code by code), the others here, through the
command that reports them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from abpl.cli import main
from abpl.diagnostics.codes import all_codes

ROOT = Path(__file__).resolve().parents[2]
LACK = ROOT / "examples" / "lack_table"

NO_GOAL = "type A { property(bool) x = False; }\nobject a(A) {}\n"
UNSOLVABLE = NO_GOAL + "goal g(p(A)) { p.x == True; }\n"
SHORT_RECIPE = ("type A { property(bool) x = False; property(bool) y = False; }\nobject a(A) {}\n"
                "action sx(p(A)) { pre { p.x == False; } post { p.x = True; } }\n"
                "goal g(p(A)) { p.y == True; }\nstep sx(a);\n")  # executes, but the goal does not hold
SYMMETRY = ("type Leg { property(Object) at = None; } type Top { group hole(Leg) [4] {} }\n"
            "object top(Top) {} group leg(Leg) [4] {}\nleg[2].at = top.hole[1];\n")

# code → (files to write: name → text, command line with {name} for the written files)
CASES = {
    "E0603": ({}, ["check", "{tmp}/missing.abpl"]),
    "E0604": ({}, ["check", "/dev/zero"]),
    "E0405": ({"nogoal.abpl": NO_GOAL}, ["plan", "{nogoal.abpl}"]),
    "E0701": ({}, ["check", "--execute", str(LACK / "blueprint.abpl"), str(LACK / "recipe.abpl")]),
    "E0702": ({"short.abpl": SHORT_RECIPE}, ["check", "--execute", "{short.abpl}"]),
    "E0703": ({"unsolvable.abpl": UNSOLVABLE}, ["plan", "{unsolvable.abpl}"]),
    "E0704": ({"plan.txt": "(fly robot0)\n"}, [str(LACK / "blueprint.abpl"), "--plan-file", "{plan.txt}"]),
    "W0002": ({"symmetry.abpl": SYMMETRY}, ["check", "{symmetry.abpl}"]),
}


def _front_end_cases() -> set[str]:
    import sys

    sys.path.insert(0, str(ROOT))
    from tests.frontend.helpers import error_cases

    return {code for case in error_cases() for code, *_ in case.expected}


def test_every_registered_code_is_produced_by_some_case():
    registered = {c.code for c in all_codes()}
    produced = _front_end_cases() | set(CASES)
    assert registered - produced == set(), "registered but produced by no case"
    assert produced - registered == set(), "a case for a code that is not registered"


@pytest.mark.parametrize("code", sorted(CASES))
@pytest.mark.parametrize("fmt", ["text", "json"])
def test_the_case_produces_its_code(code, fmt, tmp_path, capsys):
    files, command = CASES[code]
    names = {"tmp": str(tmp_path)}
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
        names[name] = str(tmp_path / name)
    args = []
    for a in command:
        for key, value in names.items():
            a = a.replace("{" + key + "}", value)
        args.append(a)
    if fmt == "json" and "--execute" not in args:
        args.append("--format=json")
    main(args)
    out = capsys.readouterr()
    if fmt == "json" and "--execute" not in args:
        assert code in {d["code"] for d in json.loads(out.out)["diagnostics"]}, out
    else:
        assert f"[{code}]" in out.err + out.out, out
