"""EC (v): the TD learners where a wrong line would still pass the other tests (mutation testing).

The batched study code was compared with the plain algorithms only at gamma = 1, where a gamma
in the wrong place vanishes; here they are compared at gamma < 1, with episodes of different
lengths (padding in play) and revisited states. The hand-sized cases are worked out in the
comments.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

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

TOL = 1e-12

# Three episodes over states 0..3 with 3 terminal: lengths 4, 1 and 3, state 1 revisited.
EPISODES = [
    SimpleNamespace(states=np.array([0, 1, 2, 1, 3]), rewards=np.array([1.0, -2.0, 0.5, 3.0])),
    SimpleNamespace(states=np.array([2, 3]), rewards=np.array([4.0])),
    SimpleNamespace(states=np.array([1, 0, 2, 3]), rewards=np.array([0.0, 1.5, -1.0])),
]
ALPHAS = np.array([0.0, 0.25, 1.0])


def _tables():
    rng = np.random.default_rng(3)
    V = rng.uniform(-1, 1, (len(EPISODES), ALPHAS.size, 4))
    V[:, :, 3] = 0.0
    return V


def _plain(update, V, **kw):
    return np.array(
        [
            [update(V[b, a], ep.states, ep.rewards, alpha=ALPHAS[a], **kw) for a in range(3)]
            for b, ep in enumerate(EPISODES)
        ]
    )


@pytest.mark.parametrize("gamma", [0.5, 0.9])
@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_ec_n_step_batch_equals_plain_at_gamma_below_one(n, gamma):
    V = _tables()
    batched = n_step_td_batch(V, pad_episodes(EPISODES), n, ALPHAS, gamma)
    assert_allclose(batched, _plain(n_step_td_episode, V, n=n, gamma=gamma), rtol=TOL, atol=TOL)


@pytest.mark.parametrize("gamma", [0.5, 0.9])
@pytest.mark.parametrize("lam", [0.0, 0.3, 0.8, 1.0])
def test_ec_lambda_return_batch_equals_plain_at_gamma_below_one(lam, gamma):
    V = _tables()
    batched = offline_lambda_return_batch(V, pad_episodes(EPISODES), lam, ALPHAS, gamma)
    plain = _plain(offline_lambda_return_episode, V, lam=lam, gamma=gamma)
    assert_allclose(batched, plain, rtol=1e-10, atol=1e-10)


def test_ec_n_step_td_by_hand_with_discount():
    """With n = 2, gamma = 1/2, alpha = 1/2, S = (0, 1, 2, end=3), R = (1, 2, 4), V = (1, 2, 4, 0).

    tau = 0: G = 1 + 2/2 + V(2)/4 = 3, V(0) = 1 + (3 - 1)/2 = 2;
    tau = 1: G = 2 + 4/2 (reaches the end) = 4, V(1) = 2 + (4 - 2)/2 = 3;
    tau = 2: G = 4, V(2) = 4 + 0 = 4.
    """
    out = n_step_td_episode([1.0, 2.0, 4.0, 0.0], [0, 1, 2, 3], [1.0, 2.0, 4.0], 2, 0.5, 0.5)
    assert_allclose(out, [2.0, 3.0, 4.0, 0.0], rtol=TOL, atol=TOL)


def test_ec_n_step_td_bootstraps_on_the_updated_table():
    """Online n-step TD reads the table its earlier updates wrote (n = 1, state 0 revisited).

    S = (0, 0, end=1), R = (0, 2), V = (4, 0), alpha = 1/2, gamma = 1:
    t = 0: V(0) = 4 + (0 + 4 - 4)/2 = 4; t = 1: V(0) = 4 + (2 + 0 - 4)/2 = 3.
    """
    assert_allclose(n_step_td_episode([4.0, 0.0], [0, 0, 1], [0.0, 2.0], 1, 0.5), [3.0, 0.0])
    # with alpha = 1/2 from V(0) = 0: 0 -> 0 + (0 + 0 - 0)/2 = 0 -> 0 + (2 - 0)/2 = 1
    assert_allclose(n_step_td_episode([0.0, 0.0], [0, 0, 1], [0.0, 2.0], 1, 0.5), [1.0, 0.0])


def test_ec_monte_carlo_by_hand_with_discount():
    """Rule (4) with gamma = 1/2: G_0 = 1 + 2/2 = 2, G_1 = 2; alpha = 1 sets V(S_t) = G_t."""
    out = monte_carlo_episode([5.0, 5.0, 0.0], [0, 1, 2], [1.0, 2.0], 1.0, 0.5)
    assert_allclose(out, [2.0, 2.0, 0.0], rtol=TOL, atol=TOL)


def test_ec_offline_lambda_return_by_hand():
    """With lambda = 1/2, gamma = 1/2, S = (0, 1, end=2), R = (2, 4), V = (0, 4, 0), alpha = 1/2.

    G^lam_1 = 4; G^lam_0 = 2 + (1/2) [(1/2) 4 + (1/2) 4] = 4. Sequential and summed updates
    agree (no revisits): V(0) = 0 + (4 - 0)/2 = 2, V(1) = 4 + (4 - 4)/2 = 4.
    """
    for sequential in (True, False):
        out = offline_lambda_return_episode(
            [0.0, 4.0, 0.0], [0, 1, 2], [2.0, 4.0], 0.5, 0.5, 0.5, sequential=sequential
        )
        assert_allclose(out, [2.0, 4.0, 0.0], rtol=TOL, atol=TOL)


def test_ec_offline_lambda_return_sequential_and_summed_differ_on_a_revisit():
    """S = (0, 0, end=1), V = (1, 0), lambda = 0, gamma = 1, alpha = 1/2.

    With R = (2, 0): G^0_0 = 2 + V_0(0) = 3, G^0_1 = 0. Sequential: V(0) = 1 + (3 - 1)/2 = 2,
    then 2 + (0 - 2)/2 = 1. Summed from V_0: 1 + (3 - 1)/2 + (0 - 1)/2 = 3/2.
    """
    args = ([1.0, 0.0], [0, 0, 1], [2.0, 0.0], 0.0, 0.5, 1.0)
    assert_allclose(offline_lambda_return_episode(*args, sequential=True), [1.0, 0.0])
    assert_allclose(offline_lambda_return_episode(*args, sequential=False), [1.5, 0.0])


def test_ec_td_lambda_by_hand_online_and_offline():
    """Accumulating traces, lambda = 1/2, gamma = 1/2, alpha = 1, S = (0, 0, end=1), R = (1, 2).

    Online: t = 0: z = e_0, delta = 1 + V(0)/2 - V(0) with V(0) = 2 gives 0, V(0) = 2;
    t = 1: z = (1/4) e_0 + e_0 = 5/4 e_0, delta = 2 + 0 - 2 = 0: V(0) = 2.
    From V(0) = 0: t = 0: delta = 1, V(0) = 1; t = 1: delta = 2 - 1 = 1, z = 5/4, V(0) = 9/4.
    Offline (V frozen at 0): deltas 1 and 2, increments 1 * 1 + 2 * 5/4 = 7/2.
    """
    ep = ([0.0, 0.0], [0, 0, 1], [1.0, 2.0], 0.5, 1.0, 0.5)
    assert_allclose(td_lambda_episode(*ep, online=True), [2.25, 0.0], rtol=TOL, atol=TOL)
    assert_allclose(td_lambda_episode(*ep, online=False), [3.5, 0.0], rtol=TOL, atol=TOL)
    assert_allclose(td_lambda_episode([2.0, 0.0], [0, 0, 1], [1.0, 2.0], 0.5, 1.0, 0.5), [2.0, 0.0])


def test_ec_pad_episodes_layout():
    """Padding repeats the terminal state and adds zero rewards; lengths are recorded."""
    batch = pad_episodes(EPISODES)
    assert batch.max_length == 4
    np.testing.assert_array_equal(batch.lengths, [4, 1, 3])
    np.testing.assert_array_equal(batch.states, [[0, 1, 2, 1, 3], [2, 3, 3, 3, 3], [1, 0, 2, 3, 3]])
    np.testing.assert_array_equal(
        batch.rewards, [[1.0, -2.0, 0.5, 3.0], [4.0, 0, 0, 0], [0.0, 1.5, -1.0, 0]]
    )
    states, rewards = batch.padded(2)
    assert states.shape == (3, 7) and rewards.shape == (3, 6)
    np.testing.assert_array_equal(states[:, -3:], [[3, 3, 3]] * 3)
    np.testing.assert_array_equal(rewards[:, -2:], np.zeros((3, 2)))


def test_ec_batched_learners_refuse_a_nonzero_terminal_value():
    V = _tables()
    V[1, 2, 3] = 0.5
    with pytest.raises(ValueError, match="terminal"):
        n_step_td_batch(V, pad_episodes(EPISODES), 2, ALPHAS)
    with pytest.raises(ValueError, match="alphas"):
        offline_lambda_return_batch(_tables(), pad_episodes(EPISODES), 0.5, [0.1, -0.1, 0.2])


def test_ec_td0_by_hand_with_discount():
    """TD(0), gamma = 1/2, alpha = 1: V(0) = 1 + V(1)/2 = 2, then V(1) = 3 + 0 = 3."""
    out = td0_episode([0.0, 2.0, 0.0], [0, 1, 2], [1.0, 3.0], 1.0, 0.5)
    assert_allclose(out, [2.0, 3.0, 0.0], rtol=TOL, atol=TOL)


def test_ec_integer_tables_are_learned_in_floats():
    """A table given as integers is copied to floats: the updates are not truncated."""
    out = td0_episode(np.array([0, 0, 0]), [0, 1, 2], [1.0, 1.0], 0.5)
    assert out.dtype == float
    assert_allclose(out, [0.5, 0.5, 0.0], rtol=TOL, atol=TOL)
    V = np.zeros((3, ALPHAS.size, 4), dtype=np.int64)
    # n = 1: V(0) = 0 + 1/4 (1 + 0.9 * 0 - 0) = 1/4
    batched = n_step_td_batch(V, pad_episodes(EPISODES), 1, ALPHAS, 0.9)
    assert batched.dtype == float and batched[0, 1, 0] == pytest.approx(0.25, abs=1e-12)
    # V = 0, lambda = 1/2, gamma = 0.9: G_3 = 3, G_2 = 0.5 + 0.45 * 3 = 1.85,
    # G_1 = -2 + 0.45 * 1.85 = -1.1675, G_0 = 1 + 0.45 * G_1 = 0.474625; V(0) = G_0 / 4
    batched = offline_lambda_return_batch(V, pad_episodes(EPISODES), 0.5, ALPHAS, 0.9)
    assert batched.dtype == float
    assert batched[0, 1, 0] == pytest.approx(0.474625 / 4, abs=1e-12)


def test_ec_a_single_episode_can_be_padded():
    batch = pad_episodes(EPISODES[:1])
    assert batch.max_length == 4
    np.testing.assert_array_equal(batch.lengths, [4])


@pytest.mark.parametrize(
    "states, rewards",
    [
        ([[0], [1]], [1.0]),  # states 2-D
        ([0.0, 2.0], [1.0]),  # states not integers
        ([0, 5], [1.0]),  # beyond the table
        ([0, 3], [1.0]),  # = S, just beyond
        ([-1, 2], [1.0]),  # negative
        ([0, 2, 2], [1.0, 1.0]),  # the terminal state visited at T - 1
        ([2, 0, 2], [1.0, 1.0]),  # the terminal state visited at 0
    ],
)
def test_ec_malformed_episodes_are_refused(states, rewards):
    with pytest.raises(ValueError):
        td0_episode([0.5, 0.5, 0.0], states, rewards, 0.1)


def test_ec_batched_and_plain_learners_refuse_mis_shaped_input():
    batch = pad_episodes(EPISODES)
    for V in (np.zeros((2, ALPHAS.size, 4)), np.zeros((3, 4)), np.zeros((3, 2, 4))):
        with pytest.raises(ValueError, match="shape"):
            n_step_td_batch(V, batch, 1, ALPHAS)
    with pytest.raises(ValueError, match="alpha"):
        td0_episode([0.0, 0.0], [0, 1], [1.0], "x")
    with pytest.raises(ValueError, match="values"):
        td0_episode([[0.0, 0.0]], [0, 1], [1.0], 0.1)
