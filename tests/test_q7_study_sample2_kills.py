"""Q7(ii): the CartPole study's path, its row labels and what each step changed, by hand.

Written against a second random sample of mutants of ``bellman.experiments.cartpole_study``
that the earlier Q7 tests let survive: the labels the report's path table prints, quoted in
full, and every entry of a step's ``change`` worked out by hand from two hand-made rows.
"""

from __future__ import annotations

import numpy as np
import pytest

import bellman.experiments.cartpole as cp
from bellman.experiments import cartpole_study as cs
from test_q7_study_sample_kills import SMALL


def test_the_path_rows_carry_the_labels_the_report_prints():
    # The report's path table prints each row's label (the first as it is, the others after
    # "+ "): the steps of path_configs's docstring, each saying what it changed.
    rows = cs.path_configs(SMALL)
    assert [(key, what) for key, what, _ in rows] == [
        ("assignment", "the assignment's setup"),
        ("no_epsilon", "no random actions (epsilon = 0)"),
        ("optimistic", "optimistic start Q0 = 1/(1-gamma)"),
        ("constant_alpha", "constant step size"),
        ("no_position_bins", "no cart-position bins"),
        ("mirror", "mirrored updates (uses CartPole's symmetry)"),
    ]
    optimistic = rows[2][2]
    assert optimistic.q_init == pytest.approx(1 / (1 - optimistic.gamma))


def _row(name, frames, ev):
    """A hand-made result of seeds 0 and 1 with the same training frames and evaluation."""
    config = cp.CartPoleConfig(
        bins=(1, 1, 2, 2), n_episodes=200, seeds=(0, 1), eval_episodes=len(ev), name=name
    )
    seeds = []
    for s in config.seeds:
        f = np.asarray(frames, dtype=np.int64)
        k = cp.episodes_to_solve(f)
        steps = int(f[:k].sum()) if k is not None else None
        e = np.asarray(ev, dtype=np.int64)
        seeds.append(cp.SeedResult(s, np.zeros((4, 2)), f, e, k, steps))
    return cp.CartPoleResult(config, seeds)


def test_each_path_step_records_what_it_changed_worked_by_hand():
    # Row "a": 20 episodes of 100 frames then 100 of 500. The window of 100 episodes ending at
    # k (100 <= k <= 120) holds 120 - k of the 100s: sum 100 (120 - k) + 500 (k - 20) =
    # 2000 + 400 k >= 47500 first at k = 114 (47600; k = 113 gives 47200); steps to solve
    # 20 x 100 + 94 x 500 = 49000. The bar of 200 frames is first reached in episode 21.
    # Evaluation 150 frames: below the bar.
    # Row "b": 100 episodes of 475 frames: solved at k = 100 (mean exactly 475), steps 47500,
    # the bar reached in episode 1; evaluation 500 frames: meets the bar, lasts all 500.
    a = _row("a", [100] * 20 + [500] * 100, [150])
    b = _row("b", [475] * 100, [500])
    out = cs._path_dict([("a", "first", a), ("b", "second", b)], 200)
    assert out["order"] == ["a", "b"]
    first, second = out["rows"]
    assert "change" not in first
    assert (first["key"], first["what"], second["key"], second["what"]) == (
        "a",
        "first",
        "b",
        "second",
    )
    assert first["episodes_to_solve"] == [114, 114] and second["episodes_to_solve"] == [100, 100]
    assert first["summary"]["steps_median"] == 49000.0
    assert second["summary"]["steps_median"] == 47500.0
    assert second["change"] == {
        "seeds_meeting_bar": 2,  # 0 -> 2 seeds
        "seeds_all_500": 2,  # 0 -> 2
        "n_solved": 0,  # 2 -> 2
        "solve_median_ratio": pytest.approx(114 / 100),
        "steps_median_ratio": pytest.approx(49000 / 47500),
        "first_reaching_bar_median_ratio": pytest.approx(21.0),
    }
    assert second["hyperparameters"]["name"] == "b"
