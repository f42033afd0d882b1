"""Q5 at scale (bellman.planning_fast): blocked value iteration, sparse exact evaluation.

The blocked sweep is checked against the general planner on the same model built as a
``FiniteMDP`` (sweep by sweep, any block size), the sparse solvers against the dense LU
solve, and the elimination count against its closed form and a count by hand.
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman import planning_fast
from bellman.mdp import FiniteMDP, uniform_policy
from bellman.planning import (
    ConvergenceError,
    bellman_optimality,
    linear_system,
    policy_evaluation,
    policy_iteration,
    value_iteration,
)
from bellman.planning_fast import (
    BlockedSweep,
    bellman_optimality_deterministic,
    check_tables,
    deterministic_tables,
    lu_multiply_adds,
    policy_evaluation_sparse,
    value_iteration_deterministic,
)


@st.composite
def tables(draw, max_states=9, max_actions=4):
    """Random ``next_state`` and ``reward`` tables, a gamma below 1 and a block size."""
    n_s, n_a = draw(st.integers(1, max_states)), draw(st.integers(1, max_actions))
    nxt = draw(st.lists(st.integers(0, n_s - 1), min_size=n_s * n_a, max_size=n_s * n_a))
    rew = draw(st.lists(st.integers(-100, 100), min_size=n_s * n_a, max_size=n_s * n_a))
    gamma = draw(st.sampled_from([0.0, 0.3, 0.5, 0.9, 0.95]))
    block = draw(st.sampled_from([2, 3, 5, 16_384]))
    shape = (n_s, n_a)
    return np.reshape(nxt, shape), np.reshape(rew, shape) / 10.0, gamma, block


def _as_mdp(nxt, rew, gamma, sparse=False):
    n_s, n_a = nxt.shape
    P = sp.csr_array(
        (np.ones(n_s * n_a), (np.arange(n_s * n_a), nxt.ravel())), shape=(n_s * n_a, n_s)
    )
    return FiniteMDP(P if sparse else P.toarray().reshape(n_s, n_a, n_s), rew, gamma,
                     tuple(f"a{i}" for i in range(n_a)))  # fmt: skip


def _grid(n=12, gamma=0.85):
    """An n x n torus-free grid: four moves, walls keep the agent in place, reward -1 there."""
    s = np.arange(n * n)
    r, c = np.divmod(s, n)
    moves = [(r > 0, s - n), (r < n - 1, s + n), (c < n - 1, s + 1), (c > 0, s - 1)]
    nxt = np.stack([np.where(ok, to, s) for ok, to in moves], axis=1)
    rew = np.stack([np.where(ok, 0.0, -1.0) for ok, _ in moves], axis=1)
    rew[0] = 10.0
    return _as_mdp(nxt, rew, gamma, sparse=True), nxt, rew


@given(case=tables(), sparse=st.booleans())
def test_q5_blocked_value_iteration_is_value_iteration_sweep_by_sweep(case, sparse):
    nxt, rew, gamma, block = case
    mdp = _as_mdp(nxt, rew, gamma, sparse)
    v = np.linspace(-2.0, 3.0, nxt.shape[0])
    assert_allclose(bellman_optimality_deterministic(nxt, rew, gamma, v, block=block),
                    bellman_optimality(mdp, v), rtol=1e-13, atol=1e-13)  # fmt: skip
    fast = value_iteration_deterministic(nxt, rew, gamma, tol=1e-9, block=block,
                                         record_history=True)  # fmt: skip
    slow = value_iteration(mdp, tol=1e-9, record_history=True)
    assert fast.iterations == slow.iterations and fast.converged
    assert_allclose(fast.history, slow.history, rtol=1e-12, atol=1e-12)
    assert_allclose(fast.residuals, slow.residuals, rtol=1e-12, atol=1e-12)
    assert_allclose(fast.q, slow.q, rtol=1e-12, atol=1e-12)
    assert_array_equal(fast.policy, slow.policy)
    assert np.max(np.abs(fast.values - policy_iteration(mdp).values)) <= 1e-9
    assert value_iteration_deterministic(nxt, rew, gamma, tol=1e-9, block=block).history is None


@pytest.mark.parametrize("tol", [1e-1, 1e-6])
def test_q5_a_loose_tolerance_still_keeps_every_tied_action(tol):
    """State 0 goes to the self-loop 1 or 2 (v* = 10): from V_0 = (0, 0, 5) both are kept."""
    nxt, rew = np.array([[1, 2], [1, 1], [2, 2]]), np.array([[0.0, 0], [1, 1], [1, 1]])
    res = value_iteration_deterministic(nxt, rew, 0.9, tol=tol, v0=[0.0, 0.0, 5.0])
    assert res.q[0, 1] - res.q[0, 0] > 1e-9 and res.policy.all()


def test_q5_an_iteration_cap_costs_no_memory_of_its_own():
    """A cap of 10^12 sweeps (7 TiB of residuals if allocated up front) is only a cap."""
    _, nxt, rew = _grid(4)
    res = value_iteration_deterministic(nxt, rew, 0.9, max_iter=10**12)
    assert res.residuals.size == res.iterations < 1000
    with pytest.raises(ConvergenceError, match="^value_iteration_deterministic did not converge "
                                               "in 3 iterations") as info:  # fmt: skip
        value_iteration_deterministic(nxt, rew, 0.9, max_iter=3)
    assert info.value.residual == 10.0 * 0.9**2  # the reward of state 0, discounted twice


def test_q5_the_blocked_tables_are_action_major_int32():
    _, nxt, rew = _grid(3)
    sw = BlockedSweep.build(nxt, rew, 0.9, 4)
    assert sw.next_t.dtype == np.int32 and sw.next_t.flags.c_contiguous
    assert_array_equal(sw.next_t, nxt.T)
    assert_array_equal(sw.reward_t, rew.T)


def test_q5_deterministic_tables_recover_the_model():
    mdp, nxt, rew = _grid(5)
    got_nxt, got_rew = deterministic_tables(mdp)
    assert_array_equal(got_nxt, nxt)
    assert_array_equal(got_rew, rew)
    assert got_nxt.dtype == np.int64
    dense = _as_mdp(nxt, rew, 0.9)
    assert_array_equal(deterministic_tables(dense)[0], nxt)
    stochastic = FiniteMDP(np.full((2, 1, 2), 0.5), np.zeros((2, 1)), 0.9, ("a",))
    with pytest.raises(ValueError, match=r"^P\[0, 0, :\] is not a point mass"):
        deterministic_tables(stochastic)
    episodic = FiniteMDP(np.ones((1, 1, 1)), np.zeros((1, 1)), 0.9, ("a",),
                         terminal=np.array([True]))  # fmt: skip
    with pytest.raises(ValueError, match="^deterministic_tables supports continuing MDPs only"):
        deterministic_tables(episodic)


def test_q5_lu_work_is_the_closed_form_and_the_count_by_hand():
    """A full n x n matrix costs (n - 1) n (2n - 1) / 6; a tridiagonal one n - 1."""
    for n in (1, 2, 5, 9):
        full = np.tril(np.ones((n, n)))
        assert lu_multiply_adds(full, full.T) == (n - 1) * n * (2 * n - 1) // 6
    lower = sp.diags([np.ones(5), np.ones(6)], [-1, 0], format="csc")  # factors of a tridiagonal
    assert lu_multiply_adds(lower, lower.T) == 5
    L = np.array([[1.0, 0.0, 0.0], [2.0, 1.0, 0.0], [0.0, 3.0, 1.0]])
    U = np.array([[1.0, 4.0, 5.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    assert lu_multiply_adds(L, U) == 1 * 2 + 1 * 0 + 0  # k = 0: one l below, two u right


def test_q5_a_sparse_solve_is_accepted_exactly_when_its_bound_is_within_tol():
    mdp, _, _ = _grid(12)
    pi = uniform_policy(mdp)
    bound = policy_evaluation_sparse(mdp, pi, method="splu").error_bound
    assert bound > 0  # the direct solve's bound does not depend on tol
    assert policy_evaluation_sparse(mdp, pi, method="splu", tol=bound).error_bound == bound
    with pytest.raises(ConvergenceError):
        policy_evaluation_sparse(mdp, pi, method="splu", tol=np.nextafter(bound, 0))


@pytest.mark.parametrize("method", ["splu", "gmres"])
def test_q5_sparse_evaluation_equals_the_dense_solve_within_its_bound(method):
    mdp, _, _ = _grid(12)
    pi = uniform_policy(mdp)
    res = policy_evaluation_sparse(mdp, pi, method=method, tol=1e-9)
    dense = policy_evaluation(mdp, pi, method="dense")
    assert np.max(np.abs(res.values - dense)) <= res.error_bound <= 1e-9
    A, b = linear_system(mdp, pi)
    assert res.residual == pytest.approx(np.max(np.abs(A @ res.values - b)), abs=1e-15)
    assert res.error_bound == res.residual / (1 - 0.85) and res.method == method
    assert res.matrix_nnz == sp.csr_array(A).nnz
    if method == "splu":
        lu = spla.splu(sp.csc_array(A), permc_spec="MMD_AT_PLUS_A")
        assert res.factor_nnz == lu.L.nnz + lu.U.nnz
        assert res.factor_work == lu_multiply_adds(lu.L, lu.U) and res.matvecs is None
    else:
        assert res.factor_nnz is None and res.factor_work is None and res.matvecs > 1


def test_q5_the_ordering_changes_the_factors_and_the_default_is_mmd_on_at_plus_a():
    mdp, _, _ = _grid(12)
    pi = uniform_policy(mdp)
    work = {p: policy_evaluation_sparse(mdp, pi, permc_spec=p).factor_work
            for p in ("NATURAL", "MMD_ATA", "MMD_AT_PLUS_A", "COLAMD")}  # fmt: skip
    assert len(set(work.values())) == 4
    assert policy_evaluation_sparse(mdp, pi).factor_work == work["MMD_AT_PLUS_A"]


def test_q5_gmres_gets_the_documented_stopping_rule_and_counts_its_products(monkeypatch):
    seen, products = [], []
    real = spla.gmres

    def gmres(op, b, **kw):  # the real solver, on an operator that counts its products
        seen.append(kw)
        counted = spla.LinearOperator(op.shape, lambda x: products.append(1) or op.matvec(x))
        return real(counted, b, **kw)

    monkeypatch.setattr(spla, "gmres", gmres)
    mdp, _, _ = _grid(8)
    res = policy_evaluation_sparse(mdp, uniform_policy(mdp), method="gmres", tol=1e-6,
                                   restart=3, maxiter=400)  # fmt: skip
    assert seen == [{"rtol": 0.0, "atol": 1e-6 * (1 - 0.85), "restart": 3, "maxiter": 400}]
    assert res.matvecs == len(products) >= 3
    with pytest.raises(ConvergenceError, match=r"^policy_evaluation_sparse \(gmres\) did not "
                                               r"converge in \d+ iterations") as info:  # fmt: skip
        policy_evaluation_sparse(mdp, uniform_policy(mdp), method="gmres", restart=1, maxiter=1)
    assert info.value.iterations >= 1 and info.value.residual > info.value.tol == 1e-10
    with pytest.raises(ConvergenceError, match=r"^policy_evaluation_sparse \(splu\) did not "
                                               r"converge in 1 iterations"):  # fmt: skip
        policy_evaluation_sparse(mdp, uniform_policy(mdp), tol=1e-300)
    monkeypatch.setattr(spla, "gmres", lambda op, b, **kw: (b, -1))
    with pytest.raises(ValueError, match=r"^gmres reported an illegal input \(info = -1\)"):
        policy_evaluation_sparse(mdp, uniform_policy(mdp), method="gmres")


MDP, NXT, REW = _grid(3)
PI = uniform_policy(MDP)
L3 = np.tril(np.ones((3, 3)))
Z9 = np.zeros(9)


def _bo(v, gamma=0.9, **kw):
    return bellman_optimality_deterministic(NXT, REW, gamma, v, **kw)


def _vi(gamma=0.9, **kw):
    return value_iteration_deterministic(NXT, REW, gamma, **kw)


def _pe(mdp=MDP, pi=PI, **kw):
    return policy_evaluation_sparse(mdp, pi, **kw)


REFUSED = [
    (
        lambda: check_tables("ab", REW),
        r"^next_state must be an \(S, A\) array of integers, got 'ab",
    ),
    (lambda: check_tables(None, REW), r"^next_state must be an \(S, A\) array of integers"),
    (lambda: check_tables(NXT > 0, REW), "^next_state must hold integers, got dtype bool"),
    (lambda: check_tables(NXT * 1.0, REW), "^next_state must hold integers, got dtype float64"),
    (lambda: check_tables(NXT[0], REW[0]), r"^next_state must have shape \(S, A\) with S, A >= 1"),
    (lambda: check_tables(np.zeros((0, 2), int), np.zeros((0, 2))), "^next_state must have shape"),
    (lambda: check_tables(NXT, REW[:, :2]), r"^reward must have the shape of next_state \(9, 4\)"),
    (lambda: check_tables(NXT + 1, REW), r"^next_state entries must lie in \[0, 9\), got 9"),
    (lambda: check_tables(NXT - 1, REW), r"^next_state entries must lie in \[0, 9\), got -1"),
    (lambda: check_tables(NXT, REW + np.inf), "^reward contains NaN or infinite entries"),
    (lambda: check_tables(NXT, "r"), "^reward must be an array of numbers"),
    (lambda: deterministic_tables("mdp"), "^mdp must be a FiniteMDP"),
    (lambda: _bo(np.zeros(2)), r"^v must have shape \(S,\) = \(9,\), got \(2,\)"),
    (lambda: _bo(Z9 + np.inf), "^v contains NaN or infinite values"),
    (lambda: _bo(Z9, block=0), "^block must be an integer >= 1"),
    (lambda: _bo(Z9, gamma=1.5), r"^gamma must be a number in \[0, 1\]"),
    (lambda: _vi(1.0), "^value_iteration_deterministic needs gamma < 1"),
    (lambda: _vi(tol=0), "^tol must be a positive number"),
    (lambda: _vi(max_iter=0), "^max_iter must be a positive integer"),
    (lambda: _vi(v0=[1.0]), r"^v0 must have shape \(S,\) = \(9,\)"),
    (lambda: _vi(record_history="no"), "^record_history must be True or False"),
    (lambda: _vi(block=1.5), "^block must be an integer >= 1"),
    (lambda: lu_multiply_adds("L", L3.T), r"^L must be a sparse or dense \(n, n\) matrix, got 'L'"),
    (lambda: lu_multiply_adds(L3, [1]), r"^U must be a sparse or dense \(n, n\) matrix"),
    (lambda: lu_multiply_adds(np.ones(3), L3.T), r"^L must be a 2-d \(n, n\) matrix, got \[1\."),
    (lambda: lu_multiply_adds(L3, np.eye(2)), r"^L and U must be square of one shape, got \(3, 3"),
    (lambda: lu_multiply_adds(np.ones((2, 3)), np.ones((2, 3))), "^L and U must be square of one"),
    (lambda: lu_multiply_adds(L3.T, L3), r"^L must be lower triangular \(the lower .* at \(0, 1\)"),
    (lambda: lu_multiply_adds(L3, L3), r"^U must be upper triangular \(the upper .* at \(1, 0\)"),
    (lambda: lu_multiply_adds(L3, np.ones((3, 3))), "^U must be upper triangular"),
    (lambda: lu_multiply_adds(L3 - np.eye(3), L3.T), "^L and U must store their diagonals"),
    (lambda: lu_multiply_adds(L3, L3.T - np.eye(3)), "^L and U must store their diagonals"),
    (lambda: _pe(method="lu"), "^method must be 'splu' or 'gmres', got 'lu'"),
    (lambda: _pe(None, None), "^mdp must be a FiniteMDP"),
    (lambda: _pe(MDP.with_gamma(1.0)), r"^gamma must be a number in \[0, 1\), got 1.0"),
    (lambda: _pe(tol=0), "^tol must be a positive number"),
    (lambda: _pe(restart=0), "^restart must be an integer >= 1"),
    (lambda: _pe(maxiter=0), "^maxiter must be an integer >= 1"),
    (lambda: _pe(permc_spec="AMD"), "^permc_spec must be one of 'NATURAL', 'MMD_ATA'"),
    (lambda: _pe(pi=np.ones((9, 1))), r"^policy must have shape \(S, A\) = \(9, 4\)"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_q5_bad_tables_factors_and_solver_settings_are_refused_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_q5_the_example_in_the_docstrings_holds():
    found = doctest.testmod(planning_fast)
    assert found.attempted > 0 and found.failed == 0
