"""Q5--Q6 study (bellman.experiments.optimal_gridworld) on boards and settings unlike the default.

Written for the mutants of ``bellman.experiments.optimal_gridworld``: the shortest-path closed
form is compared with value iteration (an independent route) on a second board, in both
readings and at several discounts; a trajectory is stepped by hand; the record's entries are
checked against the configuration that asked for them; the refusals are matched in full.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.envs.gridworld import Gridworld
from bellman.experiments.optimal_gridworld import (
    OptimalGridworldConfig,
    closed_form_values,
    draw_starts,
    optimal_trajectory,
    run,
    vi_errors,
)
from bellman.planning import value_iteration
from helpers import raises_exactly as _raises

G = 0.9
V_A = 10.0 / (1.0 - G**5)


def _board(interpretation: str) -> Gridworld:
    return Gridworld(size=4, a=(1, 2), a_prime=(3, 2), b=(3, 0), b_prime=(0, 0),
                     reward_a=6.0, reward_b=4.0, interpretation=interpretation)  # fmt: skip


@pytest.mark.parametrize("gamma", [0.0, 0.3, 0.8, 0.97])
@pytest.mark.parametrize("interpretation", ["in", "enter"])
def test_q6_closed_form_equals_value_iteration_on_another_board(gamma, interpretation):
    world = _board(interpretation)
    cf = closed_form_values(world, gamma)
    vi = value_iteration(world.to_mdp(gamma), tol=1e-12)
    assert cf.values.shape == (4, 4)
    assert_allclose(cf.values, world.grid(vi.values), rtol=0, atol=1e-9)
    # each W_T is R_T + gamma v*(T')
    assert_allclose(cf.worth["A"], 6.0 + gamma * cf.values[3, 2], rtol=1e-12)
    assert_allclose(cf.worth["B"], 4.0 + gamma * cf.values[0, 0], rtol=1e-12)
    assert set(cf.target.values()) <= {"A", "B"}
    # value_via is the worth of heading for each cell; v* is the better of the two
    if world.interpretation == "enter":
        best = np.maximum(cf.value_via["A"], cf.value_via["B"])
        assert_allclose(best, cf.values, rtol=0, atol=1e-12)


def test_q6_closed_form_step_counts_on_another_board():
    main = closed_form_values(_board("in"), 0.8)
    # main reading: walk to A = (1, 2), then act once; B = (3, 0) cannot head elsewhere
    assert main.steps_to["A"][1, 2] == 1 and main.steps_to["A"][3, 3] == 4
    assert main.steps_to["A"][0, 0] == 4 and main.steps_to["A"][3, 0] == -1
    assert main.steps_to["B"][3, 0] == 1 and main.steps_to["B"][0, 0] == 4
    assert main.steps_to["B"][1, 2] == -1
    # A' = (3, 2) -> A: 2 moves + 1; B' = (0, 0) -> B: 3 moves + 1
    assert main.steps == {"A'->A": 3, "A'->B": 3, "B'->A": 4, "B'->B": 4}
    alt = closed_form_values(_board("enter"), 0.8)
    assert alt.steps_to["A"][3, 2] == 2 and alt.steps_to["A"][1, 2] == 2
    assert alt.steps_to["B"][0, 0] == 3 and alt.steps_to["B"][3, 0] == 2


def test_q6_closed_form_refuses_a_prime_on_a_special_cell():
    world = Gridworld(a_prime=(0, 3))  # A' is B
    _raises("the closed form needs A' and B' to be ordinary cells", closed_form_values, world, G)


# --- trajectories, starts, error curves --------------------------------------------------------


def test_q6_trajectory_by_hand():
    world = Gridworld()
    vi = value_iteration(world.to_mdp(G), tol=1e-12)
    mask = vi.policy
    t = optimal_trajectory(world, mask, vi.values, G, (0, 1), 3)
    # in A every action is optimal (all jump): north; then north twice from A' = (4, 1)
    assert t.start == (0, 1) and t.cells == [(0, 1), (4, 1), (3, 1), (2, 1)]
    assert t.actions == ["north", "north", "north"] and t.rewards == [10.0, 0.0, 0.0]
    assert t.discounted_return == 10.0
    assert_allclose(t.bootstrapped_return, 10.0 + G**3 * G**2 * V_A, rtol=1e-10)
    assert_allclose(t.bootstrapped_return, V_A, rtol=1e-10)
    d = t.as_dict()
    assert d == {
        "start": [0, 1], "cells": [[0, 1], [4, 1], [3, 1], [2, 1]],
        "actions": ["north", "north", "north"], "rewards": [10.0, 0.0, 0.0],
        "discounted_return": 10.0, "bootstrapped_return": t.bootstrapped_return,
    }  # fmt: skip
    zero = optimal_trajectory(world, mask, world.grid(vi.values), G, (4, 4), 0)
    assert zero.cells == [(4, 4)] and zero.rewards == [] and zero.discounted_return == 0.0
    assert_allclose(zero.bootstrapped_return, G**7 * V_A, rtol=1e-10)
    _raises("v_star must hold 25 values, got 24", optimal_trajectory, world, mask,
            vi.values[:24], G, (0, 0), 2)  # fmt: skip
    _raises("world must be a Gridworld, got 'w' (str)", optimal_trajectory, "w", mask,
            vi.values, G, (0, 0), 2)  # fmt: skip
    with pytest.raises(ValueError, match="^horizon must"):
        optimal_trajectory(world, mask, vi.values, G, (0, 0), -1)
    with pytest.raises(ValueError, match="^start must"):
        optimal_trajectory(world, mask, vi.values, G, (5, 0), 1)


def test_q6_draw_starts_are_the_documented_draw():
    starts = draw_starts(36, 6, 7, 5)
    cells = np.random.default_rng(5).choice(36, size=7, replace=False)
    assert starts == [(int(s) // 6, int(s) % 6) for s in cells]
    assert len(set(starts)) == 7 and all(type(x) is int for c in starts for x in c)
    assert draw_starts(25, 5, 0, 1) == []
    assert sorted(draw_starts(4, 2, 4, 3)) == [(0, 0), (0, 1), (1, 0), (1, 1)]


def test_q6_vi_errors_from_zero():
    world = Gridworld()
    errors, residuals = vi_errors(world, 0.5, 1e-9, 10_000)
    assert errors.size == residuals.size + 1
    v = value_iteration(world.to_mdp(0.5), tol=1e-13).values
    assert_allclose(errors[0], np.max(np.abs(v)), rtol=1e-12)
    assert np.all(errors[1:] <= 0.5 * errors[:-1] + 1e-12)  # a gamma-contraction
    assert errors[-1] <= 1e-9
    _raises("world must be a Gridworld, got 3 (int)", vi_errors, 3, 0.5, 1e-9, 10)


# --- the run and its record ----------------------------------------------------------------------


def test_q6_config_edges_and_messages():
    cfg = OptimalGridworldConfig(gamma=np.float64(0.5), bound_gammas=[0.3], tol=np.float32(1e-6),
                                 max_iter=np.int64(50), interpretations=["in"],
                                 n_starts=np.int64(25), horizon=np.int8(1), seed=0)  # fmt: skip
    assert (cfg.gamma, cfg.bound_gammas, cfg.max_iter, cfg.n_starts, cfg.horizon, cfg.seed) == (
        0.5, (0.3,), 50, 25, 1, 0,
    )  # fmt: skip
    assert cfg.interpretations == ("in",) and type(cfg.horizon) is int
    for name, kind in [("gamma", float), ("bound_gammas", tuple), ("tol", float),
                       ("max_iter", int), ("n_starts", int), ("seed", int)]:  # fmt: skip
        assert type(getattr(cfg, name)) is kind, name
    assert OptimalGridworldConfig(max_iter=1, seed=np.int64(3)).max_iter == 1
    assert type(OptimalGridworldConfig(seed=np.int64(3)).seed) is int
    with pytest.raises(ValueError, match=r"^bound_gammas\[1\] must"):
        OptimalGridworldConfig(bound_gammas=(0.5, -0.5))
    for name, bad in (("tol", -1.0), ("max_iter", 0), ("seed", -1), ("n_starts", 26)):
        with pytest.raises(ValueError, match=f"^{name} must"):
            OptimalGridworldConfig(**{name: bad})
    _raises("interpretations must be a tuple of 'in' and 'enter', got 5 (int)",
            OptimalGridworldConfig, interpretations=5)  # fmt: skip
    assert OptimalGridworldConfig(n_starts=1).n_starts == 1
    for bad in (0, -3, 1.5, True, "2"):
        _raises(f"horizon must be a positive integer, got {bad!r} ({type(bad).__name__})",
                OptimalGridworldConfig, horizon=bad)  # fmt: skip
    _raises("interpretations must start with the main one 'in', got ('enter', 'in')",
            OptimalGridworldConfig, interpretations=("enter", "in"))  # fmt: skip
    _raises("interpretations must start with the main one 'in', got ()",
            OptimalGridworldConfig, interpretations=())  # fmt: skip
    _raises("interpretations must not repeat a value, got ('in', 'in')",
            OptimalGridworldConfig, interpretations=("in", "in"))  # fmt: skip
    _raises("interpretations must be a tuple of 'in' and 'enter', got 'in' (str)",
            OptimalGridworldConfig, interpretations="in")  # fmt: skip
    _raises("interpretations[1] must be one of 'in', 'enter', got 'on' (str)",
            OptimalGridworldConfig, interpretations=("in", "on"))  # fmt: skip
    _raises("config must be an OptimalGridworldConfig, got 4 (int)", run, 4)


@pytest.fixture
def main_only():
    return run(OptimalGridworldConfig(gamma=0.8, bound_gammas=(0.5,), n_starts=3, horizon=5,
                                      seed=7, interpretations=("in",)))  # fmt: skip


def test_q6_record_of_a_main_reading_run(main_only):
    res = main_only
    frag = res.fragment()
    assert "v_star_enter" not in frag and "trajectories_enter" not in frag
    assert list(res.solved) == ["in"]
    world = Gridworld()
    v = value_iteration(world.to_mdp(0.8), tol=1e-12).values
    assert_allclose(frag["v_star"], world.grid(v), rtol=0, atol=1e-9)
    assert frag["v_star_gamma"] == 0.8 and frag["vi_tol"] == 1e-10
    assert frag["trajectory_seed"] == 7 and frag["trajectory_horizon"] == 5
    starts = draw_starts(25, 5, 3, 7)
    assert res.starts == starts
    assert [t["start"] for t in frag["trajectories"]] == [list(s) for s in starts]
    assert all(len(t["rewards"]) == 5 for t in frag["trajectories"])
    # the error curves are at 0.5 and the main 0.8, keyed by repr
    assert list(frag["vi_errors_by_gamma"]) == ["0.5", "0.8"]
    assert frag["vi_errors"] is res.vi_errors_by_gamma[0.8]
    for g in (0.5, 0.8):
        e, r = res.vi_errors_by_gamma[g], res.vi_residuals_by_gamma[g]
        assert frag["vi_iterations_by_gamma"][repr(g)] == r.size == e.size - 1
        assert frag["vi_final_error_by_gamma"][repr(g)] == e[-1] <= 1e-10
        assert frag["vi_residuals_by_gamma"][repr(g)] is r
    main = res.solved["in"]
    assert frag["vi_iterations"] == main.vi.iterations and frag["pi_iterations"] >= 1
    assert frag["vi_residuals"] is main.vi.residuals
    assert 0.0 <= frag["vi_pi_max_diff"] <= 1e-9
    cf = frag["closed_forms"]["in"]
    assert list(frag["closed_forms"]) == ["in"]
    assert cf["max_abs_diff"] <= 1e-9 and list(cf["max_abs_diff_by_gamma"]) == ["0.5", "0.8"]
    assert list(cf["target_by_gamma"]) == ["0.5", "0.8"]
    assert_allclose(cf["v_star"], frag["v_star"], rtol=0, atol=1e-9)
    # value_via: -1 where a special cell cannot be headed for (B cannot head for A)
    assert cf["value_via"]["A"][0, 3] == -1.0 and np.all(np.isfinite(cf["value_via"]["B"]))
    assert cf["steps"] == closed_form_values(world, 0.8).steps
    # policy names: every optimal action, ties kept (all four in A and B)
    assert frag["policy_star"][0][1] == ["north", "south", "east", "west"]
    assert frag["policy_star"][4][1] == ["north"]
