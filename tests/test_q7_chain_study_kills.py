"""Q7(i): the chain Q-learning study (bellman.experiments.chain) on runs worked out by hand.

Written against the mutants of ``bellman.experiments.chain`` that the convergence tests let
survive. A one-state chain ends after every action, so each episode is one Q-learning update
``Q(A, a) <- Q(A, a) + alpha_e (r_a - Q(A, a))`` whose result is a closed form in the step sizes
``alpha_e`` of the episodes that chose ``a``; the per-episode error and the counts follow. The
configuration's record, the result's answer-key entries and the progress bar are checked
against values written out here.
"""

from __future__ import annotations

import io
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.chain import LEFT, RIGHT
from bellman.experiments.chain import ChainConfig, ChainResult, ChainRun, run, train
from bellman.learning.schedules import Constant, InverseTimeDecay
from helpers import raises_exactly as _raises


class _Terminal(io.StringIO):
    """A text stream that says it is a terminal, so tqdm draws on it when allowed to."""

    def isatty(self) -> bool:
        return True


# --- the configuration -----------------------------------------------------------------------


def test_q7_chain_config_record_by_hand():
    alpha, eps = Constant(0.25), InverseTimeDecay(start=0.5, scale=4.0, power=1.0)
    cfg = ChainConfig(
        n_states=np.int64(3),
        left_reward=np.float32(-2.0),
        right_reward=1,
        gamma=np.float64(0.5),
        n_episodes=np.int32(7),
        max_steps=np.int16(4),
        alpha=alpha,
        epsilon=eps,
        seed=np.uint8(3),
    )
    assert cfg.to_dict() == {
        "n_states": 3,
        "left_reward": -2.0,
        "right_reward": 1.0,
        "gamma": 0.5,
        "n_episodes": 7,
        "max_steps": 4,
        "alpha": {"kind": "constant", "value": 0.25},
        "alpha_formula": "0.25",
        "epsilon": {"kind": "inverse_time", "start": 0.5, "scale": 4.0, "power": 1.0,
                    "minimum": 0.0},
        "epsilon_formula": "0.5 / (1 + t/4)^1",
        "seed": 3,
        "q_init": 0.0,
    }  # fmt: skip
    # numpy numbers are stored as Python numbers
    kinds = {"n_states": int, "left_reward": float, "right_reward": float, "gamma": float,
             "n_episodes": int, "max_steps": int, "seed": int}  # fmt: skip
    for name, kind in kinds.items():
        assert type(getattr(cfg, name)) is kind, name


def test_q7_chain_config_accepts_its_edges_and_names_what_is_wrong():
    # every bound is inclusive where the docstring says so
    for kwargs in ({"n_states": 1}, {"n_states": 26}, {"gamma": 0.0}, {"n_episodes": 1},
                   {"max_steps": 1}, {"seed": 0}):  # fmt: skip
        cfg = ChainConfig(**kwargs)
        ((name, value),) = kwargs.items()
        assert getattr(cfg, name) == value
    _raises("n_states must be an integer in [1, 26], got 27 (int)", ChainConfig, n_states=27)
    _raises("n_states must be an integer in [1, 26], got 0 (int)", ChainConfig, n_states=0)
    _raises("gamma must be a finite number in [0, 1), got 1.0 (float)", ChainConfig, gamma=1.0)
    _raises("gamma must be a finite number in [0, 1), got -0.1 (float)", ChainConfig, gamma=-0.1)
    _raises("n_episodes must be an integer >= 1, got 0 (int)", ChainConfig, n_episodes=0)
    _raises("max_steps must be an integer >= 1, got 0 (int)", ChainConfig, max_steps=0)
    _raises("seed must be an integer >= 0, got -1 (int)", ChainConfig, seed=-1)
    _raises("left_reward must be a finite number, got 'x' (str)", ChainConfig, left_reward="x")
    _raises("right_reward must be a finite number, got inf (float)", ChainConfig,
            right_reward=float("inf"))  # fmt: skip
    _raises("alpha must be a Schedule (bellman.learning.schedules), got 0.1 (float)",
            ChainConfig, alpha=0.1)  # fmt: skip
    _raises("epsilon must be a Schedule (bellman.learning.schedules), got 0.5 (float)",
            ChainConfig, epsilon=0.5)  # fmt: skip


def test_q7_chain_train_and_run_name_what_is_wrong():
    cfg = ChainConfig(n_states=2, n_episodes=1)
    _raises("config must be a ChainConfig, got 'c' (str)", train, "c", np.zeros((2, 2)),
            Constant(0.1))  # fmt: skip
    _raises("epsilon must be a Schedule, got 0.1 (float)", train, cfg, np.zeros((2, 2)), 0.1)
    _raises("config must be a ChainConfig, got 3 (int)", run, 3)
    with pytest.raises(ValueError, match="^q_star must"):
        train(cfg, np.zeros((3, 2)), Constant(0.1))
    with pytest.raises(ValueError, match="^progress must"):
        run(cfg, progress="yes")


# --- training, by hand -----------------------------------------------------------------------


