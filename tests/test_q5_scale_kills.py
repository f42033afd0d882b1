"""Q5 at scale: the blocked deterministic planner and the sparse solvers against the plain ones.

Where the two implementations could differ (several blocks with a ragged last one, gamma < 1,
a start other than zero, both solvers) they must agree; the multiply-add count of an LU
factorization is checked against its closed form for full matrices (mutation testing).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.gridworld import Gridworld
from bellman.mdp import FiniteMDP, uniform_policy
from bellman.planning import bellman_optimality, policy_evaluation, value_iteration
from bellman.planning_fast import (
    bellman_optimality_deterministic,
    deterministic_tables,
    lu_multiply_adds,
    policy_evaluation_sparse,
    value_iteration_deterministic,
)
from kills_fixtures import episodic, two_state


def _random_deterministic(n_s=23, n_a=3, seed=4):
    rng = np.random.default_rng(seed)
    nxt = rng.integers(0, n_s, (n_s, n_a))
    rew = rng.normal(size=(n_s, n_a))
    P = np.zeros((n_s, n_a, n_s))
    P[np.arange(n_s)[:, None], np.arange(n_a)[None, :], nxt] = 1.0
    return nxt, rew, P


@pytest.mark.parametrize("block", [1, 4, 7, 23, 1000])
def test_q5_blocked_operator_equals_the_plain_operator(block):
    nxt, rew, P = _random_deterministic()
    mdp = FiniteMDP(P, rew, 0.8, ("a", "b", "c"))
    v = np.random.default_rng(1).normal(size=23)
    expected = bellman_optimality(mdp, v)
    got = bellman_optimality_deterministic(nxt, rew, 0.8, v, block=block)
    assert_allclose(got, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("block", [1, 5, 23, 64])
def test_q5_blocked_value_iteration_equals_planning_sweep_by_sweep(block):
    nxt, rew, P = _random_deterministic()
    mdp = FiniteMDP(P, rew, 0.7, ("a", "b", "c"))
    v0 = np.linspace(-3, 3, 23)
    plain = value_iteration(mdp, tol=1e-8, v0=v0, record_history=True)
    fast = value_iteration_deterministic(
        nxt, rew, 0.7, tol=1e-8, v0=v0, record_history=True, block=block
    )
    assert fast.iterations == plain.iterations
    assert_allclose(fast.history, plain.history, rtol=0, atol=1e-12)
    assert_allclose(fast.residuals, plain.residuals, rtol=0, atol=1e-12)
    assert_allclose(fast.values, plain.values, rtol=0, atol=1e-12)
    assert_allclose(fast.q, plain.q, rtol=0, atol=1e-12)
    assert_array_equal(fast.policy, plain.policy)
    assert fast.converged
    assert value_iteration_deterministic(nxt, rew, 0.7, tol=1e-8, block=block).history is None


def test_q5_blocked_value_iteration_keeps_the_hand_solved_tie():
    mdp = two_state()
    nxt, rew = deterministic_tables(mdp)
    assert_array_equal(nxt, [[0, 1], [1, 0]])
    assert_allclose(rew, [[1, 0], [2, 0]], rtol=0, atol=0)
    for block in (1, 2):
        res = value_iteration_deterministic(nxt, rew, 0.5, tol=1e-3, block=block)
        assert res.iterations == 12  # residual 4 / 2^t <= 1e-3 first at t = 12
        assert_allclose(res.values, [2 - 2 / 2**12, 4 - 4 / 2**12], rtol=0, atol=1e-12)
        assert_array_equal(res.policy, [[True, True], [True, False]])


def test_q5_deterministic_tables_of_the_gridworld_are_its_tables():
    g = Gridworld(size=4, a=(0, 0), a_prime=(3, 3), b=(2, 1), b_prime=(0, 3))
    for sparse in (False, True):
        nxt, rew = deterministic_tables(g.to_mdp(0.9, sparse=sparse))
        expected_nxt, expected_rew = g.tables()
        assert_array_equal(nxt, expected_nxt)
        assert_array_equal(rew, expected_rew)
    with pytest.raises(ValueError, match="continuing"):
        deterministic_tables(episodic())
    P = np.full((2, 1, 2), 0.5)
    with pytest.raises(ValueError, match="point mass"):
        deterministic_tables(FiniteMDP(P, np.zeros((2, 1)), 0.5, ("a",)))


@pytest.mark.parametrize("method", ["splu", "gmres"])
def test_q5_sparse_evaluation_equals_the_hand_solved_values(method):
    mdp = two_state(sparse=True)
    res = policy_evaluation_sparse(mdp, uniform_policy(mdp), method=method, tol=1e-10)
    assert_allclose(res.values, [1.25, 1.75], rtol=0, atol=1e-10)
    assert res.method == method
    assert res.error_bound == pytest.approx(res.residual / 0.5, rel=1e-12)
    assert res.error_bound <= 1e-10
    assert res.matrix_nnz == 4
    if method == "splu":
        assert res.factor_nnz is not None and res.matvecs is None
        assert res.factor_work == 1  # a full 2x2: (2 - 1) 2 (4 - 1) / 6
    else:
        assert res.factor_nnz is None and res.matvecs >= 1


@pytest.mark.parametrize("method", ["splu", "gmres"])
def test_q5_sparse_evaluation_equals_the_dense_solve_on_a_grid(method):
    g = Gridworld(size=6)
    mdp = g.to_mdp(0.85, sparse=True)
    pi = np.tile([0.7, 0.1, 0.1, 0.1], (mdp.n_states, 1))
    dense = policy_evaluation(g.to_mdp(0.85, sparse=False), pi, method="dense")
    res = policy_evaluation_sparse(mdp, pi, method=method, tol=1e-9)
    assert_allclose(res.values, dense, rtol=0, atol=1e-9)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8])
def test_q5_lu_work_of_a_full_matrix_is_the_closed_form(n):
    L = sp.csc_array(np.tril(np.ones((n, n))))
    U = sp.csc_array(np.triu(np.ones((n, n))))
    assert lu_multiply_adds(L, U) == (n - 1) * n * (2 * n - 1) // 6


def test_q5_lu_work_by_hand_and_refusals():
    # L stores 2 entries below the diagonal in column 0 and none elsewhere; U stores row 0
    # fully (2 right of the diagonal), row 1 one: W = 2 * 2 + 0 * 1 + 0 * 0 = 4
    L = sp.csc_array(np.array([[1.0, 0, 0], [2, 1, 0], [3, 0, 1]]))
    U = sp.csc_array(np.array([[1.0, 4, 5], [0, 1, 6], [0, 0, 1]]))
    assert lu_multiply_adds(L, U) == 4
    with pytest.raises(ValueError, match="square"):
        lu_multiply_adds(L, sp.csc_array(np.eye(2)))
    with pytest.raises(ValueError, match="diagonals"):
        lu_multiply_adds(sp.csc_array(np.array([[1.0, 0], [1, 0]])), sp.csc_array(np.eye(2)))
