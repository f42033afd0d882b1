"""Q5 at scale: the deterministic and sparse planners' refusals and give-ups in full.

Written against the mutants of ``bellman.planning_fast`` that the earlier tests let survive
(a check of the parameter's name alone lets a mutated description pass). The give-up of
value iteration on the one-state self-loop with reward 1 and gamma 1/2 is known by hand:
``V_1 = 1``, ``V_2 = 3/2``, so the second residual is 1/2.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from bellman.mdp import FiniteMDP, uniform_policy
from bellman.planning import ConvergenceError
from bellman.planning_fast import (
    bellman_optimality_deterministic,
    check_tables,
    deterministic_tables,
    lu_multiply_adds,
    policy_evaluation_sparse,
    value_iteration_deterministic,
)
from helpers import raises_exactly as _raises
from kills_fixtures import episodic, two_state


def test_q5_table_messages():
    _raises("next_state must be an (S, A) array of integers, got 'x' (str)", check_tables, "x", 0)
    _raises("next_state must be an (S, A) array of integers, got None (NoneType)",
            check_tables, None, 0)  # fmt: skip
    _raises("next_state must hold integers, got dtype bool",
            check_tables, np.array([[True]]), [[0.0]])  # fmt: skip
    _raises("next_state must have shape (S, A) with S, A >= 1, got (1,)",
            check_tables, np.array([0]), [0.0])  # fmt: skip
    _raises("next_state must have shape (S, A) with S, A >= 1, got (0, 1)",
            check_tables, np.zeros((0, 1), dtype=int), np.zeros((0, 1)))  # fmt: skip
    _raises("next_state must have shape (S, A) with S, A >= 1, got (1, 0)",
            check_tables, np.zeros((1, 0), dtype=int), np.zeros((1, 0)))  # fmt: skip
    _raises("next_state must hold integers, got dtype float64",
            check_tables, np.array([[0.0]]), [[0.0]])  # fmt: skip
    _raises("reward must have the shape of next_state (1, 1), got (1, 2)",
            check_tables, np.array([[0]]), [[0.0, 1.0]])  # fmt: skip
    _raises("next_state entries must lie in [0, 2), got -1",
            check_tables, np.array([[0, -1], [1, 2]]), np.zeros((2, 2)))  # fmt: skip
    _raises("next_state entries must lie in [0, 2), got 2",
            check_tables, np.array([[0, 1], [1, 2]]), np.zeros((2, 2)))  # fmt: skip
    _raises("reward contains NaN or infinite entries",
            check_tables, np.array([[0, 0]]), [[0.0, np.inf]])  # fmt: skip
    # the last state is a valid successor, and the tables come back as given
    nxt, rew = check_tables(np.array([[1, 0], [1, 1]]), [[1, 2], [3, 4]])
    assert nxt.tolist() == [[1, 0], [1, 1]] and rew.dtype == np.float64


def test_q5_deterministic_tables_messages():
    _raises("deterministic_tables supports continuing MDPs only (no terminal states)",
            deterministic_tables, episodic(gamma=0.5))  # fmt: skip
    P = np.zeros((2, 2, 2))
    P[0, :, 0] = 1.0
    P[1, 0, 1] = 1.0
    P[1, 1] = [0.25, 0.75]
    _raises("P[1, 1, :] is not a point mass: the MDP is not deterministic",
            deterministic_tables, FiniteMDP(P, np.zeros((2, 2)), 0.5, ("a", "b")))  # fmt: skip


def test_q5_deterministic_planner_messages():
    _raises(
        "value_iteration_deterministic needs gamma < 1 (the Q5 bound and the stopping rule need "
        "a contraction; there are no terminal states here), got gamma = 1.0",
        value_iteration_deterministic, [[0]], [[1.0]], 1.0,
    )  # fmt: skip
    _raises("v0 must have shape (S,) = (1,), got (2,)",
            value_iteration_deterministic, [[0]], [[1.0]], 0.5, v0=[0.0, 0.0])  # fmt: skip
    _raises("v0 contains NaN or infinite values",
            value_iteration_deterministic, [[0]], [[1.0]], 0.5, v0=[np.inf])  # fmt: skip
    _raises("v must have shape (S,) = (1,), got (2,)",
            bellman_optimality_deterministic, [[0]], [[1.0]], 0.5, [0.0, 0.0])  # fmt: skip
    _raises("block must be an integer >= 1, got 0 (int)",
            value_iteration_deterministic, [[0]], [[1.0]], 0.5, block=0)  # fmt: skip
    _raises("record_history must be True or False, got 1 (int)",
            value_iteration_deterministic, [[0]], [[1.0]], 0.5, record_history=1)  # fmt: skip
    with pytest.raises(ConvergenceError) as info:
        value_iteration_deterministic([[0]], [[1.0]], 0.5, max_iter=2)
    assert str(info.value) == (
        "value_iteration_deterministic did not converge in 2 iterations: last sup-norm "
        "residual 5.000e-01, tolerance 1.000e-10"
    )
    assert (info.value.iterations, info.value.residual) == (2, 0.5)


def test_q5_lu_work_messages():
    _raises("L must be a sparse or dense (n, n) matrix, got 'x' (str)",
            lu_multiply_adds, "x", np.eye(2))  # fmt: skip
    _raises("U must be a sparse or dense (n, n) matrix, got [1] (list)",
            lu_multiply_adds, np.eye(2), [1])  # fmt: skip
    _raises("U must be a 2-d (n, n) matrix, got [1. 1.] (array of shape (2,), dtype float64)",
            lu_multiply_adds, np.eye(2), np.ones(2))  # fmt: skip
    _raises("L and U must be square of one shape, got (2, 3) and (2, 3)",
            lu_multiply_adds, np.ones((2, 3)), np.ones((2, 3)))  # fmt: skip
    _raises("L and U must store their diagonals (as splu's factors do)",
            lu_multiply_adds, np.eye(2), sp.csc_array(np.array([[1.0, 0], [0, 0]])))  # fmt: skip
    # dense factors are counted as the sparse ones: a full 3 x 3 costs 2*2 + 1*1 = 5
    assert lu_multiply_adds(np.tril(np.ones((3, 3))), np.triu(np.ones((3, 3)))) == 5


def test_q5_sparse_evaluation_messages():
    m = two_state(sparse=True)
    pi = uniform_policy(m)
    _raises("method must be 'splu' or 'gmres', got 'lu'", policy_evaluation_sparse, m, pi, "lu")
    _raises("gamma must be a number in [0, 1), got 1.0 (float)",
            policy_evaluation_sparse, episodic(), uniform_policy(episodic()))  # fmt: skip
    _raises("tol must be a positive number, got 0 (int)", policy_evaluation_sparse, m, pi, tol=0)
    _raises("restart must be an integer >= 1, got 0 (int)",
            policy_evaluation_sparse, m, pi, restart=0)  # fmt: skip
    _raises("maxiter must be an integer >= 1, got 0 (int)",
            policy_evaluation_sparse, m, pi, maxiter=0)  # fmt: skip
    _raises("permc_spec must be one of 'NATURAL', 'MMD_ATA', 'MMD_AT_PLUS_A', 'COLAMD', got "
            "'X' (str)", policy_evaluation_sparse, m, pi, permc_spec="X")  # fmt: skip
