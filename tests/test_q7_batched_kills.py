"""Q7(ii): the batched trainer's grid, worker protocol, progress and refusals, each by hand.

Written against the mutants of ``bellman.experiments.cartpole_batched`` that the earlier Q7
tests let survive: the sensitivity grid's cells and summary checked field by field on a hand-made
grid, the worker processes' environment and their stdin/stdout protocol run in this process,
the progress bar's count of episodes, and every refusal matched in full.
"""

from __future__ import annotations

import io
import os
import pickle
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import bellman
import bellman.experiments.cartpole as cp
import bellman.experiments.cartpole_batched as cb
from bellman.learning.schedules import Constant, LinearDecay
from helpers import raises_exactly as _raises
from helpers import record_progress_bars

#: A small setup: one-bin cart variables, 4 x 4 pole bins, a handful of short episodes.
TINY = cp.CartPoleConfig(bins=(1, 1, 4, 4), n_episodes=4, seeds=(3, 5), eval_episodes=2)


# --- the sensitivity grid --------------------------------------------------------------------


def test_sensitivity_cells_are_the_base_with_bins_alpha_seeds_and_budget_replaced():
    base = cp.ours_config(eval_episodes=7)
    alphas = [Constant(0.2), LinearDecay(start=0.5, end=0.1, steps=10)]
    cells = cb.sensitivity_configs(base, [(1, 1, 4, 4), (1, 3, 4, 4)], alphas, seeds=[2, 0])
    assert [len(row) for row in cells] == [2, 2]
    for r, bins in enumerate([(1, 1, 4, 4), (1, 3, 4, 4)]):
        for j, alpha in enumerate(alphas):
            c = cells[r][j]
            assert c.bins == bins and c.alpha == alpha
            # column j trains the seeds shifted by j strides, so no two cells share an agent
            assert c.seeds == (2 + j * cb.COLUMN_SEED_STRIDE, 0 + j * cb.COLUMN_SEED_STRIDE)
            assert c.n_episodes == 300  # the documented default budget
            assert c.stop_when_solved is True
            assert c.eval_episodes == 0  # "without evaluation"
            assert c.name == f"{base.name} bins={bins} alpha={j}"
            for field in ("gamma", "epsilon", "q_init", "mirror", "low", "high", "eval_seed_base"):
                assert getattr(c, field) == getattr(base, field)
    one = cb.sensitivity_configs(base, [(1, 1, 4, 4)], [Constant(0.2)], seeds=[4], n_episodes=1)
    assert one[0][0].n_episodes == 1  # a budget of one episode is a budget


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"bins_options": "1144"},
            "bins_options must be a sequence of bin counts (4 integers each), got '1144' (str)",
        ),
        (
            {"bins_options": 5},
            "bins_options must be a sequence of bin counts (4 integers each), got 5 (int)",
        ),
        (
            {"bins_options": []},
            "bins_options must be a non-empty sequence of bin counts, got [] (list)",
        ),
        (
            {"bins_options": [(1, 1, 4, 0)]},
            "bins_options[0][3] must be an integer >= 1, got 0 (int)",
        ),
        (
            {"alpha_options": Constant(0.2)},
            "alpha_options must be a sequence of Schedule objects, got "
            "Constant(value=0.2) (Constant)",
        ),
        (
            {"alpha_options": "abc"},
            "alpha_options must be a sequence of Schedule objects, got 'abc' (str)",
        ),
        ({"alpha_options": 5}, "alpha_options must be a sequence of Schedule objects, got 5 (int)"),
        (
            {"alpha_options": [0.2]},
            "alpha_options must be a non-empty sequence of Schedule objects, got [0.2] (list)",
        ),
        ({"seeds": [1, -1]}, "seeds[1] must be an integer >= 0, got -1 (int)"),
        ({"seeds": [1, 1]}, "seeds must not repeat a value, got 1 twice"),
        ({"n_episodes": 0}, "n_episodes must be an integer >= 1, got 0 (int)"),
    ],
)
def test_sensitivity_configs_refuses_bad_grids_naming_them(kwargs, message):
    args = {"bins_options": [(1, 1, 4, 4)], "alpha_options": [Constant(0.2)], **kwargs}
    _raises(message, cb.sensitivity_configs, cp.ours_config(), **args)


