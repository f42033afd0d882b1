"""Q4: policy iteration step by step on a chain solved by hand, and the greedy tie rule.

Written against the mutants of ``bellman.planning`` (``policy_iteration``, ``greedy_mask``,
``greedy_policy``, ``iterative_policy_evaluation``) that the earlier tests let survive.

The chain (gamma = 0.9, continuing): states 0..3, action ``rest`` stays with reward 0,
action ``walk`` moves right with reward -1, except in state 3 where it stays with reward 1.
From ``rest`` everywhere (v = 0) only state 3 gains by walking; then ``walk`` pays in the
state to its left, and so on, one state per improvement:
``v(3) = 1 / (1 - 0.9) = 10``, ``v(2) = -1 + 0.9 * 10 = 8``, ``v(1) = -1 + 7.2 = 6.2``,
``v(0) = -1 + 5.58 = 4.58``. Each improvement changes only the newly switched state, so the
residuals are 10, 8, 6.2, 4.58, and the fifth evaluation finds the policy stable.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import FiniteMDP, uniform_policy
from bellman.planning import (
    ConvergenceError,
    greedy_mask,
    greedy_policy,
    iterative_policy_evaluation,
    policy_iteration,
    q_from_v,
)
from helpers import raises_exactly as _raises
from kills_fixtures import two_state

V_CHAIN = [4.58, 6.2, 8.0, 10.0]


def _chain(gamma=0.9):
    P = np.zeros((4, 2, 4))
    R = np.zeros((4, 2))
    for s in range(4):
        P[s, 0, s] = 1.0
        P[s, 1, min(s + 1, 3)] = 1.0
        R[s, 1] = -1.0
    R[3, 1] = 1.0
    return FiniteMDP(P, R, gamma, ("rest", "walk"))


@pytest.mark.parametrize("method", ["dense", "sparse", "auto"])
def test_q4_policy_iteration_improves_one_state_at_a_time(method):
    res = policy_iteration(_chain(), method=method)
    assert res.converged and res.iterations == 5
    assert_allclose(res.values, V_CHAIN, rtol=0, atol=1e-12)
    assert_allclose(res.residuals, [10.0, 8.0, 6.2, 4.58], rtol=0, atol=1e-12)
    assert res.residuals.dtype == np.float64
    assert_array_equal(res.policy, [[False, True]] * 4)
    assert_allclose(res.q, q_from_v(_chain(), res.values), rtol=0, atol=0)
    # q(s, rest) = 0.9 v(s), q(s, walk) = v(s)
    assert_allclose(res.q[:, 0], 0.9 * np.array(V_CHAIN), rtol=0, atol=1e-12)


def test_q4_policy_iteration_gives_up_with_the_last_residual():
    with pytest.raises(ConvergenceError) as info:
        policy_iteration(_chain(), max_iter=3)
    # three evaluations: residuals 10 and 8 so far
    assert (info.value.iterations, info.value.tol) == (3, 0.0)
    assert info.value.residual == pytest.approx(8.0, rel=1e-12)
    assert str(info.value) == (
        "policy_iteration did not converge in 3 iterations: last sup-norm residual 8.000e+00, "
        "tolerance 0.000e+00"
    )
    assert policy_iteration(_chain(), max_iter=5).iterations == 5
    with pytest.raises(ConvergenceError):
        policy_iteration(_chain(), max_iter=4)


def test_q4_greedy_mask_on_any_number_of_leading_axes():
    q = np.array([[[1.0, 3.0, 2.0], [5.0, 4.0, 5.0]], [[0.0, 0.0, -1.0], [7.0, 8.0, 9.0]]])
    expected = [[[False, True, False], [True, False, True]],
                [[True, True, False], [False, False, True]]]  # fmt: skip
    assert_array_equal(greedy_mask(q), expected)
    assert_array_equal(greedy_mask([2.0, 1.0, 2.0]), [True, False, True])
    _raises("q must have an action axis of length >= 1, got shape (3, 0)", greedy_mask,
            np.zeros((3, 0)))  # fmt: skip
    _raises("q must have an action axis of length >= 1, got shape (2, 3, 0)", greedy_mask,
            np.zeros((2, 3, 0)))  # fmt: skip
    _raises("q must have an action axis of length >= 1, got shape ()", greedy_mask, 1.0)


def test_q4_greedy_tie_tolerance_is_relative_above_one_and_absolute_below():
    # |best| <= 1: the tolerance is atol = 1e-9 itself
    assert_array_equal(greedy_mask([0.0, -0.9e-9, -1.5e-9]), [True, True, False])
    assert_array_equal(greedy_mask([0.5, 0.5 - 1.5e-9]), [True, False])
    # |best| = 10: the tolerance is 1e-8
    assert_array_equal(greedy_mask([10.0, 10.0 - 5e-9, 10.0 - 2e-8]), [True, True, False])
    assert_array_equal(greedy_mask([-10.0, -10.0 - 5e-9, -10.0 - 2e-8]), [True, True, False])
    # no tolerance at all: only the maximum itself
    assert_array_equal(greedy_mask([1.0, 2.0, 2.0 - 1e-12], atol=0.0), [False, True, False])
    assert_array_equal(greedy_mask([1.0, 2.0], atol=0.4), [False, True])
    assert_array_equal(greedy_mask([1.0, 2.0], atol=0.4, slack=1.0), [True, True])
    assert_array_equal(greedy_mask([1.0, 2.0], atol=0.0, slack=0.5), [False, True])
    # the slack replaces the relative tolerance only where it is larger
    assert_array_equal(greedy_mask([10.0, 10.0 - 5e-9], slack=1e-9), [True, True])
    _raises("atol must be a finite number in [0, inf), got -1 (int)", greedy_mask, [1.0], atol=-1)
    _raises("slack must be a finite number in [0, inf), got -1 (int)", greedy_mask, [1.0],
            slack=-1)  # fmt: skip
    _raises("q must contain only finite numbers, got NaN or infinity", greedy_mask,
            [np.nan, 1.0])  # fmt: skip


def test_q4_greedy_policy_of_the_hand_solved_values():
    mdp = two_state()
    # v* = (2, 4): q(0) = (2, 2), a tie kept; q(1) = (4, 1)
    assert_array_equal(greedy_policy(mdp, [2.0, 4.0]), [[True, True], [True, False]])
    # with no tolerance the tie still holds (both are exactly 2.0)
    assert_array_equal(greedy_policy(mdp, [2.0, 4.0], atol=0.0), [[True, True], [True, False]])
    # q(0) = (1 + 1.0/2, 4.5/2) = (1.5, 2.25): go
    assert_array_equal(greedy_policy(mdp, [1.0, 4.5], atol=0.2), [[False, True], [True, False]])
    _raises("atol must be a finite number in [0, inf), got -1 (int)", greedy_policy, mdp,
            [2.0, 4.0], atol=-1)  # fmt: skip


def test_q2_iterative_evaluation_sweep_count_and_fields_by_hand():
    """Uniform policy on two_state: V_{t+1} - V_t = (3/4) 2^-t for t >= 1, V_1 - V_0 = (1/2, 1).

    The threshold at gamma = 1/2 is tol itself: for tol = 1e-3 the first residual at most
    1e-3 is (3/4) 2^-10, at sweep 11.
    """
    mdp = two_state()
    res = iterative_policy_evaluation(mdp, uniform_policy(mdp), tol=1e-3)
    assert res.iterations == 11 and res.converged
    t = np.arange(2, 12)
    assert_allclose(res.residuals, np.r_[1.0, 0.75 * 2.0 ** -(t - 1)], rtol=0, atol=1e-15)
    assert np.max(np.abs(res.values - [1.25, 1.75])) <= 1e-3
    assert_allclose(res.q, q_from_v(mdp, res.values), rtol=0, atol=0)
    # q(0) = (1 + 5/8, 7/8), q(1) = (2 + 7/8, 5/8) near v_pi: stay in both
    assert_array_equal(res.policy, [[True, False], [True, False]])
    assert res.history is None
