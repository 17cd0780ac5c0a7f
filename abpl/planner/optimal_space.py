"""The ground space of `--optimal` with LM-cut (lmcut.py) instead of h_max where it pays.

LM-cut dominates h_max (tested), so A* expands no more states; its rounds cost one h_max
each over the relaxed task, whose goal part has one pseudo-operator per ground
alternative of each goal. A goal of many `!=` conditions has thousands (shelf: 8^6
forms), where a round costs seconds; above `max_goal_alternatives` the space keeps h_max.
"""

from __future__ import annotations

from .heuristics import HMax, RelaxedTask
from .lmcut import LMCut
from .space import GroundSpace
from .task import Task


class OptimalGroundSpace(GroundSpace):
    max_goal_alternatives = 256

    def __init__(self, task: Task):
        super().__init__(task, optimal=True)
        rt = RelaxedTask(task)
        alternatives = sum(len(g) for g in task.goals)
        self._h = LMCut(task, rt) if alternatives <= self.max_goal_alternatives else HMax(task, rt)
        self.heuristic_name = "lmcut" if isinstance(self._h, LMCut) else "hmax"
