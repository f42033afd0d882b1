"""Q7(ii): what the report says about a CartPole run: bars, curves and collapses."""

from __future__ import annotations

import statistics

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman import schema
from bellman.experiments import cartpole_stats
from bellman.experiments.cartpole import CartPoleResult, SeedResult, ours_config
from bellman.experiments.cartpole_workers import run_local


def test_q7_a_collapse_is_a_trailing_mean_falling_to_half_its_peak():
    up = [300] * 150
    fall = up + [50] * 120 + [400] * 200  # the 100-episode mean goes 300 -> 50 -> 400
    dip = up + [200] * 120  # 300 -> 200: a fall of a third only
    never = [100] * 300  # never reaches the bar
    half = up + [150] * 120  # 300 -> 150: exactly half counts
    short = up[:50]  # fewer episodes than one window: no trailing mean to fall
    low = [150] * 150 + [20] * 120  # 150 -> 20, but its peak never reached the bar
    runs = [fall, dip, never, half, short, low]
    out = cartpole_stats.collapses(runs, [7, 8, 9, 10, 11, 12], bar=200)
    assert out["collapsed_seeds"] == [7, 10] and out["n_recovered"] == 1
    big = out["largest"]
    assert (big["seed"], big["peak"], big["trough"], big["final"]) == (7, 300.0, 50.0, 400.0)
    assert big["trough_episode"] == 250 and big["peak_episode"] == 100  # 151..250 all 50
    assert out["per_seed"][1]["trough"] == 200.0 and not out["per_seed"][1]["collapsed"]
    assert out["per_seed"][4]["final"] is None and not out["per_seed"][4]["collapsed"]
    results = {"cartpole": {"stats": {"collapses": out}}}
    for i, seed in enumerate(out["per_seed"]):  # each key as results.json declares it
        for key in seed:
            schema.read(results, f"cartpole.stats.collapses.per_seed.{i}.{key}")


def test_q7_curves_keep_every_seed_to_the_end():
    stopped = [10] * 50 + [500] * 100  # stops after 150 episodes, at a trailing mean of 500
    full = list(range(300))
    out = cartpole_stats.curves([stopped, full], budget=300, window=100)
    assert out["n_training"][:150] == [2] * 150 and out["n_training"][150:] == [1] * 150
    trail = cartpole_stats.trailing_mean(full, 100)
    assert_allclose(out["trailing_median"][200:], (500.0 + trail[200:]) / 2, rtol=1e-12)
    assert_allclose(out["frames_median"][149], (500 + 149) / 2)
    assert_allclose(
        [out["frames_q1"][149], out["frames_q3"][149]], np.percentile([500, 149], [25, 75])
    )
    # the means are taken in float64 whatever the frames' dtype (float16 overflows at 65504)
    assert_array_equal(cartpole_stats.trailing_mean(np.full(300, 500, np.float16)), 500.0)
    assert len(out["frames_q3"]) == 300


@given(frames=st.lists(st.integers(0, 500), min_size=1, max_size=12), bar=st.integers(1, 500))
def test_q7_keeping_from_is_the_first_episode_of_the_final_stretch_at_the_bar(frames, bar):
    starts = [k for k in range(1, len(frames) + 1) if all(f >= bar for f in frames[k - 1 :])]
    assert cartpole_stats.keeping_from(frames, bar) == (starts[0] if starts else None)
    hits = [k for k, f in enumerate(frames, 1) if f >= bar]
    assert cartpole_stats.first_reaching(frames, bar) == (hits[0] if hits else None)


def test_q7_run_stats_stretches_and_bar_per_seed():
    res = run_local([ours_config(n_episodes=60, seeds=(0, 1), eval_episodes=5)])[0]
    st_ = cartpole_stats.run_stats(res, 200)
    for s, first, keep in zip(
        res.seeds, st_["first_reaching_bar"], st_["keeping_bar_from"], strict=True
    ):
        f = s.frames
        assert first is None or (f[first - 1] >= 200 and (f[: first - 1] < 200).all())
        assert keep is None or ((f[keep - 1 :] >= 200).all() and (keep == 1 or f[keep - 2] < 200))
    mins = [int(s.eval_frames.min()) for s in res.seeds]
    assert st_["seeds_meeting_bar"] == sum(m >= 200 for m in mins)
    assert st_["failing_seeds"] == [s.seed for s, m in zip(res.seeds, mins, strict=True) if m < 200]
    assert_array_equal(st_["training_steps"], sum(int(s.frames.sum()) for s in res.seeds))


def _result(evals) -> CartPoleResult:
    """A run whose seeds have one training episode and the evaluation frames ``evals``."""
    config = ours_config(seeds=tuple(range(len(evals))), eval_episodes=len(evals[0]))
    seeds = [
        SeedResult(s, None, np.array([9]), np.array(e), None, None) for s, e in enumerate(evals)
    ]
    return CartPoleResult(config, seeds)


def test_q7_run_stats_eval_median_is_over_the_seeds_means():
    ev = [[500, 500], [10, 30], [150, 250]]  # seed means 500, 20, 200; all frames' mean 240
    st_ = cartpole_stats.run_stats(_result(ev), 200)
    assert st_["eval_median_of_seed_means"] == statistics.median(map(statistics.mean, ev))
    assert st_["eval_mean"] == np.mean(ev)


def test_q7_path_rows_change_is_each_row_minus_the_one_before():
    evals = ([[100, 300], [500, 500]], [[300, 300], [500, 500]], [[500, 500], [500, 500]])
    rows = cartpole_stats.path_rows([(f"k{i}", "w", _result(e)) for i, e in enumerate(evals)], 200)
    meets = [sum(min(e) >= 200 for e in ev) for ev in evals]
    full = [sum(min(e) >= 500 for e in ev) for ev in evals]
    assert rows["order"] == ["k0", "k1", "k2"] and "change" not in rows["rows"][0]
    for i in (1, 2):
        change = rows["rows"][i]["change"]
        assert change["seeds_meeting_bar"] == meets[i] - meets[i - 1]
        assert change["seeds_all_500"] == full[i] - full[i - 1]
