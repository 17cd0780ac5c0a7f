"""A job that ends well with something to say (a retried attachment's search) has it in its `done` event."""
from __future__ import annotations

from dataclasses import replace

from ikeabot.dispatch import dispatch
from ikeabot.dispatch.timed import TimedExecutor

from .helpers import TEAM2, TEAM_BLUEPRINT, TEAM_RECIPE, compiled


class Saying(TimedExecutor):
    """The timed executor, every attachment that ends well saying how it found its hole."""

    def advance(self, until=None):
        out = super().advance(until)
        return [replace(o, detail="compliant search: captured at probe 2 of 36") if o.ok and
                self._attach.get(o.job) else o for o in out]

    def start(self, job, state):
        self._attach = getattr(self, "_attach", {})
        self._attach[job.id] = job.action.startswith("attach")
        super().start(job, state)


def test_the_detail_of_a_job_done_is_logged():
    program, team = compiled(TEAM_BLUEPRINT, TEAM_RECIPE, TEAM2)
    base = TimedExecutor.for_team(program, team)  # (a dataclass: the same fields, the subclass's methods)
    ex = Saying(**{k: getattr(base, k) for k in base.__dataclass_fields__})
    result = dispatch(program, team=team, executor=ex)
    assert result.ok
    done = [e for e in result.events if e["event"] == "done"]
    said = [e for e in done if e.get("detail")]
    attaches = {k + 1 for k, s in enumerate(result.steps) if s.action.startswith("attach")}
    assert {e["step"] for e in said} == attaches and len(said) == 4
    assert all("detail" not in e for e in done if e["step"] not in attaches)  # nothing said: no field
