"""The figures' drawing rules that a reader relies on."""

import numpy as np

from railmbs.plots import _segments


def test_a_jump_of_the_branch_is_not_drawn_as_a_line():
    """A run-based branch that jumps (here 1.86 -> 6.17 mm, flange contact reached between two speeds)
    is drawn as separate pieces; gradual changes stay joined."""
    v = np.array([50.0, 55.0, 60.0, 65.0, 70.0])
    a = np.array([1.70, 1.80, 1.86, 6.17, 6.30])
    assert [(s.start, s.stop) for s in _segments(v, a)] == [(0, 3), (3, 5)]
    assert [(s.start, s.stop) for s in _segments(v, np.linspace(1.0, 1.5, 5))] == [(0, 5)]
