"""EC (i), (ii), (iv): the n-step return and the lambda-return, checked by second formulas.

Each identity is computed by an independent route: the Monte Carlo return summed directly,
the one-step target written out, the lambda-return's recursive form
``G^lam_t = R_{t+1} + gamma [(1 - lam) V(S_{t+1}) + lam G^lam_{t+1}]`` (V fixed; proved
in the report's Lemma on the recursive form), and the closed form of the weights' sum.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman.learning.returns import (
    lambda_return,
    lambda_weights,
    monte_carlo_return,
    n_step_return,
)

RTOL, ATOL = 1e-12, 1e-12


@st.composite
def episodes(draw, max_len: int = 12):
    """Random rewards ``(T,)``, values ``(T + 1,)`` with ``V(S_T) = 0``, and a gamma."""
    T = draw(st.integers(1, max_len))
    ints = st.integers(-20, 20)
    rewards = np.array(draw(st.lists(ints, min_size=T, max_size=T)), dtype=float) / 4
    values = np.array(draw(st.lists(ints, min_size=T, max_size=T)) + [0], dtype=float) / 8
    gamma = draw(st.sampled_from([0.0, 0.5, 0.9, 1.0]))
    return rewards, values, gamma


def direct_mc(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``G_t = sum_{k >= t} gamma^(k - t) R_{k+1}`` by a backward loop."""
    G, out = 0.0, np.empty(rewards.size)
    for t in range(rewards.size - 1, -1, -1):
        G = rewards[t] + gamma * G
        out[t] = G
    return out


def recursive_lambda_return(rewards, values, lam, gamma):
    """``G^lam_t = R_{t+1} + gamma [(1 - lam) V(S_{t+1}) + lam G^lam_{t+1}]``, ``G^lam_T = 0``."""
    G, out = 0.0, np.empty(rewards.size)
    for t in range(rewards.size - 1, -1, -1):
        G = rewards[t] + gamma * ((1 - lam) * values[t + 1] + lam * G)
        out[t] = G
    return out


def test_ec_n_step_return_by_hand():
    """A three-step episode worked by hand: gamma = 1/2, V = (4, 2, 8, 0)."""
    r, v = np.array([1.0, 0.0, 2.0]), np.array([4.0, 2.0, 8.0, 0.0])
    # G_{0:1} = 1 + V(S_1)/2 = 2; G_{1:2} = 0 + 8/2 = 4; G_{2:3} = 2 (ends)
    assert_allclose(n_step_return(r, v, 1, 0.5), [2.0, 4.0, 2.0], rtol=RTOL, atol=ATOL)
    # G_{0:2} = 1 + 0 + 8/4 = 3; G_{1:3} = 0 + 2/2 = 1; G_{2:4} = 2
    assert_allclose(n_step_return(r, v, 2, 0.5), [3.0, 1.0, 2.0], rtol=RTOL, atol=ATOL)


@given(episodes(), st.integers(0, 5))
def test_ec_n_at_least_remaining_steps_is_monte_carlo(ep, extra):
    """Any n >= T - t leaves nothing to bootstrap on: G_{t:t+n} = G_t (eq. 7.1)."""
    r, v, gamma = ep
    T = r.size
    mc = direct_mc(r, gamma)
    assert_allclose(monte_carlo_return(r, gamma), mc, rtol=RTOL, atol=ATOL)
    assert_allclose(n_step_return(r, v, T + extra, gamma), mc, rtol=RTOL, atol=ATOL)
    for n in range(1, T + 1):  # the last n entries have n >= T - t
        assert_allclose(n_step_return(r, v, n, gamma)[T - n :], mc[T - n :], rtol=RTOL, atol=ATOL)


@given(episodes())
def test_ec_one_and_two_step_targets(ep):
    """Parts (i): G_{t:t+1} = R_{t+1} + gamma V(S_{t+1}); G_{t:t+2} adds one more reward."""
    r, v, gamma = ep
    T = r.size
    one = r + gamma * v[1:]
    two = np.array(
        [r[t] + gamma * (r[t + 1] + gamma * v[t + 2]) if t + 1 < T else r[t] for t in range(T)]
    )
    assert_allclose(n_step_return(r, v, 1, gamma), one, rtol=RTOL, atol=ATOL)
    assert_allclose(n_step_return(r, v, 2, gamma), two, rtol=RTOL, atol=ATOL)


@given(episodes())
def test_ec_lambda_zero_is_one_step_and_one_is_monte_carlo(ep):
    """Lambda = 0 gives the TD(0) target, lambda = 1 the Monte Carlo return (§12.1)."""
    r, v, gamma = ep
    assert_allclose(lambda_return(r, v, 0.0, gamma), r + gamma * v[1:], rtol=RTOL, atol=ATOL)
    assert_allclose(lambda_return(r, v, 1.0, gamma), direct_mc(r, gamma), rtol=RTOL, atol=ATOL)


@given(episodes(), st.sampled_from([0.0, 0.25, 0.5, 0.8, 0.95, 1.0]))
def test_ec_lambda_return_equals_recursive_form(ep, lam):
    """The weighted sum of n-step returns (eq. 12.3) equals the one-line recursion."""
    r, v, gamma = ep
    assert_allclose(
        lambda_return(r, v, lam, gamma),
        recursive_lambda_return(r, v, lam, gamma),
        rtol=1e-10,
        atol=1e-10,
    )


@given(st.floats(0.0, 1.0), st.integers(1, 200))
def test_ec_weights_sum_to_one_with_the_remainder(lam, horizon):
    """(1 - lam) sum_{n<H} lam^(n-1) + lam^(H-1) = 1, and without the remainder 1 - lam^(H-1)."""
    w = lambda_weights(lam, horizon)
    assert w.shape == (horizon,)
    assert np.all(w >= 0)
    assert_allclose(w.sum(), 1.0, rtol=1e-12, atol=1e-12)
    assert_allclose(w[:-1].sum(), 1.0 - lam ** (horizon - 1), rtol=1e-10, atol=1e-12)


def test_ec_weights_decay_geometrically():
    """a_{n+1} / a_n = lam before the remainder (a_n = O(lam^n), as the homework asks)."""
    w = lambda_weights(0.6, 10)
    assert_allclose(w[1:-1] / w[:-2], 0.6, rtol=1e-12, atol=0)
    assert_allclose(w[0], 0.4, rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: n_step_return([1.0], [0.0], 1), "shape"),
        (lambda: n_step_return([1.0], [0.0, 0.0], 0), "n must be"),
        (lambda: n_step_return([1.0], [0.0, 0.0], 1, gamma=1.5), "gamma"),
        (lambda: lambda_return([1.0], [0.0, 0.0], 1.2), "lambda must be a finite number in"),
        (lambda: lambda_weights(0.5, 0), "n must be"),
        (lambda: n_step_return([np.nan], [0.0, 0.0], 1), "finite"),
    ],
)
def test_ec_returns_refuse_bad_input(call, match):
    """Bad shapes and parameters raise ValueError naming what was expected."""
    with pytest.raises(ValueError, match=match):
        call()
