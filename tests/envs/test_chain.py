"""The chain of part 7 (bellman.envs.chain) as a gymnasium environment and as a model."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.chain import ACTION_NAMES, LEFT, RIGHT, ChainEnv, chain_mdp, state_names
from bellman.planning import value_iteration


def _at(env, k, seed=0):
    """``env`` reset, then walked to state ``k`` (without leaving the chain)."""
    s, _ = env.reset(seed=seed)
    while s != k:
        s = env.step(RIGHT if k > s else LEFT)[0]
    return env


@pytest.mark.filterwarnings("ignore:.*render modes.*", "ignore:.*spec.*")
def test_q7_the_environment_passes_gymnasium_checker():
    check_env(ChainEnv(), skip_render_check=True)
    check_env(ChainEnv(n_states=3, max_steps=4), skip_render_check=True)


@pytest.mark.parametrize(("n", "left", "right"), [(1, 2.0, 3.0), (2, -1.0, 4.0), (5, 1.0, 10.0)])
def test_q7_every_step_of_the_environment_is_a_transition_of_the_model(n, left, right):
    mdp = chain_mdp(n, left, right, gamma=0.5)
    assert mdp.n_states == n + 1 and mdp.action_names == ACTION_NAMES == ("left", "right")
    assert_array_equal(mdp.terminal, np.arange(n + 1) == n)
    assert mdp.state_names == state_names(n) and mdp.gamma == 0.5
    for s in range(n):
        for a in (LEFT, RIGHT):
            s2, r, terminated, truncated, info = _at(ChainEnv(n, left, right), s).step(a)
            want = s - 1 if a == LEFT else s + 1
            assert s2 == (want if 0 <= want < n else n) and mdp.P[s, a, s2] == 1.0
            assert r == mdp.expected_reward[s, a] == {-1: left, n: right}.get(want, 0.0)
            assert terminated is (s2 == n) and truncated is False and info == {}
            assert type(r) is float


@pytest.mark.parametrize(("n", "left", "right", "gamma"), [(5, 1.0, 10.0, 0.9), (4, 5.0, 6.0, 0.8)])
def test_q7_optimal_values_of_the_model_are_the_closed_form(n, left, right, gamma):
    """From s the left exit pays left after s + 1 steps, the right one right after n - s."""
    s = np.arange(n)
    via_left, via_right = gamma**s * left, gamma ** (n - 1 - s) * right
    res = value_iteration(chain_mdp(n, left, right, gamma), tol=1e-12)
    assert_allclose(res.values[:n], np.maximum(via_left, via_right), rtol=0, atol=1e-10)
    q_left = np.concatenate([[left], gamma * res.values[: n - 1]])
    q_right = np.concatenate([gamma * res.values[1:n], [right]])
    assert_allclose(res.q[:n], np.stack([q_left, q_right], 1), rtol=0, atol=1e-10)
    assert res.values[n] == 0.0


def test_q7_episodes_start_uniformly_end_at_either_exit_and_may_be_cut_short():
    starts = np.bincount([ChainEnv().reset(seed=k)[0] for k in range(1000)], minlength=6)
    assert starts[5] == 0 and starts[:5].min() > 150  # 200 each on average, never "end"
    env = _at(ChainEnv(2), 1)
    assert env.step(RIGHT)[:3] == (2, 10.0, True)
    with pytest.raises(RuntimeError, match=r"^call reset\(\) before step\(\)"):
        env.step(LEFT)
    with pytest.raises(RuntimeError, match=r"^call reset\(\) before step\(\)"):
        ChainEnv().step(LEFT)
    env = ChainEnv(5, max_steps=3)
    env.reset(seed=3)
    flags = [env.step(a)[2:4] for a in (LEFT, RIGHT, LEFT)]
    assert flags == [(False, False), (False, False), (False, True)]  # truncated, not ended
    env.reset(seed=3)  # the count starts again
    assert env.step(LEFT)[3] is False
    assert ChainEnv(max_steps=np.int64(4)).max_steps == 4
    env = ChainEnv(np.int64(3))
    assert type(env.n_states) is int and env.observation_space.n == 4 and env.action_space.n == 2
    assert (ChainEnv().left_reward, ChainEnv().right_reward, ChainEnv().max_steps) == (1, 10, None)
    assert chain_mdp().gamma == 0.9


def test_q7_state_names_run_from_a_to_z_then_end():
    assert state_names(1) == ("A", "end")
    assert "".join(state_names(26)[:26]) == "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
    assert state_names(26)[26] == "end" and chain_mdp(26).n_states == 27


def _stepped(action):
    env = _at(ChainEnv(), 2)
    try:
        env.step(action)
    finally:
        assert env.step(RIGHT)[0] == 3  # a refused action does not move the walker


REFUSED = [
    (lambda: _stepped(True), r"^action must be 0 \(left\) or 1 \(right\), got True"),
    (
        lambda: _stepped(np.bool_(False)),
        r"^action must be 0 \(left\) or 1 \(right\), got ",
    ),
    (lambda: _stepped(2), r"^action must be 0 \(left\) or 1 \(right\), got 2"),
    (lambda: _stepped(0.5), r"^action must be 0 \(left\) or 1 \(right\), got 0.5"),
    (lambda: _stepped("left"), r"^action must be 0 \(left\) or 1 \(right\), got 'left'"),
    (lambda: ChainEnv(max_steps=0), "^max_steps must be an integer >= 1, got 0"),
    (lambda: ChainEnv(left_reward=float("nan")), "^left_reward must be a finite number, got nan"),
    (lambda: chain_mdp(right_reward=np.inf), "^right_reward must be a finite number, got inf"),
    (lambda: chain_mdp(gamma=1.5), r"^gamma must be a number in \[0, 1\]"),
    (lambda: ChainEnv(27), r"^n_states must be an integer in \[1, 26\], got 27"),
    (lambda: chain_mdp(0), r"^n_states must be an integer in \[1, 26\], got 0"),
    (lambda: state_names(2.0), r"^n_states must be an integer in \[1, 26\], got 2.0"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_q7_bad_actions_and_settings_are_refused_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()
