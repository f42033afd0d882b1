"""Q5 at gamma = 1: the episodic stopping rules stop at the sweep worked out by hand.

Written against the mutants of ``bellman.planning`` that the earlier tests let survive: a
stopping rule that stops late still returns a value within ``tol``, so the sweep at which
each planner stops is checked against its hand-derived count on ``proper()`` of
``kills_fixtures_episodic`` (iterates ``V_t(1) = 6 - 6 / 2^t``, ``V_t(0) = 7 - 6 / 2^(t-1)``).

- Value iteration: ``xi = (3, 2, 0)``, weights ``1 / xi = (1/3, 1/2)``; the weighted change
  of sweep ``t`` is ``max(6 / 2^(t-1) / 3, 6 / 2^t / 2) = 4 / 2^t`` and the factor
  ``max(xi) (max(xi) - 1) = 6``: it stops at the first ``t`` with ``24 / 2^t <= tol``.
- Iterative evaluation of (a, b): ``m = max expected steps = 3``; it stops at the first ``t``
  with ``6 / 2^(t-1) <= tol / (m - 1) = tol / 2``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import deterministic_policy, uniform_policy
from bellman.planning import (
    iterative_policy_evaluation,
    policy_evaluation,
    policy_iteration,
    value_iteration,
)
from helpers import raises_exactly as _raises
from kills_fixtures import episodic, two_state
from kills_fixtures_episodic import proper

AB = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])


@pytest.mark.parametrize("sparse", [False, True])
@pytest.mark.parametrize("tol", [1e-3, 1e-6])
def test_q5_value_iteration_at_gamma_one_stops_at_the_hand_counted_sweep(tol, sparse):
    res = value_iteration(proper(sparse=sparse), tol=tol, record_history=True)
    t = math.ceil(math.log2(24 / tol))  # 15 for 1e-3, 25 for 1e-6
    assert res.iterations == t and res.converged
    k = np.arange(2, t + 1)
    assert_allclose(res.residuals[1:], 6 / 2.0 ** (k - 1), rtol=0, atol=1e-12)
    assert_allclose(res.values, [7 - 6 / 2 ** (t - 1), 6 - 6 / 2**t, 0.0], rtol=0, atol=1e-12)
    assert np.max(np.abs(res.values - [7.0, 6.0, 0.0])) <= tol
    # a in 0 and b in 1 are the greedy actions, and nothing else is within 2 tol
    assert_array_equal(res.policy, [[True, False], [False, True], [True, True]])


@pytest.mark.parametrize("tol", [1e-3, 1e-6])
def test_q5_iterative_evaluation_at_gamma_one_stops_at_the_hand_counted_sweep(tol):
    res = iterative_policy_evaluation(proper(), AB, tol=tol)
    t = 1 + math.ceil(math.log2(12 / tol))  # 6 / 2^(t-1) <= tol / 2
    assert res.iterations == t and res.converged
    assert_allclose(res.values, [7 - 6 / 2 ** (t - 1), 6 - 6 / 2**t, 0.0], rtol=0, atol=1e-12)
    assert np.max(np.abs(res.values - policy_evaluation(proper(), AB))) <= tol


def test_q5_iterative_evaluation_stops_after_one_sweep_when_every_walk_is_one_step():
    """With b in 0 and a in 1 both states end at their first step (m = 1): V_1 = r_pi is exact.

    The residual of that sweep is 2, far above any tolerance, yet no further sweep is needed.
    """
    ba = np.array([[0.0, 1.0], [1.0, 0.0], [1.0, 0.0]])
    res = iterative_policy_evaluation(proper(), ba, tol=1e-12)
    assert res.iterations == 1 and res.converged
    assert_array_equal(res.values, [0.0, 2.0, 0.0])
    assert_array_equal(res.residuals, [2.0])


def test_q5_episodic_refusals_name_the_planner():
    _raises(
        "value_iteration: gamma = 1 needs every policy to reach a terminal state with "
        "probability 1, but from state 0 some policy never does (2 such states); use gamma < 1",
        value_iteration, episodic(),
    )  # fmt: skip
    _raises(
        "policy_iteration: gamma = 1 needs every policy to reach a terminal state with "
        "probability 1, but from state 0 some policy never does (2 such states); use gamma < 1",
        policy_iteration, episodic(),
    )  # fmt: skip
    _raises(
        "iterative_policy_evaluation: gamma = 1 needs terminal states that the policy reaches "
        "with probability 1; this MDP has none: use gamma < 1",
        iterative_policy_evaluation, two_state(gamma=1.0), uniform_policy(two_state()),
    )  # fmt: skip
    _raises(
        "iterative_policy_evaluation: gamma = 1 needs the policy pi to reach a terminal state "
        "with probability 1, but from state 0 it never does (2 such states), so I - P_pi is "
        "singular; use gamma < 1",
        iterative_policy_evaluation, episodic(), deterministic_policy(episodic(), [1, 1, 1]),
    )  # fmt: skip
    # below gamma = 1 the same improper policies are evaluated
    assert iterative_policy_evaluation(episodic(gamma=0.5), uniform_policy(episodic())).converged
    assert value_iteration(episodic(gamma=0.5)).converged


@pytest.mark.parametrize("method", ["dense", "sparse", "auto"])
def test_q5_policy_iteration_at_gamma_one_by_hand(method):
    res = policy_iteration(proper(), method=method)
    assert_allclose(res.values, [7.0, 6.0, 0.0], rtol=0, atol=1e-12)
    # from a everywhere: v = (3, 2, 0); then b in 1: v = (7, 6, 0); a change of 4
    assert res.iterations == 2
    assert_allclose(res.residuals, [4.0], rtol=0, atol=1e-12)
    assert_array_equal(res.policy, [[True, False], [False, True], [True, True]])
