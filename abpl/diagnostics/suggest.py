"""'Did you mean …?': the closest known name to a misspelt one.

Closeness is the optimal-string-alignment distance (insertions, deletions,
substitutions and transpositions of adjacent characters each cost one), so
that `stpe` suggests `step` and `holdng` suggests `holding`. A candidate is
offered only if at most about a third of the name is wrong; ties go to the
candidate most similar as a whole (difflib), then alphabetically.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def edit_distance(a: str, b: str, limit: int | None = None) -> int:
    """Optimal string alignment distance between `a` and `b` (stops early above `limit`)."""
    if a == b:
        return 0
    if abs(len(a) - len(b)) > (limit if limit is not None else max(len(a), len(b))):
        return max(len(a), len(b))
    prev2: list[int] = []
    prev = list(range(len(b) + 1))
    for i in range(1, len(a) + 1):
        cur = [i] + [0] * len(b)
        for j in range(1, len(b) + 1):
            cost = 0 if a[i - 1] == b[j - 1] else 1
            cur[j] = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                cur[j] = min(cur[j], prev2[j - 2] + 1)
        if limit is not None and min(cur) > limit:
            return limit + 1
        prev2, prev = prev, cur
    return prev[-1]


def closest(name: str, candidates: Iterable[str]) -> str | None:
    pool = sorted(set(c for c in candidates if c and c != name))
    if not pool:
        return None
    lowered = [c for c in pool if c.lower() == name.lower()]
    if lowered:
        return lowered[0]
    limit = max(1, (len(name) + 1) // 3)
    best = None
    best_key = None
    for c in pool:
        d = edit_distance(name.lower(), c.lower(), limit)
        if d > limit:
            continue
        key = (d, -difflib.SequenceMatcher(None, name, c).ratio(), c)
        if best_key is None or key < best_key:
            best, best_key = c, key
    if best is None and len(name) >= 4:
        # the start of a longer name, e.g. `attach_leg` for `attach_leg_to_top`
        prefixed = sorted((c for c in pool if c.lower().startswith(name.lower())), key=lambda c: (len(c), c))
        best = prefixed[0] if prefixed else None
    if best is None:
        matches = difflib.get_close_matches(name, pool, n=1, cutoff=0.8)
        best = matches[0] if matches else None
    return best


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    best = closest(name, candidates)
    return f"did you mean `{best}`?" if best else None