def _one_state(**kwargs) -> ChainConfig:
    base = {"n_states": 1, "left_reward": -1.0, "right_reward": 10.0, "gamma": 0.9}
    return ChainConfig(**{**base, **kwargs})


@pytest.mark.parametrize("seed", range(6))
def test_q7_chain_greedy_one_state_follows_the_step_sizes(seed):
    """Greedy (epsilon = 0) on one state with left = -1, right = +10, from Q = 0.

    The first episode's tie is broken at random. Left first: Q(A, left) = -alpha_0 < 0, and
    right is greedy from then on; right first: Q(A, right) = 10 alpha_0 > 0 and stays greedy.
    After k right-updates at the episodes e: Q(A, right) = 10 (1 - prod_e (1 - alpha_e)).
    """
    alpha = InverseTimeDecay(start=0.6, scale=3.0, power=1.0)
    cfg = _one_state(n_episodes=9, alpha=alpha, seed=seed)
    q_star = np.array([[-1.0, 10.0]])
    res = train(cfg, q_star, Constant(0.0))
    a = np.array([alpha(e) for e in range(9)])
    left_first = res.visits[0, LEFT] == 1
    assert res.visits[0, LEFT] in (0, 1)
    assert res.visits[0, LEFT] + res.visits[0, RIGHT] == 9 == res.steps
    right_eps = np.arange(1, 9) if left_first else np.arange(9)
    q_left = np.full(9, -a[0] if left_first else 0.0)  # set in episode 0 or never
    q_right = np.array([10 * (1 - np.prod(1 - a[right_eps[right_eps <= k]])) for k in range(9)])
    expected_errors = np.maximum(np.abs(q_left + 1.0), np.abs(q_right - 10.0))
    assert_allclose(res.errors, expected_errors, rtol=1e-12, atol=1e-12)
    assert_allclose(res.q, [[q_left[-1], q_right[-1]]], rtol=1e-12, atol=1e-12)


def test_q7_chain_greedy_one_state_takes_both_tie_breaks():
    # The seeds of the previous test cover both first choices (so both branches are checked).
    firsts = {
        int(train(_one_state(n_episodes=1, seed=s), np.zeros((1, 2)), Constant(0.0)).visits[0, 0])
        for s in range(6)
    }
    assert firsts == {0, 1}


def test_q7_chain_exploring_one_state_with_unit_steps():
    """Uniform actions (epsilon = 1), alpha = 1: Q(A, a) = r_a once a is tried, 0 before."""
    cfg = _one_state(right_reward=7.0, n_episodes=12, alpha=Constant(1.0), seed=4)
    q_star = np.array([[-1.0, 7.0]])
    res = train(cfg, q_star, Constant(1.0))
    assert res.steps == 12 == res.visits.sum()
    assert res.visits.min() > 0 and res.visits.dtype == np.int64  # counts are integers
    assert_array_equal(res.q, q_star)
    # the error after each episode: 7 until right is tried, 1 until left is, then 0
    assert res.errors[0] in (1.0, 7.0)
    assert np.all(np.diff(res.errors) <= 0) and res.errors[-1] == 0.0
    assert set(np.unique(res.errors)) <= {0.0, 1.0, 7.0}


def test_q7_chain_time_limit_and_the_resets():
    """max_steps = 1: every episode is one step; the starts are drawn anew every episode."""
    cfg = ChainConfig(n_states=5, n_episodes=200, max_steps=1, alpha=Constant(0.5), seed=2)
    res = train(cfg, np.zeros((5, 2)), Constant(1.0))
    assert res.steps == 200 == res.visits.sum()
    starts = res.visits.sum(axis=1)
    assert starts.min() > 15  # ~40 each: uniform starts, not one start repeated
    # the exits learn their rewards; a truncated step bootstraps (B's left pair learns from A's)
    assert res.q[0, LEFT] > 0.9 and res.q[4, RIGHT] > 9.0 and res.q[1, LEFT] > 0.5
    assert res.errors[-1] == np.max(np.abs(res.q))
    # the returned table is the learner's own copy of the real states
    assert res.q.shape == (5, 2) and res.q.base is None


def test_q7_chain_bootstraps_with_the_configured_gamma():
    """Two states, left pays 0, right 10, gamma 0.5: q*(A, right) = 0.5 * 10 through B."""
    cfg = ChainConfig(n_states=2, left_reward=0.0, right_reward=10.0, gamma=0.5,
                      n_episodes=400, alpha=Constant(0.5), seed=1)  # fmt: skip
    q_star = np.array([[0.0, 5.0], [2.5, 10.0]])  # left from B reaches A: 0.5 * 5
    res = train(cfg, q_star, Constant(1.0))
    assert_allclose(res.q, q_star, rtol=0, atol=1e-6)


def test_q7_chain_seed_drives_both_streams():
    cfg = ChainConfig(n_states=3, n_episodes=30, epsilon=Constant(0.5), seed=5)
    a = train(cfg, np.zeros((3, 2)), cfg.epsilon)
    b = train(cfg, np.zeros((3, 2)), cfg.epsilon)
    c = train(ChainConfig(n_states=3, n_episodes=30, seed=6), np.zeros((3, 2)), cfg.epsilon)
    assert_array_equal(a.q, b.q) and a.steps == b.steps
    assert not np.array_equal(a.visits, c.visits)


