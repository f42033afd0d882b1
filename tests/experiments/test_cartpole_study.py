"""Q7(ii): the study's setups, its search record, its statistics and its sensitivity grid."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.experiments import cartpole_search, cartpole_setups, cartpole_stats, cartpole_study
from bellman.experiments.cartpole import ours_config
from bellman.experiments.cartpole_setups import PATH_STEPS
from bellman.experiments.cartpole_workers import run_local
from bellman.learning.schedules import Constant

RECORD = cartpole_search.load_record()


def test_q7_the_recorded_search_chose_by_its_rule_on_tuning_seeds_only():
    rows, k = RECORD["candidates"], RECORD["chosen"]
    assert cartpole_search.chosen(rows) == k
    assert rows[k]["seeds_meeting_bar"] == rows[k]["n_seeds"] == len(cartpole_search.TUNING_SEEDS)
    assert all(r["seeds_meeting_bar"] < r["n_seeds"] for r in rows[:k])
    assert len(rows) == len(cartpole_search.CANDIDATES)
    study = cartpole_study.CartPoleStudy()
    for r in rows:
        hp = r["hyperparameters"]
        assert not set(hp["seeds"]) & set(study.seeds)
        assert hp["eval_seed_base"] == cartpole_search.TUNING_EVAL_SEED_BASE
        assert (hp["q_init"], hp["mirror"], hp["stop_when_solved"]) == (0.0, False, False)
        assert hp["epsilon"]["start"] == 1.0 and hp["epsilon"]["end"] < 1.0
    chosen = cartpole_setups.assignment_config(RECORD, study.seeds, study.eval_seed_base)
    same = cartpole_search.differences(chosen.to_dict(), rows[k]["hyperparameters"])
    assert same == []  # the judged setup is the chosen candidate, on other seeds


def test_q7_a_stale_search_record_is_refused():
    k = RECORD["chosen"]
    config = cartpole_search.candidate_config(k, seeds=(1000, 1001))
    result = run_local([config])[0]
    record = {**RECORD, "candidates": [dict(c) for c in RECORD["candidates"]]}
    with pytest.raises(ValueError, match="result must be a run of the chosen candidate"):
        cartpole_search.check_chosen(record, result)
    record["candidates"][k] = {
        **cartpole_search.judged(result),
        "hyperparameters": config.to_dict(),
        "label": "x",
    }
    cartpole_search.check_chosen(record, result)  # its own numbers pass
    record["candidates"][k]["eval_min"] += 1
    with pytest.raises(ValueError, match="stale"):
        cartpole_search.check_chosen(record, result)


def test_q7_search_summary_reads_the_record():
    sm = cartpole_search.summary(RECORD)
    rows, k = RECORD["candidates"], RECORD["chosen"]
    assert sm["best_before"] == max(r["seeds_meeting_bar"] for r in rows[:k])
    assert sm["tip_binned"] == rows[0]["hyperparameters"]["discretizer"]["binned"]
    assert (
        sm["training_frames"]
        == sum(r["training_frames"] for r in rows) + RECORD["confirmation"]["training_frames"]
    )
    diff = cartpole_search.differences(
        rows[sm["closest"]]["hyperparameters"], rows[k]["hyperparameters"]
    )
    assert diff == sm["closest_differences"]
    assert all(
        len(cartpole_search.differences(rows[i]["hyperparameters"], rows[k]["hyperparameters"]))
        >= len(diff)
        for i in range(k)
    )


@pytest.mark.slow
def test_q7_the_search_record_is_what_the_search_gives():
    assert cartpole_search.search() == RECORD


def test_q7_the_path_changes_one_step_at_a_time_and_ends_in_ours():
    study = cartpole_study.CartPoleStudy()
    a = cartpole_setups.assignment_config(RECORD, study.seeds, study.eval_seed_base)
    ours = ours_config(seeds=study.seeds)
    rows = cartpole_setups.path_configs(a, ours, 700)
    assert [key for key, _, _ in rows] == ["assignment"] + [s[0] for s in PATH_STEPS]
    for (_, _, before), (_, _, after), (_, _, fields) in zip(
        rows[:-1], rows[1:], PATH_STEPS, strict=True
    ):
        changed = {f for f in fields if getattr(before, f) != getattr(after, f)}
        assert changed == set(fields)
        for f in ("bins", "low", "high", "gamma", "alpha", "epsilon", "q_init", "mirror"):
            if f not in fields:
                assert getattr(before, f) == getattr(after, f)
    assert all(c.n_episodes == 700 and c.stop_when_solved for _, _, c in rows)
    assert all(c.seeds == study.seeds for _, _, c in rows)


@given(v=st.floats(-10, 10, allow_nan=False), n=st.integers(2, 12))
def test_q7_public_rounding_buckets_are_an_equal_width_grid(v, n):
    lo, hi = -2.0, 3.0
    bucket = min(n - 1, max(0, round((n - 1) * (v - lo) / (hi - lo))))  # their formula
    low, high = cartpole_setups.rounding_bounds((1, 1, n, 1), (0, 0, lo, 0), (0, 0, hi, 0))
    edges = np.linspace(low[2], high[2], n + 1)[1:-1]
    if np.min(np.abs(edges - v)) > 1e-9:  # off an edge (where round goes to even)
        assert int(np.searchsorted(edges, v, side="right")) == bucket


@pytest.mark.parametrize(
    "changes, match",
    [
        (dict(seeds=(3, 1050)), "seeds must not meet the search's tuning seeds"),
        (dict(eval_seed_base=2_000_050), "eval_seed_base.*apart from the search's"),
        (dict(eval_seed_base=2**32), "eval_seed_base"),
        (dict(sensitivity_seeds=(1, 1)), "sensitivity_seeds.*repeat"),
        (dict(path_budget=0), "path_budget"),
    ],
)
def test_q7_study_refuses_bad_fields_by_name(changes, match):
    with pytest.raises(ValueError, match=match):
        cartpole_study.CartPoleStudy(**changes)


def test_q7_sensitivity_columns_never_share_a_seed():
    base = ours_config()
    cells = cartpole_study.sensitivity_configs(
        base, [(1, 1, 4, 4), (1, 3, 4, 4)], [Constant(0.2), Constant(0.5)], range(20), 60, 100
    )
    for row in cells:
        assert not set(row[0].seeds) & set(row[1].seeds)
        assert all(c.stop_when_solved and c.eval_episodes == 0 for c in row)
    with pytest.raises(ValueError, match="seeds must lie below column_seed_stride.*overlap"):
        cartpole_study.sensitivity_configs(base, [(1, 1, 4, 4)], [Constant(0.2)], range(20), 60, 15)
    with pytest.raises(ValueError, match="alpha_options"):
        cartpole_study.sensitivity_configs(base, [(1, 1, 4, 4)], [0.2], range(5), 60, 100)


def test_q7_sensitivity_summary_counts_each_cell():
    cells = cartpole_study.sensitivity_configs(
        ours_config(), [(1, 3, 4, 4)], [Constant(0.5), Constant(0.05)], range(3), 150, 10
    )
    trained = [run_local(row) for row in cells]
    out = cartpole_study.sensitivity_summary(cells, trained)
    for j, res in enumerate(trained[0]):
        eps = [
            cartpole_stats.first_reaching(np.convolve(s.frames, np.ones(100), "valid"), 47_500)
            for s in res.seeds
        ]
        want = [None if e is None else e + 99 for e in eps]
        assert out["episodes_to_solve"][0][j] == want
        assert out["n_solved"][0][j] == sum(w is not None for w in want)
    assert out["n_cells"] == 2 and out["n_seeds"] == 3


def test_q7_a_collapse_is_a_trailing_mean_falling_to_half_its_peak():
    up = [300] * 150
    fall = up + [50] * 120 + [400] * 200  # the 100-episode mean goes 300 -> 50 -> 400
    dip = up + [200] * 120  # 300 -> 200: a fall of a third only
    never = [100] * 300  # never reaches the bar
    out = cartpole_stats.collapses([fall, dip, never], [7, 8, 9], bar=200)
    assert out["collapsed_seeds"] == [7] and out["n_recovered"] == 1
    big = out["largest"]
    assert (big["seed"], big["peak"], big["trough"], big["final"]) == (7, 300.0, 50.0, 400.0)
    assert big["trough_episode"] == 250 and big["peak_episode"] == 100  # 151..250 all 50
    assert out["per_seed"][1]["trough"] == 200.0 and not out["per_seed"][1]["collapsed"]


def test_q7_curves_keep_every_seed_to_the_end():
    stopped = [10] * 50 + [500] * 100  # stops after 150 episodes, at a trailing mean of 500
    full = list(range(300))
    out = cartpole_stats.curves([stopped, full], budget=300, window=100)
    assert out["n_training"][:150] == [2] * 150 and out["n_training"][150:] == [1] * 150
    trail = cartpole_stats.trailing_mean(full, 100)
    assert_allclose(out["trailing_median"][200:], (500.0 + trail[200:]) / 2, rtol=1e-12)
    assert_allclose(out["frames_median"][149], (500 + 149) / 2)
    assert len(out["frames_q3"]) == 300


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
