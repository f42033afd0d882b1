"""Q7: the chain as an environment and as a model, checked against each other and by hand.

Two implementations of one chain (the gymnasium environment stepping, the model's ``P`` and
``R``) must agree on every state and action, and the model's optimal values are worked out by
hand (mutation testing found lines no other test depended on).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.chain import ACTION_NAMES, LEFT, RIGHT, ChainEnv, chain_mdp, state_names
from bellman.planning import value_iteration


def _step_from(env, s, a):
    env.reset(seed=0)
    env._state = s  # put the walker in state s (the environment has no public setter)
    env._steps = 0
    return env.step(a)


@pytest.mark.parametrize("n,left,right", [(5, 1.0, 10.0), (3, -2.0, 0.5), (1, 4.0, 7.0)])
def test_q7_environment_steps_are_the_models_transitions(n, left, right):
    env = ChainEnv(n, left, right)
    mdp = chain_mdp(n, left, right)
    for s in range(n):
        for a in (LEFT, RIGHT):
            s2, r, terminated, truncated, info = _step_from(env, s, a)
            assert mdp.P[s, a, s2] == 1.0, (s, a, s2)
            assert r == mdp.R[s, a]
            assert terminated == bool(mdp.terminal[s2])
            assert truncated is False and info == {}
    assert mdp.state_names == state_names(n)
    assert env.observation_space.n == n + 1 and env.action_space.n == 2
    assert mdp.action_names == ACTION_NAMES == ("left", "right")


def test_q7_chain_by_hand():
    """With n = 5, left from A pays 1 and ends, right from E pays 10 and ends, all else 0."""
    mdp = chain_mdp()
    assert mdp.n_states == 6 and mdp.n_actions == 2
    assert_array_equal(mdp.terminal, [False] * 5 + [True])
    assert_array_equal(np.argmax(mdp.P[:, LEFT], axis=1), [5, 0, 1, 2, 3, 5])
    assert_array_equal(np.argmax(mdp.P[:, RIGHT], axis=1), [1, 2, 3, 4, 5, 5])
    assert_array_equal(mdp.expected_reward, [[1, 0], [0, 0], [0, 0], [0, 0], [0, 10], [0, 0]])
    assert mdp.gamma == 0.9
    assert state_names(3) == ("A", "B", "C", "end")


def test_q7_chain_optimal_values_by_hand():
    """With gamma = 0.9, going right from s collects 10 * 0.9^(4 - s); at A, 6.561 > 1 (left).

    q*(A, left) = 1, q*(s, left) = 0.9 V*(s - 1) elsewhere, q*(s, right) = V*(s).
    """
    v = value_iteration(chain_mdp(), tol=1e-12).values
    v_star = 10 * 0.9 ** np.arange(4, -1, -1)
    assert_allclose(v[:5], v_star, rtol=0, atol=1e-9)
    assert v[5] == 0.0
    # a chain whose left exit pays more than the discounted right one: A prefers left
    v = value_iteration(chain_mdp(5, 8.0, 10.0, 0.5), tol=1e-12).values
    assert_allclose(v[:5], [8.0, 4.0, 2.5, 5.0, 10.0], rtol=0, atol=1e-9)


def test_q7_environment_episode_ends_and_time_limit():
    env = ChainEnv(3, max_steps=2)
    s2, _, terminated, truncated, _ = _step_from(env, 1, LEFT)
    assert (s2, terminated, truncated) == (0, False, False)
    s2, _, terminated, truncated, _ = env.step(RIGHT)  # second step: the time limit
    assert (s2, terminated, truncated) == (1, False, True)
    # a step that terminates on the limit is terminated, not truncated
    env = ChainEnv(3, max_steps=1)
    s2, r, terminated, truncated, _ = _step_from(env, 2, RIGHT)
    assert (s2, r, terminated, truncated) == (3, 10.0, True, False)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(LEFT)
    with pytest.raises(RuntimeError, match="reset"):
        ChainEnv().step(LEFT)
    env = ChainEnv()
    env.reset(seed=1)
    with pytest.raises(ValueError, match="action"):
        env.step(2)
    env = ChainEnv(4)  # no limit: a long walk is never truncated
    env.reset(seed=2)
    env._state = 1
    for _ in range(50):
        _, _, terminated, truncated, _ = env.step(RIGHT if env._state == 1 else LEFT)
        assert not terminated and not truncated


def test_q7_reset_is_uniform_over_the_real_states():
    env = ChainEnv(5)
    env.reset(seed=123)
    counts = np.bincount([env.reset()[0] for _ in range(5000)], minlength=6)
    assert counts[5] == 0
    # each of 5 states: 1000 expected, sd = sqrt(5000 * 0.2 * 0.8) ~ 28; allow 5 sd
    assert np.all(np.abs(counts[:5] - 1000) < 5 * 28.3)
    obs, info = env.reset(seed=9)
    assert info == {} and 0 <= obs < 5


def test_q7_chain_refuses_bad_arguments():
    for bad in (0, -1, 2.0, True):
        with pytest.raises(ValueError, match="^n_states must be"):
            ChainEnv(bad)
        with pytest.raises(ValueError, match="^n_states must be"):
            chain_mdp(bad)
    with pytest.raises(ValueError, match="^right_reward must be"):
        chain_mdp(5, 1.0, float("inf"))
    with pytest.raises(ValueError, match="^left_reward must be"):
        ChainEnv(5, float("nan"))
    for bad in (0, True, 2.5):
        with pytest.raises(ValueError, match="^max_steps must be"):
            ChainEnv(max_steps=bad)
