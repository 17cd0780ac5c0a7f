"""navigate.Grid.lines_free is line_free for many segments at once (the path's line-of-sight shortening
uses it): the same answer for every segment, and so the same paths."""
import numpy as np
import pytest

from ikeabot.sim.skills import navigate
from ikeabot.sim.skills.navigate import Grid, base_rect, plan


def _polys():
    return [base_rect(0.0, 0.0, 0.3), base_rect(1.2, 0.6, 1.1), base_rect(-0.9, 1.0, -0.4),
            np.array([[0.4, -1.2], [0.9, -1.1], [0.7, -0.6]])]


def test_lines_free_is_line_free_for_each_segment():
    grid = Grid(_polys(), (-3.0, -3.0), (3.0, 3.0))
    rng = np.random.default_rng(7)
    answers = []
    for _ in range(60):
        a = rng.uniform(-3, 3, 2)
        bs = list(rng.uniform(-3.2, 3.2, (40, 2))) + [a.copy(), a + [1e-7, 0.0], a + [0.0, navigate.RES / 2]]
        got = grid.lines_free(a, bs)
        want = [grid.line_free(a, b) for b in bs]
        assert got.tolist() == want
        answers += want
    assert any(answers) and not all(answers)  # both kinds of answer were compared
    assert grid.lines_free(np.zeros(2), []).shape == (0,)


@pytest.mark.parametrize("start, goal", [((-2.0, -2.0, 0.0), (2.0, 2.0, 0.5)), ((2.5, -0.2, 1.0), (-2.5, 0.3, 0.0)),
                                         ((0.0, 1.6, 0.0), (0.2, -1.8, 2.0)), ((-1.5, 0.0, 0.0), (1.0, 0.0, 0.0))])
def test_paths_are_as_with_line_free(start, goal, monkeypatch):
    polys = _polys()
    grid = Grid(polys, (-3.0, -3.0), (3.0, 3.0))
    got = plan(grid, np.array(start), np.array(goal), goal[2], polys)
    monkeypatch.setattr(Grid, "lines_free", lambda self, a, bs: np.array([self.line_free(a, b) for b in bs], bool))
    want = plan(grid, np.array(start), np.array(goal), goal[2], polys)
    assert got is not None and len(got) >= 2
    assert len(got) == len(want) and all(np.array_equal(p, q) for p, q in zip(got, want))
