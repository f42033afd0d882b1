"""EC: n-step TD, the offline lambda-return algorithm and TD(lambda) (bellman.learning.td).

Independent routes: updates worked by hand; the special cases that must agree (TD(lambda = 0)
online is TD(0), the lambda = 1 offline lambda-return is constant-alpha Monte Carlo, n >= T
is Monte Carlo); the forward and backward views in total (summed TD(lambda) increments equal
the offline lambda-return's); convergence to the true values of the five-state walk; and the
batched study code against the plain one-episode functions.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.random_walk import Episode, five_state_walk
from bellman.learning.returns import monte_carlo_return
from bellman.learning.td import (
    EpisodeBatch,
    monte_carlo_episode,
    n_step_td_batch,
    n_step_td_episode,
    offline_lambda_return_batch,
    offline_lambda_return_episode,
    pad_episodes,
    td0_episode,
    td_lambda_episode,
)

GAMMAS = st.sampled_from([0.5, 0.9, 1.0])
LAMBDAS = st.sampled_from([0.0, 0.3, 0.8, 1.0])


def test_ec_updates_by_hand():
    """TD(0), n-step TD bootstrapping on the updated table, TD(lambda) online and offline."""
    V = np.array([0.5, 0.2, 0.0])
    # V(0) += 1/2 (0 + 0.2 - 0.5) = 0.35; V(1) += 1/2 (1 + 0 - 0.2) = 0.6
    assert_allclose(td0_episode(V, [0, 1, 2], [0.0, 1.0], alpha=0.5), [0.35, 0.6, 0], atol=1e-15)
    assert_array_equal(V, [0.5, 0.2, 0.0])  # the argument is left alone
    # S = (0, 1, 0, 2), R = (1, 0, 2), n = 2, gamma = alpha = 1/2, V = (1, 2, 0):
    # tau 0: G = 1 + 0 + V(0) / 4 = 1.25, V(0) = 1.125; tau 1: G = 0 + 2 / 2 = 1, V(1) = 1.5;
    # tau 2: G = 2, V(0) = 1.125 + (2 - 1.125) / 2 = 1.5625 (from the updated V(0))
    got = n_step_td_episode([1.0, 2.0, 0.0], [0, 1, 0, 2], [1.0, 0.0, 2.0], 2, 0.5, 0.5)
    assert_array_equal(got, [1.5625, 1.5, 0.0])
    # S = (0, 1, 0, 2), R = (0, 0, 1), V = (1, 0, 0), lambda = alpha = 1/2, gamma = 1.
    # Online: delta = -1 (V0 = .5), then .5 (z = (.5, 1): V = (.625, .25)), then .375
    # (z = (1.25, .5)): V = (.859375, .34375). Offline, deltas -1, 1, 0 from V_0 and
    # increments -.5 e0, then .5 (.5, 1): V = (.75, .5).
    args = ([1.0, 0.0, 0.0], [0, 1, 0, 2], [0.0, 0.0, 1.0], 0.5, 0.5)
    assert_array_equal(td_lambda_episode(*args), [0.859375, 0.34375, 0.0])
    assert_array_equal(td_lambda_episode(*args, online=False), [0.75, 0.5, 0.0])
    # offline lambda-return, lambda = 1/2: G^lam = (.5 (0 + 0) + .25 (0 + 1) + .25 * 1, ...)
    G = [0.5 * 0.0 + 0.25 * 1.0 + 0.25 * 1.0, 0.5 * 1.0 + 0.5 * 1.0, 1.0]
    seq = [1 + 0.5 * (G[0] - 1), 0.5 * G[1]]
    seq[0] += 0.5 * (G[2] - seq[0])  # the revisit moves from where the first update left it
    assert_allclose(offline_lambda_return_episode(*args), seq + [0.0], rtol=0, atol=1e-15)
    summed = [1 + 0.5 * (G[0] - 1) + 0.5 * (G[2] - 1), 0.5 * G[1], 0.0]
    assert_allclose(offline_lambda_return_episode(*args, sequential=False), summed, atol=1e-15)
    assert td0_episode([0, 0], [0, 1], [1], 1).dtype == float  # integer tables learn in floats


@given(data=st.data(), gamma=GAMMAS, lam=LAMBDAS, alpha=st.sampled_from([0.0, 0.1, 1.0]))
def test_ec_the_special_cases_agree(walk_episodes, data, gamma, lam, alpha):
    V, ep = data.draw(walk_episodes)
    s, r = ep.states, ep.rewards
    td0 = td0_episode(V, s, r, alpha, gamma)
    assert_allclose(td_lambda_episode(V, s, r, 0.0, alpha, gamma), td0, rtol=1e-12, atol=1e-12)
    assert_array_equal(n_step_td_episode(V, s, r, 1, alpha, gamma), td0)
    mc = monte_carlo_episode(V, s, r, alpha, gamma)
    assert_array_equal(n_step_td_episode(V, s, r, ep.length + 3, alpha, gamma), mc)
    direct, G = V.copy(), monte_carlo_return(r, gamma)
    for t in range(ep.length):  # eq. 6.1 after the episode, in order
        direct[s[t]] += alpha * (G[t] - direct[s[t]])
    assert_allclose(mc, direct, rtol=1e-12, atol=1e-12)
    one = offline_lambda_return_episode(V, s, r, 1.0, alpha, gamma)
    assert_allclose(one, mc, rtol=1e-12, atol=1e-12)
    backward = td_lambda_episode(V, s, r, lam, alpha, gamma, online=False)
    forward = offline_lambda_return_episode(V, s, r, lam, alpha, gamma, sequential=False)
    assert_allclose(backward, forward, rtol=1e-10, atol=1e-10)  # the two views, in total
    for out in (td0, mc, one, backward, forward):
        assert out[-1] == 0.0  # the terminal entry is never changed


@given(perm=st.permutations(range(5)), lam=LAMBDAS)
def test_ec_sequential_and_summed_updates_agree_without_revisits(perm, lam):
    V = np.array([0.1, -0.4, 0.3, 0.7, -0.2, 0.0])
    s, r = list(perm) + [5], [0.0, 0.5, 0.0, -1.0, 1.0]
    assert_allclose(offline_lambda_return_episode(V, s, r, lam, 0.7),
                    offline_lambda_return_episode(V, s, r, lam, 0.7, sequential=False),
                    rtol=1e-12, atol=1e-12)  # fmt: skip


def _averaged(update, alpha, episodes, seed):
    walk, rng = five_state_walk(), np.random.default_rng(seed)
    V, total = np.zeros(6), np.zeros(6)
    for k in range(episodes):
        ep = walk.episode(rng)
        V = update(V, ep.states, ep.rewards, alpha)
        total += V if k >= episodes // 2 else 0.0
    return total[:5] / (episodes - episodes // 2)


@pytest.mark.slow
@pytest.mark.parametrize("update", [td0_episode, monte_carlo_episode], ids=["td0", "mc"])
def test_ec_td0_and_monte_carlo_learn_the_five_state_walk(update):
    """Constant small alpha, iterates averaged: within 0.03 of 1/6 .. 5/6 (Example 6.2)."""
    assert_allclose(_averaged(update, 0.02, 3000, 7), np.arange(1, 6) / 6, rtol=0, atol=0.03)


@given(data=st.data(), n=st.integers(1, 12), lam=LAMBDAS, gamma=GAMMAS, B=st.integers(1, 4))
def test_ec_the_batched_learners_are_the_plain_ones_run_by_run(walk_episodes, data, n, lam,
                                                               gamma, B):  # fmt: skip
    pairs = [data.draw(walk_episodes) for _ in range(B)]
    eps = [ep for _, ep in pairs]
    alphas = np.array([0.0, 0.1, 1.0])
    V = np.stack([np.stack([v * (1 + a) for a in range(3)]) for v, _ in pairs])
    batch = pad_episodes(eps)
    learners = (
        (n_step_td_batch, n_step_td_episode, n),
        (offline_lambda_return_batch, offline_lambda_return_episode, lam),
    )
    for batched, plain, param in learners:
        got = batched(V.copy(), batch, param, alphas, gamma)
        for b, ep in enumerate(eps):
            for a, alpha in enumerate(alphas):
                want = plain(V[b, a], ep.states, ep.rewards, param, alpha, gamma)
                assert_allclose(got[b, a], want, rtol=1e-10, atol=1e-10)


def test_ec_episodes_are_padded_in_their_terminal_state_with_zero_rewards():
    batch = pad_episodes([Episode([2, 3], [1.0]), Episode([1, 2, 1, 3], [0.0, 0.5, 2.0])])
    assert_array_equal(batch.states, [[2, 3, 3, 3], [1, 2, 1, 3]])
    assert_array_equal(batch.rewards, [[1.0, 0.0, 0.0], [0.0, 0.5, 2.0]])
    assert_array_equal(batch.lengths, [1, 3]) and batch.max_length == 3
    states, rewards = batch.padded(2)
    assert_array_equal(states[0], [2, 3, 3, 3, 3, 3]) and rewards.shape == (2, 5)
    assert_array_equal(rewards[:, 3:], 0.0)
    empty = pad_episodes([Episode([4], [])])
    V = np.zeros((1, 2, 5))
    assert_array_equal(
        n_step_td_batch(V + [0, 1, 2, 3, 0], empty, 2, [0.5, 1.0])[0, :, :4], [[0, 1, 2, 3]] * 2
    )


V3, S3, R3 = np.zeros(3), [0, 1, 2], [0.0, 1.0]
B1 = pad_episodes([Episode([0, 1, 2], [0.0, 1.0])])
V13 = np.zeros((1, 2, 3))
REFUSED = [
    (lambda: td0_episode(V3, S3, R3, 1.5), r"^alpha must be a finite number in \[0, 1\], got 1.5"),
    (lambda: td0_episode(V3, S3, R3, -0.1), r"^alpha must be a finite number in \[0, 1\]"),
    (lambda: td_lambda_episode(V3, S3, R3, 0.5, 2), r"^alpha must be a finite number in \[0, 1\]"),
    (lambda: offline_lambda_return_episode(V3, S3, R3, 0.5, 1.01), r"^alpha must be a finite"),
    (lambda: n_step_td_batch(V13, B1, 1, [0.5, 1.5]), r"^alphas must be step sizes in \[0, 1\]"),
    (lambda: n_step_td_batch(V13, B1, 1, [-0.5, 0.5]), r"^alphas must be step sizes in \[0, 1\]"),
    (lambda: n_step_td_batch(V13, B1, 1, [np.inf, 0.5]), r"^alphas must be step sizes"),
    (lambda: n_step_td_batch(V13, B1, 1, 0.5), r"^alphas must be a 1-d array"),
    (lambda: td0_episode(V3, S3, [0.0, 1.0, 2.0], 0.1), r"^an episode needs T \+ 1 states and T"),
    (lambda: td0_episode(V3, [[0, 1, 2]], R3, 0.1), r"^an episode needs T \+ 1 states and T"),
    (lambda: td0_episode(V3, S3, [[0.0, 1.0]], 0.1), r"^an episode needs T \+ 1 states and T"),
    (lambda: td0_episode(np.zeros((3, 1)), S3, R3, 0.1), r"^values must be a 1-D table, got sha"),
    (lambda: td0_episode([0, np.nan, 0], S3, R3, 0.1), "^values must contain only finite numbers"),
    (lambda: td0_episode("V", S3, R3, 0.1), "^values must be an array of finite numbers, got 'V'"),
    (lambda: td0_episode(V3, "012", R3, 0.1), "^states must be a 1-d array of integer states"),
    (lambda: td0_episode(V3, None, R3, 0.1), "^states must be a 1-d array of integer states"),
    (lambda: td0_episode(V3, [0, 3, 2], R3, 0.1), r"^states must be integers in \[0, 3\), got"),
    (lambda: td0_episode(V3, [0.0, 1.0, 2.0], R3, 0.1), r"^states must be integers in \[0, 3\)"),
    (lambda: td0_episode(V3, [True, False, True], R3, 0.1), r"^states must be integers in"),
    (
        lambda: td0_episode(V3, [2, 1, 2], R3, 0.1),
        r"^the last state S_T = 2 \(terminal\) is visited",
    ),
    (  # reached one step early and stayed: visited at T - 1
        lambda: td0_episode(V3, [0, 2, 2], R3, 0.1),
        r"^the last state S_T = 2 \(terminal\) is visited",
    ),
    (
        lambda: td0_episode([0, 0, 1.5], S3, R3, 0.1),
        r"^the terminal state's value must be 0, got V\[2\] = 1.5",
    ),
    (lambda: td0_episode(V3, S3, [np.inf, 0], 0.1), "^rewards must contain only finite numbers"),
    (lambda: n_step_td_episode(V3, S3, R3, 0, 0.1), "^n must be an integer >= 1, got 0"),
    (
        lambda: td_lambda_episode(V3, S3, R3, 1.5, 0.1),
        r"^lambda must be a finite number in \[0, 1\]",
    ),
    (lambda: td_lambda_episode(V3, S3, R3, 0.5, 0.1, online=0), "^online must be True or False"),
    (
        lambda: offline_lambda_return_episode(V3, S3, R3, 0.5, 0.1, sequential="y"),
        "^sequential must be True or False",
    ),
    (lambda: monte_carlo_episode(V3, S3, R3, 0.1, gamma=2), r"^gamma must be a number in \[0, 1\]"),
    (lambda: pad_episodes("ab"), "^episodes must be a sequence of episodes, got 'ab'"),
    (lambda: pad_episodes([]), "^pad_episodes needs at least one episode"),
    (
        lambda: pad_episodes([object()]),
        r"^episodes\[0\] must be an episode with states and rewards",
    ),
    (
        lambda: pad_episodes([Episode([0, 1], [1.0]), EpisodeBatch([0, 1], [], [])]),
        r"^episodes\[1\] needs T \+ 1 integer states and T finite rewards",
    ),
    (lambda: n_step_td_batch(V13, "batch", 1, [0.5, 0.5]), "^batch must be an EpisodeBatch"),
    (
        lambda: n_step_td_batch(np.zeros((2, 2, 3)), B1, 1, [0.5, 0.5]),
        r"^expected V of shape \(B, A, S\) with B = 1 runs",
    ),
    (
        lambda: n_step_td_batch(V13, B1, 1, [0.5]),
        r"^expected V of shape \(B, A, S\) with B = 1 runs",
    ),
    (
        lambda: n_step_td_batch(np.zeros((1, 2, 2)), B1, 1, [0.5, 0.5]),
        r"^batch.states must be integers in \[0, 2\)",
    ),
    (
        lambda: n_step_td_batch(V13 + 1, B1, 1, [0.5, 0.5]),
        "^the terminal state's value must be 0 in every run",
    ),
    (
        lambda: offline_lambda_return_batch(V13, B1, 2.0, [0.5, 0.5]),
        r"^lambda must be a finite number in \[0, 1\]",
    ),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_ec_bad_tables_episodes_and_step_sizes_are_refused_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()
