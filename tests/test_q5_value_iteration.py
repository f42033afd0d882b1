"""Q5: value iteration converges, with ||V_t - V*|| <= gamma^t ||V_0 - V*|| at every iteration.

``V*`` always comes from another route than value iteration: policy iteration (exact linear
solves) on random MDPs, brute force over deterministic policies on tiny ones.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.gridworld import Gridworld
from bellman.mdp import FiniteMDP
from bellman.planning import ConvergenceError, policy_iteration, value_iteration
from oracles import brute_force_values, q_by_loops
from strategies import finite_mdps, value_vectors

GAMMAS = st.sampled_from([0.0, 0.3, 0.5, 0.8, 0.9, 0.95])


@given(data=st.data(), mdp=finite_mdps(gamma=GAMMAS))
def test_q5_error_bound_holds_at_every_iteration(data, mdp):
    v_star = policy_iteration(mdp).values
    v0 = data.draw(value_vectors(mdp.n_states, bound=50.0))
    result = value_iteration(mdp, tol=1e-9, v0=v0, record_history=True)
    errors = np.max(np.abs(result.history - v_star), axis=1)
    bound = mdp.gamma ** np.arange(errors.size) * errors[0]
    # Slack for the round-off in V* and in the iterates (values are at most ~200 here).
    assert np.all(errors <= bound + 1e-9), (errors - bound).max()


@given(mdp=finite_mdps(gamma=GAMMAS))
def test_q5_a_posteriori_bound_behind_the_stopping_rule(mdp):
    # ||V_t - V*|| <= gamma / (1 - gamma) ||V_t - V_{t-1}||, the bound the stopping rule uses.
    v_star = policy_iteration(mdp).values
    result = value_iteration(mdp, tol=1e-9, record_history=True)
    errors = np.max(np.abs(result.history[1:] - v_star), axis=1)
    steps = np.max(np.abs(np.diff(result.history, axis=0)), axis=1)
    assert_allclose(steps, result.residuals, rtol=0, atol=0)
    assert np.all(errors <= mdp.gamma / (1 - mdp.gamma) * steps + 1e-9)


@pytest.mark.parametrize("tol", [1e-1, 1e-4, 1e-7, 1e-10])
@given(mdp=finite_mdps(gamma=st.sampled_from([0.5, 0.9, 0.95])))
def test_q5_value_iteration_meets_the_tolerance_it_promises(tol, mdp):
    v_star = policy_iteration(mdp).values
    result = value_iteration(mdp, tol=tol)
    assert result.converged
    assert np.max(np.abs(result.values - v_star)) <= tol + 1e-11
    # It stops at the first sweep meeting the rule gamma/(1-gamma) residual <= tol.
    rule = mdp.gamma / (1 - mdp.gamma) * result.residuals
    assert rule[-1] <= tol
    assert np.all(rule[:-1] > tol)
    # Every optimal action is kept in the mask, however loose the tolerance.
    q_star = q_by_loops(mdp, v_star)
    exact_best = q_star >= q_star.max(axis=1, keepdims=True) - 1e-12
    assert np.all(result.policy[exact_best])


@given(mdp=finite_mdps(max_states=4, max_actions=3, gamma=GAMMAS))
def test_q5_value_iteration_agrees_with_brute_force_and_policy_iteration(mdp):
    result = value_iteration(mdp, tol=1e-10)
    v_best = brute_force_values(mdp).max(axis=0)
    pi_result = policy_iteration(mdp)
    assert_allclose(result.values, v_best, rtol=0, atol=1e-9)
    assert_allclose(result.values, pi_result.values, rtol=0, atol=1e-9)
    # The greedy masks agree wherever no two action values are within 1e-6 of each other.
    q = pi_result.q
    gaps = np.sort(q, axis=1)
    clear = (gaps[:, -1] - gaps[:, -2] > 1e-6) if mdp.n_actions > 1 else np.ones(mdp.n_states, bool)
    assert_array_equal(result.policy[clear], pi_result.policy[clear])


def test_q5_gamma_zero_is_one_exact_sweep():
    mdp = Gridworld().to_mdp(0.0)
    result = value_iteration(mdp)
    assert result.iterations == 1
    # v* with gamma = 0 is the best immediate reward: 10 in A, 5 in B, 0 elsewhere.
    expected = np.zeros(25)
    expected[[1, 3]] = [10.0, 5.0]
    assert_allclose(result.values, expected, rtol=0, atol=0)


def test_q5_non_convergence_reports_iterations_and_last_residual():
    mdp = Gridworld().to_mdp(0.9)
    with pytest.raises(ConvergenceError, match=r"3 iterations.*residual") as info:
        value_iteration(mdp, tol=1e-10, max_iter=3)
    # By hand: from V_0 = 0, V_1 = 10 in A (5 in B) and V_2 = V_1 + 0.9 * 10 in the cells next
    # to A, so each sweep adds 0.9^t * 10 somewhere: the third residual is 0.9^2 * 10.
    assert info.value.iterations == 3
    assert_allclose(info.value.residual, 0.81 * 10, rtol=1e-12, atol=0)
    assert info.value.tol == 1e-10


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tol": 0.0}, "tol must be a positive number, got 0.0"),
        ({"tol": -1e-3}, "tol must be a positive number"),
        ({"tol": float("nan")}, "tol must be a positive number"),
        ({"tol": float("inf")}, "tol must be a positive number"),
        ({"tol": "small"}, "tol must be a positive number, got 'small'"),
        ({"max_iter": 0}, "max_iter must be a positive integer, got 0"),
        ({"max_iter": -5}, "max_iter must be a positive integer"),
        ({"max_iter": 2.5}, "max_iter must be a positive integer, got 2.5"),
        ({"max_iter": True}, "max_iter must be a positive integer"),
        ({"v0": np.zeros(3)}, r"v0 must have shape \(S,\) = \(25,\), got \(3,\)"),
    ],
)
def test_q5_bad_arguments_get_a_clear_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        value_iteration(Gridworld().to_mdp(0.9), **kwargs)


@pytest.mark.parametrize("gamma", [1.2, -0.1, float("nan"), float("inf"), "0.9x"])
def test_q5_bad_gamma_is_refused_with_its_value(gamma):
    P = np.ones((1, 1, 1))
    with pytest.raises(ValueError, match=r"gamma must (lie in \[0, 1\]|be a number)"):
        FiniteMDP(P, np.zeros((1, 1)), gamma, ("a",))
    with pytest.raises(ValueError, match="gamma must"):
        Gridworld().to_mdp(0.5).with_gamma(gamma)


def test_q5_gamma_one_on_a_continuing_mdp_is_refused():
    with pytest.raises(ValueError, match="gamma < 1 on a continuing MDP.*got gamma = 1.0"):
        value_iteration(Gridworld().to_mdp(1.0))
    with pytest.raises(ValueError, match="max_iter must be a positive integer"):
        policy_iteration(Gridworld().to_mdp(0.9), max_iter=0)


def test_q5_gamma_one_is_allowed_on_an_episodic_mdp():
    # Two states: 0 --(reward 3)--> 1 (terminal). v*(0) = 3, v*(1) = 0.
    P = np.zeros((2, 1, 2))
    P[0, 0, 1] = 1.0
    P[1, 0, 1] = 1.0
    mdp = FiniteMDP(P, np.array([[3.0], [0.0]]), 1.0, ("go",), terminal=np.array([False, True]))
    assert_allclose(value_iteration(mdp).values, [3.0, 0.0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("tol", [1e-1, 1e-3, 1e-6])
def test_q5_loose_tolerance_still_keeps_every_tied_action(tol):
    # State 0 chooses between state 1 and state 2, each a self-loop paying 1: both actions are
    # optimal (v* = 10 everywhere at gamma 0.9). From V_0 = (0, 0, 5) the iterates of states
    # 1 and 2 differ by 0.9^t * 5 until convergence, so the mask must allow for the tolerance.
    P = np.zeros((3, 2, 3))
    P[0, 0, 1] = P[0, 1, 2] = 1.0
    P[1, :, 1] = P[2, :, 2] = 1.0
    R = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]])
    mdp = FiniteMDP(P, R, 0.9, ("to1", "to2"))
    result = value_iteration(mdp, tol=tol, v0=np.array([0.0, 0.0, 5.0]))
    assert result.q[0, 1] - result.q[0, 0] > 1e-9  # the iterates really are unequal
    assert_array_equal(result.policy, np.ones((3, 2), dtype=bool))
    assert_allclose(result.values, [9.0, 10.0, 10.0], rtol=0, atol=tol)
