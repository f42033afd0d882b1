"""Q7: the Q-learning update and action selection worked by hand (mutation testing).

The update of equation (3) on a 2-state, 2-action table with gamma < 1, per-agent step sizes
and a terminated transition; epsilon-greedy's action frequencies against
``epsilon / |A| + (1 - epsilon) / k`` with a tie of ``k = 2`` greedy actions.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.learning.q_learning import epsilon_greedy, greedy_actions, q_learning_update

Q = np.array([[1.0, 2.0], [4.0, 3.0]])


def upd(q, s, a, r, s2, terminated, alpha, gamma, **kw):
    """Equation (3) with the step size and discount named."""
    return q_learning_update(q, s, a, r, s2, terminated, alpha=alpha, gamma=gamma, **kw)


def test_q7_update_by_hand():
    """Q(0, 1) += 1/2 [1 + 0.9 * max Q(1) - 2] = 2 + (1 + 3.6 - 2)/2 = 3.3."""
    out = upd(Q, 0, 1, 1.0, 1, False, 0.5, 0.9)
    assert_allclose(out, [[1.0, 3.3], [4.0, 3.0]], rtol=0, atol=1e-12)
    assert_allclose(Q, [[1.0, 2.0], [4.0, 3.0]], rtol=0, atol=0)  # left alone
    # terminated: no bootstrap, Q(1, 0) += 1/4 [-2 - 4] = 2.5
    out = upd(Q, 1, 0, -2.0, 0, True, 0.25, 0.9)
    assert_allclose(out, [[1.0, 2.0], [2.5, 3.0]], rtol=0, atol=1e-12)
    # gamma = 0: the target is the reward alone; alpha = 1 replaces the entry by it
    out = upd(Q, 1, 1, 7.0, 0, False, 1.0, 0.0)
    assert_allclose(out, [[1.0, 2.0], [4.0, 7.0]], rtol=0, atol=0)
    # alpha = 0 changes nothing
    assert_allclose(upd(Q, 0, 0, 9.0, 1, False, 0.0, 0.9), Q, rtol=0, atol=0)


def test_q7_update_in_place_and_batched():
    q = Q.copy()
    ret = upd(q, 0, 0, 0.0, 0, False, 0.5, 0.5, out=q)
    # Q(0, 0) += 1/2 [0 + 1/2 * 2 - 1] = 1 (target reads max Q(0) = 2 before the write)
    assert ret is q
    assert_allclose(q, [[1.0, 2.0], [4.0, 3.0]], rtol=0, atol=1e-12)
    ret = upd(q, 0, 0, 2.0, 0, False, 0.5, 0.5, out=q)
    assert_allclose(q[0, 0], 1.0 + 0.5 * (2.0 + 1.0 - 1.0), rtol=0, atol=1e-12)  # 2
    # three agents, one table each, their own alpha; agent 2 terminates
    tables = np.stack([Q, Q, Q])
    out = upd(
        tables,
        np.array([0, 1, 0]),
        np.array([1, 1, 0]),
        np.array([1.0, 0.0, 5.0]),
        np.array([1, 0, 1]),
        np.array([False, False, True]),
        np.array([0.5, 0.1, 1.0]),
        0.9,
    )
    expected = np.stack([Q, Q, Q])
    expected[0, 0, 1] = 2.0 + 0.5 * (1.0 + 0.9 * 4.0 - 2.0)  # 3.3
    expected[1, 1, 1] = 3.0 + 0.1 * (0.0 + 0.9 * 2.0 - 3.0)  # 2.88
    expected[2, 0, 0] = 5.0  # terminated, alpha = 1
    assert_allclose(out, expected, rtol=0, atol=1e-12)


def test_q7_update_refuses_bad_arguments():
    for kwargs in ({"alpha": 1.5}, {"alpha": -0.1}, {"gamma": 1.2}):
        args = {"alpha": 0.5, "gamma": 0.9} | kwargs
        with pytest.raises(ValueError):
            upd(Q, 0, 0, 1.0, 1, False, args["alpha"], args["gamma"])
    with pytest.raises(ValueError):
        upd(Q, 2, 0, 1.0, 1, False, 0.5, 0.9)
    with pytest.raises(ValueError):
        upd(Q, 0, 2, 1.0, 1, False, 0.5, 0.9)


def test_q7_greedy_actions_break_ties_to_the_lowest_index():
    assert greedy_actions([1.0, 3.0, 3.0]) == 1
    assert greedy_actions([5.0, 5.0]) == 0
    assert_array_equal(greedy_actions([[0.0, -1.0], [2.0, 2.0], [1.0, 4.0]]), [0, 0, 1])
    assert isinstance(greedy_actions([1.0, 0.0]), int)


def test_q7_epsilon_greedy_frequencies_with_a_tie():
    """Epsilon = 0.3, A = 3, actions 0 and 2 tied best: P = 0.1 + 0.35 = 0.45, 0.1, 0.45."""
    rng = np.random.default_rng(99)
    n = 20_000
    qv = np.tile([2.0, 1.0, 2.0], (n, 1))
    actions = epsilon_greedy(qv, 0.3, rng)
    freq = np.bincount(actions, minlength=3) / n
    sd = np.sqrt(0.45 * 0.55 / n)
    assert_allclose(freq, [0.45, 0.1, 0.45], rtol=0, atol=5 * sd)
    # epsilon = 0: only the tied greedy actions, each about half the time
    actions = epsilon_greedy(qv, 0.0, rng)
    assert set(np.unique(actions)) == {0, 2}
    assert abs(np.mean(actions == 0) - 0.5) < 5 * np.sqrt(0.25 / n)
    # epsilon = 1: uniform over all actions
    freq = np.bincount(epsilon_greedy(qv, 1.0, rng), minlength=3) / n
    assert_allclose(freq, [1 / 3] * 3, rtol=0, atol=5 * np.sqrt(2 / 9 / n))


def test_q7_epsilon_greedy_batch_equals_calls_in_a_row():
    qv = np.array([[0.0, 1.0, 1.0], [3.0, 0.0, 0.0], [2.0, 2.0, 2.0], [0.0, 0.0, 5.0]])
    batch = epsilon_greedy(qv, 0.4, np.random.default_rng(5))
    rng = np.random.default_rng(5)
    one_by_one = [epsilon_greedy(row, 0.4, rng) for row in qv]
    assert_array_equal(batch, one_by_one)
    assert all(isinstance(a, int) for a in one_by_one)
