"""Q2: the exact evaluator picks the solver it documents and refuses a numerically singular system.

Written against the mutants of ``bellman.planning.policy_evaluation`` that the earlier tests
let survive: both solvers give the same values, so which one ran is observed directly (the
documented rule: ``"auto"`` is sparse for a sparse model or more than 2000 states), and the
singularity checks are driven to their edge with the largest float below 1 as gamma
(``1 - gamma = 2^-53``: ``I - gamma P_pi`` is singular to working precision), against a
gamma with ``1 - gamma = 2^-34`` whose system is well within reach (``v = r / (1 - gamma)``
under "stay": exactly ``(2^34, 2^35)``).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.testing import assert_allclose, assert_array_equal

import bellman.planning as planning
from bellman.mdp import FiniteMDP, deterministic_policy, uniform_policy
from bellman.planning import policy_evaluation
from kills_fixtures import two_state

NEAR_ONE = float(np.nextafter(1.0, 0.0))


def _spy(monkeypatch):
    calls = []
    real_sparse, real_dense = spla.spsolve, scipy.linalg.lu_factor

    def sparse(*args, **kwargs):
        calls.append("sparse")
        return real_sparse(*args, **kwargs)

    def dense(*args, **kwargs):
        calls.append("dense")
        return real_dense(*args, **kwargs)

    monkeypatch.setattr(planning.spla, "spsolve", sparse)
    monkeypatch.setattr(planning.scipy.linalg, "lu_factor", dense)
    return calls


def _cycle(n, sparse=False):
    """A cycle of n states, one action, reward 1: v = 1 / (1 - gamma) = 2 everywhere."""
    rows = np.arange(n)
    P = sp.csr_array((np.ones(n), (rows, (rows + 1) % n)), shape=(n, n))
    return FiniteMDP(P if sparse else P.toarray()[:, None, :], np.ones((n, 1)), 0.5, ("go",))


@pytest.mark.parametrize(
    ("n", "sparse", "method", "expected"),
    [
        (2000, False, "auto", "dense"),
        (2001, False, "auto", "sparse"),
        (3, True, "auto", "sparse"),
        (3, False, "auto", "dense"),
        (3, False, "sparse", "sparse"),
        (3, True, "dense", "dense"),
        (2001, False, "dense", "dense"),
    ],
)
def test_q2_policy_evaluation_runs_the_documented_solver(monkeypatch, n, sparse, method, expected):
    mdp = _cycle(n, sparse)
    pi = np.ones((n, 1))
    calls = _spy(monkeypatch)
    v = policy_evaluation(mdp, pi, method=method)
    assert calls == [expected]
    assert isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (n,)
    assert_allclose(v, 2.0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["dense", "sparse"])
@pytest.mark.parametrize("sparse", [False, True])
def test_q2_a_system_singular_to_working_precision_is_refused(method, sparse):
    mdp = two_state(gamma=NEAR_ONE, sparse=sparse)
    with pytest.raises(ValueError) as info:
        policy_evaluation(mdp, uniform_policy(mdp), method=method)
    assert str(info.value) == (
        "I - gamma P_pi is singular for gamma = 0.9999999999999999: the policy does not end "
        "the episode with probability 1 from every state"
    )


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_q2_a_nearly_undiscounted_system_is_still_solved(method):
    mdp = two_state(gamma=1.0 - 2.0**-34)
    stay = deterministic_policy(mdp, [0, 0])
    v = policy_evaluation(mdp, stay, method=method)
    assert_array_equal(v, [2.0**34, 2.0**35])
    # a pivot of 2^-34 against a largest pivot of 1: far above the 1e-12 relative cut-off
    go = deterministic_policy(mdp, [1, 1])
    assert_allclose(policy_evaluation(mdp, go, method=method), [0.0, 0.0], atol=0)
