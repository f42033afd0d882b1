"""Q7(ii): the study's fields and its sensitivity grid."""

from __future__ import annotations

import numpy as np
import pytest

from bellman import schema
from bellman.experiments import cartpole_stats, cartpole_study
from bellman.experiments.cartpole import ours_config
from bellman.experiments.cartpole_workers import run_local
from bellman.learning.schedules import Constant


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
