"""EC: the n-step return and the lambda-return of one episode (bellman.learning.returns)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.learning.returns import (
    check_episode_arrays,
    check_lambda,
    check_n,
    lambda_return,
    lambda_weights,
    monte_carlo_return,
    n_step_return,
)

GAMMAS = st.sampled_from([0.0, 0.5, 0.9, 1.0])


@st.composite
def episodes(draw):
    """Rewards (T,) and values (T + 1,) on a grid of 0.25, the last value terminal (0) or not."""
    T = draw(st.integers(1, 8))
    r = np.array(draw(st.lists(st.integers(-8, 8), min_size=T, max_size=T))) / 4
    v = np.array(draw(st.lists(st.integers(-8, 8), min_size=T + 1, max_size=T + 1))) / 4
    return r, v


def test_ec_n_step_returns_by_hand():
    """R = (1, 2, 4), V = (., 10, 20, 0), gamma = 1/2: G_{0:2} = 1 + 1 + 20/4 = 7."""
    r, v = [1.0, 2.0, 4.0], [0.0, 10.0, 20.0, 0.0]
    assert_array_equal(n_step_return(r, v, 1, 0.5), [1 + 5, 2 + 10, 4 + 0])
    assert_array_equal(n_step_return(r, v, 2, 0.5), [1 + 1 + 5, 2 + 2, 4])
    assert_array_equal(n_step_return(r, v, 3, 0.5), [1 + 1 + 1, 2 + 2, 4])
    assert_array_equal(n_step_return(r, v, 1), [11, 22, 4])  # undiscounted by default
    assert_array_equal(monte_carlo_return(r, 0.5), [3, 4, 4])
    assert_array_equal(monte_carlo_return(r), [7, 6, 4])
    assert_array_equal(lambda_weights(0.5, 4), [0.5, 0.25, 0.125, 0.125])
    assert_array_equal(lambda_weights(0.0, 3), [1, 0, 0])  # 0 ** 0 = 1
    # G^lambda_0 = 1/2 G_{0:1} + 1/4 G_{0:2} + 1/4 G_0 at lambda = 1/2
    assert lambda_return(r, v, 0.5, 0.5)[0] == 0.5 * 6 + 0.25 * 7 + 0.25 * 3


@given(ep=episodes(), gamma=GAMMAS, n=st.integers(1, 10))
def test_ec_n_step_returns_satisfy_their_recursion(ep, gamma, n):
    """G_{t:t+1} = R_{t+1} + gamma V(S_{t+1}); G_{t:t+n} = R_{t+1} + gamma G_{t+1:t+n}."""
    r, v = ep
    T = r.size
    G = n_step_return(r, v, n, gamma)
    shorter = n_step_return(r, v, n - 1, gamma)[1:] if n > 1 else v[1:T]
    assert_allclose(G[:-1], r[:-1] + gamma * shorter, rtol=1e-12, atol=1e-12)
    assert G[-1] == r[-1] + gamma * v[T]
    if n >= T:  # every return reaches the end: the Monte Carlo return when V(S_T) = 0
        direct = [sum(gamma**k * r[t + k] for k in range(T - t)) for t in range(T)]
        assert_allclose(n_step_return(r, np.append(v[:T], 0.0), n, gamma), direct, atol=1e-12)
        assert_allclose(monte_carlo_return(r, gamma), direct, rtol=1e-12, atol=1e-12)


@given(ep=episodes(), gamma=GAMMAS, lam=st.sampled_from([0.0, 0.3, 0.5, 0.9, 1.0]))
def test_ec_lambda_returns_equal_their_recursive_form(ep, gamma, lam):
    """G^lam_t = R_{t+1} + gamma [(1 - lam) V(S_{t+1}) + lam G^lam_{t+1}], G^lam_T = V(S_T)."""
    r, v = ep
    G = lambda_return(r, v, lam, gamma)
    nxt = np.append(G[1:], v[-1])
    assert_allclose(G, r + gamma * ((1 - lam) * v[1:] + lam * nxt), rtol=1e-12, atol=1e-12)
    if lam == 0.0:
        assert_allclose(G, n_step_return(r, v, 1, gamma), rtol=0, atol=1e-15)
    if lam == 1.0:
        assert_allclose(G, n_step_return(r, v, r.size, gamma), rtol=0, atol=1e-12)


@given(lam=st.floats(0, 1), horizon=st.integers(1, 30))
def test_ec_lambda_weights_are_geometric_and_sum_to_one(lam, horizon):
    w = lambda_weights(lam, horizon)
    assert w.shape == (horizon,) and np.all(w >= 0)
    assert w.sum() == pytest.approx(1.0, abs=1e-12)
    assert_allclose(w[:-1], (1 - lam) * lam ** np.arange(horizon - 1), rtol=1e-12, atol=0)
    assert w[-1] == pytest.approx(lam ** (horizon - 1), rel=1e-12, abs=0)


def test_ec_an_empty_episode_has_no_returns():
    for got in (n_step_return([], [0.0], 2), monte_carlo_return([]), lambda_return([], [0.0], 0.5)):
        assert got.shape == (0,) and got.dtype == float
    r, v = check_episode_arrays([1, 2], (0, 0, 0))
    assert r.dtype == v.dtype == float and check_n(np.int64(3)) == 3 and check_lambda(1) == 1.0


REFUSED = [
    (lambda: n_step_return([1.0], [0.0], 1), r"^expected rewards of shape \(T,\) and values of"),
    (lambda: n_step_return([[1.0]], [[0.0, 0.0]], 1), r"^expected rewards of shape \(T,\)"),
    (lambda: n_step_return([np.inf], [0, 0], 1), "^rewards must contain only finite numbers"),
    (lambda: n_step_return([1.0], [0, np.nan], 1), "^values must contain only finite numbers"),
    (lambda: n_step_return("r", [0.0], 1), "^rewards must be an array of finite numbers"),
    (lambda: n_step_return([1.0], [0, 0], 0), "^n must be an integer >= 1, got 0"),
    (lambda: n_step_return([1.0], [0, 0], 1.0), "^n must be an integer >= 1, got 1.0"),
    (lambda: n_step_return([1.0], [0, 0], 1, 1.5), r"^gamma must be a number in \[0, 1\]"),
    (lambda: lambda_return([1.0], [0, 0], 1.5), r"^lambda must be a finite number in \[0, 1\]"),
    (lambda: lambda_return([1.0], [0, 0], True), "^lambda must be a finite number"),
    (lambda: lambda_weights(0.5, 0), "^horizon must be an integer >= 1, got 0"),
    (lambda: lambda_weights(-0.1, 2), r"^lambda must be a finite number in \[0, 1\]"),
    (lambda: monte_carlo_return([1.0], -0.5), r"^gamma must be a number in \[0, 1\]"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_ec_bad_episodes_and_parameters_are_refused_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()
