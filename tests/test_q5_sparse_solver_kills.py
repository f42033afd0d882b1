"""Q5 at scale: the sparse evaluator reports what its solver really did.

Written against the mutants of ``bellman.planning_fast.policy_evaluation_sparse`` that the
earlier tests let survive (every solve gives the same values, so the cost figures and the
solver's arguments are what differs):

- the factor size and work of ``"splu"`` are those of SuperLU's factors of
  ``A = I - gamma P_pi`` computed here directly, with the requested column ordering;
- the matrix-vector products of ``"gmres"`` are counted by a wrapper around the operator the
  solver receives, and GMRES is asked for the documented stopping rule
  ``||A v - b||_2 <= tol (1 - gamma)`` (``rtol = 0``) with the given restart length and
  number of restarts;
- a solve that cannot meet ``tol`` gives up with the number of products it used.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import bellman.planning_fast as planning_fast
from bellman.envs.gridworld import Gridworld
from bellman.planning import ConvergenceError, linear_system
from bellman.planning_fast import lu_multiply_adds, policy_evaluation_sparse

PI = np.tile([0.7, 0.1, 0.1, 0.1], (36, 1))


def _grid():
    return Gridworld(size=6).to_mdp(0.85, sparse=True)


@pytest.mark.parametrize("permc", ["NATURAL", "MMD_ATA", "MMD_AT_PLUS_A", "COLAMD"])
def test_q5_splu_costs_are_those_of_the_requested_ordering(permc):
    mdp = _grid()
    A, b = linear_system(mdp, PI)
    lu = spla.splu(sp.csc_array(A), permc_spec=permc)
    res = policy_evaluation_sparse(mdp, PI, method="splu", permc_spec=permc)
    assert res.factor_nnz == lu.L.nnz + lu.U.nnz
    assert res.factor_work == lu_multiply_adds(lu.L, lu.U)
    assert res.matvecs is None and res.method == "splu"
    assert res.matrix_nnz == sp.csr_array(A).nnz
    # the residual of the returned values (up to the order of the additions in A @ v)
    direct = float(np.max(np.abs(A @ res.values - b)))
    assert abs(res.residual - direct) <= 1e-14 and res.residual <= 1e-13
    assert res.error_bound == res.residual / (1 - 0.85)


def test_q5_the_orderings_differ_and_the_default_is_minimum_degree_on_at_plus_a():
    mdp = _grid()
    nnz = {
        p: policy_evaluation_sparse(mdp, PI, permc_spec=p).factor_nnz
        for p in ("NATURAL", "MMD_AT_PLUS_A", "COLAMD")
    }
    assert len(set(nnz.values())) > 1, nnz  # the ordering matters on this grid
    assert policy_evaluation_sparse(mdp, PI).factor_nnz == nnz["MMD_AT_PLUS_A"]


def _gmres_spy(monkeypatch):
    seen = {"calls": [], "products": 0}
    real = spla.gmres

    def gmres(op, b, **kwargs):
        seen["calls"].append(kwargs)

        def counted(x):
            seen["products"] += 1
            return op.matvec(x)

        wrapped = spla.LinearOperator(op.shape, matvec=counted, dtype=op.dtype)
        return real(wrapped, b, **kwargs)

    monkeypatch.setattr(planning_fast.spla, "gmres", gmres)
    return seen


def test_q5_gmres_gets_the_documented_stopping_rule_and_counts_its_products(monkeypatch):
    seen = _gmres_spy(monkeypatch)
    res = policy_evaluation_sparse(_grid(), PI, method="gmres", tol=1e-9)
    assert seen["calls"] == [{"rtol": 0.0, "atol": 1e-9 * (1 - 0.85), "restart": 10,
                              "maxiter": 1000}]  # fmt: skip
    assert res.matvecs == seen["products"] and res.matvecs > 1
    assert res.factor_nnz is None and res.factor_work is None
    seen["calls"].clear()
    seen["products"] = 0
    res = policy_evaluation_sparse(_grid(), PI, method="gmres", tol=1e-6, restart=3, maxiter=400)
    assert seen["calls"] == [{"rtol": 0.0, "atol": 1e-6 * (1 - 0.85), "restart": 3,
                              "maxiter": 400}]  # fmt: skip
    assert res.matvecs == seen["products"]
    assert res.error_bound <= 1e-6


def test_q5_a_solve_that_cannot_meet_tol_gives_up_with_its_products(monkeypatch):
    seen = _gmres_spy(monkeypatch)
    with pytest.raises(ConvergenceError) as info:
        policy_evaluation_sparse(_grid(), PI, method="gmres", tol=1e-9, restart=1, maxiter=1)
    err = info.value
    assert err.iterations == seen["products"] and err.iterations >= 1
    assert err.tol == 1e-9 and err.residual > 1e-9
    assert str(err).startswith("policy_evaluation_sparse (gmres) did not converge in ")
    # a direct solve cannot promise 1e-300: it gives up after its one factorization
    with pytest.raises(ConvergenceError) as info:
        policy_evaluation_sparse(_grid(), PI, method="splu", tol=1e-300)
    assert info.value.iterations == 1 and info.value.tol == 1e-300
    assert str(info.value).startswith("policy_evaluation_sparse (splu) did not converge in 1 ")
