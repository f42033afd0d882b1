"""Q5 at scale: the blocked deterministic value iteration and the sparse exact evaluation.

Independent routes: the deterministic value iteration is checked against the general
``planning.value_iteration`` on the same model built as a ``FiniteMDP`` (dense and sparse),
against policy iteration's exact ``v*``, and its sweep against ``bellman_optimality``; the
sparse solvers against the dense LU solve and against iterative policy evaluation.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.mdp import FiniteMDP, uniform_policy
from bellman.planning import (
    ConvergenceError,
    bellman_optimality,
    iterative_policy_evaluation,
    policy_evaluation,
    policy_iteration,
    value_iteration,
)
from bellman.planning_fast import (
    bellman_optimality_deterministic,
    deterministic_tables,
    policy_evaluation_sparse,
    value_iteration_deterministic,
)


@st.composite
def deterministic_models(draw, max_states=12, max_actions=4):
    """Random ``next_state``, ``reward`` tables (integer-valued rewards scaled to [-10, 10])."""
    n_s = draw(st.integers(1, max_states))
    n_a = draw(st.integers(1, max_actions))
    nxt = np.array(
        draw(st.lists(st.integers(0, n_s - 1), min_size=n_s * n_a, max_size=n_s * n_a))
    ).reshape(n_s, n_a)
    rew = (
        np.array(
            draw(st.lists(st.integers(-100, 100), min_size=n_s * n_a, max_size=n_s * n_a)),
            dtype=float,
        ).reshape(n_s, n_a)
        / 10.0
    )
    gamma = draw(st.sampled_from([0.0, 0.3, 0.5, 0.8, 0.9, 0.95]))
    block = draw(st.sampled_from([1, 2, 3, 5, 16_384]))
    return nxt, rew, gamma, block


def _as_mdp(nxt, rew, gamma, sparse=False):
    n_s, n_a = nxt.shape
    P = np.zeros((n_s, n_a, n_s))
    P[np.arange(n_s)[:, None], np.arange(n_a)[None, :], nxt] = 1.0
    if sparse:
        import scipy.sparse as sp

        P = sp.csr_array(P.reshape(n_s * n_a, n_s))
    return FiniteMDP(P, rew, gamma, tuple(f"a{i}" for i in range(n_a)))


@given(model=deterministic_models(), sparse=st.booleans())
def test_q5_fast_vi_equals_planning_value_iteration(model, sparse):
    nxt, rew, gamma, block = model
    mdp = _as_mdp(nxt, rew, gamma, sparse=sparse)
    ref = value_iteration(mdp, tol=1e-9)
    fast = value_iteration_deterministic(nxt, rew, gamma, tol=1e-9, block=block)
    assert fast.converged
    # The same sweeps in another order of summation: same iteration count, same residuals.
    assert fast.iterations == ref.iterations
    assert_allclose(fast.residuals, ref.residuals, rtol=1e-12, atol=1e-12)
    assert_allclose(fast.values, ref.values, rtol=1e-12, atol=1e-12)
    assert_allclose(fast.q, ref.q, rtol=1e-12, atol=1e-12)
    assert_array_equal(fast.policy, ref.policy)


@given(model=deterministic_models())
def test_q5_fast_vi_meets_its_tolerance_against_policy_iteration(model):
    nxt, rew, gamma, block = model
    v_star = policy_iteration(_as_mdp(nxt, rew, gamma)).values
    for tol in (1e-2, 1e-6, 1e-10):
        fast = value_iteration_deterministic(nxt, rew, gamma, tol=tol, block=block)
        assert np.max(np.abs(fast.values - v_star)) <= tol + 1e-11


@given(model=deterministic_models(), data=st.data())
def test_q5_deterministic_sweep_is_the_bellman_optimality_operator(model, data):
    nxt, rew, gamma, block = model
    v = np.array(
        data.draw(st.lists(st.integers(-50, 50), min_size=nxt.shape[0], max_size=nxt.shape[0])),
        dtype=float,
    )
    assert_allclose(
        bellman_optimality_deterministic(nxt, rew, gamma, v, block=block),
        bellman_optimality(_as_mdp(nxt, rew, gamma), v),
        rtol=1e-13,
        atol=1e-13,
    )


@pytest.mark.parametrize("interpretation", ["in", "enter"])
@pytest.mark.parametrize("size", [5, 23])
def test_q5_fast_vi_on_gridworlds_equals_planning(size, interpretation):
    world = Gridworld(size=size, interpretation=interpretation)
    nxt, rew = world.tables()
    ref = value_iteration(world.to_mdp(0.9), tol=1e-10, record_history=True)
    fast = value_iteration_deterministic(nxt, rew, 0.9, tol=1e-10, record_history=True, block=64)
    assert fast.iterations == ref.iterations
    assert_allclose(fast.history, ref.history, rtol=1e-12, atol=1e-12)
    assert_array_equal(fast.policy, ref.policy)


def test_q5_deterministic_tables_recover_the_gridworld():
    world = Gridworld(size=6)
    nxt, rew = world.tables()
    for sparse in (False, True):
        n2, r2 = deterministic_tables(world.to_mdp(0.9, sparse=sparse))
        assert_array_equal(n2, nxt)
        assert_array_equal(r2, rew)


def test_q5_deterministic_tables_refuse_a_stochastic_mdp():
    P = np.array([[[0.5, 0.5]], [[0.0, 1.0]]])
    with pytest.raises(ValueError, match=r"P\[0, 0, :\] is not a point mass"):
        deterministic_tables(FiniteMDP(P, np.zeros((2, 1)), 0.9, ("a",)))


@pytest.mark.parametrize(
    ("nxt", "rew", "gamma", "match"),
    [
        ([[0, 1]], [[0.0, 0.0]], 0.9, r"must lie in \[0, 1\), got 1"),
        ([[0.0]], [[0.0]], 0.9, "must hold integers"),
        ([[0]], [[0.0, 1.0]], 0.9, "reward must have the shape"),
        ([[0]], [[np.nan]], 0.9, "NaN"),
        ([[0]], [[0.0]], 1.0, "gamma < 1"),
        ([[0]], [[0.0]], 1.5, r"gamma must be a number in \[0, 1\]"),
    ],
)
def test_q5_fast_vi_refuses_bad_input(nxt, rew, gamma, match):
    with pytest.raises(ValueError, match=match):
        value_iteration_deterministic(np.asarray(nxt), rew, gamma)


def test_q5_fast_vi_raises_with_the_count_when_it_does_not_converge():
    nxt, rew = Gridworld().tables()
    with pytest.raises(ConvergenceError, match="did not converge in 3 iterations"):
        value_iteration_deterministic(nxt, rew, 0.9, tol=1e-10, max_iter=3)


def test_q5_sparse_solvers_equal_the_dense_solve_at_moderate_size():
    world = Gridworld(size=30)
    dense = world.to_mdp(0.9, sparse=False)
    sparse = world.to_mdp(0.9, sparse=True)
    pi = uniform_policy(dense)
    v_dense = policy_evaluation(dense, pi, method="dense")
    lu = policy_evaluation_sparse(sparse, pi, method="splu", tol=1e-10)
    kr = policy_evaluation_sparse(sparse, pi, method="gmres", tol=1e-10)
    assert_allclose(lu.values, v_dense, rtol=0, atol=1e-11)
    assert_allclose(kr.values, v_dense, rtol=0, atol=1e-10)
    assert lu.error_bound <= 1e-10 and kr.error_bound <= 1e-10
    assert lu.factor_nnz >= lu.matrix_nnz and kr.matvecs > 0


def test_q5_sparse_exact_evaluation_at_200x200_equals_iterative_evaluation():
    # 40 000 states: the direct sparse LU and GMRES against synchronous sweeps of T^pi,
    # for the uniform policy and for the optimal one (from the fast value iteration).
    world = Gridworld(size=200)
    mdp = world.to_mdp(0.9, sparse=True)
    nxt, rew = world.tables()
    star = value_iteration_deterministic(nxt, rew, 0.9, tol=1e-10)
    first_best = np.argmax(star.q, axis=1)
    greedy = np.zeros((mdp.n_states, len(ACTIONS)))
    greedy[np.arange(mdp.n_states), first_best] = 1.0
    for pi in (uniform_policy(mdp), greedy):
        iterative = iterative_policy_evaluation(mdp, pi, tol=1e-10).values
        lu = policy_evaluation_sparse(mdp, pi, method="splu", tol=1e-10)
        kr = policy_evaluation_sparse(mdp, pi, method="gmres", tol=1e-10)
        assert_allclose(lu.values, iterative, rtol=0, atol=2e-10)
        assert_allclose(kr.values, iterative, rtol=0, atol=2e-10)
    # A policy greedy for V with ||V - v*|| <= tol loses at most 2 gamma tol / (1 - gamma).
    assert np.all(lu.values <= star.values + 2e-10)
    assert np.all(lu.values >= star.values - 2 * 0.9 * 1e-10 / (1 - 0.9) - 2e-10)


def test_q5_sparse_evaluation_refuses_bad_input():
    mdp = Gridworld().to_mdp(0.9, sparse=True)
    pi = uniform_policy(mdp)
    with pytest.raises(ValueError, match="method must be 'splu' or 'gmres'"):
        policy_evaluation_sparse(mdp, pi, method="cg")
    with pytest.raises(ValueError, match=r"gamma must be a number in \[0, 1\)"):
        policy_evaluation_sparse(mdp.with_gamma(1.0), pi)
