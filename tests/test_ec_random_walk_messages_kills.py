"""EC: the random walks' sampling procedure, types and refusals, by a second implementation.

Written against the mutants of ``bellman.envs.random_walk`` that the earlier EC tests let
survive. An episode drawn with a wrong block size or a shifted step is still a valid walk, so
the invariant tests cannot see it; the docstring fixes the procedure ("the steps are drawn in
blocks of ``2 n`` signs until the walk leaves the row"), and a plain one-step-at-a-time loop
over those signs must give the same episodes from the same seed. Every refusal is matched in
full.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.envs.random_walk import (
    ACTION_NAMES,
    LEFT,
    RIGHT,
    Episode,
    RandomWalk,
    five_state_walk,
    nineteen_state_walk,
)
from helpers import raises_exactly as _raises


def _reference_episode(walk, rng, start):
    """One step at a time over blocks of 2n signs +-1 (the documented draw)."""
    n = walk.n_states
    s, states = start, [start]
    while True:
        block = 2 * rng.integers(0, 2, size=2 * n) - 1
        for step in block:
            s += int(step)
            if s < 0 or s >= n:
                reward = walk.right_reward if s >= n else walk.left_reward
                states.append(n)
                return states, [0.0] * (len(states) - 2) + [reward]
            states.append(s)


@pytest.mark.parametrize("walk", [RandomWalk(1, -1.0, 2.0), RandomWalk(3, 0.5, -0.5),
                                  nineteen_state_walk()], ids=["n1", "n3", "n19"])  # fmt: skip
def test_ec_episodes_are_the_documented_draw(walk):
    ours, ref = np.random.default_rng(11), np.random.default_rng(11)
    for i in range(40):
        start = i % walk.n_states
        ep = walk.episode(ours, start=start)
        states, rewards = _reference_episode(walk, ref, start)
        assert_array_equal(ep.states, states)
        assert_array_equal(ep.rewards, rewards)
        assert ep.states.dtype.kind == "i" and ep.rewards.dtype == float
    # the default start is the middle state, and episodes() draws one after the other
    a = walk.episodes(np.random.default_rng(4), 3)
    ref = np.random.default_rng(4)
    for ep in a:
        states, _ = _reference_episode(walk, ref, walk.n_states // 2)
        assert_array_equal(ep.states, states)


def test_ec_walk_attributes_and_types():
    walk = RandomWalk(np.int64(7), left_reward=np.float32(-1), right_reward=2)
    assert type(walk.n_states) is int and walk.n_states == 7
    assert type(walk.left_reward) is float and type(walk.right_reward) is float
    assert (walk.start, walk.terminal, walk.gamma) == (3, 7, 1.0)
    default = RandomWalk(3)
    assert (default.left_reward, default.right_reward) == (0.0, 1.0)
    # n = 1: p(right) = 1/2, so v = (left + right) / 2
    assert_array_equal(RandomWalk(1, -1.0, 3.0).true_values(), [1.0])
    # v(s) = left + (right - left)(s + 1)/(n + 1) = -1 + 3 (s + 1)/8 at n = 7
    assert walk.true_values() == pytest.approx([-1 + 3 * (s + 1) / 8 for s in range(7)])
    assert five_state_walk() == RandomWalk(5, 0.0, 1.0)
    assert nineteen_state_walk() == RandomWalk(19, -1.0, 1.0)
    assert (LEFT, RIGHT, ACTION_NAMES) == (0, 1, ("left", "right"))
    mdp = RandomWalk(3, -2.0, 3.0).to_mdp()
    assert mdp.action_names == ("left", "right")
    assert_array_equal(mdp.P[3], [[0, 0, 0, 1], [0, 0, 0, 1]])  # terminal absorbs
    assert mdp.R[0, LEFT, 3] == -2.0 and mdp.R[2, RIGHT, 3] == 3.0
    assert mdp.R.sum() == 1.0  # no other reward anywhere
    ep = Episode(states=[1, 3], rewards=[1.0])
    assert ep.states.dtype.kind == "i" and ep.length == 1
    assert Episode(states=np.array([4]), rewards=np.zeros(0)).length == 0


def test_ec_walk_refusals_in_full():
    for bad in (0, 2, -3, True, np.bool_(True), 3.0, "5"):
        _raises(f"n_states must be a positive odd integer, got {bad!r} ({type(bad).__name__})",
                RandomWalk, bad)  # fmt: skip
    _raises("left_reward must be a finite number, got nan (float)", RandomWalk, 3,
            left_reward=float("nan"))  # fmt: skip
    walk = five_state_walk()
    rng = np.random.default_rng(0)
    _raises("rng must be a numpy.random.Generator, got RandomState", walk.episode,
            np.random.RandomState(0))  # fmt: skip
    _raises("start must lie in [0, 5), got 5", walk.episode, rng, start=5)
    _raises("start must lie in [0, 5), got -1", walk.episode, rng, start=-1)
    _raises("start must be an integer, got 1.0 (float)", walk.episode, rng, start=1.0)
    assert walk.episode(rng, start=np.int64(4)).states[0] == 4
    assert walk.episode(rng, start=0).states[0] == 0
    _raises("count must be an integer >= 0, got -1 (int)", walk.episodes, rng, -1)


def test_ec_episode_refusals_in_full():
    _raises("states must be a 1-d array of integer states, got '01' (str)", Episode, "01", [0.0])
    _raises("states must be a 1-d array of integer states, got None (NoneType)", Episode, None,
            [0.0])  # fmt: skip
    _raises("an episode needs T + 1 states and T rewards, got (2,) states and (2,) rewards",
            Episode, [0, 1], [0.0, 1.0])  # fmt: skip
    _raises("an episode needs T + 1 states and T rewards, got (1, 2) states and (1,) rewards",
            Episode, [[0, 1]], [0.0])  # fmt: skip
    _raises("states must be integers, got dtype float64", Episode, [0.0, 1.0], [0.0])
    _raises("states must be non-negative indices, got -2", Episode, [1, -2], [0.0])
    with pytest.raises(ValueError) as info:
        Episode([0, 1], [[0.0]])
    assert str(info.value).startswith("rewards must be a 1-d array of finite numbers, got ")
    ep = Episode(states=np.array([0, 1]), rewards=np.array([2.0]))
    assert not ep.states.flags.writeable and not ep.rewards.flags.writeable
    states = np.array([0, 1])
    ep = Episode(states=states, rewards=[2.0])
    states[0] = 3  # the caller's array changes, the episode does not
    assert ep.states[0] == 0


def test_ec_episode_of_2d_states_is_refused():
    from bellman.envs.random_walk import Episode

    with pytest.raises(ValueError) as info:
        Episode(states=[[0], [1], [2]], rewards=[0.0, 1.0])
    assert (
        str(info.value)
        == "an episode needs T + 1 states and T rewards, got (3, 1) states and (2,) rewards"
    )
