"""Q2/Q4/Q5: the planners' refusals and give-ups say exactly what went wrong.

Written against the mutants of ``bellman.planning`` that the earlier tests let survive: each
message is matched in full (which solver, after how many iterations, with which residual), on
the two-state MDP of ``kills_fixtures`` whose iterates are known by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import deterministic_policy, uniform_policy
from bellman.planning import (
    ConvergenceError,
    bellman_expectation,
    bellman_optimality,
    greedy_action,
    iterative_policy_evaluation,
    policy_evaluation,
    policy_from_mask,
    policy_iteration,
    q_from_v,
    value_iteration,
)
from helpers import raises_exactly as _raises
from kills_fixtures import episodic, two_state


def test_q5_value_iteration_gives_up_with_the_count_and_the_residual():
    """From V_0 = 0 the residual of sweep t is 4 / 2^t: 1/2 after three sweeps."""
    with pytest.raises(ConvergenceError) as info:
        value_iteration(two_state(), tol=1e-10, max_iter=3)
    err = info.value
    assert str(err) == (
        "value_iteration did not converge in 3 iterations: last sup-norm residual 5.000e-01, "
        "tolerance 1.000e-10"
    )
    assert (err.iterations, err.residual, err.tol) == (3, 0.5, 1e-10)


def test_q2_iterative_evaluation_gives_up_with_the_count_and_the_residual():
    """Uniform policy: V_1 = r_pi = (1/2, 1), V_2 = (7/8, 11/8), so the second residual is 3/8."""
    with pytest.raises(ConvergenceError) as info:
        iterative_policy_evaluation(two_state(), uniform_policy(two_state()), 1e-10, 2)
    assert str(info.value) == (
        "iterative_policy_evaluation did not converge in 2 iterations: last sup-norm residual "
        "3.750e-01, tolerance 1.000e-10"
    )
    assert (info.value.iterations, info.value.residual) == (2, 0.375)


def test_q4_policy_iteration_gives_up_before_any_residual():
    """From "go" everywhere (v = 0), staying in state 0 is better: one step is not enough."""
    mdp = two_state(order=("go", "stay"))
    with pytest.raises(ConvergenceError) as info:
        policy_iteration(mdp, max_iter=1)
    assert str(info.value) == (
        "policy_iteration did not converge in 1 iterations: last sup-norm residual inf, "
        "tolerance 0.000e+00"
    )
    assert info.value.iterations == 1 and info.value.residual == np.inf
    # with two steps it stops: v goes from (0, 0) to (2, 4), a change of 4
    res = policy_iteration(mdp, max_iter=2)
    assert res.iterations == 2 and res.converged
    assert_allclose(res.residuals, [4.0], rtol=0, atol=1e-12)
    assert_allclose(res.values, [2.0, 4.0], rtol=0, atol=1e-12)


def test_q5_tolerance_and_iteration_messages():
    mdp = two_state()

    def ipe(m, **kw):
        return iterative_policy_evaluation(m, uniform_policy(m), **kw)

    for fn in (value_iteration, ipe):
        _raises("tol must be a positive number, got 'x' (str)", fn, mdp, tol="x")
        _raises("tol must be a positive number, got 0.0 (float)", fn, mdp, tol=0.0)
        _raises("tol must be a positive number, got -1 (int)", fn, mdp, tol=-1)
        _raises("tol must be a positive number, got nan (float)", fn, mdp, tol=float("nan"))
        _raises("max_iter must be a positive integer, got 0 (int)", fn, mdp, max_iter=0)
        _raises("max_iter must be a positive integer, got True (bool)", fn, mdp, max_iter=True)
        _raises("max_iter must be a positive integer, got 2.0 (float)", fn, mdp, max_iter=2.0)
    assert value_iteration(mdp, max_iter=np.int64(200)).converged
    assert value_iteration(mdp, tol=1).converged
    for bad in (0, True, 1.0):
        _raises(
            f"max_iter must be a positive integer, got {bad!r} ({type(bad).__name__})",
            policy_iteration,
            mdp,
            bad,
        )
    assert policy_iteration(mdp, max_iter=np.int64(1)).iterations == 1
    _raises(
        "value_iteration needs gamma < 1 on a continuing MDP (the Q5 bound and the stopping "
        "rule need a contraction), got gamma = 1.0; mark terminal states for an episodic task",
        value_iteration, two_state(gamma=1.0),
    )  # fmt: skip


def test_q5_value_messages():
    mdp = two_state()
    _raises("v must have shape (S,) = (2,), got (3,)", q_from_v, mdp, [0.0, 0.0, 0.0])
    _raises("v must not contain NaN", q_from_v, mdp, [np.nan, 0.0])
    _raises("v contains NaN or infinite values", bellman_optimality, mdp, [np.inf, 0.0])
    _raises("v0 must have shape (S,) = (2,), got (1,)", value_iteration, mdp, v0=[0.0])
    _raises("v0 must not contain NaN", iterative_policy_evaluation, mdp,
            uniform_policy(mdp), v0=[np.nan, 0.0])  # fmt: skip
    # the start is copied, not overwritten
    v0 = np.array([1.0, 1.0])
    value_iteration(mdp, v0=v0)
    iterative_policy_evaluation(mdp, uniform_policy(mdp), v0=v0)
    assert_array_equal(v0, [1.0, 1.0])


@pytest.mark.filterwarnings("ignore::scipy.sparse.linalg.MatrixRankWarning")
def test_q2_policy_evaluation_messages():
    mdp = two_state()
    _raises("method must be one of 'auto', 'dense', 'sparse', got 'lu' (str)",
            policy_evaluation, mdp, uniform_policy(mdp), "lu")  # fmt: skip
    _raises(
        "gamma = 1 makes I - gamma P_pi singular (P_pi has eigenvalue 1): use gamma < 1, "
        "or mark absorbing terminal states",
        policy_evaluation, two_state(gamma=1.0), uniform_policy(mdp),
    )  # fmt: skip
    wait = deterministic_policy(episodic(), [1, 1, 1])
    for method in ("dense", "sparse"):
        _raises(
            "policy_evaluation: gamma = 1 needs the policy pi to reach a terminal state with "
            "probability 1, but from state 0 it never does (2 such states), so I - P_pi is "
            "singular; use gamma < 1",
            policy_evaluation, episodic(), wait, method,
        )  # fmt: skip


def test_q4_mask_messages():
    for fn in (greedy_action, policy_from_mask):
        for bad in ([[True, False], [False, False]], [True, False]):
            _raises("mask must be (S, A) with at least one True per row", fn, bad)


def test_q2_bellman_expectation_of_a_deterministic_policy_by_hand():
    """Going everywhere: (T v)(0) = 0 + v(1)/2, (T v)(1) = 0 + v(0)/2."""
    mdp = two_state()
    go = deterministic_policy(mdp, [1, 1])
    assert_allclose(bellman_expectation(mdp, go, [2.0, 6.0]), [3.0, 1.0], rtol=0, atol=1e-15)
    assert_allclose(bellman_optimality(mdp, [2.0, 6.0]), [3.0, 5.0], rtol=0, atol=1e-15)
