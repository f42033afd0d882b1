"""Q7(ii): the study's setups: the path from the assignment's to ours, and the public ones."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman.experiments import cartpole_setups, cartpole_study
from bellman.experiments.cartpole import ours_config
from bellman.experiments.cartpole_setups import PATH_STEPS


def test_q7_the_path_changes_one_step_at_a_time_and_ends_in_ours(search_record):
    study = cartpole_study.CartPoleStudy()
    a = cartpole_setups.assignment_config(search_record, study.seeds, study.eval_seed_base)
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


def test_q7_assignment_setup_refuses_a_record_that_names_another_candidate(search_record):
    study = cartpole_study.CartPoleStudy()
    record = {**search_record, "chosen": search_record["chosen"] - 1}
    with pytest.raises(ValueError, match="record must name the candidate its rule chooses"):
        cartpole_setups.assignment_config(record, study.seeds, study.eval_seed_base)


@given(v=st.floats(-10, 10, allow_nan=False), n=st.integers(1, 12))
def test_q7_public_rounding_buckets_are_an_equal_width_grid(v, n):
    lo, hi = -2.0, 3.0
    bucket = min(n - 1, max(0, round((n - 1) * (v - lo) / (hi - lo))))  # their formula
    low, high = cartpole_setups.rounding_bounds((1, 1, n, 1), (0, 0, lo, 0), (0, 0, hi, 0))
    assert (low[::3], high[::3]) == ((0.0, 0.0), (0.0, 0.0))  # one bin: left as it is
    if n == 1:
        assert (low[2], high[2]) == (lo, hi)
        return
    assert_allclose((high[2] - low[2]) / n, (hi - lo) / (n - 1), rtol=1e-12)  # end bins too
    edges = np.linspace(low[2], high[2], n + 1)[1:-1]
    if np.min(np.abs(edges - v)) > 1e-9:  # off an edge (where round goes to even)
        assert int(np.searchsorted(edges, v, side="right")) == bucket


def test_q7_rounding_bounds_refuses_bounds_of_another_length_than_bins():
    for low, high in [((0, 0, 0), (1, 1, 1, 1)), ((0, 0, 0, 0), (1, 1, 1))]:
        with pytest.raises(ValueError, match="shorter|longer"):
            cartpole_setups.rounding_bounds((1, 1, 6, 3), low, high)


PUBLIC = {
    "chan": (cartpole_setups.chan_config, (1, 1, 6, 3)),
    "mutsch": (cartpole_setups.mutsch_config, (1, 1, 6, 12)),
}
CLIPS = (4.8, 0.5, 2 * math.radians(12), math.radians(50))  # x, x_dot, theta, theta_dot


@pytest.mark.parametrize("setup", PUBLIC)
@given(obs=st.lists(st.floats(-6, 6, width=32), min_size=4, max_size=4))
def test_q7_public_setups_bucket_each_variable_by_their_rounding(setup, obs):
    make, bins = PUBLIC[setup]
    config = make()
    scaled = [(n - 1) * (v + c) / (2 * c) for n, v, c in zip(bins, obs, CLIPS, strict=True)]
    if all(abs(x - math.floor(x) - 0.5) > 1e-4 for x in scaled):  # off an edge
        idx = [min(n - 1, max(0, round(x))) for n, x in zip(bins, scaled, strict=True)]
        assert config.discretizer()(obs) == np.ravel_multi_index(idx, bins)


DECAYS = {  # (alpha floor, alpha start, epsilon floor, epsilon start), as their docstrings say
    "chan": (0.1, 0.5, 0.01, 1.0),
    "mutsch": (0.1, 1.0, 0.1, 1.0),
}


@pytest.mark.parametrize("setup", PUBLIC)
def test_q7_public_setups_decay_by_log10_of_episodes_over_25(setup):
    config = PUBLIC[setup][0]()
    a_lo, a_hi, e_lo, e_hi = DECAYS[setup]
    for t in (0, 24, 25, 40, 100, 249, 1000):
        raw = 1 - math.log10((t + 1) / 25)
        assert_allclose(config.alpha(t), max(a_lo, min(a_hi, raw)), rtol=1e-12)
        assert_allclose(config.epsilon(t), max(e_lo, min(e_hi, raw)), rtol=1e-12)


@pytest.mark.parametrize("setup", PUBLIC)
@pytest.mark.parametrize("field", ["mirror", "q_init"])
def test_q7_public_setups_start_at_zero_unmirrored_whatever_the_overrides(setup, field):
    make = PUBLIC[setup][0]
    assert (make().q_init, make().mirror) == (0.0, False)
    with pytest.raises(TypeError, match=field):
        make(**{field: {"mirror": True, "q_init": 1.0}[field]})


def test_q7_every_path_row_is_a_config_named_by_its_key(search_record):
    study = cartpole_study.CartPoleStudy()
    a = cartpole_setups.assignment_config(search_record, study.seeds, study.eval_seed_base)
    rows = cartpole_setups.path_configs(a, ours_config(seeds=study.seeds), 700)
    assert [c.name for _, _, c in rows] == [key for key, _, _ in rows]
