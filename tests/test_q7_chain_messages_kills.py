"""Q7: the chain's defaults, names, step counting and refusals, each by hand.

Written against the mutants of ``bellman.envs.chain`` that the earlier Q7 tests let survive:
the documented defaults (5 states, rewards 1 and 10, no time limit, gamma 0.9), the 26
state names A..Z, the time limit counted from the last ``reset()``, and every refusal matched
in full.
"""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_array_equal

from bellman.envs.chain import LEFT, RIGHT, ChainEnv, chain_mdp, state_names
from helpers import raises_exactly as _raises


def _at(env, s):
    """``env`` reset, then put in state ``s`` (the environment has no public setter)."""
    env.reset(seed=0)
    env._state = s
    return env


def test_q7_chain_defaults_are_the_documented_ones():
    env = ChainEnv()
    assert (env.n_states, env.left_reward, env.right_reward, env.max_steps) == (5, 1.0, 10.0, None)
    assert type(env.left_reward) is float and type(env.right_reward) is float
    assert env.observation_space.n == 6 and env.action_space.n == 2
    assert env.metadata == {"render_modes": []}
    mdp = chain_mdp()
    assert mdp.gamma == 0.9 and mdp.R[0, LEFT] == 1.0 and mdp.R[4, RIGHT] == 10.0
    assert ChainEnv(np.int64(3)).n_states == 3 and type(ChainEnv(np.int64(3)).n_states) is int
    # right from E pays the default 10, left from A the default 1
    s2, r, terminated, truncated, info = _at(ChainEnv(), 4).step(RIGHT)
    assert (s2, r, terminated, truncated, info) == (5, 10.0, True, False, {})
    assert type(r) is float and type(truncated) is bool
    s2, r, terminated, truncated, info = _at(ChainEnv(), 0).step(LEFT)
    assert (s2, r, terminated, truncated) == (5, 1.0, True, False)
    # an inner move pays 0.0 (a float) and does not end the episode
    s2, r, terminated, truncated, _ = _at(ChainEnv(), 2).step(np.int64(RIGHT))
    assert (s2, r, terminated, truncated) == (3, 0.0, False, False) and type(r) is float


def test_q7_chain_state_names_a_to_z():
    assert state_names(1) == ("A", "end")
    names = state_names(26)
    assert len(names) == 27 and names[0] == "A" and names[25] == "Z" and names[26] == "end"
    assert "".join(names[:26]) == "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
    assert chain_mdp(26).n_states == 27 and ChainEnv(26).observation_space.n == 27
    assert chain_mdp(2).state_names == ("A", "B", "end")
    for make in (ChainEnv, chain_mdp, state_names):
        _raises("n_states must be an integer in [1, 26], got 27 (int)", make, 27)
        _raises("n_states must be an integer in [1, 26], got 0 (int)", make, 0)


def test_q7_chain_time_limit_counts_from_reset():
    env = ChainEnv(5, max_steps=3)
    env = _at(env, 2)
    assert env.step(LEFT)[3] is False and env.step(RIGHT)[3] is False
    env.reset(seed=1)  # the count starts again
    env._state = 2
    flags = [env.step(a)[3] for a in (LEFT, RIGHT, LEFT)]
    assert flags == [False, False, True]
    # max_steps = 1 truncates the first inner step
    s2, _, terminated, truncated, _ = _at(ChainEnv(3, max_steps=1), 1).step(LEFT)
    assert (s2, terminated, truncated) == (0, False, True)
    assert ChainEnv(max_steps=np.int64(4)).max_steps == 4


def test_q7_chain_model_of_one_state_and_of_two():
    # n = 1: both actions leave; left pays left_reward, right pays right_reward
    mdp = chain_mdp(1, 2.0, 3.0, 0.5)
    assert_array_equal(mdp.P[0], [[0.0, 1.0], [0.0, 1.0]])
    assert_array_equal(mdp.R, [[2.0, 3.0], [0.0, 0.0]])
    assert_array_equal(mdp.P[1], [[0.0, 1.0], [0.0, 1.0]])
    assert_array_equal(mdp.terminal, [False, True])
    # n = 2: A -left-> end, A -right-> B, B -left-> A, B -right-> end
    mdp = chain_mdp(2, -1.0, 4.0, 1.0)
    assert_array_equal(mdp.P[:2].argmax(axis=2), [[2, 1], [0, 2]])
    assert_array_equal(mdp.R, [[-1.0, 0.0], [0.0, 4.0], [0.0, 0.0]])
    assert mdp.gamma == 1.0 and mdp.action_names == ("left", "right")


def test_q7_chain_refusals_in_full():
    reset_first = "call reset() before step() (the episode has ended)"
    _raises(reset_first, ChainEnv().step, LEFT, exc=RuntimeError)
    env = _at(ChainEnv(2), 1)
    env.step(RIGHT)  # leaves the chain
    _raises(reset_first, env.step, LEFT, exc=RuntimeError)
    env = _at(ChainEnv(), 2)
    for bad in (True, np.bool_(False), 2, -1, 0.5, "left"):
        _raises(f"action must be 0 (left) or 1 (right), got {bad!r}", env.step, bad)
    assert env._state == 2  # a refused action does not move the walker
    _raises("max_steps must be an integer >= 1, got 0 (int)", ChainEnv, max_steps=0)
    _raises("left_reward must be a finite number, got nan (float)", ChainEnv,
            left_reward=float("nan"))  # fmt: skip
    _raises("right_reward must be a finite number, got inf (float)", chain_mdp,
            right_reward=float("inf"))  # fmt: skip
