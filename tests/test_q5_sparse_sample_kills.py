"""Q5 at scale: the sparse evaluation's solver paths (mutation sample survivors).

Values are compared with the dense solve (an independent route); the gmres failure path is
driven by a stand-in solver, since scipy's gmres does not report illegal input for a valid
system.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman import planning_fast
from bellman.envs.gridworld import Gridworld
from bellman.mdp import uniform_policy
from bellman.planning import policy_evaluation
from bellman.planning_fast import policy_evaluation_sparse
from helpers import raises_exactly as _raises


def test_q5_splu_gets_its_matrix_in_csc_and_warns_about_nothing():
    # scipy's splu factors CSC; given CSR it converts and warns (SparseEfficiencyWarning)
    world = Gridworld(size=6)
    sparse, dense = world.to_mdp(0.9, sparse=True), world.to_mdp(0.9, sparse=False)
    pi = uniform_policy(dense)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lu = policy_evaluation_sparse(sparse, pi, method="splu", tol=1e-10)
        kr = policy_evaluation_sparse(sparse, pi, method="gmres", tol=1e-10)
    v = policy_evaluation(dense, pi, method="dense")
    assert_allclose(lu.values, v, rtol=0, atol=1e-11)
    assert_allclose(kr.values, v, rtol=0, atol=1e-10)


def test_q5_gmres_reporting_illegal_input_is_an_error_naming_its_code(monkeypatch):
    def gmres(op, b, **kwargs):
        return np.zeros_like(b), -3

    monkeypatch.setattr(planning_fast.spla, "gmres", gmres)
    mdp = Gridworld(size=5).to_mdp(0.9, sparse=True)
    _raises(
        "gmres reported an illegal input (info = -3)",
        policy_evaluation_sparse,
        mdp,
        uniform_policy(mdp),
        method="gmres",
    )
    # a positive info (no convergence) is judged by the error bound instead
    monkeypatch.setattr(planning_fast.spla, "gmres", lambda op, b, **kw: (np.zeros_like(b), 7))
    with pytest.raises(planning_fast.ConvergenceError):
        policy_evaluation_sparse(mdp, uniform_policy(mdp), method="gmres")
