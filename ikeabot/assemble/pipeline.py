"""Running the stages in order, from `--from` to `--until`, and recording the run in OUT/run.json.

run.json keeps, per stage that ran (in this run or in the run a `--from`
resumes), its status (`ok`; `failed`: it could not run, or its result is a failure,
such as a recipe the dispatcher cannot finish; `not assembled`: the
simulation ran and the furniture does not stand assembled), seconds, figures, files and notes, so the
summary and the report cover the whole pipeline even when only its end was
re-run. Starting at a stage forgets that stage and every later one (their
records and files), so nothing stale is reported.
"""
from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from .files import clean_scratch, write_text
from .progress import Progress
from .stages import ADAPTERS, PRODUCES, STAGES, Inputs, StageError

RUN_FILE = "run.json"


@dataclass(frozen=True)
class RunRecord:
    spec: str
    team: str | None
    stages: tuple[tuple[str, dict], ...]  # (stage, record) in pipeline order

    def get(self, stage: str) -> dict | None:
        return dict(self.stages).get(stage)

    @property
    def failed(self) -> tuple[str, dict] | None:
        return next(((s, r) for s, r in self.stages if r["status"] != "ok"), None)

    @property
    def assembled(self) -> bool:
        sim = self.get("simulate")
        return sim is not None and sim["status"] == "ok"

    def to_json(self) -> dict:
        return {"spec": self.spec, "team": self.team, "stages": {s: r for s, r in self.stages}}

    @staticmethod
    def from_json(data: dict) -> "RunRecord":
        stages = data.get("stages") or {}
        return RunRecord(data.get("spec", ""), data.get("team"),
                         tuple((s, stages[s]) for s in STAGES if isinstance(stages.get(s), dict)))


def load_record(out: Path) -> RunRecord | None:
    path = Path(out) / RUN_FILE
    try:
        return RunRecord.from_json(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, ValueError, AttributeError):
        return None


def _forget(out: Path, previous: RunRecord | None, stages) -> None:
    """Remove the files of `stages` (as recorded, and the names they always write)."""
    for stage in stages:
        names = set(PRODUCES[stage]) | set((previous.get(stage) or {}).get("files", ()) if previous else ())
        for name in names:
            path = out / name
            if path.is_dir():
                shutil.rmtree(path)
            elif path.is_file():
                path.unlink()


def run_pipeline(inp: Inputs, first: str, last: str, progress: Progress) -> RunRecord:
    """Run the stages first..last; earlier stages' records come from OUT/run.json (a resumed run)."""
    out = inp.out
    out.mkdir(parents=True, exist_ok=True)
    clean_scratch(out)
    i, j = STAGES.index(first), STAGES.index(last)
    previous = load_record(out)
    # what an earlier run did before `first` (a stage that failed there left no files to resume from)
    kept = [(s, r) for s, r in (previous.stages if previous else ()) if STAGES.index(s) < i and r["status"] == "ok"]
    _forget(out, previous, STAGES[i:])
    records = list(kept)

    def save() -> RunRecord:
        rec = RunRecord(str(inp.spec), None if inp.team is None else str(inp.team), tuple(records))
        write_text(out / RUN_FILE, json.dumps(rec.to_json(), indent=2) + "\n")
        return rec

    for stage in STAGES[i:j + 1]:
        progress.start(stage)
        started = time.perf_counter()
        try:
            outcome = ADAPTERS[stage](inp, progress.say)
        except StageError as exc:
            seconds = time.perf_counter() - started
            progress.fail(stage, seconds, exc.problems[0])
            records.append((stage, {"status": "failed", "seconds": round(seconds, 3), "files": [],
                                    "metrics": {}, "notes": [], "error": {"file": exc.file, "cause": exc.problems}}))
            return save()
        seconds = time.perf_counter() - started
        status = "ok" if outcome.failure is None else ("not assembled" if stage == "simulate" else "failed")
        record = {"status": status, "seconds": round(seconds, 3),
                  "files": list(outcome.files), "metrics": dict(outcome.metrics), "notes": list(outcome.notes)}
        if outcome.failure is not None:
            record["error"] = {"file": outcome.failure_file, "cause": [outcome.failure]}
            progress.fail(stage, seconds, outcome.failure)
            records.append((stage, record))
            return save()
        progress.done(stage, seconds, ", ".join(outcome.files))
        records.append((stage, record))
        save()
    return save()
