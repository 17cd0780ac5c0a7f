"""The dispatcher's output files: OUT/schedule.json and OUT/schedule.png (a Gantt chart per robot)."""
from __future__ import annotations

import json
import os
from pathlib import Path


def write_schedule(result, out_dir) -> tuple[Path, Path]:
    """Write schedule.json and schedule.png into out_dir (created); each written to a temporary name first."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = result.schedule_json()
    json_path = out / "schedule.json"
    tmp = out / ".schedule.json.tmp"
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    os.replace(tmp, json_path)
    png_path = out / "schedule.png"
    tmp_png = out / ".schedule.png.tmp"
    gantt(data, tmp_png)
    os.replace(tmp_png, png_path)
    return json_path, png_path


def gantt(schedule: dict, path) -> None:
    """One row per robot, one bar per executed step (team steps in every member's row), failures in red."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robots = list(schedule["utilization"].keys())
    row = {r: k for k, r in enumerate(robots)}
    fig, ax = plt.subplots(figsize=(10, 0.6 * max(len(robots), 1) + 1.6))
    palette = plt.get_cmap("tab20")
    actions = sorted({s["action"] for s in schedule["steps"]})
    colour = {a: palette(k % 20) for k, a in enumerate(actions)}
    for s in schedule["steps"]:
        for r in s["robots"]:
            if r not in row:
                continue
            ax.barh(row[r], s["end_s"] - s["start_s"], left=s["start_s"], height=0.6, color=colour[s["action"]],
                    edgecolor="black", linewidth=0.5)
            ax.text((s["start_s"] + s["end_s"]) / 2, row[r], str(s["step"]), ha="center", va="center", fontsize=7)
    for e in schedule["events"]:
        if e["event"] == "failed" and "start" in e:
            for r in e.get("robots", []):
                if r in row:
                    ax.barh(row[r], e["t"] - e["start"], left=e["start"], height=0.6, color="none",
                            edgecolor="red", hatch="//", linewidth=1.0)
        if e["event"] == "robot_stopped":
            for r in e.get("robots", []):
                if r in row:
                    ax.plot([e["t"]], [row[r]], marker="x", color="red", markersize=12)
    ax.set_yticks(range(len(robots)), robots)
    ax.invert_yaxis()
    ax.set_xlabel("schedule time (s)")
    ax.set_title(f"makespan {schedule['makespan_s']:g} s, critical path {schedule['critical_path_s']:g} s")
    handles = [plt.Rectangle((0, 0), 1, 1, color=colour[a]) for a in actions]
    if handles:
        ax.legend(handles, actions, loc="upper center", bbox_to_anchor=(0.5, -0.25), ncol=min(4, len(actions)),
                  fontsize=8, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=100, format="png")
    plt.close(fig)
