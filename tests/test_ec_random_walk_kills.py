"""EC: the random walks' episodes and model, by invariants and by hand (mutation testing).

An episode must be a walk (steps of one state), end in the terminal state the first time it
leaves the row, and pay the exit reward of the side it left by; the right-exit frequency from
each start must match ``(s + 1) / (n + 1)``; the model is written out by hand for n = 3.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.random_walk import Episode, RandomWalk, five_state_walk, nineteen_state_walk
from bellman.mdp import uniform_policy
from bellman.planning import policy_evaluation


@pytest.mark.parametrize("walk", [RandomWalk(1, -2.0, 3.0), RandomWalk(3, 0.5, -1.0),
                                  nineteen_state_walk()], ids=["n1", "n3", "n19"])  # fmt: skip
def test_ec_episodes_are_walks_that_stop_on_leaving(walk):
    rng = np.random.default_rng(5)
    n = walk.n_states
    for start in sorted({0, walk.start, n - 1}):
        for ep in walk.episodes(rng, 30, start=start):
            s, r = ep.states, ep.rewards
            assert s[0] == start and s[-1] == walk.terminal
            assert ep.length == r.size == s.size - 1
            inner = s[:-1]
            assert np.all((inner >= 0) & (inner < n))
            assert_array_equal(np.abs(np.diff(inner)), np.ones(inner.size - 1))
            assert inner[-1] in (0, n - 1)
            assert_array_equal(r[:-1], np.zeros(r.size - 1))
            assert r[-1] in (walk.left_reward, walk.right_reward)
            if n > 1:  # the last real state tells the exit side
                expected = walk.left_reward if inner[-1] == 0 else walk.right_reward
                assert r[-1] == expected


def test_ec_right_exit_frequency_is_s_plus_one_over_n_plus_one():
    """From start s of the 5-state walk the right exit has probability (s + 1) / 6."""
    walk = RandomWalk(5, left_reward=0.0, right_reward=1.0)
    rng = np.random.default_rng(17)
    for s in range(5):
        exits = np.array([ep.rewards[-1] for ep in walk.episodes(rng, 2000, start=s)])
        p = (s + 1) / 6
        assert abs(exits.mean() - p) < 4 * np.sqrt(p * (1 - p) / 2000)


def test_ec_long_episodes_cross_the_blocks_of_drawn_steps():
    """The 19-state walk often takes more than 2n = 38 steps: the walk continues seamlessly."""
    walk = nineteen_state_walk()
    eps = walk.episodes(np.random.default_rng(3), 40)
    long = [ep for ep in eps if ep.length > 2 * walk.n_states]
    assert long
    for ep in long:
        assert_array_equal(np.abs(np.diff(ep.states[:-1])), 1)
    again = walk.episodes(np.random.default_rng(3), 40)
    for a, b in zip(eps, again, strict=True):
        assert_array_equal(a.states, b.states)


def test_ec_walk_model_by_hand():
    """With n = 3, left exit -2 and right exit 3, P moves one state, R pays on the exits only."""
    walk = RandomWalk(3, left_reward=-2.0, right_reward=3.0)
    mdp = walk.to_mdp()
    assert mdp.gamma == 1.0 == walk.gamma
    assert_array_equal(mdp.terminal, [False, False, False, True])
    assert_array_equal(np.argmax(mdp.P[:, 0], axis=1), [3, 0, 1, 3])
    assert_array_equal(np.argmax(mdp.P[:, 1], axis=1), [1, 2, 3, 3])
    assert_array_equal(mdp.expected_reward, [[-2, 0], [0, 0], [0, 3], [0, 0]])
    # v(s) = -2 + 5 (s + 1) / 4 = -0.75, 0.5, 1.75 -- and the exact linear solve agrees
    assert_allclose(walk.true_values(), [-0.75, 0.5, 1.75], rtol=0, atol=1e-12)
    v = policy_evaluation(mdp, uniform_policy(mdp))
    assert_allclose(v[:3], [-0.75, 0.5, 1.75], rtol=0, atol=1e-12)
    assert walk.start == 1 and walk.terminal == 3
    assert five_state_walk().start == 2
    assert_allclose(nineteen_state_walk().true_values()[[0, 9, 18]], [-0.9, 0.0, 0.9], atol=1e-12)


def test_ec_walk_and_episode_refuse_bad_input():
    for bad in (0, 2, -1, True, 3.0):
        with pytest.raises(ValueError, match="odd"):
            RandomWalk(bad)
    with pytest.raises(ValueError, match="right_reward"):
        RandomWalk(3, 0.0, float("nan"))
    walk = five_state_walk()
    with pytest.raises(ValueError, match="Generator"):
        walk.episode(np.random.RandomState(0))
    for bad in (5, -1):
        with pytest.raises(ValueError, match="start must lie"):
            walk.episode(np.random.default_rng(0), start=bad)
    with pytest.raises(ValueError, match="start must be an integer"):
        walk.episode(np.random.default_rng(0), start=True)
    for bad in (-1, True, 2.0):
        with pytest.raises(ValueError, match="count"):
            walk.episodes(np.random.default_rng(0), bad)
    assert walk.episodes(np.random.default_rng(0), 0) == []
    with pytest.raises(ValueError, match="T \\+ 1 states"):
        Episode(states=np.array([0, 1]), rewards=np.array([1.0, 2.0]))
    with pytest.raises(ValueError, match="integers"):
        Episode(states=np.array([0.0, 1.0]), rewards=np.array([1.0]))
    ep = Episode(states=[2, 3], rewards=[1])
    assert ep.length == 1 and ep.rewards.dtype == float
    with pytest.raises(ValueError):
        ep.states[0] = 1  # read-only
