"""Q7(ii): the study's fields and its sensitivity grid."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from bellman import schema
from bellman.experiments import cartpole_search, cartpole_stats, cartpole_study
from bellman.experiments.cartpole import ours_config
from bellman.experiments.cartpole_workers import run_local
from bellman.learning.schedules import Constant, LinearDecay


@pytest.fixture(scope="module")
def small_study():
    """A whole study run on one seed with tiny budgets (the assignment's at its own)."""
    study = cartpole_study.CartPoleStudy(
        seeds=(0,), eval_episodes=1, path_budget=1, ours_episodes=2, public_budget=1,
        sensitivity_seeds=(0,), sensitivity_budget=1, recheck=False, workers=1,
    )  # fmt: skip
    return cartpole_study.run(study)


@pytest.mark.parametrize(
    "changes, match",
    [
        (dict(seeds=(3, 1050)), "seeds must not meet the search's tuning seeds"),
        (dict(eval_seed_base=2_000_050), "eval_seed_base.*apart from the search's"),
        (dict(eval_seed_base=2**32), "eval_seed_base"),
        (dict(sensitivity_seeds=(1, 1)), "sensitivity_seeds.*repeat"),
        (dict(path_budget=0), "path_budget"),
        (dict(workers=0), "workers"),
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
    with pytest.raises(ValueError, match=r"seeds\[0\].*>= 0"):  # refused as negative, first
        cartpole_study.sensitivity_configs(base, [(1, 1, 4, 4)], [Constant(0.2)], [-1, 20], 60, 15)
    with pytest.raises(ValueError, match="alpha_options"):
        cartpole_study.sensitivity_configs(base, [(1, 1, 4, 4)], [0.2], range(5), 60, 100)


@pytest.mark.parametrize(
    "bins, match",
    [("1144", "^bins_options must be a sequence"), ([], "^bins_options must be a non-empty")],
)
def test_q7_sensitivity_grid_refuses_bad_bins_options_by_name(bins, match):
    with pytest.raises(ValueError, match=match):
        cartpole_study.sensitivity_configs(ours_config(), bins, [Constant(0.2)], range(5), 60, 100)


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
    for key in out:  # each as results.json declares it
        schema.read(
            {"cartpole": {"sensitivity": {"mirror": out}}}, f"cartpole.sensitivity.mirror.{key}"
        )


def test_q7_study_section_keys_are_the_results_schemas(small_study, undeclared):
    out = small_study.to_dict()
    assert undeclared(out, "cartpole") == []
    for key in schema.contract_keys():
        if key.startswith("cartpole."):
            assert key.split(".", 1)[1] in out


def _last_change(schedule, n):
    """The episode from which ``schedule`` stays where it is (0: it never moves)."""
    moves = np.flatnonzero(np.diff(schedule(np.arange(n + 1))))
    return int(moves[-1]) + 1 if moves.size else 0


def test_q7_decay_episodes_is_where_the_assignments_schedules_stop_moving(small_study):
    config = small_study.assignment.config
    a = small_study.to_dict()["assignment_setup"]
    n = config.n_episodes
    want = max(_last_change(config.alpha, n), _last_change(config.epsilon, n))
    assert a["decay_episodes"] == want
    assert a["decay_episodes"] > 0
    (fixed,) = run_local([ours_config(n_episodes=3, seeds=(0,), eval_episodes=1)])
    assert isinstance(fixed.config.alpha, Constant) and isinstance(fixed.config.epsilon, Constant)
    a = dataclasses.replace(small_study, assignment=fixed).to_dict()["assignment_setup"]
    assert (a["decay_episodes"], a["collapses_during_decay"]) == (0, 0)


def test_q7_decay_episodes_follows_whichever_schedule_moves_longest(small_study):
    config = small_study.assignment.config
    n = config.n_episodes
    slow, fixed = LinearDecay(start=0.5, end=0.1, steps=7), Constant(value=0.1)
    for alpha, epsilon in [(slow, fixed), (fixed, slow)]:
        run = dataclasses.replace(
            small_study.assignment, config=config.replace(alpha=alpha, epsilon=epsilon)
        )
        a = dataclasses.replace(small_study, assignment=run).to_dict()["assignment_setup"]
        assert a["decay_episodes"] == max(_last_change(alpha, n), _last_change(epsilon, n))


def test_q7_study_rechecks_the_candidate_its_search_record_chose(monkeypatch, search_record):
    class Batch(Exception):
        pass

    def run_many(configs, workers):
        raise Batch(configs)  # stop at the batch: which configs it holds is all this checks

    monkeypatch.setattr(cartpole_study, "run_many", run_many)
    chosen = cartpole_search.candidate_config(search_record["chosen"])
    for recheck in (True, False):
        with pytest.raises(Batch) as batch:
            cartpole_study.run(cartpole_study.CartPoleStudy(recheck=recheck, workers=1))
        configs = batch.value.args[0]
        assert (configs[0] == chosen) is recheck and configs.count(chosen) == recheck
    assert chosen.seeds == cartpole_search.TUNING_SEEDS


def test_q7_study_error_prints_the_evaluation_resets_it_would_use():
    study = cartpole_study.CartPoleStudy()
    base = 2_000_050
    with pytest.raises(ValueError, match="eval_seed_base") as info:
        cartpole_study.CartPoleStudy(eval_seed_base=base)
    first, last = map(int, re.search(r"resets (\d+)\.\.(\d+)", str(info.value)).groups())
    assert (first, last) == (base, base + study.eval_episodes - 1)
    first, last = map(int, re.search(r"search's (\d+)\.\.(\d+)", str(info.value)).groups())
    tune = cartpole_search.TUNING_EVAL_SEED_BASE
    assert (first, last) == (tune, tune + study.eval_episodes - 1)


def test_q7_study_entry_points_refuse_another_object_by_name():
    with pytest.raises(ValueError, match="^study must be a CartPoleStudy"):
        cartpole_study.run({"seeds": (0,)})
    with pytest.raises(ValueError, match="^base must be a CartPoleConfig"):
        cartpole_study.sensitivity_configs({}, [(1, 1, 4, 4)], [Constant(0.2)], range(5), 60, 100)


def test_q7_public_and_no_mirror_runs_are_written_without_their_frames(small_study):
    out = small_study.to_dict()
    assert "frames_per_episode" in out and "greedy_eval_frames" in out  # ours keeps them
    for run in [out["no_mirror"], *out["public"].values()]:
        assert "frames_per_episode" not in run and "greedy_eval_frames" not in run
        assert "stats" in run
