"""`make demo`: the IkeaBot pipeline on the Lack table, one command after another.

Each stage is the command a user would type; its output is shown as it is.
    1. check Listings 2 and 3 of the paper (the blueprint and its recipe)
    2. preplan: deduce the assembly from the parts and holes (Listing 1)
    3. check the generated blueprint and plan it (native planner)
    4. emit PDDL for external planners and the recipe (Listing 3 syntax)
    5. execute the paper's recipe: it fails where the paper's robots hand a leg over
    6. dispatch a correct recipe on the robot team, then simulate it in MuJoCo
"""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
OUT = ROOT / "out" / "demo"


def run(title: str, *argv: str, expect_fail: bool = False) -> int:
    print(f"\n=== {title}\n$ {' '.join(shlex.quote(a) for a in argv)}", flush=True)
    exe = str(BIN / argv[0]) if (BIN / argv[0]).exists() else argv[0]
    code = subprocess.call([exe, *argv[1:]], cwd=ROOT)
    status = "failed as expected" if (expect_fail and code != 0) else ("ok" if code == 0 else f"exit {code}")
    print(f"--- {status}", flush=True)
    return code


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    lack = "examples/lack_table"
    out = os.path.relpath(OUT, ROOT)
    failures = 0
    failures += run("Listings 2 and 3 of the paper check clean", "abplc", "check", f"{lack}/blueprint.abpl", f"{lack}/recipe.abpl") != 0
    failures += run("Geometric preplanning from Listing 1", "ikeabot", "preplan", f"{lack}/parts.yaml", "-o", f"{out}/lack") != 0
    failures += run("The generated blueprint checks clean", "abplc", "check", f"{out}/lack/blueprint.abpl") != 0
    failures += run("Native planner on the generated blueprint", "abplc", "plan", f"{out}/lack/blueprint.abpl") != 0
    failures += run("Native planner on Listing 2, as a recipe", "abplc", "plan", f"{lack}/blueprint.abpl", "--emit", "recipe", "-o", f"{out}/lack_recipe.abpl") != 0
    failures += run("PDDL for Fast Downward, FF and pyperplan", "abplc", f"{lack}/blueprint.abpl", "--emit", "pddl", "-o", f"{out}/pddl") != 0
    run("Executing Listing 3 against Listing 2 (no hand-off action: must fail)", "abplc", "check", "--execute",
        f"{lack}/blueprint.abpl", f"{lack}/recipe.abpl", expect_fail=True)
    failures += run("Dispatching the planned recipe on the team", "ikeabot", "dispatch", f"{lack}/blueprint.abpl", f"{out}/lack_recipe.abpl") != 0
    failures += run("Simulating it in MuJoCo", "ikeabot", "simulate", f"{lack}/blueprint.abpl", f"{out}/lack_recipe.abpl",
                    "--assembly", f"{out}/lack/assembly.json") != 0
    print(f"\ndemo finished: {failures} stage{'s' if failures != 1 else ''} failed; outputs in {out}/")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
