"""Q7(ii): the scalar CartPole driver's config, record and summary, against their definitions.

Written against a second random sample of mutants of ``bellman.experiments.cartpole`` that the
earlier Q7 tests let survive: the peer setup checked field by field against its docstring,
``run`` drawing its progress bar unless told not to, the schedule table in float64, the
refusals quoted in full, the evaluation seeds recorded as the first and last reset actually
used, and a summary whose every evaluation lasts exactly 500 frames.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import bellman.experiments.cartpole as cp
from bellman.learning.schedules import LogarithmicDecay, Schedule
from helpers import raises_exactly as _raises

# --- the peer setup is what its docstring says ---------------------------------------------------


def test_peer_config_is_the_setup_its_docstring_describes():
    c = cp.peer_config()
    # "1 x 1 x 6 x 12 equal bins over +-24 degrees of angle and +-50 degrees/s of angular
    # velocity; alpha and epsilon both max(0.01, min(1, 1 - log10((t + 1) / 25))); gamma = 1;
    # Q starting at 0."
    assert c.bins == (1, 1, 6, 12)
    assert c.low[2] == pytest.approx(-math.radians(24), abs=1e-6)
    assert c.high[2] == pytest.approx(math.radians(24), abs=1e-6)
    assert (c.low[3], c.high[3]) == (-math.radians(50), math.radians(50))
    assert c.gamma == 1.0 and c.q_init == 0.0 and c.mirror is False and c.name == "peer"
    # The formula by hand: 1 for t + 1 <= 25, 1 - log10(4) at t = 99, 0 -> 0.01 from t = 249.
    t = np.array([0, 24, 99, 249, 999])
    want = [1.0, 1.0, 1.0 - math.log10(4.0), 0.01, 0.01]
    for schedule in (c.alpha, c.epsilon):
        assert schedule(t) == pytest.approx(want, rel=1e-12)
    # An override replaces the field, the others stay.
    d = cp.peer_config(q_init=5.0, name="p2")
    assert d.q_init == 5.0 and d.name == "p2" and d.gamma == 1.0 and d.bins == c.bins


# --- run draws its bar by default --------------------------------------------------------------


def test_run_draws_a_progress_bar_unless_told_not_to(monkeypatch):
    # The docstring: "progress: show a tqdm bar", default True. The bar is recorded, then made
    # silent so the test prints nothing.
    asked = []
    real_bar = cp.progress_bar

    def recording_bar(*args, enabled, **kwargs):
        asked.append(enabled)
        return real_bar(*args, enabled=False, **kwargs)

    def fake_train(cfg, seed, progress=None):
        return cp.TrainResult(seed, np.zeros((4, 2)), np.asarray([7], dtype=np.int64))

    monkeypatch.setattr(cp, "progress_bar", recording_bar)
    monkeypatch.setattr(cp, "train", fake_train)
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=1, seeds=(0,), eval_episodes=0)
    cp.run(config)
    cp.run(config, progress=False)
    cp.run(config, progress=True)
    assert asked == [True, False, True]


# --- the schedule table is float64 -------------------------------------------------------------


class _Float32Steps(Schedule):
    """A schedule returning single-precision floats (a float array, as the contract allows)."""

    kind = "float32"

    def __call__(self, t):
        return np.full(np.shape(t), 0.1, dtype=np.float32)


def test_schedule_table_holds_float64_whatever_float_type_the_schedule_returns():
    # The drivers compute in float64: the table converts the schedule's floats to float64
    # (0.1 in float32 is 13421773 / 2^27 exactly, kept as that double).
    table = cp.schedule_table(_Float32Steps(), 3)
    assert table.dtype == np.float64 and table.shape == (3,)
    assert table.tolist() == [13421773 / 2**27] * 3
    built_in = cp.schedule_table(LogarithmicDecay(minimum=0.1, ratio=25), 2)
    assert built_in.dtype == np.float64 and built_in.tolist() == [1.0, 1.0]


# --- refusals, quoted in full ------------------------------------------------------------------


@pytest.mark.parametrize(("values", "shown"), [("12", "'12' (str)"), (7, "7 (int)")])
def test_solve_quantile_refuses_what_is_not_a_sequence_of_counts_in_full(values, shown):
    _raises(
        f"values must be a sequence of counts (non-negative integers or None), got {shown}",
        cp.solve_quantile,
        values,
        0.5,
    )


@pytest.mark.parametrize("name", ["alpha", "epsilon"])
def test_a_schedule_field_that_is_not_a_schedule_is_refused_in_full(name):
    _raises(
        f"{name} must be a Schedule (bellman.learning.schedules), got 0.5 (float)",
        cp.CartPoleConfig,
        **{name: 0.5},
    )


# --- to_dict records the evaluation it runs ----------------------------------------------------


@pytest.mark.parametrize(("base", "n"), [(10, 3), (1_000_000, 1), (50, 4)])
def test_to_dict_records_the_evaluation_episodes_and_the_first_and_last_reset(base, n):
    c = cp.CartPoleConfig(bins=(1, 1, 2, 2), seeds=(0, 1), eval_episodes=n, eval_seed_base=base)
    d = c.to_dict()
    # Two routes: the resets evaluate() is given (eval_seeds()) and, by hand, base .. base+n-1.
    used = c.eval_seeds()
    assert used == list(range(base, base + n))
    assert d["eval_seeds"] == [used[0], used[-1]] == [base, base + n - 1]
    assert d["eval_episodes"] == n == len(used) and d["eval_seed_base"] == base
    assert "EVAL_EPISODES" not in d


# --- a summary whose every evaluation lasts the full 500 frames --------------------------------


def test_every_evaluation_at_the_500_frame_cut_counts_as_all_500():
    # CartPole-v1 cuts episodes at 500 frames, so 500 is the most an evaluation can last:
    # "all 500" means every evaluation reached that cut, i.e. the minimum equals 500.
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=5, seeds=(0, 1), eval_episodes=3)

    def seed(s, ev):
        f = np.asarray([9], dtype=np.int64)
        e = np.asarray(ev, dtype=np.int64)
        return cp.SeedResult(s, np.zeros((4, 2)), f, e, None, None)

    full = cp.CartPoleResult(config, [seed(0, [500] * 3), seed(1, [500] * 3)]).summary()
    assert full["eval_all_500"] is True and full["eval_seeds_all_500"] == 2
    assert full["eval_min"] == 500 and full["eval_all_at_least_200"] is True
    one_short = cp.CartPoleResult(config, [seed(0, [500] * 3), seed(1, [500, 499, 500])])
    s = one_short.summary()
    assert s["eval_all_500"] is False and s["eval_seeds_all_500"] == 1
