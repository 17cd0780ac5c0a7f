"""The project's command lines, as the tests run them: `python -m abpl` and `python -m ikeabot`
with the interpreter running the tests, so that the suite passes from any environment
(a venv elsewhere, an installed wheel, CI) and never depends on where scripts are installed.

    from clis import ABPLC, IKEABOT, run
    run(ABPLC, "check", "blueprint.abpl")        # a CompletedProcess (text, captured)
    [*ABPLC, "plan", "x.abpl"]                    # the command as a list, for subprocess
"""

from __future__ import annotations

import subprocess
import sys

ABPLC: tuple[str, ...] = (sys.executable, "-m", "abpl")
IKEABOT: tuple[str, ...] = (sys.executable, "-m", "ikeabot")
PYTHON: str = sys.executable


def run(cli: tuple[str, ...], *args, **kwargs) -> subprocess.CompletedProcess:
    """Run `cli` with `args` (converted with str), capturing text output; kwargs go to subprocess.run."""
    kwargs.setdefault("capture_output", True)
    kwargs.setdefault("text", True)
    return subprocess.run([*cli, *map(str, args)], **kwargs)
