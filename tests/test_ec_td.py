"""EC (v) and the package: n-step TD, the offline lambda-return algorithm, TD(lambda).

Checked by independent routes: the forward/backward equivalence (summed TD(lambda) increments
equal the offline lambda-return increments when V is frozen), special cases that must agree
(TD(lambda = 0) online is TD(0); the lambda = 1 offline lambda-return is constant-alpha Monte
Carlo), convergence of TD(0) and Monte Carlo to the analytic true values of the five-state
walk, and the batched study code against the plain one-episode functions.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman.envs.random_walk import five_state_walk, nineteen_state_walk
from bellman.learning.td import (
    monte_carlo_episode,
    n_step_td_batch,
    n_step_td_episode,
    offline_lambda_return_batch,
    offline_lambda_return_episode,
    pad_episodes,
    td0_episode,
    td_lambda_episode,
)


@st.composite
def walk_episodes(draw):
    """A 19-state walk episode from a drawn start and seed, and a random table (terminal 0)."""
    walk = nineteen_state_walk()
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    ep = walk.episode(rng, start=draw(st.integers(0, walk.n_states - 1)))
    V = np.append(rng.uniform(-1, 1, walk.n_states), 0.0)
    return V, ep


def test_ec_td0_by_hand():
    """Two TD(0) steps on a hand-sized table: S = (0, 1, end), R = (0, 1), alpha = 1/2."""
    V = np.array([0.5, 0.2, 0.0])
    out = td0_episode(V, [0, 1, 2], [0.0, 1.0], alpha=0.5)
    # V(0) += 0.5 (0 + 0.2 - 0.5) = 0.35; V(1) += 0.5 (1 + 0 - 0.2) = 0.6
    assert_allclose(out, [0.35, 0.6, 0.0], rtol=1e-12, atol=1e-12)
    assert_allclose(V, [0.5, 0.2, 0.0], rtol=0, atol=0)  # the argument is left alone


@given(walk_episodes(), st.sampled_from([0.0, 0.3, 0.8, 0.95, 1.0]), st.sampled_from([0.5, 1.0]))
def test_ec_summed_td_lambda_equals_offline_lambda_return(ep, lam, gamma):
    """Backward view = forward view in total, V frozen during the episode (§12.2)."""
    V, episode = ep
    args = (V, episode.states, episode.rewards, lam, 0.1, gamma)
    backward = td_lambda_episode(*args, online=False)
    forward = offline_lambda_return_episode(*args, sequential=False)
    assert_allclose(backward, forward, rtol=1e-10, atol=1e-10)


@given(walk_episodes())
def test_ec_td_lambda_zero_online_is_td0(ep):
    """With lambda = 0 the trace is the indicator of S_t, so TD(lambda) is TD(0) step by step."""
    V, episode = ep
    assert_allclose(
        td_lambda_episode(V, episode.states, episode.rewards, 0.0, 0.3),
        td0_episode(V, episode.states, episode.rewards, 0.3),
        rtol=1e-12,
        atol=1e-12,
    )


@given(walk_episodes())
def test_ec_lambda_one_offline_is_monte_carlo(ep):
    """G^1_t = G_t whatever V is, so the lambda = 1 algorithm is constant-alpha Monte Carlo."""
    V, episode = ep
    assert_allclose(
        offline_lambda_return_episode(V, episode.states, episode.rewards, 1.0, 0.2),
        monte_carlo_episode(V, episode.states, episode.rewards, 0.2),
        rtol=1e-12,
        atol=1e-12,
    )


def test_ec_sequential_and_summed_agree_without_revisits():
    """Eq. 12.4 applied in sequence or summed: the same when no state repeats (0, 1, 2, exit)."""
    V = np.array([0.1, -0.4, 0.3, 0.0])
    s, r = [0, 1, 2, 3], [0.0, 0.0, 1.0]
    for lam in (0.0, 0.5, 1.0):
        assert_allclose(
            offline_lambda_return_episode(V, s, r, lam, 0.7, sequential=True),
            offline_lambda_return_episode(V, s, r, lam, 0.7, sequential=False),
            rtol=1e-12,
            atol=1e-12,
        )


def _polyak_average(update, walk, alpha, episodes, seed):
    """Run ``update`` from V = 0 and average the table over the second half of the episodes."""
    rng = np.random.default_rng(seed)
    V = np.zeros(walk.n_states + 1)
    total = np.zeros_like(V)
    for k in range(episodes):
        ep = walk.episode(rng)
        V = update(V, ep.states, ep.rewards, alpha)
        if k >= episodes // 2:
            total += V
    return total[: walk.n_states] / (episodes - episodes // 2)


@pytest.mark.parametrize("update", [td0_episode, monte_carlo_episode], ids=["td0", "mc"])
def test_ec_td0_and_monte_carlo_converge_on_five_state_walk(update):
    """Constant small alpha, iterates averaged: within 0.03 of 1/6 .. 5/6 (Example 6.2)."""
    walk = five_state_walk()
    estimate = _polyak_average(update, walk, alpha=0.02, episodes=4000, seed=7)
    assert_allclose(estimate, np.arange(1, 6) / 6, rtol=0, atol=0.03)


@pytest.mark.parametrize("n", [1, 2, 5, 40])
def test_ec_n_step_batch_equals_plain_n_step_td(n):
    """The vectorized study code reproduces the textbook algorithm run by run, alpha by alpha."""
    walk = nineteen_state_walk()
    rng = np.random.default_rng(11)
    eps = walk.episodes(rng, 4)
    alphas = np.array([0.0, 0.1, 0.5, 1.0])
    V = np.concatenate([rng.uniform(-1, 1, (4, alphas.size, walk.n_states)),
                        np.zeros((4, alphas.size, 1))], axis=2)  # fmt: skip
    batched = n_step_td_batch(V, pad_episodes(eps), n, alphas)
    plain = np.array(
        [
            [
                n_step_td_episode(V[b, a], eps[b].states, eps[b].rewards, n, alphas[a])
                for a in range(4)
            ]
            for b in range(4)
        ]
    )
    assert_allclose(batched, plain, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("lam", [0.0, 0.4, 0.9, 1.0])
def test_ec_lambda_return_batch_equals_plain_algorithm(lam):
    """The batched offline lambda-return (recursive returns) against eq. 12.3 summed literally."""
    walk = nineteen_state_walk()
    rng = np.random.default_rng(12)
    eps = walk.episodes(rng, 4)
    alphas = np.array([0.0, 0.05, 0.3, 1.0])
    V = np.concatenate([rng.uniform(-1, 1, (4, alphas.size, walk.n_states)),
                        np.zeros((4, alphas.size, 1))], axis=2)  # fmt: skip
    batched = offline_lambda_return_batch(V, pad_episodes(eps), lam, alphas)
    plain = np.array(
        [
            [
                offline_lambda_return_episode(
                    V[b, a], eps[b].states, eps[b].rewards, lam, alphas[a]
                )
                for a in range(4)
            ]
            for b in range(4)
        ]
    )
    assert_allclose(batched, plain, rtol=1e-10, atol=1e-10)


def test_ec_learners_refuse_bad_input():
    """A non-zero terminal value, a bad alpha or a mis-shaped episode raise ValueError."""
    with pytest.raises(ValueError, match="terminal state's value"):
        td0_episode([0.0, 1.0], [0, 1], [1.0], 0.1)
    with pytest.raises(ValueError, match="alpha"):
        td0_episode([0.0, 0.0], [0, 1], [1.0], -0.1)
    with pytest.raises(ValueError, match="T \\+ 1 states"):
        td0_episode([0.0, 0.0], [0, 1], [1.0, 0.0], 0.1)
