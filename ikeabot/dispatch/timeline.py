"""The dispatcher's output: who did what, when."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Execution:
    """One executed step: its concrete binding, robots and times."""

    step: int  # index into the steps that were dispatched
    action: str
    text: str  # the recipe line as written
    grounded: str  # the action with every root's object, e.g. attach_leg_to_top(robot[1], leg[1], table_top) {table_top.hole[0]=table_top.hole[2]}
    binding: tuple[tuple[str, str], ...]  # (root as written, object path)
    robots: tuple[str, ...]
    start: float
    end: float
    team: bool

    def to_json(self) -> dict:
        return {"step": self.step, "action": self.action, "text": self.text, "grounded": self.grounded,
                "binding": {k: v for k, v in self.binding}, "robots": list(self.robots),
                "start": self.start, "end": self.end, "team": self.team}


@dataclass
class Timeline:
    robots: tuple[str, ...]
    executions: list[Execution] = field(default_factory=list)

    @property
    def makespan(self) -> float:
        return max((e.end for e in self.executions), default=0.0)

    def for_robot(self, robot: str) -> list[Execution]:
        return sorted((e for e in self.executions if robot in e.robots), key=lambda e: (e.start, e.step))

    def ordered(self) -> list[Execution]:
        return sorted(self.executions, key=lambda e: (e.start, e.step))

    def busy(self, robot: str) -> float:
        return sum(e.end - e.start for e in self.for_robot(robot))

    def to_json(self) -> dict:
        return {
            "makespan": self.makespan,
            "robots": {r: [{"start": e.start, "end": e.end, "step": e.step, "action": e.grounded}
                           for e in self.for_robot(r)] for r in self.robots},
            "steps": [e.to_json() for e in self.ordered()],
        }

    def render(self) -> str:
        lines = []
        for r in self.robots:
            lines.append(f"{r}: busy {self.busy(r):g} s of {self.makespan:g} s")
            for e in self.for_robot(r):
                team = " [team]" if e.team else ""
                lines.append(f"  {e.start:7.1f} – {e.end:7.1f} s  step {e.step + 1}: {e.grounded}{team}")
        lines.append(f"makespan: {self.makespan:g} s ({len(self.executions)} steps)")
        return "\n".join(lines)
