"""Errors the preplanner reports to users (never as tracebacks)."""
from __future__ import annotations


class SpecError(Exception):
    """A part specification is malformed; ``problems`` holds one line each."""

    def __init__(self, problems: list[str]):
        super().__init__("\n".join(problems))
        self.problems = list(problems)


class InfeasibleError(Exception):
    """No plausible assembly exists; carries the report and the best partial one."""

    def __init__(self, problems: list[str], partial=None):
        super().__init__("\n".join(problems))
        self.problems = list(problems)
        self.partial = partial
