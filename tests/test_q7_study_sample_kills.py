"""Q7(ii): the CartPole study's wiring, statistics and refusals, checked by hand.

Written against a random sample of mutants of ``bellman.experiments.cartpole_study`` that the
earlier Q7 tests let survive. Training is replaced by stand-ins that return hand-made results
(the trainers are tested elsewhere): what is checked is what the study asks to be trained
(every config of ``run``, each candidate of the search) and how it assembles and counts the
results; the statistics of ``run_stats`` and of a sensitivity grid are worked out by hand.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import bellman.experiments.cartpole as cp
from bellman.experiments import cartpole_study as cs
from bellman.learning.schedules import Constant
from helpers import raises_exactly as _raises

SMALL = cs.CartPoleStudy(
    seeds=(0, 1),
    scalar_seeds=(0,),
    eval_episodes=2,
    assignment_wide_seeds=(0, 1, 2),
    sensitivity_seeds=(0, 1),
    tuning_seeds=(1000, 1001),
)


def _result(config: cp.CartPoleConfig, frames_of, eval_of) -> cp.CartPoleResult:
    """A hand-made result: per seed the given frames and evaluation, episodes-to-solve derived."""
    seeds = []
    for seed in config.seeds:
        f = np.asarray(frames_of(seed), dtype=np.int64)
        k = cp.episodes_to_solve(f)
        steps = int(f[:k].sum()) if k is not None else None
        ev = np.asarray(eval_of(seed), dtype=np.int64)
        q = np.zeros((config.discretizer().n_states, 2))
        seeds.append(cp.SeedResult(seed, q, f, ev, k, steps))
    return cp.CartPoleResult(config, seeds)


# --- run_stats, by hand ------------------------------------------------------------------------


def test_run_stats_of_three_hand_made_seeds():
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=5, seeds=(7, 8, 9), eval_episodes=2)
    frames = {7: [5, 210, 80, 200, 300], 8: [250, 300, 100], 9: [10, 20]}
    evals = {7: [500, 500], 8: [200, 499], 9: [10, 300]}
    s = cs.run_stats(_result(config, frames.get, evals.get), 200)
    # Seed 7 first reaches 200 in episode 2 and keeps it from episode 4 (episode 3 has 80);
    # seed 8 reaches it at once but ends below it; seed 9 never reaches it.
    assert s["first_reaching_bar"] == [2, 1, None] and s["keeping_bar_from"] == [4, None, None]
    assert s["n_reaching_bar"] == 2 and s["n_keeping_bar"] == 1
    assert s["first_reaching_bar_median"] == 2.0  # sorted (1, 2, +inf)
    assert s["first_reaching_bar_worst"] is None  # a seed never reaches it
    assert s["keeping_bar_from_median"] is None  # sorted (4, +inf, +inf)
    # Evaluation minima 500, 200, 10: two meet the bar of 200, one lasts all 500 frames.
    assert s["seeds_meeting_bar"] == 2 and s["seeds_all_500"] == 1
    assert s["every_seed_meets_bar"] is False and s["failing_seeds"] == [9]
    assert s["eval_min"] == 10
    assert s["eval_median_of_seed_means"] == 349.5  # median of 500, 349.5, 155
    assert s["eval_mean"] == pytest.approx(2009 / 6)
    assert (s["n_seeds"], s["training_steps"], s["training_episodes"]) == (3, 795 + 650 + 30, 10)


def test_every_seed_keeping_the_bar_is_counted():
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=5, seeds=(1, 2), eval_episodes=1)
    frames = {1: [300, 300], 2: [100, 200]}
    s = cs.run_stats(_result(config, frames.get, lambda seed: [500]), 200)
    assert s["keeping_bar_from"] == [1, 2] and s["n_keeping_bar"] == 2
    assert s["keeping_bar_from_median"] == 1.5 and s["first_reaching_bar_worst"] == 2
    assert s["every_seed_meets_bar"] is True and s["failing_seeds"] == []


# --- the sensitivity grid's statistics, by hand ------------------------------------------------


def test_sensitivity_stats_of_a_hand_made_grid():
    sens = {
        "seeds": [0, 1, 2, 3, 4],
        "median_episodes": [[30.0, None, 25.0], [20.0, 20.0, 40.0]],
        "n_solved": [[5, 2, 4], [5, 5, 3]],
    }
    out = cs._sensitivity_stats(sens)
    # Cells where all 5 seeds solved: (0, 0), (1, 0), (1, 1). Smallest median 20 at (1, 0)
    # and (1, 1): the tie goes to the first cell in row-major order.
    assert out == {
        "cells_all_solved": 3,
        "n_cells": 6,
        "best_cell": [1, 0],
        "median_min": 20.0,
        "median_max": 40.0,
    }
    none_solved = {"seeds": [0, 1], "median_episodes": [[None, None]], "n_solved": [[0, 1]]}
    assert cs._sensitivity_stats(none_solved) == {"cells_all_solved": 0, "n_cells": 2}


# --- the path: each row named by its key, described by what it changes ------------------------


def test_every_path_row_is_named_by_its_key_and_says_what_it_changed():
    rows = cs.path_configs(SMALL)
    assert [key for key, _, _ in rows] == [
        "assignment",
        "no_epsilon",
        "optimistic",
        "constant_alpha",
        "no_position_bins",
        "mirror",
    ]
    for key, _, cfg in rows:
        assert cfg.name == key
    assert cs.assignment_config(SMALL).name == "assignment"
    what = {key: text for key, text, _ in rows}
    cfg = {key: c for key, _, c in rows}
    # Each description names the quantity the row changed, with the row's own value.
    assert cfg["no_epsilon"].epsilon == Constant(0.0)
    assert "no random actions" in what["no_epsilon"] and "epsilon = 0" in what["no_epsilon"]
    g = cfg["optimistic"].gamma
    assert cfg["optimistic"].q_init == 1 / (1 - g) and "Q0 = 1/(1-gamma)" in what["optimistic"]
    assert isinstance(cfg["constant_alpha"].alpha, Constant)
    assert "constant step size" in what["constant_alpha"]
    assert (
        cfg["no_position_bins"].bins[0] == 1 and "no cart-position bins" in what["no_position_bins"]
    )
    assert cfg["mirror"].mirror and "mirrored updates" in what["mirror"]


# --- the study's refusals, quoted in full --------------------------------------------------------


@pytest.mark.parametrize("name", ["eval_seed_base", "tuning_eval_seed_base"])
@pytest.mark.parametrize("value", [0, -3])
def test_an_evaluation_seed_base_below_one_is_refused(name, value):
    _raises(f"{name} must be an integer >= 1, got {value} (int)", cs.CartPoleStudy, **{name: value})


def test_tuning_resets_overlapping_the_study_s_evaluation_are_refused_in_full():
    # The study evaluates on resets 1_000_000 .. 1_000_099 (base 1e6, 100 episodes).
    want = (
        "the tuning seeds and tuning evaluation resets must be disjoint from the study's "
        "evaluation resets 1000000..1000099"
    )
    _raises(want, cs.CartPoleStudy, tuning_eval_seed_base=1_000_050)
    _raises(want, cs.CartPoleStudy, tuning_seeds=(5, 1_000_099))
    # Three episodes from 10: resets 10..12.
    _raises(
        "the tuning seeds and tuning evaluation resets must be disjoint from the study's "
        "evaluation resets 10..12",
        cs.CartPoleStudy,
        eval_seed_base=10,
        eval_episodes=3,
        tuning_seeds=(12,),
    )


# --- the search: one row per candidate, counted by hand -----------------------------------------


def test_search_assignment_reports_each_candidate_s_evaluation(monkeypatch):
    cands = cs.assignment_candidates(SMALL)
    calls = []

    def fake_run_batched(cfg, progress=True):
        k = int(cfg.name.split()[-1])
        calls.append((cfg, progress))
        # Candidate k: seed 1000's shortest evaluation 150 + 10 k, seed 1001's 195 + 10 k.
        low = {1000: 150 + 10 * k, 1001: 195 + 10 * k}
        return _result(cfg, lambda seed: [20], lambda seed: [500, low[seed]])

    monkeypatch.setattr(cs, "run_batched", fake_run_batched)
    rows = cs.search_assignment(SMALL, progress=False)
    assert [c for c, _ in calls] == cands and all(p is False for _, p in calls)
    assert len(rows) == len(cands) == 6
    for k, (row, cand) in enumerate(zip(rows, cands, strict=True)):
        mins = [150 + 10 * k, 195 + 10 * k]
        # The bar is 200: seed 1001 meets it from candidate 1 on, seed 1000 at candidate 5.
        meeting = int(k >= 1) + int(k >= 5)
        assert row == {
            "name": f"candidate {k}",
            "hyperparameters": cand.to_dict(),
            "seeds_meeting_bar": meeting,
            "eval_min_per_seed": mins,
        }


# --- run: what it asks to be trained, and how it puts the results together ----------------------


def _fake_run(monkeypatch):
    """Replace training by hand-made results; return the configs the study asked for."""
    asked: dict[str, list] = {"many": [], "scalar": []}

    def frames_for(config):
        # The i-th config asked for (from 0) trains 10 (i + 1) + seed + 1 frames per seed, so
        # a result can be traced back to its config.
        tag = 10 * (len(asked["many"]) + len(asked["scalar"]))
        return lambda seed: [tag + seed + 1]

    def fake_run_many(configs, progress=True, workers=1, meanwhile=None):
        out = []
        for c in configs:
            asked["many"].append(c)
            out.append(_result(c, frames_for(c), lambda seed, c=c: [200 + seed] * c.eval_episodes))
        if meanwhile is not None:
            meanwhile()
        return out

    def fake_scalar_run(config, progress=True):
        asked["scalar"].append(config)
        return _result(config, frames_for(config), lambda seed: [300] * config.eval_episodes)

    monkeypatch.setattr(cs, "run_many", fake_run_many)
    monkeypatch.setattr(cp, "run", fake_scalar_run)
    return asked


def test_run_trains_every_setup_of_the_study_and_assembles_their_results(monkeypatch):
    asked = _fake_run(monkeypatch)
    res = cs.run(SMALL, progress=False, workers=1)
    many = asked["many"]
    path = cs.path_configs(SMALL)
    ours = cs.study_ours(SMALL)
    # The first config is the path's first row on the wide seeds, then the rest of the path.
    assert many[0] == cp.CartPoleConfig(**{**cp._fields(path[0][2]), "seeds": (0, 1, 2)})
    assert many[1:6] == [cfg for _, _, cfg in path[1:]]
    assert many[6] == ours and many[7].mirror is False and many[7].name != ours.name
    assert many[7] == cs.study_ours(SMALL, mirror=False, name=many[7].name)
    assert [c.name for c in many[8:10]] == ["chan", "mutsch"]
    cells = many[10:]
    n = len(SMALL.sensitivity_bins) * len(SMALL.sensitivity_alpha)
    assert len(cells) == 2 * n
    # The first grid is our setup with the mirror, the second without it; only the
    # mirror, the name and what a cell replaces (bins, alpha, seeds, budget) differ.
    for grid, mirror in ((cells[:n], True), (cells[n:], False)):
        for cell in grid:
            assert cell.mirror is mirror and cell.name.startswith(f"ours, mirror={mirror} ")
            assert cell.n_episodes == SMALL.sensitivity_budget and cell.stop_when_solved
            for f in ("gamma", "epsilon", "q_init", "low", "high", "eval_seed_base"):
                assert getattr(cell, f) == getattr(ours, f)
    assert [c.seeds for c in asked["scalar"]] == [SMALL.scalar_seeds]
    assert asked["scalar"][0].mirror is True  # the cross-check is our setup

    # The path's first row is the wide run's agents of the study's seeds.
    assert [s.seed for s in res.assignment.seeds] == [0, 1]
    assert res.assignment.config == path[0][2] and res.path[0][2] is res.assignment
    assert [s.frames.tolist() for s in res.assignment_wide.seeds] == [[11], [12], [13]]
    assert [s.frames.tolist() for s in res.assignment.seeds] == [[11], [12]]
    assert [r.config for _, _, r in res.path[1:]] == many[1:6]
    assert res.ours.config == many[6] and res.ours_no_mirror.config == many[7]
    assert list(res.public) == ["chan", "mutsch"] and res.scalar.config == asked["scalar"][0]
    # Config i trained 10 (i + 1) + seed + 1 frames for each seed of a cell (two seeds, column
    # j's shifted by j strides); the cells are configs 10 .. 10 + 2 n - 1, row by row.
    for key, first in (("mirror", 10), ("no_mirror", 10 + n)):
        want = [
            20 * (first + j + 1) + sum(s + 1 for s in cells[first - 10 + j].seeds) for j in range(n)
        ]
        got = [v for row in res.sensitivity[key]["training_steps"] for v in row]
        assert got == want


def test_study_result_labels_each_public_setup_with_its_source(monkeypatch):
    _fake_run(monkeypatch)
    res = cs.run(SMALL, progress=False, workers=1)
    out = res.to_dict()
    assert out["public"]["chan"]["source"] == cs.CHAN
    assert out["public"]["mutsch"]["source"] == cs.MUTSCH
    assert out["public_order"] == ["chan", "mutsch"]
    assert out["study"]["n_candidates"] == len(cs.assignment_candidates(SMALL))
    # Two sources for two setups: a different number of setups cannot be labelled, so it is
    # refused rather than silently cut to the shorter list.
    only_chan = dataclasses.replace(res, public={"chan": res.public["chan"]})
    with pytest.raises(ValueError, match=r"zip\(\) argument 2 is longer than argument 1"):
        only_chan.to_dict()
