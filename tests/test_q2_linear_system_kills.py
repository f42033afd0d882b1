"""Q2: the MDP's derived arrays and the linear system ``(I - gamma P_pi) v = r_pi`` by hand.

The two-state and episodic MDPs of ``kills_fixtures`` are solved in closed form; dense and
sparse storage must give the same system and the same values (mutation testing).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import (
    FiniteMDP,
    P_pi,
    check_gamma,
    deterministic_policy,
    policy_from_probabilities,
    r_pi,
    uniform_policy,
)
from bellman.planning import iterative_policy_evaluation, linear_system, policy_evaluation
from kills_fixtures import episodic, two_state

TOL = 1e-12


def _dense(x):
    return x.toarray() if sp.issparse(x) else np.asarray(x)


@pytest.mark.parametrize("sparse", [False, True])
def test_q2_uniform_policy_system_by_hand(sparse):
    mdp = two_state(sparse=sparse)
    pi = uniform_policy(mdp)
    assert_allclose(pi, [[0.5, 0.5], [0.5, 0.5]], rtol=0, atol=0)
    assert_allclose(_dense(P_pi(mdp, pi)), [[0.5, 0.5], [0.5, 0.5]], rtol=0, atol=TOL)
    assert_allclose(r_pi(mdp, pi), [0.5, 1.0], rtol=0, atol=TOL)
    A, b = linear_system(mdp, pi)
    assert_allclose(_dense(A), [[0.75, -0.25], [-0.25, 0.75]], rtol=0, atol=TOL)
    assert_allclose(b, [0.5, 1.0], rtol=0, atol=TOL)
    for method in ("auto", "dense", "sparse"):
        assert_allclose(policy_evaluation(mdp, pi, method), [1.25, 1.75], rtol=0, atol=1e-12)


@pytest.mark.parametrize("sparse", [False, True])
def test_q2_a_skewed_policy_by_hand(sparse):
    """A policy staying with probability 1/4 in state 0 and 1 in state 1.

    v(1) = 2 / (1 - 1/2) = 4; v(0) = 1/4 (1 + v(0)/2) + 3/4 (v(1)/2) = 1/4 + v(0)/8 + 3/2,
    so v(0) = 2.
    """
    mdp = two_state(sparse=sparse)
    pi = np.array([[0.25, 0.75], [1.0, 0.0]])
    assert_allclose(_dense(P_pi(mdp, pi)), [[0.25, 0.75], [0.0, 1.0]], rtol=0, atol=TOL)
    assert_allclose(r_pi(mdp, pi), [0.25, 2.0], rtol=0, atol=TOL)
    assert_allclose(policy_evaluation(mdp, pi), [2.0, 4.0], rtol=0, atol=1e-12)
    it = iterative_policy_evaluation(mdp, pi, tol=1e-9)
    assert np.max(np.abs(it.values - [2.0, 4.0])) <= 1e-9
    assert it.converged and it.iterations == it.residuals.size
    assert_allclose(it.q, [[1 + it.values[0] / 2, it.values[1] / 2],
                           [2 + it.values[1] / 2, it.values[0] / 2]], atol=TOL)  # fmt: skip


@pytest.mark.parametrize("sparse", [False, True])
def test_q2_terminal_rows_read_v_equals_zero(sparse):
    mdp = episodic(sparse=sparse)
    pi = uniform_policy(mdp)
    A, b = linear_system(mdp, pi)
    # rows 0, 1: v(s) - (v(s) + v(s + 1)) / 2 = -3/2; row 2: v(2) = 0
    assert_allclose(_dense(A), [[0.5, -0.5, 0], [0, 0.5, -0.5], [0, 0, 1]], rtol=0, atol=TOL)
    assert_allclose(b, [-1.5, -1.5, 0.0], rtol=0, atol=TOL)
    for method in ("dense", "sparse"):
        assert_allclose(policy_evaluation(mdp, pi, method), [-6.0, -3.0, 0.0], atol=1e-10)
    it = iterative_policy_evaluation(mdp, pi, tol=1e-8)
    assert_allclose(it.values, [-6.0, -3.0, 0.0], rtol=0, atol=1e-7)


@pytest.mark.filterwarnings("ignore::scipy.sparse.linalg.MatrixRankWarning")
@pytest.mark.parametrize("sparse", [False, True])
def test_q2_an_improper_policy_is_singular(sparse):
    """Always waiting never reaches the terminal state: with gamma = 1 there is no solution."""
    mdp = episodic(sparse=sparse)
    wait = deterministic_policy(mdp, [1, 1, 1])
    for method in ("dense", "sparse"):
        with pytest.raises(ValueError, match="singular"):
            policy_evaluation(mdp, wait, method)
    with pytest.raises(ValueError, match="singular"):
        policy_evaluation(two_state(gamma=1.0), uniform_policy(two_state()))
    with pytest.raises(ValueError, match="method"):
        policy_evaluation(two_state(), uniform_policy(two_state()), "lu")


def test_q2_policies_by_name_and_by_action():
    mdp = two_state()
    assert_allclose(policy_from_probabilities(mdp, {"go": 0.3, "stay": 0.7}), [[0.7, 0.3]] * 2)
    assert_allclose(policy_from_probabilities(mdp, {"go": 1.0}), [[0.0, 1.0]] * 2)
    with pytest.raises(ValueError, match="unknown action"):
        policy_from_probabilities(mdp, {"jump": 1.0})
    with pytest.raises(ValueError, match="sum to 1"):
        policy_from_probabilities(mdp, {"go": 0.5})
    assert_array_equal(deterministic_policy(mdp, [1, 0]), [[0, 1], [1, 0]])
    for bad in ([0], [0, 2], [-1, 0], [0.0, 1.0]):
        with pytest.raises(ValueError, match="actions"):
            deterministic_policy(mdp, bad)
    with pytest.raises(ValueError, match="shape"):
        P_pi(mdp, [[1.0, 0.0]])
    with pytest.raises(ValueError, match="non-negative"):
        r_pi(mdp, [[1.5, -0.5], [1.0, 0.0]])


def test_q2_the_model_is_validated_and_frozen():
    mdp = two_state()
    assert (mdp.n_states, mdp.n_actions, mdp.is_sparse) == (2, 2, False)
    assert mdp.action_index("go") == 1
    assert_array_equal(mdp.nonterminal, [True, True])
    assert_array_equal(episodic().nonterminal, [True, True, False])
    with pytest.raises(ValueError):
        mdp.P[0, 0, 0] = 0.5
    assert mdp.with_gamma(0.25).gamma == 0.25 and mdp.gamma == 0.5
    assert_allclose(mdp.transition_matrix().toarray(), mdp.P.reshape(4, 2), atol=0)
    # R[s, a, s'] is averaged under P into r(s, a)
    P = np.array([[[0.25, 0.75]], [[0.0, 1.0]]])
    R = np.array([[[4.0, 8.0]], [[1.0, 3.0]]])
    assert_allclose(FiniteMDP(P, R, 0.5, ("a",)).expected_reward, [[7.0], [3.0]], atol=TOL)
    for bad in (-0.1, 1.1, float("nan"), "x"):
        with pytest.raises(ValueError, match="gamma"):
            check_gamma(bad)
    assert check_gamma(1) == 1.0
    with pytest.raises(ValueError, match="gamma"):
        check_gamma(1.0, allow_one=False)
    with pytest.raises(ValueError, match="sum to 1"):
        FiniteMDP(np.full((2, 1, 2), 0.6), np.zeros((2, 1)), 0.5, ("a",))
    with pytest.raises(ValueError, match="absorbing"):
        FiniteMDP(np.full((2, 1, 2), 0.5), np.zeros((2, 1)), 0.5, ("a",),
                  terminal=np.array([True, False]))  # fmt: skip
    with pytest.raises(ValueError, match="action_names"):
        FiniteMDP(np.full((2, 2, 2), 0.5), np.zeros((2, 2)), 0.5, ("a", "a"))
    with pytest.raises(ValueError, match="sparse"):
        FiniteMDP(sp.csr_array(np.full((2, 2), 0.5)), np.zeros((2, 1, 2)), 0.5, ("a",))
