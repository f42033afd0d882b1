"""EC (i), (ii): returns worked by hand where other tests left a line free (mutation testing).

Defaults (undiscounted unless told), the empty episode, and one discounted episode whose
n-step and lambda-returns are computed below by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.learning.returns import (
    check_lambda,
    check_n,
    lambda_return,
    lambda_weights,
    monte_carlo_return,
    n_step_return,
)

TOL = 1e-12
R = np.array([1.0, 2.0, 3.0])
V = np.array([10.0, 20.0, 30.0, 0.0])


def test_ec_returns_are_undiscounted_by_default():
    assert_allclose(monte_carlo_return(R), [6.0, 5.0, 3.0], rtol=TOL, atol=TOL)
    assert_allclose(n_step_return(R, V, 1), [21.0, 32.0, 3.0], rtol=TOL, atol=TOL)
    # lam = 1/2, gamma = 1: G^lam_2 = 3; G^lam_1 = 2 + (30 + 3)/2 = 18.5;
    # G^lam_0 = 1 + (20 + 18.5)/2 = 20.25
    assert_allclose(lambda_return(R, V, 0.5), [20.25, 18.5, 3.0], rtol=TOL, atol=TOL)


def test_ec_discounted_returns_by_hand():
    """Gamma = 1/2, R = (1, 2, 3), V = (10, 20, 30, 0).

    n = 1: 1 + 20/2 = 11, 2 + 30/2 = 17, 3.   n = 2: 1 + 2/2 + 30/4 = 9.5, 2 + 3/2 = 3.5, 3.
    n = 3 (Monte Carlo): 1 + 1 + 3/4 = 2.75, 3.5, 3.
    lam = 1/2: G^lam_0 = 11/2 + 9.5/4 + 2.75/4 = 8.5625, G^lam_1 = 17/2 + 3.5/2 = 10.25, 3.
    """
    assert_allclose(n_step_return(R, V, 1, 0.5), [11.0, 17.0, 3.0], rtol=TOL, atol=TOL)
    assert_allclose(n_step_return(R, V, 2, 0.5), [9.5, 3.5, 3.0], rtol=TOL, atol=TOL)
    assert_allclose(n_step_return(R, V, 3, 0.5), [2.75, 3.5, 3.0], rtol=TOL, atol=TOL)
    assert_allclose(n_step_return(R, V, 7, 0.5), [2.75, 3.5, 3.0], rtol=TOL, atol=TOL)
    assert_allclose(monte_carlo_return(R, 0.5), [2.75, 3.5, 3.0], rtol=TOL, atol=TOL)
    assert_allclose(lambda_return(R, V, 0.5, 0.5), [8.5625, 10.25, 3.0], rtol=TOL, atol=TOL)
    # a cut-short episode bootstraps on V(S_T) = 8: n = 1 at t = 2 is 3 + 8/2 = 7
    assert n_step_return(R, [10.0, 20.0, 30.0, 8.0], 1, 0.5)[2] == 7.0


def test_ec_lambda_weights_by_hand():
    assert_allclose(lambda_weights(0.5, 3), [0.5, 0.25, 0.25], rtol=TOL, atol=TOL)
    assert_allclose(lambda_weights(0.0, 3), [1.0, 0.0, 0.0], rtol=0, atol=0)
    assert_allclose(lambda_weights(1.0, 3), [0.0, 0.0, 1.0], rtol=0, atol=0)
    assert_allclose(lambda_weights(0.3, 1), [1.0], rtol=0, atol=0)
    assert lambda_weights(1, 2).dtype == float


def test_ec_empty_episode_has_no_returns():
    for out in (
        lambda_return([], [0.0], 0.5),
        monte_carlo_return([]),
        n_step_return([], [0.0], 2, 0.9),
    ):
        assert out.shape == (0,)


def test_ec_return_arguments_are_checked():
    with pytest.raises(ValueError, match="shape"):
        n_step_return([1.0], [0.0], 1)
    with pytest.raises(ValueError, match="finite"):
        n_step_return([np.nan], [0.0, 0.0], 1)
    for bad in (0, -2, 1.0, True):
        with pytest.raises(ValueError, match="n must be"):
            check_n(bad)
    assert check_n(np.int64(3)) == 3
    for bad in (-0.1, 1.5, float("nan"), "x"):
        with pytest.raises(ValueError, match="lambda"):
            check_lambda(bad)
    assert check_lambda(1) == 1.0 and check_lambda(0) == 0.0


def test_ec_episode_arrays_are_float_and_one_dimensional():
    from bellman.learning.returns import check_episode_arrays

    r, v = check_episode_arrays([1, 2], [0, 1, 0])
    assert r.dtype == float and v.dtype == float
    with pytest.raises(ValueError, match="shape"):
        check_episode_arrays([[1.0], [2.0]], [0.0, 0.0, 0.0])  # rewards 2-D, values 1-D
    with pytest.raises(ValueError, match="shape"):
        check_episode_arrays([1.0, 2.0], [[0.0], [0.0], [0.0]])
    with pytest.raises(ValueError, match="finite"):
        check_episode_arrays([1.0], [0.0, np.inf])
