"""The random walks of the extra credit (bellman.envs.random_walk): episodes and true values."""

from __future__ import annotations

import doctest
import importlib

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.random_walk import (
    ACTION_NAMES,
    LEFT,
    RIGHT,
    Episode,
    RandomWalk,
    five_state_walk,
    nineteen_state_walk,
)
from bellman.mdp import uniform_policy
from bellman.planning import policy_evaluation

WALKS = [
    RandomWalk(1, -1.0, 2.0),
    RandomWalk(3, 0.5, -0.5),
    five_state_walk(),
    nineteen_state_walk(),
]


def _reference_episode(walk, rng, start):
    """The documented draw, one step at a time: blocks of 2n signs until the walk leaves."""
    n, s, states = walk.n_states, start, [start]
    while True:
        for step in 2 * rng.integers(0, 2, size=2 * n) - 1:
            s += int(step)
            if not 0 <= s < n:
                states.append(n)
                reward = walk.right_reward if s >= n else walk.left_reward
                return states, [0.0] * (len(states) - 2) + [reward]
            states.append(s)


@pytest.mark.parametrize("walk", WALKS, ids=lambda w: f"n{w.n_states}")
def test_ec_episodes_are_the_documented_draw(walk):
    ours, ref = np.random.default_rng(11), np.random.default_rng(11)
    lengths = []
    for i in range(40):
        ep = walk.episode(ours, start=i % walk.n_states)
        states, rewards = _reference_episode(walk, ref, i % walk.n_states)
        assert_array_equal(ep.states, states)
        assert_array_equal(ep.rewards, rewards)
        assert ep.length == len(rewards) and ep.states.dtype.kind == "i"
        assert ep.rewards.dtype == float and not ep.states.flags.writeable
        lengths.append(ep.length)
    assert walk.n_states == 1 or max(lengths) > 2 * walk.n_states  # some cross a block
    ref = np.random.default_rng(4)
    for ep in walk.episodes(np.random.default_rng(4), 3):  # from the middle, one after the other
        assert_array_equal(ep.states, _reference_episode(walk, ref, walk.n_states // 2)[0])
    assert walk.episodes(np.random.default_rng(4), 0) == []


def test_ec_the_right_exit_is_taken_with_probability_s_plus_one_over_n_plus_one():
    walk, rng = RandomWalk(5, left_reward=0.0, right_reward=1.0), np.random.default_rng(17)
    for s in range(5):
        exits = np.array([ep.rewards[-1] for ep in walk.episodes(rng, 800, start=s)])
        p = (s + 1) / 6
        assert abs(exits.mean() - p) < 4 * np.sqrt(p * (1 - p) / 800)


@pytest.mark.parametrize("walk", WALKS, ids=lambda w: f"n{w.n_states}")
def test_ec_true_values_solve_the_walk_model_exactly(walk):
    mdp = walk.to_mdp()
    n = walk.n_states
    assert mdp.gamma == walk.gamma == 1.0 and mdp.action_names == ACTION_NAMES
    assert_array_equal(mdp.terminal, np.arange(n + 1) == n)
    assert walk.terminal == n and walk.start == n // 2
    s = np.arange(n)
    assert_array_equal(np.argmax(mdp.P[:n, LEFT], axis=1), np.where(s == 0, n, s - 1))
    assert_array_equal(np.argmax(mdp.P[:n, RIGHT], axis=1), np.where(s == n - 1, n, s + 1))
    v = policy_evaluation(mdp, uniform_policy(mdp))
    assert_allclose(walk.true_values(), v[:n], rtol=0, atol=1e-12)
    assert v[n] == 0.0


def test_ec_the_textbook_walks_and_their_values():
    assert_allclose(five_state_walk().true_values(), np.arange(1, 6) / 6, rtol=0, atol=1e-15)
    assert_allclose(nineteen_state_walk().true_values(), np.arange(-9, 10) / 10, atol=1e-15)
    assert (five_state_walk().left_reward, five_state_walk().right_reward) == (0.0, 1.0)
    walk = RandomWalk(np.int64(3), left_reward=np.int64(-2), right_reward=3)
    assert type(walk.n_states) is int and type(walk.left_reward) is float
    assert_allclose(walk.true_values(), [-0.75, 0.5, 1.75], rtol=0, atol=1e-15)
    ep = Episode(states=[2, 3], rewards=[1])
    assert ep.length == 1 and ep.rewards.dtype == float
    assert Episode(np.array([0]), np.zeros(0)).length == 0


WALK = five_state_walk()
REFUSED = [
    (lambda: RandomWalk(0), "^n_states must be a positive odd integer, got 0"),
    (lambda: RandomWalk(4), "^n_states must be a positive odd integer, got 4"),
    (lambda: RandomWalk(True), "^n_states must be a positive odd integer, got True"),
    (lambda: RandomWalk(3.0), "^n_states must be a positive odd integer, got 3.0"),
    (lambda: RandomWalk(3, right_reward=np.nan), "^right_reward must be a finite number, got nan"),
    (lambda: RandomWalk(3, left_reward="0"), "^left_reward must be a finite number, got '0'"),
    (lambda: WALK.episode(np.random.RandomState(0)), "^rng must be a numpy.random.Generator, got"),
    (lambda: WALK.episode(np.random.default_rng(0), 5), r"^start must lie in \[0, 5\), got 5"),
    (lambda: WALK.episode(np.random.default_rng(0), -1), r"^start must lie in \[0, 5\), got -1"),
    (lambda: WALK.episode(np.random.default_rng(0), 1.0), "^start must be an integer, got 1.0"),
    (lambda: WALK.episodes(np.random.default_rng(0), -1), "^count must be an integer >= 0"),
    (lambda: Episode("ab", [0.0]), "^states must be a 1-d array of integer states, got 'ab'"),
    (lambda: Episode(None, [0.0]), "^states must be a 1-d array of integer states, got None"),
    (lambda: Episode([0, 1], [0.0, 1.0]), r"^an episode needs T \+ 1 states and T rewards, got"),
    (lambda: Episode([[0, 1]], [0.0]), r"^an episode needs T \+ 1 states and T rewards"),
    (lambda: Episode([0.0, 1.0], [0.0]), "^states must be integers, got dtype float64"),
    (lambda: Episode([-1, 1], [0.0]), "^states must be non-negative indices, got -1"),
    (lambda: Episode([0, 1], [np.nan]), "^rewards must contain only finite numbers"),
    (lambda: Episode([0, 1, 2], [[0.0, 1.0]]), "^rewards must be a 1-d array of finite numbers"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_ec_bad_walks_and_episodes_are_refused_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("module", ["random_walk", "gridworld", "chain"])
def test_the_examples_in_the_docstrings_hold(module):
    found = doctest.testmod(importlib.import_module(f"bellman.envs.{module}"))
    assert found.attempted > 0 and found.failed == 0
