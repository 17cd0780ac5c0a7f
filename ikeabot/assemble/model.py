"""The values the stages of `ikeabot assemble` hand each other: the user's inputs, a stage's outcome, its error."""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

STAGES = ("preplan", "blueprint", "compile", "plan", "dispatch", "simulate")

Say = Callable[[str], None]  # a progress message for the stage that runs


@dataclass(frozen=True)
class Inputs:
    """What the user gave; the same for every stage."""

    spec: Path
    out: Path
    team: Path | None = None
    video: bool = False


@dataclass(frozen=True)
class StageOutcome:
    files: tuple[str, ...]  # written, relative to OUT
    metrics: Mapping[str, object] = field(default_factory=lambda: MappingProxyType({}))
    notes: tuple[str, ...] = ()  # warnings worth showing, the run goes on
    failure: str | None = None  # the stage ran and wrote its files, but its result is a failure
    failure_file: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "metrics", MappingProxyType(dict(self.metrics)))


class StageError(Exception):
    """A stage could not run: which stage, on which file, and why (one line per problem)."""

    def __init__(self, stage: str, file, problems):
        self.stage, self.file = stage, str(file)
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        super().__init__(f"{stage}: {self.file}: " + "; ".join(self.problems))


PRODUCES = {
    "preplan": ("assembly.json", "assembly.png"), "blueprint": ("blueprint.abpl",),
    "compile": ("domain.pddl", "problem.pddl"), "plan": ("recipe.abpl", "plan.json"),
    "dispatch": ("schedule.json", "schedule.png"), "simulate": ("sim.json", "frames", "run.mp4"),
}
"""The files (and directories) each stage may write into OUT."""