def _frames(*episodes):
    return SimpleNamespace(frames=np.array(episodes, dtype=np.int64))


def test_sensitivity_summary_of_a_hand_made_grid():
    # Two cells of one row, two seeds each. episodes_to_solve = the first episode count at
    # which the trailing window meets the bar; a seed whose frames never do is unsolved.
    window, bar = cp.SOLVED_WINDOW, int(np.ceil(cp.SOLVED_THRESHOLD))
    solved_at_window = _frames(*([500] * window))  # solved after exactly `window` episodes
    never = _frames(*([9] * 3))  # three short episodes: unsolved
    late = _frames(*([9] + [bar] * window))  # solved one episode later
    alphas = [Constant(0.2), Constant(0.5)]
    cells = cb.sensitivity_configs(
        cp.ours_config(), [(1, 1, 4, 4)], alphas, seeds=[7, 8], n_episodes=150
    )
    out = cb.sensitivity_summary(cells, [[[solved_at_window, never], [late, solved_at_window]]])
    assert set(out) == {
        "bins",
        "alpha",
        "alpha_formula",
        "seeds",
        "column_seed_stride",
        "n_episodes",
        "median_episodes",
        "n_solved",
        "episodes_to_solve",
        "training_steps",
    }
    assert out["bins"] == [[1, 1, 4, 4]]
    assert out["alpha"] == [a.to_dict() for a in alphas]
    assert out["alpha_formula"] == [a.describe() for a in alphas]
    assert out["seeds"] == [7, 8]
    assert out["column_seed_stride"] == cb.COLUMN_SEED_STRIDE
    assert out["n_episodes"] == 150
    assert out["episodes_to_solve"] == [[[window, None], [window + 1, window]]]
    assert out["n_solved"] == [[1, 2]]
    # median over two seeds: (window + inf) / 2 is unsolved; (window + 1 + window) / 2
    assert out["median_episodes"] == [[None, window + 0.5]]
    assert out["training_steps"] == [[500 * window + 27, 9 + bar * window + 500 * window]]


def test_sensitivity_counts_every_episode_on_its_progress_bar(monkeypatch):
    bars = record_progress_bars(monkeypatch, cb)
    out = cb.sensitivity(
        TINY, [(1, 1, 4, 4), (1, 1, 2, 2)], [Constant(0.3)], seeds=[1, 2], n_episodes=3
    )
    (bar,) = bars
    # 2 cells x 2 seeds x 3 episodes at most; agents that solve stop early (not in 3 here)
    assert bar.kwargs == {"total": 12, "desc": "sensitivity", "enabled": True, "leave": False}
    assert bar.n == 12
    assert out["n_episodes"] == 3 and out["n_solved"] == [[0], [0]]
    cb.sensitivity(TINY, [(1, 1, 4, 4)], [Constant(0.3)], seeds=[1], n_episodes=2, progress=False)
    assert bars[-1].kwargs["enabled"] is False and bars[-1].kwargs["total"] == 2


def test_sensitivity_default_budget_is_the_documented_300(monkeypatch):
    seen = []
    monkeypatch.setattr(cb, "train_many", lambda flat, progress: seen.append(flat) or [[]])
    monkeypatch.setattr(cb, "sensitivity_summary", lambda cells, trained: None)
    cb.sensitivity(TINY, [(1, 1, 4, 4)], [Constant(0.3)], seeds=[1], progress=False)
    assert [c.n_episodes for c in seen[0]] == [300]


def test_run_batched_shows_progress_by_default(monkeypatch):
    calls = []
    monkeypatch.setattr(cb, "run_many", lambda configs, progress: calls.append(progress) or [0])
    cb.run_batched(TINY)
    cb.run_batched(TINY, progress=False)
    assert calls == [True, False]


# --- the worker processes ------------------------------------------------------------------------


