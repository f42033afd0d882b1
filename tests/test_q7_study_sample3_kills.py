"""Q7(ii): the CartPole study's JSON keys, its search's last candidate and the rounding grid.

Written against a third random sample of mutants of ``bellman.experiments.cartpole_study``
that the earlier Q7 tests let survive: the study's config in results.json under exactly the
keys the answer key lists, the ``no_mirror`` run without its per-episode frames (as the answer
key says), the search's last candidate being the assignment's setup the study runs (two
routes to one config), and ``rounding_bounds`` refusing lists of unequal lengths.
"""

from __future__ import annotations

import pytest

from bellman.experiments import cartpole_study as cs
from test_q7_study_sample_kills import SMALL, _fake_run

#: docs/answer-key.md, the ``study`` entry of the ``cartpole`` section (before n_candidates,
#: which StudyResult.to_dict adds).
STUDY_KEYS = [
    "seeds",
    "scalar_seeds",
    "eval_episodes",
    "eval_seed_base",
    "bar_frames",
    "path_budget",
    "ours_episodes",
    "public_budget",
    "sensitivity_seeds",
    "sensitivity_budget",
    "assignment_wide_seeds",
    "tuning_seeds",
    "tuning_eval_seed_base",
]


def test_the_study_s_config_is_recorded_under_the_answer_key_s_names():
    # Every number distinct, so a value stored under another field's name would show.
    study = cs.CartPoleStudy(
        seeds=(3, 4),
        scalar_seeds=(3,),
        eval_episodes=6,
        eval_seed_base=5000,
        bar_frames=190,
        path_budget=700,
        ours_episodes=37,
        public_budget=41,
        sensitivity_seeds=(8, 9),
        sensitivity_budget=43,
        assignment_wide_seeds=(3, 4, 11),
        tuning_seeds=(1000, 1001),
        tuning_eval_seed_base=9000,
    )
    out = study.to_dict()
    assert sorted(out) == sorted(STUDY_KEYS)
    for key in STUDY_KEYS:
        value = getattr(study, key)
        assert out[key] == (list(value) if isinstance(value, tuple) else value), key
    assert out["ours_episodes"] == 37


def test_the_no_mirror_run_is_recorded_without_its_frames(monkeypatch):
    # docs/answer-key.md: `no_mirror` is a "run without frames_per_episode,
    # greedy_eval_frames"; the headline run beside it keeps both.
    _fake_run(monkeypatch)
    out = cs.run(SMALL, progress=False, workers=1).to_dict()
    for key in ("frames_per_episode", "greedy_eval_frames"):
        assert key not in out["no_mirror"]
        assert key in out and key in out["assignment_setup"]
    assert "summary" in out["no_mirror"] and "stats" in out["no_mirror"]


def test_the_search_s_last_candidate_is_the_assignment_s_setup():
    # assignment_candidates: the last "trains each seed until it meets CartPole-v1's solved
    # bar (at most study.path_budget episodes) ... and the one the study uses", i.e.
    # assignment_config's setup; only the seeds and evaluation resets (the tuning ones) and the
    # name differ.
    last = cs.assignment_candidates(SMALL)[-1]
    used = cs.assignment_config(SMALL)
    for f in ("bins", "low", "high", "gamma", "alpha", "epsilon", "q_init", "mirror"):
        assert getattr(last, f) == getattr(used, f), f
    assert last.n_episodes == used.n_episodes == SMALL.path_budget
    assert last.stop_when_solved and used.stop_when_solved
    assert last.seeds == SMALL.tuning_seeds
    assert last.eval_seed_base == SMALL.tuning_eval_seed_base


@pytest.mark.parametrize(
    ("bins", "low", "high"),
    [
        ((3, 3), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),  # bounds for a third variable
        ((3, 3, 3), (0.0, 0.0), (1.0, 1.0, 1.0)),  # a variable without its lower bound
        ((3, 3, 3), (0.0, 0.0, 0.0), (1.0, 1.0)),  # ... or without its upper one
    ],
)
def test_rounding_bounds_refuses_bins_and_bounds_of_unequal_lengths(bins, low, high):
    # One (n, lo, hi) per variable: bounds cut to the shortest list would silently drop one.
    with pytest.raises(ValueError, match=r"^zip\(\) argument \d is (shorter|longer) than"):
        cs.rounding_bounds(bins, low, high)
