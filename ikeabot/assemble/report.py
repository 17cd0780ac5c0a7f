"""OUT/report.html: the whole run on one self-contained page.

Sections, each shown when its stage's files are there: the summary and
the failure (if any); the assembly picture (preplan); the blueprint with
syntax colouring (blueprint, compile); the plan as a partial-order graph and
the recipe (plan); the Gantt chart (dispatch); the simulation's key frames,
video and checks (simulate); the time per stage and the list of files.
Pictures and the video are embedded as data URIs, so the page can be mailed
or attached to an issue on its own.
"""
from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from .files import write_text
from .pipeline import RunRecord
from .stages import STAGES
from .summary import error_lines, headline, key_figures, timings
from .template import PAGE

MIME = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".svg": "image/svg+xml",
        ".mp4": "video/mp4", ".webm": "video/webm"}


def data_uri(path: Path) -> str:
    return f"data:{MIME[path.suffix.lower()]};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _value(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _secs(value) -> str:
    return "" if value is None else f"{float(value):.1f} s"


def _esc(value) -> str:
    return html.escape(str(value))


def _section(title: str, body: str, file: str | None = None, anchor: str = "") -> str:
    f = f"<span class='file'>{_esc(file)}</span>" if file else ""
    return f"<section id='{anchor}'><h2>{_esc(title)}{f}</h2>\n{body}\n</section>"


