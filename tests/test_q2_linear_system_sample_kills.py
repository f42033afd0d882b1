"""Q2's linear system ``A v = b`` of an episodic MDP, worked by hand (mutation sample survivors)."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_array_equal

from bellman.mdp import FiniteMDP
from bellman.planning import linear_system, policy_evaluation


def _episode(gamma: float) -> FiniteMDP:
    """State 0 moves to the terminal state 1 with reward 1; state 1 is absorbing.

    The terminal state's own reward (5) is never collected: an episode ends on entering it.
    """
    P = np.array([[[0.0, 1.0]], [[0.0, 1.0]]])
    R = np.array([[1.0], [5.0]])
    return FiniteMDP(P, R, gamma, ("go",), terminal=np.array([False, True]))


def test_q2_terminal_rows_of_the_dense_system_read_v_equals_zero():
    # row 0: v(0) - gamma v(1) = 1; row 1 (terminal): v(1) = 0, whatever gamma and its reward
    pi = np.ones((2, 1))
    for gamma in (1.0, 0.5):
        A, b = linear_system(_episode(gamma), pi)
        assert_array_equal(A, [[1.0, -gamma], [0.0, 1.0]])
        assert_array_equal(b, [1.0, 0.0])
    # gamma = 1 is solvable only because the terminal row is v(1) = 0
    assert_array_equal(policy_evaluation(_episode(1.0), pi, method="dense"), [1.0, 0.0])
