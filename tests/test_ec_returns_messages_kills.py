"""EC (i), (ii): the return functions' refusals in full, and lambda = 1 / lambda = 0 by hand.

Written against the mutants of ``bellman.learning.returns`` that the earlier EC tests let
survive: a message matched on one word still matches one with text added or changed around it.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.learning.returns import (
    check_episode_arrays,
    check_lambda,
    check_n,
    lambda_return,
    lambda_weights,
    monte_carlo_return,
    n_step_return,
)
from helpers import raises_exactly as _raises


def test_ec_return_refusals_in_full():
    shapes = "expected rewards of shape (T,) and values of shape (T + 1,), got "
    _raises(shapes + "(1,) and (1,)", n_step_return, [1.0], [0.0], 1)
    _raises(shapes + "(2, 1) and (3,)", check_episode_arrays, [[1.0], [2.0]], [0.0] * 3)
    _raises(shapes + "(2,) and (3, 1)", lambda_return, [1.0, 2.0], [[0.0]] * 3, 0.5)
    _raises("rewards must contain only finite numbers, got NaN or infinity", n_step_return,
            [np.nan], [0.0, 0.0], 1)  # fmt: skip
    _raises("values must contain only finite numbers, got NaN or infinity", n_step_return,
            [1.0], [0.0, np.inf], 1)  # fmt: skip
    _raises("n must be an integer >= 1, got 0 (int)", n_step_return, [1.0], [0.0, 0.0], 0)
    _raises("n must be an integer >= 1, got 1.0 (float)", check_n, 1.0)
    _raises("k must be an integer >= 1, got -1 (int)", check_n, -1, "k")
    _raises("horizon must be an integer >= 1, got 0 (int)", lambda_weights, 0.5, 0)
    _raises("lambda must be a finite number in [0, 1], got 1.5 (float)", lambda_weights, 1.5, 2)
    _raises("lambda must be a finite number in [0, 1], got -0.5 (float)", lambda_return,
            [1.0], [0.0, 0.0], -0.5)  # fmt: skip
    _raises("trace must be a finite number in [0, 1], got 2 (int)", check_lambda, 2, "trace")
    _raises("gamma must be a number in [0, 1], got 1.5 (float)", n_step_return, [1.0],
            [0.0, 0.0], 1, 1.5)  # fmt: skip
    _raises("gamma must be a number in [0, 1], got -1 (int)", monte_carlo_return, [1.0], -1)
    with pytest.raises(ValueError, match="^rewards must be a"):
        monte_carlo_return("ab")


def test_ec_lambda_return_extremes_by_hand():
    """R = (1, 2), V = (4, 8, 0), gamma = 1/2: lam = 0 is TD(0)'s target, lam = 1 Monte Carlo.

    n = 1: 1 + 8/2 = 5, 2.   Monte Carlo: 1 + 2/2 = 2, 2.
    """
    r, v = [1.0, 2.0], [4.0, 8.0, 0.0]
    assert_array_equal(lambda_return(r, v, 0.0, 0.5), [5.0, 2.0])
    assert_array_equal(lambda_return(r, v, 1.0, 0.5), [2.0, 2.0])
    assert_array_equal(n_step_return(r, v, 1, 0.5), [5.0, 2.0])
    # lam = 1/4: G^lam_0 = 3/4 * 5 + 1/4 * 2 = 4.25
    assert lambda_return(r, v, 0.25, 0.5)[0] == 4.25
    assert lambda_return(r, v, 0.25, 0.5).dtype == float
    assert_array_equal(monte_carlo_return([3]), [3.0])
    assert_array_equal(lambda_weights(0.25, 2), [0.75, 0.25])