def test_worker_processes_import_this_package_first_and_keep_the_callers_path(monkeypatch):
    # A worker must import the bellman the caller imported (a checkout, or mutmut's mutated
    # copy), ahead of whatever the caller's PYTHONPATH holds, which it keeps after it.
    monkeypatch.setenv("PYTHONPATH", "/elsewhere/first")
    monkeypatch.setenv("BELLMAN_TEST_MARKER", "kept")
    launched = []
    real = subprocess.Popen

    def spy(args, **kwargs):
        launched.append((args, kwargs))
        return real(args, **kwargs)

    monkeypatch.setattr(cb.subprocess, "Popen", spy)
    out = cb.run_many([TINY], progress=False, workers=2)
    assert [s.seed for s in out[0].seeds] == [3, 5]
    root = str(Path(bellman.__file__).resolve().parents[1])
    assert len(launched) == 2
    for args, kwargs in launched:
        assert args[0] == sys.executable
        env = kwargs["env"]
        assert env["PYTHONPATH"] == os.pathsep.join([root, "/elsewhere/first"])
        assert env["BELLMAN_TEST_MARKER"] == "kept"
        assert env[cb.WORKER_ENV] == "1"
    monkeypatch.delenv("PYTHONPATH")
    launched.clear()
    cb.run_many([TINY], progress=False, workers=2)
    assert launched[0][1]["env"]["PYTHONPATH"] == os.pathsep.join([root, ""])


def test_a_worker_reads_configs_and_writes_their_results(monkeypatch):
    # The worker's protocol, run in this process: pickled configs on stdin, the pickled
    # run_many of them on stdout, the same bits as run_many here; and no progress bar of its
    # own (its stderr is the parent's terminal, whose bar counts finished processes).
    real_bar, shown = cb.progress_bar, []

    def bar(*args, enabled, **kwargs):
        shown.append(enabled)
        return real_bar(*args, enabled=enabled, **kwargs)

    monkeypatch.setattr(cb, "progress_bar", bar)
    configs = [TINY, cp.CartPoleConfig(**{**cp._fields(TINY), "seeds": (9,), "mirror": True})]
    stdin = SimpleNamespace(buffer=io.BytesIO(pickle.dumps(configs)))
    stdout = SimpleNamespace(buffer=io.BytesIO())
    monkeypatch.setattr(sys, "stdin", stdin)
    monkeypatch.setattr(sys, "stdout", stdout)
    cb._serve_share()
    assert shown == [False]
    got = pickle.loads(stdout.buffer.getvalue())
    want = cb.run_many(configs, progress=False)
    assert len(got) == len(want) == 2
    for a, b in zip(got, want, strict=True):
        assert a.config == b.config
        for x, y in zip(a.seeds, b.seeds, strict=True):
            assert x.seed == y.seed
            assert_array_equal(x.q, y.q)
            assert_array_equal(x.frames, y.frames)
            assert_array_equal(x.eval_frames, y.eval_frames)


def test_a_worker_process_never_starts_workers_of_its_own(monkeypatch):
    # A worker runs run_many(workers=1); asked for more (a bug, or a mutant of the default)
    # it must refuse rather than start a chain of processes.
    monkeypatch.setenv(cb.WORKER_ENV, "1")
    with pytest.raises(RuntimeError) as info:
        cb.run_many([TINY], progress=False, workers=2)
    assert str(info.value) == (
        "a CartPole worker process (BELLMAN_CARTPOLE_WORKER is set) was asked to start worker "
        "processes of its own; it trains its share itself"
    )


# --- evaluation and the solve statistics ---------------------------------------------------------


def _balancing_table(disc):
    """A table whose greedy policy pushes toward where the pole is going (theta + theta'/2).

    Each state's action is the majority of that rule over random observations falling in it;
    it holds the pole for all 500 frames from CartPole's starts, so the time limit is reached.
    """
    rng = np.random.default_rng(0)
    obs = rng.uniform([-1, -1, -0.2, -2], [1, 1, 0.2, 2], size=(4000, 4)).astype(np.float32)
    votes = np.zeros((disc.n_states, 2))
    for o in obs:
        votes[disc(o), int(o[2] + 0.5 * o[3] > 0)] += 1
    return votes / np.maximum(votes.sum(axis=1, keepdims=True), 1)


