"""Q5: value iteration on a two-state MDP solved by hand (mutation testing).

Every iterate, residual, the stopping sweep, the recorded history, the tie kept in the
returned mask and the failure modes are known in closed form (see ``kills_fixtures``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.planning import ConvergenceError, _stopping_threshold, value_iteration
from kills_fixtures import episodic, two_state

TOL = 1e-12


@pytest.mark.parametrize("sparse", [False, True])
def test_q5_every_iterate_and_residual_by_hand(sparse):
    res = value_iteration(two_state(sparse=sparse), tol=1e-3, record_history=True)
    # stop at the first t with residual 4 / 2^t <= tol (1 - gamma) / gamma = 1e-3: t = 12
    assert res.iterations == 12 == math.ceil(math.log2(4 / 1e-3))
    assert res.converged is True
    t = np.arange(13)
    assert_allclose(res.history, np.stack([2 - 2 / 2**t, 4 - 4 / 2**t], 1), rtol=0, atol=TOL)
    assert_allclose(res.residuals, 4 / 2 ** t[1:], rtol=0, atol=TOL)
    assert_allclose(res.values, res.history[-1], rtol=0, atol=0)
    # the promise: within tol of v* = (2, 4)
    assert np.max(np.abs(res.values - [2.0, 4.0])) <= 1e-3
    # q of the returned values: q(s, stay) = r + V(s)/2, q(s, go) = V(other)/2
    v = res.values
    assert_allclose(res.q, [[1 + v[0] / 2, v[1] / 2], [2 + v[1] / 2, v[0] / 2]], atol=TOL)
    # q(0, stay) - q(0, go) = 2^-12 < slack 2 gamma tol = 1e-3: the tie is kept
    assert_array_equal(res.policy, [[True, True], [True, False]])


def test_q5_without_history_and_from_a_start():
    res = value_iteration(two_state(), tol=1e-3, v0=[2.0, 4.0])
    assert res.history is None
    assert res.iterations == 1  # v* is a fixed point: residual 0 at the first sweep
    assert_allclose(res.values, [2.0, 4.0], rtol=0, atol=TOL)
    res = value_iteration(two_state(), tol=1e-3, v0=[2.0, 0.0], record_history=True)
    assert_allclose(res.history[0], [2.0, 0.0], rtol=0, atol=0)
    assert_allclose(res.history[1], [2.0, 2.0], rtol=0, atol=TOL)  # (max(2, 0), max(2, 1))


def test_q5_gamma_zero_stops_after_one_exact_sweep():
    res = value_iteration(two_state(gamma=0.0), tol=1e-9)
    assert res.iterations == 1
    assert_allclose(res.values, [1.0, 2.0], rtol=0, atol=0)
    assert _stopping_threshold(0.0, 1e-3) == math.inf


def test_q5_stopping_threshold_by_hand():
    assert _stopping_threshold(0.5, 1e-3) == pytest.approx(1e-3, rel=1e-12)
    assert _stopping_threshold(0.9, 1.0) == pytest.approx(0.1 / 0.9, rel=1e-12)
    assert _stopping_threshold(0.2, 0.01) == pytest.approx(0.04, rel=1e-12)
    assert _stopping_threshold(1.0, 0.25) == 0.25


def test_q5_episodic_gamma_one_stops_on_the_residual():
    """Gamma = 1 where some policy never terminates: refused (issue 12), no 'converged' value."""
    with pytest.raises(ValueError, match="gamma = 1 needs every policy"):
        value_iteration(episodic(), tol=1e-6, record_history=True)


def test_q5_failure_modes():
    with pytest.raises(ConvergenceError) as info:
        value_iteration(two_state(), tol=1e-3, max_iter=3)
    err = info.value
    assert (err.iterations, err.tol) == (3, 1e-3)
    assert err.residual == pytest.approx(0.5, rel=1e-12)  # 4 / 2^3
    assert "3 iterations" in str(err)
    with pytest.raises(ValueError, match="gamma < 1"):
        value_iteration(two_state(gamma=1.0))
    for bad in (0.0, -1e-3, float("nan"), "x"):
        with pytest.raises(ValueError, match="tol"):
            value_iteration(two_state(), tol=bad)
    for bad in (0, True, 2.5):
        with pytest.raises(ValueError, match="max_iter"):
            value_iteration(two_state(), max_iter=bad)
    with pytest.raises(ValueError, match="v0"):
        value_iteration(two_state(), v0=[1.0])
    with pytest.raises(ValueError, match="v0"):
        value_iteration(two_state(), v0=[1.0, np.inf])
