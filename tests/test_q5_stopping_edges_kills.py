"""Q5: the stopping rules at their edges, and what the blocked sweep stores.

Written against the mutants of ``bellman.planning`` and ``bellman.planning_fast`` that the
earlier tests let survive:

- a residual *equal* to the threshold stops (the rule is ``<=``): on ``two_state`` the
  residuals ``4 / 2^t`` are exact binary fractions, and at gamma = 1/2 the threshold
  ``tol (1 - gamma) / gamma`` is ``tol`` itself, so ``tol = 2^-10`` is met exactly at
  sweep 12; for the uniform policy the residuals are ``(3/4) 2^-(t-1)`` (t >= 2), met
  exactly at sweep 11 by ``tol = (3/4) 2^-10``;
- the returned mask keeps exactly the actions within ``2 gamma tol`` of the best: one state,
  two self-loops with rewards 1 and ``1 - d``, gamma = 1/2, started at ``v* = 2`` (so the
  first residual is 0): ``q = (2, 2 - d)``, and with ``2 gamma tol = tol`` the second action
  is kept for ``d = 0.8 tol`` and dropped for ``d = 1.2 tol``;
- the default ``max_iter`` is 100 000: a self-loop with reward 1 and
  ``gamma = 2^(-1/50000)`` has residuals ``gamma^(t-1)``, and a threshold of
  ``0.25 gamma^-1/2`` is first met at sweep 100 001;
- the blocked sweep keeps int32 successor tables, action-major and C-contiguous.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import FiniteMDP, uniform_policy
from bellman.planning import ConvergenceError, iterative_policy_evaluation, value_iteration
from bellman.planning_fast import BlockedSweep, value_iteration_deterministic
from kills_fixtures import two_state
from kills_fixtures_episodic import proper


def _two_loops(d):
    P = np.ones((1, 2, 1))
    return FiniteMDP(P, np.array([[1.0, 1.0 - d]]), 0.5, ("a", "b"))


@pytest.mark.parametrize("block", [1, 2, 64])
def test_q5_a_residual_equal_to_the_threshold_stops(block):
    tol = 2.0**-10
    assert value_iteration(two_state(), tol=tol).iterations == 12
    assert value_iteration(two_state(sparse=True), tol=tol).iterations == 12
    nxt, rew = np.array([[0, 1], [1, 0]]), np.array([[1.0, 0.0], [2.0, 0.0]])
    res = value_iteration_deterministic(nxt, rew, 0.5, tol=tol, block=block)
    assert res.iterations == 12 and res.residuals[-1] == tol
    # just below: one more sweep
    assert value_iteration(two_state(), tol=tol * (1 - 1e-12)).iterations == 13
    res = value_iteration_deterministic(nxt, rew, 0.5, tol=tol * (1 - 1e-12), block=block)
    assert res.iterations == 13


def test_q5_iterative_evaluation_residual_equal_to_the_threshold_stops():
    mdp = two_state()
    res = iterative_policy_evaluation(mdp, uniform_policy(mdp), tol=0.75 * 2.0**-10)
    assert res.iterations == 11 and res.residuals[-1] == 0.75 * 2.0**-10


@pytest.mark.parametrize(("d", "kept"), [(0.8, True), (1.2, False)])
def test_q5_the_mask_keeps_what_lies_within_two_gamma_tol(d, kept):
    tol = 1e-3
    res = value_iteration(_two_loops(d * tol), tol=tol, v0=[2.0])
    assert res.iterations == 1
    assert_array_equal(res.policy, [[True, kept]])
    fast = value_iteration_deterministic([[0, 0]], [[1.0, 1.0 - d * tol]], 0.5, tol=tol, v0=[2.0])
    assert fast.iterations == 1
    assert_array_equal(fast.policy, [[True, kept]])


def test_q5_the_default_sweep_limit_is_one_hundred_thousand():
    g = 2.0 ** (-1 / 50000)
    tol = 0.25 * g**-0.5 * g / (1 - g)  # threshold 0.25 gamma^-1/2
    with pytest.raises(ConvergenceError) as info:
        value_iteration_deterministic([[0]], [[1.0]], g, tol=tol)
    assert info.value.iterations == 100_000
    with pytest.raises(ConvergenceError) as info:
        value_iteration(FiniteMDP(np.ones((1, 1, 1)), np.ones((1, 1)), g, ("a",)), tol=tol)
    assert info.value.iterations == 100_000


def test_q5_the_blocked_sweep_stores_int32_action_major_tables():
    nxt = np.arange(300).reshape(100, 3) % 100
    rew = np.arange(300, dtype=float).reshape(100, 3)
    sw = BlockedSweep.build(nxt, rew, 0.5, 7)
    assert sw.next_t.dtype == np.int32 and sw.next_t.shape == (3, 100)
    assert sw.next_t.flags.c_contiguous and sw.reward_t.flags.c_contiguous
    assert sw.reward_t.dtype == np.float64
    assert_array_equal(sw.next_t, nxt.T)
    assert_array_equal(sw.reward_t, rew.T)
    assert sw.block == 7 and type(sw.block) is int and sw.gamma == 0.5


def test_q5_the_default_tolerance_is_1e_minus_10():
    """Residuals 4 / 2^t (value iteration) and (3/4) 2^-(t-1) (uniform evaluation), gamma 1/2.

    The threshold is tol: 4 / 2^t <= 1e-10 first at t = 36; (3/4) 2^-(t-1) <= 1e-10 at 34.
    """
    mdp = two_state()
    assert value_iteration(mdp).iterations == 36
    assert iterative_policy_evaluation(mdp, uniform_policy(mdp)).iterations == 34
    nxt, rew = np.array([[0, 1], [1, 0]]), np.array([[1.0, 0.0], [2.0, 0.0]])
    assert value_iteration_deterministic(nxt, rew, 0.5).iterations == 36


def test_q5_a_terminal_start_value_does_not_count_in_the_episodic_rule():
    """proper() from v0 = (7, 6, x): sweep 1 gives (7, 6 + x/2, 0).

    Only the non-terminal changes are weighed (weights 1/3, 1/2): 6 * (x/2) / 2 = 1.5 x. For
    x = 5e-4 that is 7.5e-4 <= tol = 1e-3, so one sweep is enough; the terminal state's
    change x (its value is 0 by definition) is not part of the rule.
    """
    res = value_iteration(proper(), tol=1e-3, v0=[7.0, 6.0, 5e-4])
    assert res.iterations == 1
    assert_allclose(res.values, [7.0, 6.0 + 2.5e-4, 0.0], rtol=0, atol=1e-14)


def test_q5_iterative_evaluation_with_two_expected_steps_is_not_cut_short():
    """proper() under b everywhere: m = (1, 2), so the threshold is tol / (2 - 1) = tol.

    ``V_t(1) = 6 - 6 / 2^t``, ``V_t(0) = 0``: residual ``3 / 2^(t-1)``, at most 1e-3 first at
    ``t = 13``.
    """
    b = np.array([[0.0, 1.0], [0.0, 1.0], [1.0, 0.0]])
    res = iterative_policy_evaluation(proper(), b, tol=1e-3)
    assert res.iterations == 13
    assert_array_equal(res.values[[0, 2]], [0.0, 0.0])