def _json(path: Path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _files_of(rec: RunRecord, stage: str) -> list[str]:
    r = rec.get(stage)
    return [] if r is None else list(r.get("files", []))


class Page:
    """Builds the sections from OUT and the run record (pure: reads files, returns text)."""

    def __init__(self, out: Path, rec: RunRecord, last: str):
        self.out, self.rec, self.last = Path(out), rec, last

    def has(self, stage: str, name: str) -> Path | None:
        p = self.out / name
        return p if name in _files_of(self.rec, stage) and p.exists() else None

    # --------------------------------------------------------------- sections
    def summary(self) -> str:
        cells = "".join(f"<div class='figure'><div class='k'>{_esc(k)}</div><div class='v'>{_esc(v)}</div></div>"
                        for k, v in key_figures(self.rec))
        total = sum(t for _, _, t in timings(self.rec))
        cells += f"<div class='figure'><div class='k'>time</div><div class='v'>{total:.1f} s</div></div>"
        body = f"<div class='figures'>{cells}</div>"
        errors = error_lines(self.rec)
        if errors:
            body += f"<div class='error'>{_esc(chr(10).join(errors))}</div>"
        notes = [f"{s}: {n}" for s, r in self.rec.stages for n in r.get("notes", [])]
        if notes:
            body += "".join(f"<p class='note'>⚠ {_esc(n)}</p>" for n in notes)
        return _section("Summary", body, anchor="summary")

    def assembly(self) -> str:
        png = self.has("preplan", "assembly.png")
        if png is None:
            return ""
        m = (self.rec.get("preplan") or {}).get("metrics", {})
        rows = "".join(f"<tr><th>{_esc(k)}</th><td>{_esc(_value(v))}</td></tr>" for k, v in m.items())
        body = (f"<div class='grid2'><div><img class='picture' alt='the assembled furniture, as the preplanner "
                f"deduced it' src='{data_uri(png)}'></div><div><p>The geometric preplanner deduced how the parts "
                f"fit from their shapes and holes alone: green holes are mated, red ones free.</p>"
                f"<table>{rows}</table></div></div>")
        return _section("Assembly (preplanner)", body, "assembly.json, assembly.png", "assembly")

    def blueprint(self) -> str:
        path = self.has("blueprint", "blueprint.abpl")
        if path is None:
            return ""
        from .highlight import highlight_html

        m = (self.rec.get("compile") or {}).get("metrics", {})
        facts = " · ".join(f"{k} {v}" for k, v in m.items())
        lead = f"<p>The blueprint compiles ({_esc(facts)}).</p>" if facts else ""
        return _section("Blueprint", f"{lead}<pre class='code abpl'>{highlight_html([path], path)}</pre>",
                        "blueprint.abpl", "blueprint")

    def plan(self) -> str:
        recipe, plan_json = self.has("plan", "recipe.abpl"), self.has("plan", "plan.json")
        if recipe is None or plan_json is None:
            return ""
        from .graphs import plan_svg
        from .highlight import highlight_html

        data = _json(plan_json) or {}
        svg = plan_svg(data.get("steps", []), [tuple(e) for e in data.get("order", [])])
        blue = self.out / "blueprint.abpl"
        text = highlight_html([blue, recipe], recipe)
        lead = (f"<p>{len(data.get('steps', []))} steps found by the {_esc(data.get('planner'))} planner in "
                f"{data.get('time_s', 0):.3f} s. An arrow means the lower step must wait for the upper one; steps "
                f"side by side may run at the same time.</p>")
        return _section("Plan (partial order)", f"{lead}<div class='scroll tall'>{svg}</div><h3>Recipe</h3>"
                        f"<pre class='code abpl'>{text}</pre>", "plan.json, recipe.abpl", "plan")

    def schedule(self) -> str:
        path = self.has("dispatch", "schedule.json")
        if path is None:
            return ""
        data = _json(path) or {}
        png = self.has("dispatch", "schedule.png")
        chart = (f"<img class='picture' alt='Gantt chart of the schedule, one row per robot' src='{data_uri(png)}'>"
                 if png is not None else "")
        util = "".join(f"<tr><td><code>{_esc(r)}</code></td><td class='num'>{100 * u:.0f} %</td>"
                       f"<td><span class='bar' style='width:{200 * u:.0f}px'></span></td></tr>"
                       for r, u in (data.get("utilization") or {}).items())
        lead = f"Makespan {data.get('makespan_s', 0):g} s"
        if data.get("critical_path_s"):
            lead += f" (the longest chain of steps takes {data['critical_path_s']:g} s)"
        body = (f"<p>{_esc(lead)}; the numbers in the bars are the recipe's steps.</p>{chart}"
                f"<table class='narrow'><tr><th>robot</th><th>busy</th><th></th></tr>{util}</table>")
        events = [e for e in data.get("events") or [] if e.get("event") in ("failed", "robot_stopped", "replan",
                                                                             "replan_failed")]
        if events:
            rows = "".join(f"<tr><td class='num'>{float(e.get('t', 0)):g} s</td><td>{_esc(e['event'])}</td>"
                           f"<td>{_esc(e.get('step', ''))}</td><td>{_esc(e.get('cause', ''))}</td></tr>" for e in events)
            body += f"<h3>Events</h3><table><tr><th>time</th><th>event</th><th>step</th><th>cause</th></tr>{rows}</table>"
        return _section("Schedule (dispatcher)", body, "schedule.json, schedule.png", "schedule")

    def simulation(self) -> str:
        path = self.has("simulate", "sim.json")
        if path is None:
            return ""
        data = _json(path) or {}
        parts = []
        scalars = {k: data[k] for k in ("success", "goal_met", "sim_time_s", "wall_time_s", "teleports",
                                         "collisions") if k in data}
        if scalars:
            parts.append("<div class='figures'>" + "".join(
                f"<div class='figure'><div class='k'>{_esc(k.replace('_', ' '))}</div><div class='v'>{_esc(_value(v))}</div>"
                f"</div>" for k, v in scalars.items()) + "</div>")
        causes = data.get("causes") or []
        if causes:
            parts.append(f"<div class='error'>{_esc(chr(10).join(causes))}</div>")
        frames = self._frame_files(data)
        if frames:
            figs = "".join(f"<figure><img alt='{_esc(f.stem)}' src='{data_uri(f)}'><figcaption>{_esc(f.stem)}"
                           f"</figcaption></figure>" for f in frames)
            parts.append(f"<h3>Key frames</h3><div class='frames'>{figs}</div>")
        else:
            why = (data.get("render") or {}).get("message") or "the simulation rendered none"
            parts.append(f"<p class='note'>No key frames: {_esc(why)}.</p>")
        video = self.has("simulate", "run.mp4")
        if video is not None:
            poster = f" poster='{data_uri(frames[0])}'" if frames else ""
            parts.append(f"<h3>Video</h3><video controls muted preload='metadata'{poster} "
                         f"src='{data_uri(video)}'></video>")
        checks = data.get("checks") or []
        if checks:
            rows = "".join(f"<tr><td>{_esc(c.get('name'))}</td><td class='{'ok' if c.get('ok') else 'bad'}'>"
                           f"{'pass' if c.get('ok') else 'FAIL'}</td><td>{_esc(c.get('detail', ''))}</td></tr>"
                           for c in checks)
            parts.append(f"<h3>Checks</h3><table><tr><th>check</th><th></th><th>detail</th></tr>{rows}</table>")
        errs = data.get("parts") or {}
        if errs:
            rows = "".join(f"<tr><td><code>{_esc(k)}</code></td><td class='num'>"
                           f"{1000 * float(v.get('pos_error_m') or 0):.1f} mm</td><td class='num'>"
                           f"{float(v.get('angle_error_deg') or 0):.2f}°</td></tr>" for k, v in sorted(errs.items()))
            parts.append(f"<h3>Pose errors against assembly.json</h3><table class='narrow'><tr><th>part</th>"
                         f"<th>position</th><th>angle</th></tr>{rows}</table>")
        steps = data.get("steps") or []
        if steps:
            rows = "".join(
                f"<tr><td class='num'>{_esc(st.get('step'))}</td><td><code>{_esc(st.get('grounded') or st.get('action'))}"
                f"</code></td><td class='num'>{_secs(st.get('start_s'))}</td><td class='num'>{_secs(st.get('duration_s'))}"
                f"</td><td class='num'>{_secs(st.get('paper_s'))}</td><td class='{'ok' if st.get('ok') else 'bad'}'>"
                f"{'ok' if st.get('ok') else _esc(st.get('cause') or 'failed')}</td></tr>" for st in steps)
            parts.append("<h3>Steps in simulated time</h3><table><tr><th>step</th><th>action</th><th>start</th>"
                         f"<th>took</th><th>paper</th><th></th></tr>{rows}</table>")
        return _section("Simulation (MuJoCo)", "".join(parts), "sim.json", "simulation")

    def _frame_files(self, data: dict) -> list[Path]:
        """The key frames, in the order the simulator rendered them."""
        folder = self.out / "frames"
        if "frames" not in _files_of(self.rec, "simulate") or not folder.is_dir():
            return []
        listed = [self.out / k for k in ((data.get("render") or {}).get("key_frames") or [])]
        return [f for f in listed if f.is_file()] or sorted(folder.glob("*.png"))

    def timing(self) -> str:
        rows = timings(self.rec)
        if not rows:
            return ""
        longest = max(t for _, _, t in rows) or 1.0
        body = "".join(f"<tr><td>{_esc(s)}</td><td class='{'ok' if st == 'ok' else 'bad'}'>{_esc(st)}</td>"
                       f"<td class='num'>{t:.2f} s</td><td><span class='bar' style='width:{300 * t / longest:.0f}px'>"
                       f"</span></td></tr>" for s, st, t in rows)
        skipped = [s for s in STAGES if self.rec.get(s) is None]
        tail = f"<p class='note'>not run: {_esc(', '.join(skipped))}</p>" if skipped else ""
        return _section("Time per stage", f"<table><tr><th>stage</th><th>status</th><th>time</th><th></th></tr>"
                        f"{body}</table>{tail}", "run.json", "timing")

    def files(self) -> str:
        rows = []
        for stage, r in self.rec.stages:
            for name in r.get("files", []):
                p = self.out / name
                size = p.stat().st_size if p.is_file() else sum(f.stat().st_size for f in p.glob("*")) if p.is_dir() else 0
                rows.append(f"<tr><td>{_esc(stage)}</td><td><a href='{_esc(name)}'><code>{_esc(name)}</code></a></td>"
                            f"<td class='num'>{size / 1024:.1f} KiB</td></tr>")
        return _section("Files", "<table><tr><th>stage</th><th>file</th><th>size</th></tr>" + "".join(rows)
                        + "</table>", anchor="files")

    def render(self) -> str:
        body = "\n".join(s for s in (self.summary(), self.assembly(), self.blueprint(), self.plan(),
                                     self.schedule(), self.simulation(), self.timing(), self.files()) if s)
        failed = self.rec.failed
        badge = "bad" if failed else ("ok" if self.rec.assembled else "partial")
        spec = Path(self.rec.spec)
        title = f"{spec.parent.name or spec.stem}: ikeabot assemble"
        sub = f"{_esc(self.rec.spec)}" + (f" · team {_esc(self.rec.team)}" if self.rec.team else "")
        return PAGE.substitute(title=_esc(title), subtitle=sub, headline=_esc(headline(self.rec, self.last)),
                               badge_class=badge, body=body)


def write_report(out: Path, rec: RunRecord, last: str) -> Path:
    path = Path(out) / "report.html"
    write_text(path, Page(out, rec, last).render())
    return path