def test_batched_evaluation_equals_the_scalar_one_at_the_time_limit_and_at_a_fall():
    # A fast stand-in for the exhaustive comparison that mutation runs leave out: one policy
    # lasting the 500 frames (the cut must come after exactly 500), one falling at once.
    disc = cp.CartPoleConfig(bins=(1, 1, 6, 12)).discretizer()
    good = _balancing_table(disc)
    tables = np.stack([good, np.zeros_like(good)])
    seeds = [0, 1, 2]
    got = cb.evaluate_batched(tables, disc, seeds)
    want = np.stack([cp.evaluate(t, disc, seeds) for t in tables])
    assert got.dtype == np.int64 and got.shape == (2, 3)
    assert_array_equal(got, want)
    assert (got[0] == 500).all() and (got[1] < 20).all()
    assert_array_equal(cb.evaluate_batched(tables[:1], disc, [2]), [[500]])  # one episode
    assert_array_equal(cb.evaluate_batched(tables, disc, []), np.zeros((2, 0), dtype=np.int64))


def test_evaluated_agents_carry_their_solve_statistics():
    # _evaluated on hand-made training results: episodes_to_solve is the first episode count
    # whose trailing window meets the bar, env_steps_to_solve the frames up to it; without
    # evaluation episodes each agent's eval_frames is an empty int64 array.
    window = cp.SOLVED_WINDOW
    cfg = cp.CartPoleConfig(**{**cp._fields(TINY), "eval_episodes": 0})
    q = np.zeros((cfg.discretizer().n_states, 2))
    solved = cp.TrainResult(3, q + 1.0, np.array([10] + [500] * window, dtype=np.int64))
    unsolved = cp.TrainResult(5, q, np.array([10, 20], dtype=np.int64))
    out = cb._evaluated(cfg, [solved, unsolved])
    assert out.config == cfg
    a, b = out.seeds
    # after `window` episodes the window's mean is (10 + 500 (window - 1)) / window >= 475
    assert (10 + 500 * (window - 1)) / window >= cp.SOLVED_THRESHOLD
    assert (a.seed, a.episodes_to_solve) == (3, window)
    assert a.env_steps_to_solve == 10 + 500 * (window - 1)
    assert (b.seed, b.episodes_to_solve, b.env_steps_to_solve) == (5, None, None)
    assert_array_equal(a.q, q + 1.0) and a.q is solved.q
    assert_array_equal(a.frames, solved.frames)
    for s in (a, b):
        assert s.eval_frames.dtype == np.int64 and s.eval_frames.shape == (0,)


def test_starting_states_are_set_as_a_reset_would_leave_them():
    # _set_states puts every sub-environment at its start, its episode clock at 0 and its
    # autoreset flag down, and returns what reset would have observed (float32).
    env = cb._make_vec_env(3)
    env.reset(seed=0)
    env.step(np.ones(3, dtype=np.int64))  # move the clock and the states on
    starts = cb.initial_states([4, 5, 6])
    obs = cb._set_states(env, starts)
    inner = env.unwrapped
    assert obs.dtype == np.float32 and obs.shape == (3, 4)
    assert_array_equal(obs, starts.astype(np.float32))
    assert inner.state.dtype == np.float64 and inner.state.flags.c_contiguous
    assert_array_equal(inner.state, starts.T)
    assert_array_equal(inner.steps, [0, 0, 0])
    assert not inner.prev_done.any()
    env.close()


def test_evaluation_and_starting_states_refuse_bad_input_in_full():
    disc = TINY.discretizer()
    tables = np.zeros((1, disc.n_states, 2))
    _raises(
        "discretizer must be a CartPoleDiscretizer, got 'd' (str)",
        cb.evaluate_batched,
        tables,
        "d",
        [1],
    )
    _raises(
        "seeds[1] must be an integer >= 0, got -1 (int)", cb.evaluate_batched, tables, disc, [1, -1]
    )
    _raises("seeds[0] must be an integer >= 0, got -2 (int)", cb.initial_states, [-2])
    # with no agent there is nothing to run, and a bad seed is still refused
    no_agent = np.zeros((0, disc.n_states, 2))
    _raises(
        "seeds[0] must be an integer >= 0, got -1 (int)", cb.evaluate_batched, no_agent, disc, [-1]
    )
    # no seed is no episode, and seed 0 is a seed
    assert cb.initial_states([]).shape == (0, 4)
    assert_array_equal(
        cb.evaluate_batched(np.zeros((0, disc.n_states, 2)), disc, [0]),
        np.zeros((0, 1), dtype=np.int64),
    )
    start = cb.initial_states([0])
    env = cp._make_env()
    obs, _ = env.reset(seed=0)
    assert_array_equal(start[0].astype(np.float32), obs)
    env.close()