# --- the run and its record ------------------------------------------------------------------


def test_q7_chain_result_record_by_hand():
    cfg = ChainConfig(n_states=2, n_episodes=2)
    explore = ChainRun(np.full((2, 2), 1.0), np.array([3.0, 2.5, 2.0]), np.full((2, 2), 4), 11)
    greedy = ChainRun(np.full((2, 2), 5.0), np.array([7.0, 6.5, 6.0]), np.full((2, 2), 8), 13)
    q_star, v_star = np.full((2, 2), 9.0), np.array([9.5, 9.0])
    out = ChainResult(cfg, q_star, v_star, 17, explore, greedy).to_dict()
    assert set(out) == {
        "q_star", "v_star", "q_learned", "q_error_per_episode", "q_error_final", "visits",
        "steps", "q_learned_no_exploration", "q_error_per_episode_no_exploration",
        "q_error_final_no_exploration", "visits_no_exploration", "vi_iterations", "states",
        "actions", "config",
    }  # fmt: skip
    assert out["q_star"] is q_star and out["v_star"] is v_star
    assert out["q_learned"] is explore.q and out["q_error_per_episode"] is explore.errors
    assert out["q_error_final"] == 2.0 and type(out["q_error_final"]) is float
    assert out["visits"] is explore.visits and out["steps"] == 11
    assert out["q_learned_no_exploration"] is greedy.q
    assert out["q_error_per_episode_no_exploration"] is greedy.errors
    assert out["q_error_final_no_exploration"] == 6.0
    assert type(out["q_error_final_no_exploration"]) is float
    assert out["visits_no_exploration"] is greedy.visits
    assert out["vi_iterations"] == 17
    assert out["states"] == ["A", "B"] and out["actions"] == ["left", "right"]
    assert out["config"] == cfg.to_dict()


def test_q7_chain_run_by_hand_on_one_state():
    """One state: q* = (left, right), v* = max; greedy run from Q = 0 with alpha = 1."""
    cfg = _one_state(n_episodes=5, alpha=Constant(1.0), epsilon=Constant(1.0), seed=3)
    res = run(cfg, progress=False)
    assert_allclose(res.q_star, [[-1.0, 10.0]], rtol=0, atol=1e-12)
    assert_allclose(res.v_star, [10.0], rtol=0, atol=1e-12)
    assert res.vi_iterations >= 1
    # the contrast run does not explore: the first greedy choice is kept unless it is left
    assert res.greedy.visits[0, LEFT] <= 1
    assert res.greedy.q[0, RIGHT] == 10.0
    assert res.explore.visits.min() > 0 or res.explore.q[0, LEFT] == 0.0
    assert res.config is cfg


def test_q7_chain_run_progress_bar(monkeypatch):
    """progress=True draws one bar, "chain", cleared at the end; progress=False draws none."""
    monkeypatch.delenv("TQDM_DISABLE", raising=False)
    cfg = _one_state(n_episodes=2)
    for progress in (True, False, None):  # None: the default, a bar
        stream = _Terminal()
        monkeypatch.setattr(sys, "stderr", stream)
        run(cfg) if progress is None else run(cfg, progress=progress)
        text = stream.getvalue()
        if progress is not False:
            assert text.startswith("\rchain: ") and "/2 " in text
            assert text.endswith("\r") and "\n" not in text  # leave=False: the bar is cleared
        else:
            assert text == ""


def test_q7_chain_run_solves_the_configured_model():
    """q* of the run is the configured chain's: gamma 0.5, left 0, right 10 on two states."""
    cfg = ChainConfig(n_states=2, left_reward=0.0, right_reward=10.0, gamma=0.5, n_episodes=1)
    res = run(cfg, progress=False)
    assert_allclose(res.q_star, [[0.0, 5.0], [2.5, 10.0]], rtol=0, atol=1e-12)
    assert_allclose(res.v_star, [5.0, 10.0], rtol=0, atol=1e-12)
    assert res.explore.errors.shape == (1,) and res.greedy.errors.shape == (1,)


def test_q7_chain_q_star_is_exact_for_tiny_rewards():
    """q* to 1e-12 whatever the rewards' scale: right pays 5e-12 three steps from A.

    Value iteration stops once a sweep changes less than tol (1 - gamma) / gamma; with a loose
    tol the first sweep's change (5e-12) would stop it before the reward reaches A.
    """
    cfg = ChainConfig(n_states=3, left_reward=0.0, right_reward=5e-12, gamma=0.9, n_episodes=1)
    res = run(cfg, progress=False)
    r = 5e-12
    want = [[0.0, 0.81 * r], [0.729 * r, 0.9 * r], [0.81 * r, r]]  # q(s, left) = 0.9 v*(s - 1)
    assert_allclose(res.q_star, want, rtol=1e-9, atol=0)
