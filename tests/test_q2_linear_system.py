"""Q2: policy evaluation as the linear system (I - gamma P_pi) v = r_pi.

The two-state example of the report is checked by hand; the linear solve is compared with
iterative evaluation (a different algorithm) and the dense solve with the sparse one; bad
input is refused with a ValueError that names the problem.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.mdp import (
    FiniteMDP,
    P_pi,
    deterministic_policy,
    policy_from_probabilities,
    r_pi,
    uniform_policy,
)
from bellman.planning import iterative_policy_evaluation, linear_system, policy_evaluation
from strategies import finite_mdps


def two_state(gamma: float, r1: float, r2: float) -> FiniteMDP:
    """s1 -> s2 with reward r1, s2 -> s1 with reward r2 (one action): the report's example."""
    P = np.zeros((2, 1, 2))
    P[0, 0, 1] = P[1, 0, 0] = 1.0
    R = np.array([[r1], [r2]])
    return FiniteMDP(P, R, gamma, ("go",))


def test_q2_two_state_system_by_hand():
    gamma, r1, r2 = 0.5, 2.0, -1.0
    mdp = two_state(gamma, r1, r2)
    A, b = linear_system(mdp, np.ones((2, 1)))
    # A = [[1, -gamma], [-gamma, 1]], b = [r1, r2]: worked by hand in the report's Q2.
    assert_allclose(A, [[1.0, -0.5], [-0.5, 1.0]], atol=1e-15)
    assert_allclose(b, [2.0, -1.0], atol=1e-15)
    # v1 = (r1 + gamma r2) / (1 - gamma^2) = 1.5 / 0.75 = 2, v2 = (r2 + gamma r1) / 0.75 = 0.
    assert_allclose(policy_evaluation(mdp, np.ones((2, 1))), [2.0, 0.0], atol=1e-12)


def test_q2_stay_or_switch_closed_form():
    """Two states, switch with probability p, stay otherwise; reward r_i in state i."""
    gamma, p, r = 0.9, 0.3, np.array([1.0, 4.0])
    P = np.array([[[1 - p, p]], [[p, 1 - p]]])
    mdp = FiniteMDP(P, np.repeat(r[:, None], 1, axis=1), gamma, ("go",))
    # Solve [[1 - g(1-p), -g p], [-g p, 1 - g(1-p)]] v = r by Cramer's rule.
    a, c = 1 - gamma * (1 - p), -gamma * p
    det = a * a - c * c
    expected = np.array([(a * r[0] - c * r[1]) / det, (a * r[1] - c * r[0]) / det])
    assert_allclose(det, (1 - gamma) * (1 - gamma + 2 * gamma * p), rtol=1e-12)
    assert_allclose(policy_evaluation(mdp, np.ones((2, 1))), expected, rtol=1e-12)


def test_q2_deterministic_entries_match_the_formula():
    """A_ij = 1[i=j] - gamma sum_a pi(a|s_i) 1[s_j = next(s_i,a)], b_i = sum_a pi R(s_i, next)."""
    world = Gridworld()
    mdp = world.to_mdp(0.9)
    pi = policy_from_probabilities(mdp, {"north": 0.7, "south": 0.1, "east": 0.1, "west": 0.1})
    A_expected = np.eye(world.n_states)
    b_expected = np.zeros(world.n_states)
    for i in range(world.n_states):
        for a, name in enumerate(ACTIONS):
            nxt, reward = world.step(world.cell(i), name)
            A_expected[i, world.state(nxt)] -= 0.9 * pi[i, a]
            b_expected[i] += pi[i, a] * reward
    A, b = linear_system(mdp, pi)
    assert_allclose(A, A_expected, atol=1e-14)
    assert_allclose(b, b_expected, atol=1e-14)


@given(finite_mdps(max_states=6, max_actions=3, gamma=st.sampled_from([0.0, 0.3, 0.9, 0.95])))
def test_q2_linear_solve_equals_iterative_evaluation(mdp):
    pi = uniform_policy(mdp)
    exact = policy_evaluation(mdp, pi)
    iterative = iterative_policy_evaluation(mdp, pi, tol=1e-9)
    assert iterative.converged
    assert_allclose(iterative.values, exact, rtol=0, atol=1e-9)


@given(finite_mdps(max_states=6, max_actions=3))
def test_q2_dense_solve_equals_sparse_solve(mdp):
    pi = uniform_policy(mdp)
    dense = policy_evaluation(mdp, pi, method="dense")
    sparse = policy_evaluation(mdp, pi, method="sparse")
    assert_allclose(sparse, dense, rtol=1e-10, atol=1e-10)


