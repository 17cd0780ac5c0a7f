"""Running external planners on the emitted PDDL: Fast Downward (pip up-fast-downward) and pyperplan.

Each run goes to a fresh temporary directory, with a wall-clock timeout; the
result carries the plan text (or None), the time and why it stopped.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

FD_ALIASES = {"lama-first": ["--alias", "lama-first"], "seq-opt-lmcut": ["--alias", "seq-opt-lmcut"],
              "seq-opt-blind": ["--search", "astar(blind())"]}
# LM-cut does not support axioms (Fast Downward exits 34): an optimal run on a domain with
# derived predicates is A* with the blind heuristic, which does and is as exact
AXIOM_FALLBACK = {"seq-opt-lmcut": "seq-opt-blind"}


@dataclass(frozen=True)
class ExternalResult:
    planner: str
    status: str  # "solved" | "unsolvable" | "timeout" | "error"
    plan_text: str | None
    time_s: float
    message: str = ""


def fast_downward_script() -> Path | None:
    """The driver script shipped inside the up-fast-downward wheel."""
    try:
        import up_fast_downward
    except ImportError:
        return None
    path = Path(up_fast_downward.__file__).parent / "downward" / "fast-downward.py"
    return path if path.exists() else None


def _run(cmd: list[str], cwd: str, timeout: float | None) -> tuple[int | None, str, float]:
    """Run in a session of its own, so that a timeout ends the planner's children too
    (Fast Downward's driver starts the translator and the search as subprocesses)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out or "", time.perf_counter() - t0
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        out, _ = proc.communicate()
        return None, out or "", time.perf_counter() - t0


def run_fast_downward(domain: str, problem: str, alias: str = "lama-first",
                      timeout: float | None = 60.0, memory_mb: int | None = None) -> ExternalResult:
    script = fast_downward_script()
    if ":derived-predicates" in domain:
        alias = AXIOM_FALLBACK.get(alias, alias)
    name = f"fd:{alias}"
    if script is None:
        return ExternalResult(name, "error", None, 0.0, "up-fast-downward is not installed")
    with tempfile.TemporaryDirectory(prefix="abpl-fd-") as tmp:
        Path(tmp, "domain.pddl").write_text(domain)
        Path(tmp, "problem.pddl").write_text(problem)
        cmd = [sys.executable, str(script), "--plan-file", "plan"]
        if memory_mb:
            cmd += ["--overall-memory-limit", f"{memory_mb}M"]
        opts = FD_ALIASES[alias]  # an alias precedes the input files, a --search follows them
        cmd += opts + ["domain.pddl", "problem.pddl"] if opts[0] == "--alias" else ["domain.pddl", "problem.pddl"] + opts
        rc, out, dt = _run(cmd, tmp, timeout)
        if rc is None:
            return ExternalResult(name, "timeout", None, dt, f"no plan within {timeout:g} s")
        plan = Path(tmp, "plan")
        if rc == 0 and plan.exists():
            return ExternalResult(name, "solved", plan.read_text(), dt)
        if rc in (11, 12):
            return ExternalResult(name, "unsolvable", None, dt, "Fast Downward proved the task unsolvable")
        return ExternalResult(name, "error", None, dt, f"exit code {rc}: {out.strip().splitlines()[-1] if out.strip() else ''}")


def run_pyperplan(domain: str, problem: str, search: str = "gbf", heuristic: str = "hff",
                  timeout: float | None = 60.0) -> ExternalResult:
    name = f"pyperplan:{search}-{heuristic}"
    with tempfile.TemporaryDirectory(prefix="abpl-pyperplan-") as tmp:
        d, p = Path(tmp, "domain.pddl"), Path(tmp, "problem.pddl")
        d.write_text(domain)
        p.write_text(problem)
        cmd = [sys.executable, "-m", "pyperplan", "-s", search, "-H", heuristic, str(d), str(p)]
        rc, out, dt = _run(cmd, tmp, timeout)
        if rc is None:
            return ExternalResult(name, "timeout", None, dt, f"no plan within {timeout:g} s")
        soln = Path(str(p) + ".soln")
        if rc == 0 and soln.exists():
            return ExternalResult(name, "solved", soln.read_text(), dt)
        if rc == 0:
            return ExternalResult(name, "unsolvable", None, dt, "pyperplan found no plan")
        return ExternalResult(name, "error", None, dt, f"exit code {rc}: {out.strip().splitlines()[-1] if out.strip() else ''}")


def planner_env_ok() -> bool:
    return fast_downward_script() is not None and os.access(sys.executable, os.X_OK)


def plan_with_pddl_planner(program, planner: str, optimal: bool, time_limit: float | None,
                           memory_limit_mb: float | None):
    """The external-planner pipeline: emit PDDL (Fast Downward: the adl profile, pyperplan:
    strips), run the planner, read its plan back as ABPL steps.

    Returns (summary dict, steps or None), or an error message string when the program
    cannot be put to that planner or its plan cannot be read."""
    from ..backends.pddl import PddlUnsupported, PlanFileError, emit_pddl, read_pddl_plan

    profile = "adl" if planner == "fd" else "strips"
    try:
        domain, problem = emit_pddl(program, profile)
    except PddlUnsupported as exc:
        return f"the {profile} PDDL profile cannot express this program: {exc}"
    timeout = time_limit if time_limit is not None else 600.0
    if planner == "fd":
        ext = run_fast_downward(domain, problem, "seq-opt-lmcut" if optimal else "lama-first", timeout,
                                int(memory_limit_mb) if memory_limit_mb else None)
    else:
        ext = run_pyperplan(domain, problem, "astar" if optimal else "gbf", "hmax" if optimal else "hff", timeout)
    steps = None
    if ext.plan_text is not None:
        try:
            steps = read_pddl_plan(program, ext.plan_text, profile)
        except PlanFileError as exc:
            return f"cannot read the plan of {ext.planner}: {exc}"
    summary = {"planner": ext.planner, "status": ext.status, "solved": steps is not None,
               "time_s": round(ext.time_s, 6), "message": ext.message, "optimal": bool(optimal)}
    return summary, steps
