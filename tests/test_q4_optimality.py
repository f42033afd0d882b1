"""Q4: the Bellman optimality operator, q from v, greedy policies, and q* (equations 1 and 2).

The oracle for ``v*`` on random MDPs is brute force (``tests/oracles.py``), independent of the
package: every deterministic policy is evaluated by ``numpy.linalg.solve`` on
``(I - gamma P_pi) v = r_pi`` and the componentwise maximum is taken.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import FiniteMDP
from bellman.planning import (
    bellman_optimality,
    greedy_action,
    greedy_mask,
    greedy_policy,
    policy_evaluation,
    policy_from_mask,
    policy_iteration,
    q_from_v,
)
from oracles import brute_force_values, q_by_loops
from strategies import finite_mdps, value_vectors

TINY = {"max_states": 4, "max_actions": 3}


# --- hand-computed cases ------------------------------------------------------------------


def two_state_mdp(gamma: float = 0.5) -> FiniteMDP:
    """State 0: 'stay' (reward 1, stay) or 'go' (reward 0, to state 1); state 1: both stay, 2."""
    P = np.zeros((2, 2, 2))
    P[0, 0, 0] = 1.0
    P[0, 1, 1] = 1.0
    P[1, :, 1] = 1.0
    R = np.array([[1.0, 0.0], [2.0, 2.0]])
    return FiniteMDP(P, R, gamma, ("stay", "go"))


def test_q4_q_from_v_hand_computed():
    # q(0, stay) = 1 + 0.5 v0, q(0, go) = 0 + 0.5 v1, q(1, .) = 2 + 0.5 v1.
    q = q_from_v(two_state_mdp(0.5), np.array([4.0, 10.0]))
    assert_allclose(q, [[3.0, 5.0], [7.0, 7.0]], rtol=0, atol=1e-12)


def test_q4_optimal_values_hand_computed():
    # v*(1) = 2 / (1 - 0.5) = 4; staying in 0 is worth 1 / 0.5 = 2, going is 0.5 * 4 = 2: a tie.
    mdp = two_state_mdp(0.5)
    result = policy_iteration(mdp)
    assert_allclose(result.values, [2.0, 4.0], rtol=0, atol=1e-12)
    assert_array_equal(result.policy, [[True, True], [True, True]])
    # With gamma = 0.6 going wins: 0.6 * 2 / 0.4 = 3 > 1 / 0.4 = 2.5.
    result = policy_iteration(two_state_mdp(0.6))
    assert_allclose(result.values, [3.0, 5.0], rtol=0, atol=1e-12)
    assert_array_equal(result.policy, [[False, True], [True, True]])


def test_q4_greedy_mask_keeps_ties_within_stated_tolerance():
    q = np.array([[1.0, 1.0 + 1e-12, 0.5], [3.0, 2.0, 3.0 - 1e-3], [-1.0, -1.0, -1.0]])
    mask = greedy_mask(q)
    assert_array_equal(mask, [[True, True, False], [True, False, False], [True, True, True]])
    # The tolerance is relative for large values: 1e-9 * 1e6 = 1e-3.
    big = np.array([[1e6, 1e6 - 5e-4, 1e6 - 5e-3]])
    assert_array_equal(greedy_mask(big), [[True, True, False]])
    # An absolute slack widens it.
    assert_array_equal(greedy_mask(q, slack=2e-3)[1], [True, False, True])


def test_q4_deterministic_tie_break_is_first_action_in_order():
    mask = np.array([[False, True, True, False], [True, False, False, True], [False] * 3 + [True]])
    assert_array_equal(greedy_action(mask), [1, 0, 3])
    with pytest.raises(ValueError, match="at least one True"):
        greedy_action(np.array([[False, False]]))


# --- properties on random MDPs --------------------------------------------------------------


@given(data=st.data(), mdp=finite_mdps())
def test_q4_optimality_operator_is_gamma_contraction(data, mdp):
    u = data.draw(value_vectors(mdp.n_states))
    v = data.draw(value_vectors(mdp.n_states))
    lhs = np.max(np.abs(bellman_optimality(mdp, u) - bellman_optimality(mdp, v)))
    rhs = mdp.gamma * np.max(np.abs(u - v))
    assert lhs <= rhs + 1e-9 * (1.0 + rhs)


@given(data=st.data(), mdp=finite_mdps())
def test_q4_q_from_v_and_operator_match_the_definition(data, mdp):
    v = data.draw(value_vectors(mdp.n_states))
    q = q_by_loops(mdp, v)
    assert_allclose(q_from_v(mdp, v), q, rtol=1e-12, atol=1e-10)
    assert_allclose(bellman_optimality(mdp, v), q.max(axis=1), rtol=1e-12, atol=1e-10)


@given(mdp=finite_mdps(**TINY))
def test_q4_no_deterministic_policy_beats_the_greedy_policy_of_v_star(mdp):
    values = brute_force_values(mdp)
    v_best = values.max(axis=0)
    # Some single policy attains the componentwise maximum (an optimal policy exists).
    assert np.any(np.all(values >= v_best - 1e-9 * (1 + np.abs(v_best)), axis=1))
    # Every greedy policy of v* (ties spread uniformly, or the tie-break) is worth exactly v*.
    mask = greedy_policy(mdp, v_best)
    for pi in (policy_from_mask(mask), np.eye(mdp.n_actions)[greedy_action(mask)]):
        v_pi = np.linalg.solve(
            np.eye(mdp.n_states) - mdp.gamma * np.einsum("sa,sat->st", pi, mdp.P),
            np.einsum("sa,sa->s", pi, mdp.expected_reward),
        )
        assert_allclose(v_pi, v_best, rtol=1e-9, atol=1e-8)


@given(mdp=finite_mdps(**TINY))
def test_q4_v_star_satisfies_equation_1(mdp):
    v_best = brute_force_values(mdp).max(axis=0)
    assert_allclose(q_by_loops(mdp, v_best).max(axis=1), v_best, rtol=1e-9, atol=1e-9)


@given(mdp=finite_mdps(**TINY))
def test_q4_q_star_satisfies_equation_2_and_v_star_is_its_max(mdp):
    result = policy_iteration(mdp)
    q_star = result.q
    # Equation (2): q*(s, a) = sum_s' p(s'|s, a) [R_a(s, s') + gamma max_a' q*(s', a')].
    P, R = np.asarray(mdp.P), np.asarray(mdp.R)
    rhs = np.einsum("sat,sat->sa", P, R + mdp.gamma * q_star.max(axis=1)[None, None, :])
    assert_allclose(q_star, rhs, rtol=1e-9, atol=1e-9)
    v_best = brute_force_values(mdp).max(axis=0)
    assert_allclose(q_star.max(axis=1), v_best, rtol=1e-9, atol=1e-8)
    assert_allclose(result.values, v_best, rtol=1e-9, atol=1e-8)


@given(mdp=finite_mdps(**TINY))
def test_q4_policy_iteration_policy_is_exactly_optimal(mdp):
    result = policy_iteration(mdp)
    pi = np.eye(mdp.n_actions)[greedy_action(result.policy)]
    v_best = brute_force_values(mdp).max(axis=0)
    assert_allclose(policy_evaluation(mdp, pi), v_best, rtol=1e-9, atol=1e-8)


def test_q4_policy_iteration_is_robust_to_ties():
    # Every action identical: every policy optimal, the loop must stop at once.
    P = np.full((3, 4, 3), 1.0 / 3.0)
    R = np.ones((3, 4))
    result = policy_iteration(FiniteMDP(P, R, 0.9, ("n", "s", "e", "w")))
    assert result.iterations == 1
    assert result.policy.all()
    assert_allclose(result.values, np.full(3, 10.0), rtol=1e-12, atol=1e-12)
