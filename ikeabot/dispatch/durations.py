"""How long each action takes: a table of (action-name pattern, seconds).

The defaults are the execution times the paper reports for the Lack table
(Section IX): pick up leg 20 s, place leg in hole 13 s, hand off leg 6 s,
screw in leg 45 s, flip table 50 s. Attaching a leg to the top is placing it
in the hole and screwing it in, 13 s + 45 s = 58 s.

Patterns are shell-style (`fnmatch`), matched against the action name in
order; the first match wins. `DurationTable.parse` reads user overrides
written `PATTERN=SECONDS`; overrides are tried before the defaults.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass

PICK_UP_S = 20.0
PLACE_S = 13.0
HAND_OFF_S = 6.0
SCREW_S = 45.0
FLIP_S = 50.0

DEFAULT_RULES: tuple[tuple[str, float], ...] = (
    ("pick_up*", PICK_UP_S),
    ("pickup*", PICK_UP_S),
    ("fetch*", PICK_UP_S),
    ("hand_off*", HAND_OFF_S),
    ("handoff*", HAND_OFF_S),
    ("place*", PLACE_S),
    ("insert*", PLACE_S),
    ("screw*", SCREW_S),
    ("attach*", PLACE_S + SCREW_S),
    ("flip*", FLIP_S),
)
DEFAULT_S = 30.0  # any other action


@dataclass(frozen=True)
class DurationTable:
    rules: tuple[tuple[str, float], ...] = DEFAULT_RULES
    default: float = DEFAULT_S

    def duration(self, action: str) -> float:
        for pattern, seconds in self.rules:
            if fnmatch.fnmatchcase(action, pattern):
                return seconds
        return self.default

    def with_overrides(self, items) -> "DurationTable":
        """A table whose rules start with `items` ([(pattern, seconds)]); `*` also sets the default."""
        rules, default = [], self.default
        for pattern, seconds in items:
            if seconds < 0:
                raise ValueError(f"duration for {pattern!r} is negative")
            if pattern == "*":
                default = float(seconds)
            else:
                rules.append((pattern, float(seconds)))
        return DurationTable(tuple(rules) + self.rules, default)

    @staticmethod
    def parse(texts) -> list[tuple[str, float]]:
        """`["pick_up*=15", "flip*=40"]` → [(pattern, seconds)]; ValueError with a readable message."""
        out = []
        for text in texts or []:
            pattern, sep, value = text.partition("=")
            try:
                seconds = float(value)
            except ValueError:
                seconds = None
            if not sep or not pattern or seconds is None or seconds < 0:
                raise ValueError(f"--duration {text!r}: expected PATTERN=SECONDS, e.g. 'pick_up*=20'")
            out.append((pattern, seconds))
        return out