def test_q2_sparse_gridworld_model_equals_dense_model():
    world = Gridworld(size=7)
    dense, sparse = world.to_mdp(0.9, sparse=False), world.to_mdp(0.9, sparse=True)
    pi = deterministic_policy(dense, np.arange(world.n_states) % 4)
    assert sp.issparse(P_pi(sparse, pi))
    assert_allclose(P_pi(sparse, pi).toarray(), P_pi(dense, pi), atol=0)
    assert_allclose(r_pi(sparse, pi), r_pi(dense, pi), atol=0)
    assert_allclose(policy_evaluation(sparse, pi), policy_evaluation(dense, pi), atol=1e-10)


@given(finite_mdps(max_states=6, max_actions=3, gamma=st.sampled_from([0.5, 0.9, 0.99])))
def test_q2_matrix_is_invertible_for_gamma_below_one(mdp):
    A, _ = linear_system(mdp, uniform_policy(mdp))
    # Strict diagonal dominance by rows: |A_ii| - sum_{j != i} |A_ij| >= 1 - gamma > 0.
    diag = np.abs(np.diag(A))
    off = np.abs(A).sum(axis=1) - diag
    assert np.all(diag - off >= (1 - mdp.gamma) - 1e-12)
    assert np.linalg.matrix_rank(A) == mdp.n_states


# --- bad input ------------------------------------------------------------------------------


def _ok_arrays():
    P = np.zeros((2, 1, 2))
    P[0, 0, 1] = P[1, 0, 0] = 1.0
    return P, np.zeros((2, 1))


def test_q2_gamma_one_is_singular_and_refused():
    mdp = two_state(1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="gamma = 1"):
        policy_evaluation(mdp, np.ones((2, 1)))


@pytest.mark.parametrize("gamma", [-0.1, 1.2, float("nan"), "high", None])
def test_q2_gamma_outside_its_range_is_refused(gamma):
    P, R = _ok_arrays()
    with pytest.raises(ValueError, match="gamma"):
        FiniteMDP(P, R, gamma, ("go",))


def test_q2_negative_probability_is_refused():
    P, R = _ok_arrays()
    P[0, 0] = [-0.5, 1.5]
    with pytest.raises(ValueError, match="non-negative"):
        FiniteMDP(P, R, 0.9, ("go",))


def test_q2_probabilities_not_summing_to_one_are_refused():
    P, R = _ok_arrays()
    P[1, 0] = [0.5, 0.4]
    with pytest.raises(ValueError, match=r"sum to 1.*\(1, 0\)"):
        FiniteMDP(P, R, 0.9, ("go",))


def test_q2_sparse_rows_not_summing_to_one_are_refused():
    P = sp.csr_array(np.array([[0.0, 1.0], [0.3, 0.3]]))
    with pytest.raises(ValueError, match="sum to 1"):
        FiniteMDP(P, np.zeros((2, 1)), 0.9, ("go",))


@pytest.mark.parametrize(
    ("P_shape", "R_shape", "match"),
    [
        ((2, 1), (2, 1), "shape \\(S, A, S\\)"),
        ((2, 1, 3), (2, 1), "shape \\(S, A, S\\)"),
        ((2, 1, 2), (3, 1), "R must have shape"),
    ],
)
def test_q2_wrong_shapes_are_refused(P_shape, R_shape, match):
    P = np.zeros(P_shape)
    P[..., 0] = 1.0
    with pytest.raises(ValueError, match=match):
        FiniteMDP(P, np.zeros(R_shape), 0.9, ("go",))


def test_q2_policy_of_wrong_shape_or_not_a_distribution_is_refused():
    mdp = two_state(0.9, 0.0, 0.0)
    with pytest.raises(ValueError, match="policy must have shape"):
        policy_evaluation(mdp, np.ones((3, 1)))
    with pytest.raises(ValueError, match="sum to 1"):
        policy_evaluation(mdp, np.full((2, 1), 0.5))


def test_q2_unknown_action_names_are_refused():
    mdp = Gridworld().to_mdp(0.9)
    with pytest.raises(ValueError, match="unknown action 'up'"):
        policy_from_probabilities(mdp, {"up": 0.7, "south": 0.1, "east": 0.1, "west": 0.1})
    with pytest.raises(ValueError, match="unknown action"):
        Gridworld().step((0, 0), "jump")


def test_q2_singular_episodic_policy_is_refused():
    """Gamma = 1 with a terminal state, but a policy that never reaches it: singular."""
    P = np.zeros((2, 2, 2))
    P[0, 0, 0] = 1.0  # action 0 in state 0: stay forever
    P[0, 1, 1] = 1.0  # action 1: reach the terminal state
    P[1, :, 1] = 1.0
    mdp = FiniteMDP(P, np.zeros((2, 2)), 1.0, ("stay", "end"), terminal=np.array([False, True]))
    assert_allclose(policy_evaluation(mdp, np.array([[0.0, 1.0], [1.0, 0.0]])), [0, 0], atol=0)
    with pytest.raises(ValueError, match="singular"):
        policy_evaluation(mdp, np.array([[1.0, 0.0], [1.0, 0.0]]))
