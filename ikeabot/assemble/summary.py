"""The summary printed at the end of `ikeabot assemble` (and shown at the top of the report)."""
from __future__ import annotations

from .pipeline import RunRecord
from .stages import STAGES


def headline(rec: RunRecord, last: str) -> str:
    failed = rec.failed
    if failed is not None:
        stage, r = failed
        return "NOT ASSEMBLED" if r["status"] == "not assembled" else f"FAILED at stage {stage}"
    if rec.assembled:
        return "ASSEMBLED: the furniture stands"
    return f"stopped after stage {last} (not simulated)"


def _n(count, noun: str) -> str:
    return f"{count} {noun}{'' if count == 1 else 's'}"


def key_figures(rec: RunRecord) -> list[tuple[str, str]]:
    """(label, value) of the figures a person asks first, from whichever stages ran."""
    out = []

    def metric(stage, name):
        r = rec.get(stage)
        return None if r is None else r.get("metrics", {}).get(name)

    if (v := metric("preplan", "parts")) is not None:
        out.append(("parts", f"{v} parts, {metric('preplan', 'matings')} matings"))
    if (v := metric("plan", "steps")) is not None:
        out.append(("plan", f"{v} steps, at most {metric('plan', 'max parallel steps')} in parallel"))
    if (v := metric("dispatch", "makespan s")) is not None:
        out.append(("makespan", f"{v:g} s on {metric('dispatch', 'robots')} robots"))
    if (v := metric("simulate", "simulated s")) is not None:
        out.append(("simulation", f"{v:.1f} s simulated in {metric('simulate', 'wall s'):.1f} s wall, "
                                  f"{_n(metric('simulate', 'steps failed'), 'step')} failed, goal "
                                  f"{'met' if metric('simulate', 'goal met') else 'not met'}"))
    if (v := metric("simulate", "pose error")) is not None:
        out.append(("pose errors", str(v)))
    if (v := metric("simulate", "checks")) is not None:
        out.append(("checks", f"{metric('simulate', 'checks passed')} of {v} passed"))
    return out


def timings(rec: RunRecord) -> list[tuple[str, str, float]]:
    return [(s, r["status"], float(r.get("seconds", 0.0))) for s, r in rec.stages]


def render_text(rec: RunRecord, last: str, out_dir: str) -> str:
    lines = [f"assemble: {headline(rec, last)}"]
    for label, value in key_figures(rec):
        lines.append(f"  {label + ':':<13}{value}")
    lines.append("  time per stage:")
    for stage, status, seconds in timings(rec):
        lines.append(f"    {stage:<10}{seconds:8.2f} s  {status}")
    lines.append(f"    {'total':<10}{sum(t for _, _, t in timings(rec)):8.2f} s")
    lines.append(f"  outputs in {out_dir}/")
    return "\n".join(lines)


def error_lines(rec: RunRecord) -> list[str]:
    """The failing stage's message: `stage plan: out/x/blueprint.abpl: no plan: ...`."""
    failed = rec.failed
    if failed is None:
        return []
    stage, r = failed
    err = r.get("error") or {}
    causes = [line for c in err.get("cause") or ["failed"] for line in str(c).splitlines() if line.strip()]
    where = str(err.get("file") or "")
    first = f"stage {stage}: {causes[0]}" if causes[0].startswith(where) else f"stage {stage}: {where}: {causes[0]}"
    return [first] + [f"  {c}" for c in causes[1:]]


__all__ = ["STAGES", "headline", "key_figures", "timings", "render_text", "error_lines"]
