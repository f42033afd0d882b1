"""Q7(ii): the CartPole-v1 training driver and its greedy evaluation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import bellman.experiments.cartpole as cp
from helpers import one_state_cartpole_config


class _FallsAtOnce(gym.Env):
    """Every episode terminates on its first step with reward 1 (a pole that always falls)."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(4,))
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(4, dtype=np.float32), {}

    def step(self, action):
        return np.zeros(4, dtype=np.float32), 1.0, True, False, {}


def test_no_bootstrap_at_termination_in_the_driver(monkeypatch):
    # alpha = 1, Q0 = 10: a terminated step sets Q(s, a) = R = 1 (a bootstrap would give 1 + 10g)
    monkeypatch.setattr(cp, "_make_env", _FallsAtOnce)
    cfg = one_state_cartpole_config(n_episodes=2, seeds=(0,))
    res = cp.train(cfg, 0)
    assert_allclose(np.sort(res.q[0]), [1.0, 1.0], rtol=0, atol=1e-15)
    assert_array_equal(res.frames, [1, 1])


def test_bootstrap_at_truncation_in_the_driver(monkeypatch):
    # The real CartPole-v1 cut at 3 frames (the pole cannot fall that fast); one state, alpha = 1,
    # gamma = 0.5, Q0 = 10, greedy. Step 1 (tie): Q(a) = 1 + 0.5 * 10 = 6; step 2 takes the other
    # action: 1 + 0.5 * 10 = 6; step 3, the truncated one, still bootstraps: 1 + 0.5 * 6 = 4.
    # Stopping the bootstrap at truncation would leave 1 instead of 4.
    monkeypatch.setattr(cp, "_make_env", lambda: gym.make("CartPole-v1", max_episode_steps=3))
    cfg = one_state_cartpole_config(n_episodes=1, seeds=(0,))
    res = cp.train(cfg, 0)
    assert_array_equal(res.frames, [3])
    assert_allclose(np.sort(res.q[0]), [4.0, 6.0], rtol=0, atol=1e-12)


def test_episodes_to_solve_definition():
    f = np.full(250, 500)
    f[:30] = 10
    # window k-99..k must avoid enough of the 30 bad episodes: deficit 490 each, budget 25*100
    # => at most 5 bad episodes in the window => first k with k - 99 >= 26, k = 125
    assert cp.episodes_to_solve(f) == 125
    assert cp.episodes_to_solve(np.full(99, 500)) is None
    assert cp.episodes_to_solve(np.full(100, 500)) == 100
    assert cp.episodes_to_solve(np.full(300, 474)) is None
    assert cp.episodes_to_solve([475] * 100, window=100, threshold=475) == 100


def test_training_seeds_are_disjoint_from_evaluation_seeds():
    with pytest.raises(ValueError, match="eval_seed_base"):
        cp.CartPoleConfig(seeds=(0, 1_000_000))
    cfg = cp.CartPoleConfig(seeds=(3, 4), eval_episodes=5)
    assert set(cfg.eval_seeds()).isdisjoint(cfg.seeds)
    with pytest.raises(ValueError, match="Schedule"):
        cp.CartPoleConfig(alpha=0.5)  # type: ignore[arg-type]


def test_short_training_run_holds_the_pole_for_200_frames():
    cfg = cp.ours_config(n_episodes=120, seeds=(11,), eval_episodes=10)
    res = cp.run(cfg, progress=False)
    assert res.seeds[0].eval_frames.min() >= cp.ASSIGNMENT_FRAMES, res.seeds[0].eval_frames
    assert res.seeds[0].frames.size == 120


def test_same_seed_twice_gives_identical_tables_and_frames():
    cfg = cp.ours_config(n_episodes=40, seeds=(5,), eval_episodes=0)
    a, b = cp.train(cfg, 5), cp.train(cfg, 5)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.frames, b.frames)
    c = cp.train(cfg, 6)
    assert not np.array_equal(a.frames, c.frames)
    peer = cp.peer_config(n_episodes=30, seeds=(5,), eval_episodes=0)
    assert np.array_equal(cp.train(peer, 5).q, cp.train(peer, 5).q)


def _result_with(episodes):
    """A CartPoleResult whose seeds solve after ``episodes`` (None: not within the budget)."""
    cfg = cp.ours_config(n_episodes=400, seeds=tuple(range(len(episodes))), eval_episodes=0)
    seeds = [
        cp.SeedResult(
            i,
            np.zeros((1, 2)),
            np.zeros(0, dtype=np.int64),
            np.zeros(0),
            k,
            None if k is None else 500 * k,
        )
        for i, k in enumerate(episodes)
    ]
    return cp.CartPoleResult(cfg, seeds)


def test_solve_summary_matches_numpy_when_every_seed_solves():
    ks = [101, 140, 107, 125, 199, 110, 103]
    s = _result_with(ks).summary()
    assert s["all_solved"] and s["n_solved"] == 7
    assert s["episodes_median"] == np.median(ks)
    assert s["episodes_q1"] == np.percentile(ks, 25)
    assert s["episodes_q3"] == np.percentile(ks, 75)
    assert (s["episodes_best"], s["episodes_worst"]) == (101, 199)
    assert s["steps_median"] == 500 * np.median(ks)


def test_solve_summary_counts_unsolved_seeds_as_beyond_the_budget():
    # 5 seeds, 2 unsolved: the median (3rd of 5) is finite, the upper quartile is not.
    s = _result_with([120, None, 100, None, 110]).summary()
    assert not s["all_solved"] and s["n_solved"] == 3
    assert s["episodes_median"] == 120.0
    assert s["episodes_q1"] == 110.0
    assert s["episodes_q3"] is None and s["episodes_worst"] is None
    assert s["episodes_best"] == 100
    # A majority unsolved: no median.
    assert _result_with([None, None, 100]).summary()["episodes_median"] is None
