"""Q6: the optimal gridworld, checked against closed forms derived by hand and the model itself.

Hand derivations (gamma = 0.9, main reading "in": any action IN A jumps to A' with +10):
from A' = (4, 1) the agent walks 4 moves north back to A = (0, 1) and acts once more, so the
cycle A -> A' -> ... -> A has 5 steps and one reward of 10: ``v*(A) = 10 / (1 - gamma^5)``.
B' = (2, 3) is also 4 moves from A, so from B the agent jumps to B' and then heads for A:
``v*(B) = 5 + gamma^5 v*(A)``. Alternate reading ("enter": moving INTO A jumps): from A' three
moves north reach (1, 1) and the fourth move enters A, so ``v*(A') = gamma^3 (10 + gamma v*(A'))``,
``v*(A') = 10 gamma^3 / (1 - gamma^4)``; from B' one move north and one into B:
``W_B = 5 + gamma^2 W_B``, ``v*(B') = gamma 5 / (1 - gamma^2)``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.experiments.optimal_gridworld import (
    OptimalGridworldConfig,
    closed_form_values,
    run,
)
from bellman.planning import policy_iteration
from bellman.plots.grid import trajectory_waypoints
from bellman.reporting.io import dumps_json
from bellman.reporting.sections import q6 as q6_section

G = 0.9


@pytest.fixture(scope="module")
def result():
    return run(OptimalGridworldConfig())


@pytest.fixture(scope="module")
def fragment(result):
    # Through JSON, exactly as the report and a grader read it.
    return json.loads(dumps_json(result.fragment()))


def test_q6_v_star_main_reading_matches_hand_closed_forms(fragment):
    v = np.asarray(fragment["v_star"])
    v_a = 10.0 / (1.0 - G**5)
    v_b = 5.0 + G**5 * v_a
    expected = {
        (0, 1): v_a,  # A
        (4, 1): G**4 * v_a,  # A': 4 moves north, then the jump
        (0, 3): v_b,  # B
        (2, 3): G**4 * v_a,  # B': 4 moves to A
        (0, 0): G * v_a,
        (0, 2): G * v_a,
        (0, 4): G * v_b,  # into B beats walking round B to A (5 moves + jump)
        (4, 0): G**5 * v_a,
        (4, 4): G**7 * v_a,  # 7 moves to A (via B: 5 moves, worth less)
    }
    for cell, value in expected.items():
        assert_allclose(v[cell], value, rtol=1e-9, atol=0, err_msg=str(cell))
    assert G * v_b > G**5 * v_a  # the reason (0, 4) heads west into B


def test_q6_v_star_alternate_reading_matches_hand_closed_forms(fragment):
    v = np.asarray(fragment["v_star_enter"])
    w_a = 10.0 / (1.0 - G**4)
    w_b = 5.0 / (1.0 - G**2)
    expected = {
        (4, 1): G**3 * w_a,  # A'
        (1, 1): w_a,  # one move from entering A
        (0, 0): w_a,
        (0, 1): G * w_a,  # in A itself: step out, then back in
        (2, 3): G * w_b,  # B' heads back to B: gamma 5/(1-gamma^2) > gamma^3 w_a
        (0, 4): w_b,
    }
    for cell, value in expected.items():
        assert_allclose(v[cell], value, rtol=1e-9, atol=0, err_msg=str(cell))
    assert G * w_b > G**3 * w_a


@pytest.mark.parametrize("gamma", [0.5, 0.9, 0.99])
@pytest.mark.parametrize("interpretation", ["in", "enter"])
def test_q6_shortest_path_closed_form_equals_v_star_everywhere(gamma, interpretation):
    world = Gridworld(interpretation=interpretation)
    closed = closed_form_values(world, gamma)
    v_star = world.grid(policy_iteration(world.to_mdp(gamma)).values)
    assert_allclose(closed.values, v_star, rtol=1e-10, atol=1e-10)


def test_q6_small_gamma_makes_b_prime_return_to_b():
    # gamma = 0.5: B' -> B (jump + 2 moves, 3 steps) is worth gamma^2 * 5/(1 - gamma^3) from B',
    # more than heading 4 moves to A: gamma^4 * 10/(1 - gamma^5).
    g = 0.5
    closed = closed_form_values(Gridworld(), g)
    assert closed.target == {"A": "A", "B": "B"}
    assert_allclose(closed.values[0, 3], 5.0 / (1.0 - g**3), rtol=1e-12, atol=0)
    assert_allclose(closed.values[0, 1], 10.0 / (1.0 - g**5), rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    ("interpretation", "v_key", "policy_key"),
    [("in", "v_star", "policy_star"), ("enter", "v_star_enter", "policy_star_enter")],
)
def test_q6_bellman_equality_for_every_optimal_action_at_every_cell(
    fragment, interpretation, v_key, policy_key
):
    world = Gridworld(interpretation=interpretation)
    v = np.asarray(fragment[v_key])
    policy = fragment[policy_key]
    for r in range(5):
        for c in range(5):
            assert policy[r][c], (r, c)
            for name in ACTIONS:
                (nr, nc), reward = world.step((r, c), name)
                q = reward + G * v[nr, nc]
                if name in policy[r][c]:
                    assert_allclose(q, v[r, c], rtol=1e-10, atol=1e-10, err_msg=f"{(r, c)} {name}")
                else:
                    assert q < v[r, c] - 1e-6, ((r, c), name)


def test_q6_ties_are_kept(fragment):
    # In A every action jumps, so all four are optimal; from (4, 0) north and east both start a
    # 5-move shortest path to A.
    assert fragment["policy_star"][0][1] == list(ACTIONS)
    assert fragment["policy_star"][4][0] == ["north", "east"]


def test_q6_q_star_is_consistent_with_v_star(fragment):
    world = Gridworld()
    q = np.asarray(fragment["q_star"])
    v = np.asarray(fragment["v_star"])
    assert q.shape == (25, 4)
    assert_allclose(q.max(axis=1), v.ravel(), rtol=1e-12, atol=1e-12)
    for s in range(25):
        for a, name in enumerate(ACTIONS):
            (nr, nc), reward = world.step(world.cell(s), name)
            assert_allclose(q[s, a], reward + G * v[nr, nc], rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize(
    ("interpretation", "traj_key", "v_key", "policy_key"),
    [
        ("in", "trajectories", "v_star", "policy_star"),
        ("enter", "trajectories_enter", "v_star_enter", "policy_star_enter"),
    ],
)
def test_q6_trajectories_follow_the_greedy_policy(
    fragment, interpretation, traj_key, v_key, policy_key
):
    world = Gridworld(interpretation=interpretation)
    v = np.asarray(fragment[v_key])
    policy = fragment[policy_key]
    horizon, seed = fragment["trajectory_horizon"], fragment["trajectory_seed"]
    trajectories = fragment[traj_key]
    assert len(trajectories) >= 4
    starts = np.random.default_rng(seed).choice(25, size=len(trajectories), replace=False)
    assert [t["start"] for t in trajectories] == [list(divmod(int(s), 5)) for s in starts]
    for t in trajectories:
        cells, rewards = t["cells"], t["rewards"]
        assert cells[0] == t["start"]
        assert len(cells) == horizon + 1 and len(rewards) == horizon
        for k in range(horizon):
            r, c = cells[k]
            # The documented tie-break: the first optimal action in the order N, S, E, W.
            action = next(a for a in ACTIONS if a in policy[r][c])
            assert t["actions"][k] == action
            nxt, reward = world.step((r, c), action)
            assert list(nxt) == cells[k + 1]
            assert reward == rewards[k]
        # Along an optimal path, discounted rewards plus the discounted value at the end give
        # back v*(start) (the Bellman equation unrolled H times).
        ret = sum(G**k * x for k, x in enumerate(rewards))
        end = cells[-1]
        assert_allclose(
            ret + G**horizon * v[end[0], end[1]],
            v[cells[0][0], cells[0][1]],
            rtol=1e-10,
            atol=1e-10,
        )
        assert_allclose(t["discounted_return"], ret, rtol=1e-12, atol=1e-12)


def test_q6_vi_errors_start_at_v_star_norm_and_respect_the_bound(fragment):
    # From V_0 = 0, ||V_0 - V*|| = max v* = v*(A); then every error is below gamma^t v*(A).
    errors = np.asarray(fragment["vi_errors"])
    v_star = np.asarray(fragment["v_star"])
    assert_allclose(errors[0], v_star.max(), rtol=1e-10, atol=0)
    bound = G ** np.arange(errors.size) * errors[0]
    assert np.all(errors <= bound + 1e-10)
    assert errors[-1] <= fragment["vi_tol"]
    for key, e in fragment["vi_errors_by_gamma"].items():
        e = np.asarray(e)
        assert np.all(e <= float(key) ** np.arange(e.size) * e[0] + 1e-10), key
        assert e[-1] <= fragment["vi_tol"], key


def test_q6_fragment_has_the_spec_keys_and_no_q3_keys(fragment):
    for key in ("v_star", "q_star", "policy_star", "v_star_enter", "vi_errors", "trajectories"):
        assert key in fragment
    for key in ("gamma", "v_uniform", "v_up", "v_uniform_enter"):
        assert key not in fragment  # written by the Q3 notebook
    assert np.asarray(fragment["v_star"]).shape == (5, 5)
    assert np.asarray(fragment["v_star_enter"]).shape == (5, 5)
    assert set(fragment["trajectories"][0]) >= {"start", "cells", "rewards"}


def test_q6_run_is_deterministic(result):
    again = run(OptimalGridworldConfig())
    assert dumps_json(again.fragment()) == dumps_json(result.fragment())


def test_q6_renderer_writes_every_table_and_macro(fragment):
    files = q6_section.render({"gridworld": fragment})
    assert {"q6_macros.tex", "q6_vstar_table.tex", "q6_qstar_table.tex"} <= set(files)
    macros = files["q6_macros.tex"]
    names = [line.split("}")[0].removeprefix("\\newcommand{\\") for line in macros.splitlines()]
    assert all(name.startswith("QSix") and name.isalpha() for name in names)
    assert len(names) == len(set(names))
    assert all("nan" not in text.lower() for text in files.values())
    # The v* table shows v*(A) to one decimal, as computed by hand.
    assert f"${10.0 / (1.0 - G**5):.1f}$" in files["q6_vstar_table.tex"]


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("gamma", 1.0, r"gamma must be a number in \[0, 1\)"),
        ("n_starts", 0, r"n_starts must be an integer in \[1, 25\]"),
        ("horizon", 0, "horizon must be a positive integer"),
        ("interpretations", ("enter",), "must start with the main one"),
    ],
)
def test_q6_config_refuses_bad_settings(field, value, match):
    with pytest.raises(ValueError, match=match):
        OptimalGridworldConfig(**{field: value})


def test_q6_trajectory_drawing_shows_the_rewarded_cell():
    # Alternate reading: north from (1, 3) enters B and lands in B' = (2, 3); the drawing goes
    # through B. Main reading: the step out of A is the jump itself.
    points, jumps = trajectory_waypoints(
        Gridworld(interpretation="enter"), [[1, 3], [2, 3], [1, 3]], [5.0, 0.0]
    )
    assert points == [(1, 3), (0, 3), (2, 3), (1, 3)]
    assert jumps == [False, True, False]
    points, jumps = trajectory_waypoints(Gridworld(), [[0, 1], [4, 1], [3, 1]], [10.0, 0.0])
    assert points == [(0, 1), (4, 1), (3, 1)]
    assert jumps == [True, False]


def test_q6_closed_form_step_counts_by_hand():
    # Main reading: from (4, 4) 7 moves reach A, plus the action in A: 8 steps. From (0, 4) the
    # way to A must go round B (in B every action jumps): 5 moves + 1. In B the agent cannot
    # head for A at all (-1). Alternate: from A' the 4th move north enters A.
    main = closed_form_values(Gridworld(), G)
    assert main.steps_to["A"][4, 4] == 8
    assert main.steps_to["A"][0, 4] == 6
    assert main.steps_to["A"][0, 3] == -1
    assert main.steps_to["B"][0, 4] == 2
    assert_allclose(main.value_via["A"][0, 4], G**5 * 10.0 / (1.0 - G**5), rtol=1e-12, atol=0)
    alt = closed_form_values(Gridworld(interpretation="enter"), G)
    assert alt.steps_to["A"][4, 1] == 4
    assert alt.steps_to["A"][0, 1] == 2  # from A itself: step out, step back in
