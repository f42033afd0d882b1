"""Q7(ii): the CartPole drivers' refusals, stored fields, summary and batch ends, by hand.

Written against a random sample of mutants of ``bellman.experiments.cartpole`` and
``cartpole_batched`` that the earlier Q7 tests let survive: the refusals quoted in full, every
field of a config stored in its canonical type under its own name (and no other attribute),
the summary of a hand-made result worked out field by field, ``run`` recording the
episodes-to-solve of what training returned, and a batch whose last two agents finish on the
same step.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import bellman.experiments.cartpole as cp
import bellman.experiments.cartpole_batched as cb
from bellman.learning.schedules import Constant
from helpers import raises_exactly as _raises

#: One-bin cart variables, 2 x 2 pole bins: 4 states, short episodes.
SMALL = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=2, seeds=(4,), eval_episodes=0)


# --- refusals, quoted in full ------------------------------------------------------------------


@pytest.mark.parametrize("fn", [cp.run, cp.train])
def test_a_config_that_is_not_a_cartpole_config_is_refused_naming_the_value(fn):
    args = ("peer",) if fn is cp.run else ("peer", 0)
    _raises("config must be a CartPoleConfig, got 'peer' (str)", fn, *args)


def test_a_q_table_of_the_wrong_shape_is_refused_showing_it():
    disc = SMALL.discretizer()  # 4 states: a table must be (4, 2)
    q = np.zeros((3, 2))
    want = "q must be a float array of shape (4, 2), got [[0. 0.]\n [0. 0.]\n [0. 0.]] (array of "
    _raises(want + "shape (3, 2), dtype float64)", cp.evaluate, q, disc, [1])
    _raises("q must be a float array of shape (4, 2), got 5 (int)", cp.evaluate, 5, disc, [1])


def test_alphas_that_are_not_all_schedules_are_refused_listing_their_types():
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=1, seeds=(1, 2), eval_episodes=0)
    _raises(
        "alphas must hold one Schedule per seed (2), got 2 (['Constant', 'float'])",
        cb.train_batched,
        config,
        alphas=[Constant(0.5), 0.5],
    )
    _raises(
        "alphas must hold one Schedule per seed (2), got 1 (['Constant'])",
        cb.train_batched,
        config,
        alphas=[Constant(0.5)],
    )


# --- the config stores each field under its name, canonically ----------------------------------


def test_every_field_is_stored_under_its_own_name_in_its_canonical_type():
    c = cp.CartPoleConfig(
        bins=[np.int64(1), 1, 2, 2],
        low=[-1, -1, -0.2, -1],
        high=[1, 1, 0.2, 1],
        gamma=np.float64(0.5),
        q_init=np.int64(3),
        mirror=np.True_,
        n_episodes=np.int64(7),
        stop_when_solved=np.True_,
        seeds=[np.int64(2), 3],
        eval_episodes=np.int64(2),
        eval_seed_base=np.int64(10),
    )
    # No attribute beyond the dataclass's fields (a misspelt store would add one).
    assert set(vars(c)) == {f.name for f in dataclasses.fields(c)}
    for name in ("mirror", "stop_when_solved"):
        assert type(getattr(c, name)) is bool and getattr(c, name) is True
    for name in ("n_episodes", "eval_episodes", "eval_seed_base"):
        assert type(getattr(c, name)) is int
    assert (c.n_episodes, c.eval_episodes, c.eval_seed_base) == (7, 2, 10)
    assert type(c.gamma) is float and c.gamma == 0.5
    assert type(c.q_init) is float and c.q_init == 3.0
    assert c.seeds == (2, 3) and all(type(s) is int for s in c.seeds)
    assert c.bins == (1, 1, 2, 2) and all(type(b) is int for b in c.bins)
    assert c.low == (-1.0, -1.0, -0.2, -1.0) and c.high == (1.0, 1.0, 0.2, 1.0)
    d = c.to_dict()
    assert d["stop_when_solved"] is True and d["mirror"] is True  # plain JSON booleans


# --- the summary of a hand-made result ----------------------------------------------------------


def _seed(seed, frames, ev, k=None, steps=None):
    f = np.asarray(frames, dtype=np.int64)
    return cp.SeedResult(seed, np.zeros((4, 2)), f, np.asarray(ev, dtype=np.int64), k, steps)


def test_summary_of_two_solving_seeds_worked_by_hand():
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=5, seeds=(0, 1), eval_episodes=3)
    res = cp.CartPoleResult(
        config,
        [
            _seed(0, [10, 20, 30], [200, 500, 300], k=120, steps=1000),
            _seed(1, [5, 5], [100, 150, 500], k=140, steps=3000),
        ],
    )
    s = res.summary()
    # Two seeds, both solved: median of (120, 140) is 130, quartiles at 1/4 and 3/4 of the way.
    assert s["n_seeds"] == 2 and s["n_solved"] == 2 and s["all_solved"] is True
    assert (s["episodes_median"], s["episodes_q1"], s["episodes_q3"]) == (130.0, 125.0, 135.0)
    assert (s["episodes_best"], s["episodes_worst"], s["episodes_mean"]) == (120, 140, 130.0)
    assert (s["steps_median"], s["steps_worst"], s["steps_mean"]) == (2000.0, 3000, 2000.0)
    assert s["total_training_steps"] == 60 + 10
    # Evaluation: minima 200 and 100, means 1000/3 and 250, overall 1750/6.
    assert s["eval_min"] == 100 and s["eval_mean"] == pytest.approx(1750 / 6)
    assert s["eval_min_per_seed"] == [200, 100]
    assert s["eval_mean_per_seed"] == pytest.approx([1000 / 3, 250.0])
    assert s["eval_all_at_least_200"] is False and s["eval_all_500"] is False
    assert s["eval_seeds_all_500"] == 0
    assert set(s) == {
        "n_seeds", "n_solved", "all_solved", "episodes_median", "episodes_q1", "episodes_q3",
        "episodes_best", "episodes_worst", "episodes_mean", "steps_median", "steps_worst",
        "steps_mean", "total_training_steps", "eval_min", "eval_mean", "eval_min_per_seed",
        "eval_mean_per_seed", "eval_all_at_least_200", "eval_all_500", "eval_seeds_all_500",
    }  # fmt: skip


def test_summary_with_an_unsolved_seed_keeps_worst_and_means_undefined():
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=5, seeds=(0, 1), eval_episodes=0)
    res = cp.CartPoleResult(config, [_seed(0, [9], [], k=100, steps=700), _seed(1, [8], [])])
    s = res.summary()
    assert s["n_solved"] == 1 and s["all_solved"] is False
    # Every quantile of (100, +inf) at q > 0 interpolates with the unsolved seed: beyond the
    # budget (None); the best is the solved seed's 100; worst and means need every seed.
    assert s["episodes_best"] == 100
    for key in ("episodes_median", "episodes_q1", "episodes_q3", "episodes_worst"):
        assert s[key] is None
    for key in ("episodes_mean", "steps_median", "steps_worst", "steps_mean"):
        assert s[key] is None
    assert "eval_min" not in s and s["total_training_steps"] == 17


# --- run records what training returned ---------------------------------------------------------


def test_run_records_the_episode_and_steps_at_which_the_training_solved(monkeypatch):
    # Frames 1 x 10 then 500 x 100: the window ending at episode k holds 110 - k ones for
    # k in 100..110, so its sum is (110 - k) + 500 (k - 10) >= 475 * 100 = 47500 first at
    # k = 105 (47505; at 104: 47006). Steps to solve: 10 + 95 * 500 = 47510.
    frames = np.asarray([1] * 10 + [500] * 100, dtype=np.int64)
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=110, seeds=(3, 8), eval_episodes=0)
    calls = []

    def fake_train(cfg, seed, progress=None):
        calls.append(seed)
        mine = frames if seed == 3 else frames[:50]  # seed 8: too short a run to solve
        return cp.TrainResult(seed, np.full((4, 2), float(seed)), mine)

    monkeypatch.setattr(cp, "train", fake_train)
    res = cp.run(config, progress=False)
    assert calls == [3, 8]
    solved, unsolved = res.seeds
    assert (solved.seed, solved.episodes_to_solve, solved.env_steps_to_solve) == (3, 105, 47510)
    assert unsolved.seed == 8
    assert unsolved.episodes_to_solve is None and unsolved.env_steps_to_solve is None
    assert_array_equal(solved.q, np.full((4, 2), 3.0))
    assert solved.eval_frames.shape == (0,) and solved.eval_frames.dtype == np.int64
    assert res.episodes_to_solve == [105, None] and res.env_steps_to_solve == [47510, None]


# --- a batch whose last agents end on the same step ----------------------------------------------


def test_two_identical_agents_finishing_together_end_the_batch_as_the_scalar_driver():
    # Two configs with the same seed give two agents with the same streams, so they finish on
    # the same step: the batch then has no busy slot left (nothing to move to a smaller env).
    # tail=0 keeps them on the vector path to the end. Each equals the scalar run.
    out = cb.train_many([SMALL, SMALL], tail=0)
    scalar = cp.train(SMALL, 4)
    for (tr,) in out:
        assert tr.seed == 4
        assert_array_equal(tr.frames, scalar.frames)
        assert_array_equal(tr.q, scalar.q)
