"""Q7(ii): the CartPole study config -- its setups, the path, the statistics it derives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.experiments import cartpole_study as cs
from bellman.experiments.cartpole import CartPoleConfig

STUDY = cs.CartPoleStudy()


def _chan_bucket(value: float, n: int, lo: float, hi: float) -> int:
    """Chan's and Mütsch's published bucketing rule, written as they state it."""
    if n == 1:
        return 0
    if value <= lo:
        return 0
    if value >= hi:
        return n - 1
    width = hi - lo
    return int(round((n - 1) * value / width - (n - 1) * lo / width))


@pytest.mark.parametrize("make", [cs.chan_config, cs.mutsch_config])
def test_public_setups_bucket_as_the_rounding_rule(make):
    cfg = make()
    disc = cfg.discretizer()
    lo = (-cs.OBS_X, -cs.PUBLIC_X_DOT, -cs.OBS_THETA, -cs.PUBLIC_THETA_DOT)
    hi = (cs.OBS_X, cs.PUBLIC_X_DOT, cs.OBS_THETA, cs.PUBLIC_THETA_DOT)
    rng = np.random.default_rng(3)
    obs = rng.uniform(-1.2, 1.2, size=(2000, 4)) * np.asarray(hi)
    for o in obs:
        idx = [_chan_bucket(o[i], cfg.bins[i], lo[i], hi[i]) for i in range(4)]
        assert disc(o) == int(np.ravel_multi_index(idx, cfg.bins))


def test_public_setups_are_the_published_hyperparameters():
    chan, mutsch = cs.chan_config(), cs.mutsch_config()
    assert chan.bins == (1, 1, 6, 3) and mutsch.bins == (1, 1, 6, 12)
    assert (chan.gamma, mutsch.gamma, chan.q_init, mutsch.q_init) == (0.99, 1.0, 0.0, 0.0)
    assert not chan.mirror and not mutsch.mirror
    t = np.arange(400)
    raw = 1.0 - np.log10((t + 1) / 25)
    assert_allclose(chan.alpha(t), np.maximum(0.1, np.minimum(0.5, raw)), rtol=0, atol=1e-15)
    assert_allclose(chan.epsilon(t), np.maximum(0.01, np.minimum(1.0, raw)), rtol=0, atol=1e-15)
    assert_allclose(mutsch.alpha(t), np.maximum(0.1, np.minimum(1.0, raw)), rtol=0, atol=1e-15)
    assert_allclose(mutsch.epsilon(t), mutsch.alpha(t), rtol=0, atol=0)


def test_assignment_setup_follows_the_assignment():
    a = cs.assignment_config(STUDY)
    assert a.q_init == 0.0 and not a.mirror
    assert a.bins[0] > 1 and a.bins[2] > 1  # cart position and pole angle binned
    assert a.epsilon(0) == 1.0
    floor = a.epsilon(cs.ASSIGNMENT_DECAY_EPISODES)
    assert math.isclose(floor, 0.1, abs_tol=1e-12) or math.isclose(floor, 0.01, abs_tol=1e-12)
    assert 1000 <= cs.ASSIGNMENT_DECAY_EPISODES <= 2000
    assert a.alpha(a.n_episodes - 1) < a.alpha(0)  # alpha decays
    assert a.seeds == STUDY.seeds and a.eval_seed_base == STUDY.eval_seed_base


def test_tuning_never_touches_the_evaluation_seeds():
    study_eval = set(range(STUDY.eval_seed_base, STUDY.eval_seed_base + STUDY.eval_episodes))
    for cand in cs.assignment_candidates(STUDY):
        assert not set(cand.eval_seeds()) & study_eval
        assert not set(cand.seeds) & set(STUDY.seeds)
    with pytest.raises(ValueError, match="disjoint"):
        cs.CartPoleStudy(tuning_eval_seed_base=STUDY.eval_seed_base + 5)


def _differences(a: CartPoleConfig, b: CartPoleConfig) -> set[str]:
    fields = ("bins", "low", "high", "gamma", "alpha", "epsilon", "q_init", "mirror")
    return {f for f in fields if getattr(a, f) != getattr(b, f)}


def test_the_path_changes_one_thing_at_a_time_and_ends_in_ours():
    rows = cs.path_configs(STUDY)
    assert rows[0][2] == cs.assignment_config(STUDY)
    ours = cs.study_ours(STUDY)
    assert not _differences(rows[-1][2], ours)
    assert rows[-1][2].n_episodes == rows[0][2].n_episodes and rows[-1][2].stop_when_solved
    expected = [{"epsilon"}, {"q_init"}, {"alpha"}, {"bins", "low", "high"}, {"mirror"}]
    pairs = zip(rows[:-1], rows[1:], strict=True)
    for ((_, _, before), (_, _, after)), want in zip(pairs, expected, strict=True):
        diff = _differences(before, after)
        assert diff and diff <= want  # the grid step may keep the bounds
        assert min(want) in diff or len(want) == 1
        assert after.seeds == before.seeds and after.eval_seeds() == before.eval_seeds()
    assert rows[-2][2].bins == rows[-1][2].bins and not rows[-2][2].mirror
    assert all(cfg.stop_when_solved and cfg.n_episodes == STUDY.path_budget for *_, cfg in rows)


def test_first_reaching_and_keeping_by_hand():
    f = [5, 210, 80, 200, 300]
    assert cs.first_reaching(f, 200) == 2
    assert cs.keeping_from(f, 200) == 4
    assert cs.keeping_from([200, 201], 200) == 1
    assert cs.keeping_from([300, 100], 200) is None
    assert cs.first_reaching([1, 2], 200) is None


def test_rounding_bounds_by_hand():
    low, high = cs.rounding_bounds((1, 1, 6, 3), (-4.8, -0.5, -1.0, -2.0), (4.8, 0.5, 1.0, 2.0))
    # 6 buckets on [-1, 1]: w = 2/5, half = 0.2; 3 buckets on [-2, 2]: w = 2, half = 1.
    assert_allclose(low, (-4.8, -0.5, -1.2, -3.0), rtol=0, atol=1e-15)
    assert_allclose(high, (4.8, 0.5, 1.2, 3.0), rtol=0, atol=1e-15)
    assert math.isclose(cs.PUBLIC_THETA_DOT, math.radians(50))


def test_study_refuses_bad_input_by_name():
    with pytest.raises(ValueError, match="path_budget"):
        cs.CartPoleStudy(path_budget=0)
    with pytest.raises(ValueError, match="seeds"):
        cs.CartPoleStudy(seeds=(1, 1))
    with pytest.raises(ValueError, match="workers"):
        cs.run(STUDY, progress=False, workers=0)


def test_a_tiny_study_runs_end_to_end_and_the_wide_run_holds_the_path_agents():
    # The whole study at toy budgets: the path's first row is the study's seeds of the
    # assignment's setup on the wide seeds, the very same agents; the assignment's setup
    # trained on its own for those seeds gives the same bits.
    from numpy.testing import assert_array_equal

    from bellman.experiments.cartpole_batched import run_batched

    tiny = cs.CartPoleStudy(
        seeds=(0, 1),
        scalar_seeds=(0,),
        eval_episodes=2,
        path_budget=3,
        ours_episodes=3,
        public_budget=3,
        sensitivity_seeds=(0,),
        sensitivity_budget=2,
        assignment_wide_seeds=(0, 1, 2),
    )
    res = cs.run(tiny, progress=False, workers=1)
    assert [s.seed for s in res.assignment_wide.seeds] == [0, 1, 2]
    assert res.path[0][2] is res.assignment
    alone = run_batched(cs.assignment_config(tiny), progress=False)
    wide_first = res.assignment_wide.seeds[:2]
    for mine, wide, own in zip(res.assignment.seeds, wide_first, alone.seeds, strict=True):
        for x in (wide, own):
            assert_array_equal(mine.q, x.q)
            assert_array_equal(mine.frames, x.frames)
            assert_array_equal(mine.eval_frames, x.eval_frames)
    d = res.to_dict()
    assert d["assignment_setup_wide"]["seeds"] == [0, 1, 2]
    assert "frames_per_episode" not in d["assignment_setup_wide"]
    assert d["study"]["assignment_wide_seeds"] == [0, 1, 2]


def test_the_wide_seeds_must_include_the_study_seeds():
    with pytest.raises(ValueError, match="assignment_wide_seeds"):
        cs.CartPoleStudy(seeds=(0, 1, 2), assignment_wide_seeds=(0, 1))
