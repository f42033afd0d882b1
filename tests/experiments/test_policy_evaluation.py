"""Q3's study (bellman.experiments.policy_evaluation), checked by routes of its own.

Every grid the study returns is checked against the Bellman equation written with
:meth:`Gridworld.step` (not the MDP's tables), on a configuration whose every setting differs
from the default; the quantities the report is judged on are recomputed from those grids, and
the helpers are worked out by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.experiments.policy_evaluation import (
    COMPARE_ATOL,
    PolicyEvaluationConfig,
    columns_first_reaching,
    compare_cells,
    edges_below_inward,
    extreme_cells,
    first_jump,
    long_run_average,
    recursion_terms,
    repeated_action_value,
    run,
    stationary_distribution,
    toward_a_policy,
)
from bellman.mdp import FiniteMDP, deterministic_policy, uniform_policy
from bellman.planning import policy_evaluation, value_iteration
from bellman.reporting.io import dumps_json

UNIFORM = dict.fromkeys(ACTIONS, 0.25)
PROBS = {"north": 0.4, "south": 0.2, "east": 0.3, "west": 0.1}
CFG = PolicyEvaluationConfig(
    gamma=0.8, up_probabilities=PROBS, check_cell=(1, 3), gammas=(0.3, 0.95),
    long_run_gammas=(0.5, 0.97),
)  # fmt: skip
W = Gridworld()


def _expectation(world, probs, gamma, grid):
    """``sum_a pi(a) [r(s, a) + gamma v(next(s, a))]`` on the grid, from ``world.step``."""
    v, out = np.asarray(grid, dtype=float), np.zeros((world.size, world.size))
    for (r, c), _ in np.ndenumerate(out):
        for name, p in probs.items():
            (r2, c2), reward = world.step((r, c), name)
            out[r, c] += p * (reward + gamma * v[r2, c2])
    return out


def _solves(world, probs, gamma, grid):
    assert np.shape(grid) == (world.size, world.size)
    assert_allclose(_expectation(world, probs, gamma, grid), grid, rtol=0, atol=1e-9)


def _chain(world, probs):
    P = np.zeros((world.n_states, world.n_states))
    for s in range(world.n_states):
        for name, p in probs.items():
            P[s, world.state(world.step(world.cell(s), name)[0])] += p
    return P


@pytest.fixture  # not module-scoped: mutation testing credits run() to the tests that call it
def study():
    return run(CFG)


@pytest.mark.parametrize(
    ("settings", "match"),
    [
        ({"gamma": 1.0}, "gamma"),
        ({"gamma": True}, "gamma"),
        ({"up_probabilities": {"up": 1.0}}, "up_probabilities"),
        ({"up_probabilities": {**PROBS, "north": "0.4"}}, "up_probabilities"),
        ({"up_probabilities": {**PROBS, "north": 0.5}}, "up_probabilities.*sum to 1"),
        ({"up_probabilities": [0.7, 0.1, 0.1, 0.1]}, "up_probabilities.*dict"),
        ({"up_probabilities": {**PROBS, "south": -0.1}}, "up_probabilities"),
        ({"check_cell": (5, 5)}, "check_cell"),
        ({"check_cell": (2.5, 2)}, "check_cell"),
        ({"gammas": (1.0,)}, "gammas"),
        ({"gammas": ()}, "gammas"),
        ({"gammas": (0.5, 0.5)}, "gammas"),
        ({"long_run_gammas": (0.9, 1.0)}, "long_run_gammas"),
        ({"long_run_gammas": (0.9, 0.9)}, "long_run_gammas.*repeat"),
    ],
)
def test_q3_config_refuses_bad_settings_by_name(settings, match):
    with pytest.raises(ValueError, match="^" + match):
        PolicyEvaluationConfig(**settings)


def test_q3_helpers_refuse_what_is_not_theirs():
    mdp = W.to_mdp(0.9)
    with pytest.raises(ValueError, match="config.*PolicyEvaluationConfig"):
        run(2)
    for call in (lambda: toward_a_policy("w", mdp), lambda: recursion_terms("w", mdp, 0, 0, 0)):
        with pytest.raises(ValueError, match="world.*Gridworld"):
            call()
    with pytest.raises(ValueError, match="^v must"):
        recursion_terms(W, mdp, uniform_policy(mdp), np.zeros(24), (0, 0))
    with pytest.raises(ValueError, match="cell"):
        recursion_terms(W, mdp, uniform_policy(mdp), np.zeros(25), (2.0, 2))
    with pytest.raises(ValueError, match="grid.*2-D"):
        extreme_cells(np.zeros(3))
    for v, v_ref, name in ((np.zeros(25), np.zeros((5, 5)), "v"), (np.zeros((5, 5)), 0, "v_ref")):
        with pytest.raises(ValueError, match=f"^{name} must"):
            compare_cells(W, v, v_ref)


def test_q3_uniform_values_solve_the_bellman_equation_of_the_step_function(study):
    enter = Gridworld(interpretation="enter")
    assert study["gamma"] == 0.8 and study["up_probabilities"] == PROBS
    for world, key, probs in (
        (W, "v_uniform", UNIFORM), (W, "v_up", PROBS),
        (enter, "v_uniform_enter", UNIFORM), (enter, "v_up_enter", PROBS),
    ):  # fmt: skip
        _solves(world, probs, 0.8, study[key])
    assert list(study["gamma_sweep"]) == ["0.3", "0.95"]
    for key, entry in study["gamma_sweep"].items():
        assert entry["gamma"] == float(key)
        _solves(W, UNIFORM, entry["gamma"], entry["v_uniform"])
        _solves(W, PROBS, entry["gamma"], entry["v_up"])
        rest = np.delete(np.ravel(entry["v_uniform"]), [W.state(W.a), W.state(W.b)])
        assert entry["v_uniform_rest"] == {"min": rest.min(), "max": rest.max()}


def test_q3_uniform_values_are_sutton_and_bartos_figure_3_2():
    # The textbook's Figure 3.2 (gamma 0.9), printed to one decimal: an outside reference.
    fig = [[3.3, 8.8, 4.4, 5.3, 1.5], [1.5, 3.0, 2.3, 1.9, 0.5], [0.1, 0.7, 0.7, 0.4, -0.4],
           [-1.0, -0.4, -0.4, -0.6, -1.2], [-1.9, -1.3, -1.2, -1.4, -2.0]]  # fmt: skip
    assert_allclose(run()["v_uniform"], fig, atol=0.05 + 1e-12)


def test_q3_recursion_terms_by_hand():
    mdp = W.to_mdp(0.9)
    v = np.arange(25.0)  # not a solution: the difference is visible
    out = recursion_terms(W, mdp, uniform_policy(mdp), v, (2, 2))
    assert out["cell"] == [2, 2] and out["v"] == 12.0
    assert [t["next"] for t in out["terms"]] == [[1, 2], [3, 2], [2, 3], [2, 1]]
    assert [t["v_next"] for t in out["terms"]] == [7.0, 17.0, 13.0, 11.0]
    assert_allclose([t["term"] for t in out["terms"]], [1.575, 3.825, 2.925, 2.475], rtol=1e-12)
    assert_allclose([out["sum"], out["difference"]], [10.8, -1.2], rtol=1e-12)
    up = np.tile([0.7, 0.1, 0.1, 0.1], (25, 1))  # in A every action jumps to A' with +10
    out = recursion_terms(W, mdp, up, v, (0, 1))
    assert [t["next"] for t in out["terms"]] == [[4, 1]] * 4
    assert [t["reward"] for t in out["terms"]] == [10.0] * 4
    assert_allclose(out["difference"], 28.9 - 1.0, rtol=1e-12)


def test_q3_study_recursion_and_iterative_checks(study):
    chk, v_up = study["recursion_check"], np.asarray(study["v_up"])
    assert chk["uniform"]["cell"] == [1, 3] and chk["uniform_at_a"]["cell"] == [0, 1]
    assert chk["up"]["v"] == v_up[1, 3]
    assert [t["pi"] for t in chk["up"]["terms"]] == [0.4, 0.2, 0.3, 0.1]
    assert all(abs(chk[k]["difference"]) < 1e-9 for k in ("uniform", "up", "uniform_at_a"))
    it = study["iterative_check"]
    assert it["tol"] == 1e-10 and 0.0 <= it["max_difference"] <= it["tol"]


def test_q3_hand_designed_policy_and_first_jumps_by_hand():
    mdp = W.to_mdp(0.9)
    pi = toward_a_policy(W, mdp)
    names = np.array(ACTIONS)[np.argmax(pi, axis=1)].reshape(5, 5)
    assert names[0].tolist() == ["east", "north", "west", "west", "west"]
    assert (names[1:] == "north").all()
    assert first_jump(W, pi) == [["A", "A", "A", "B", "B"]] * 5
    north = deterministic_policy(mdp, np.zeros(25, dtype=int))
    assert first_jump(W, north) == [["none", "A", "none", "B", "none"]] * 5
    west = first_jump(W, deterministic_policy(mdp, np.full(25, ACTIONS.index("west"))))
    assert west == [["none", "A", "A", "B", "B"]] + [["none"] * 5] * 4
    assert columns_first_reaching(west) == {"A": [], "B": [], "none": [0]}
    assert columns_first_reaching(first_jump(W, north)) == {"A": [1], "B": [3], "none": [0, 2, 4]}
    assert first_jump(W, uniform_policy(mdp)) is None and columns_first_reaching(None) is None


def test_q3_policy_comparison_and_its_distance_to_the_optimum(study):
    comp, v_uni = study["policy_comparison"], np.asarray(study["v_uniform"])
    assert list(comp) == ["uniform", "up", "north", "toward_a", "greedy_uniform"]
    _solves(W, {"north": 1.0}, 0.8, comp["north"]["values"])
    v_star = W.grid(value_iteration(W.to_mdp(0.8), tol=1e-12).values)  # another route to v*
    for entry in comp.values():
        v = np.asarray(entry["values"])
        assert (entry["min"], entry["max"]) == (v.min(), v.max())
        assert entry["mean"] == pytest.approx(v.mean(), abs=1e-12)
        assert entry["states_above_uniform"] == int(np.sum(v > v_uni + COMPARE_ATOL))
        assert entry["cells_below_optimal"] == int(np.sum(v < v_star - COMPARE_ATOL))
        assert entry["max_above_optimal"] == pytest.approx(np.max(v - v_star), abs=1e-10)
        assert entry["max_above_optimal"] <= 1e-10  # no policy beats v*
    assert np.all(np.asarray(comp["greedy_uniform"]["values"]) >= v_uni - 1e-9)
    means = {k: e["mean"] for k, e in comp.items()}
    assert study["best_mean_policies"] == sorted(
        k for k in means if means[k] == max(means.values())
    )
    diff = np.max(np.abs(np.subtract(comp["greedy_uniform"]["values"], comp["toward_a"]["values"])))
    assert study["greedy_vs_hand_max_difference"] == diff


def test_q3_long_run_average_from_the_chain_of_the_step_function(study):
    for key, probs in (("uniform", UNIFORM), ("up", PROBS)):
        entry = study["long_run"][key]
        d = np.ravel(entry["stationary"])
        assert_allclose(d @ _chain(W, probs), d, rtol=0, atol=1e-12)
        reward = [sum(p * W.step(W.cell(s), a)[1] for a, p in probs.items()) for s in range(25)]
        rho = entry["average_reward"]
        assert_allclose(rho, d @ np.asarray(reward), rtol=1e-12, atol=1e-14)
        income = 10 * d[W.state(W.a)] + 5 * d[W.state(W.b)]
        assert_allclose([entry["income_ab"], entry["wall_cost"]], [income, rho - income])
        visits = d[W.state(W.a)] + d[W.state(W.b)]
        assert_allclose(entry["wall_over_ab_visits"], (income - rho) / visits, rtol=1e-12)
        negative = []
        for gk, m in entry["mean_value_by_gamma"].items():
            v = np.asarray(policy_evaluation(W.to_mdp(m["gamma"]), np.tile(
                [probs.get(a, 0.0) for a in ACTIONS], (25, 1))))  # fmt: skip
            assert gk == f"{m['gamma']:g}" and m["mean"] == pytest.approx(v.mean(), rel=1e-9)
            assert m["spread"] == pytest.approx(v.max() - v.min(), rel=1e-9)
            assert m["spread_share"] == pytest.approx(m["spread"] / abs(m["mean"]), rel=1e-12)
            assert_allclose(m["rho_over_one_minus_gamma"], rho / (1 - m["gamma"]), rtol=1e-12)
            negative += [m["gamma"]] if m["mean"] < 0 else []
        assert entry["first_negative_mean_gamma"] == (min(negative) if negative else None)


def test_q3_the_scaled_mean_value_tends_to_the_long_run_average():
    # Independent route to rho: (1 - gamma) v_gamma -> rho as gamma -> 1 (the Abelian limit).
    lr = run()["long_run"]["uniform"]
    assert lr["average_reward"] < 0
    assert_allclose(lr["mean_value_by_gamma"]["0.9999"]["scaled_mean"], lr["average_reward"],
                    rtol=0.02)  # fmt: skip


def test_q3_stationary_distribution_by_hand_and_its_refusals():
    two = FiniteMDP(np.array([[[0.0, 1.0]], [[1 / 3, 2 / 3]]]), np.array([[4.0], [-2.0]]), 0.9,
                    ("go",))  # fmt: skip
    d, rho = long_run_average(two, np.ones((2, 1)))
    assert_allclose(d, [0.25, 0.75], rtol=1e-12) and rho == pytest.approx(-0.5, abs=1e-12)
    uniform = uniform_policy(W.to_mdp(0.9))  # a sparse MDP gives the dense one's distribution
    assert_allclose(
        stationary_distribution(W.to_mdp(0.9, sparse=True), uniform),
        stationary_distribution(W.to_mdp(0.9), uniform),
        rtol=1e-12,
        atol=1e-15,
    )
    stay = FiniteMDP(np.eye(2)[:, None, :], np.zeros((2, 1)), 0.9, ("go",))
    with pytest.raises(ValueError, match="pi induces no unique stationary.*recurrent class"):
        stationary_distribution(stay, np.ones((2, 1)))


@given(st.lists(st.floats(-5, 5, allow_nan=False), min_size=25, max_size=25))
def test_q3_extreme_cells_list_every_tied_cell(values):
    grid = np.round(np.reshape(values, (5, 5)))  # rounding makes ties common
    out = extreme_cells(grid)
    assert out["argmax"] == [[r, c] for (r, c), x in np.ndenumerate(grid) if x == grid.max()]
    assert out["argmin"] == [[r, c] for (r, c), x in np.ndenumerate(grid) if x == grid.min()]


def test_q3_edges_and_cell_comparisons_by_hand():
    # Values rising toward the centre: every edge below the top row is below its inward cell.
    r, c = np.indices((5, 5))
    grid = -np.maximum(abs(r - 2), abs(c - 2)).astype(float)
    assert edges_below_inward(W, grid) == {"edge_cells": 11, "below_inward": 11}
    grid[4, 4] = 0.0  # the corner now beats its diagonal neighbour (3, 3)
    assert edges_below_inward(W, grid)["below_inward"] == 10
    ref = np.zeros((5, 5))
    v = ref + 1.0
    v[0, 0], v[0, 4], v[2, 2] = -1.0, -1.0, COMPARE_ATOL  # a gap of exactly the tolerance ties
    out = compare_cells(W, v, ref)
    assert out["better"] == 22 and out["worse"] == [[0, 0], [0, 4]] and out["tied"] == [[2, 2]]
    assert out["worse_borders"] == [["A"], ["B"]]  # (0, 0) is next to A, (0, 4) next to B
    low = Gridworld(a=(2, 1), a_prime=(4, 1))  # A off the top row: (1, 1), (2, 2) border it
    assert compare_cells(low, -np.eye(5), ref)["worse_borders"] == [[], ["A"], ["A"], [], []]


@pytest.mark.parametrize("gamma", [0.3, 0.9, 0.99])
def test_q3_repeated_action_values_equal_the_linear_solve(gamma):
    # The closed form (prefix + geometric cycle) against always-north solved by LU.
    mdp = W.to_mdp(gamma)
    v = W.grid(policy_evaluation(mdp, deterministic_policy(mdp, np.zeros(25, dtype=int))))
    for cell in [(r, c) for r in range(5) for c in range(5)]:
        out = repeated_action_value(W, cell, "north", gamma)
        assert out["value"] == pytest.approx(v[cell], rel=1e-12, abs=1e-12)
    a = repeated_action_value(W, W.a, "north", gamma)
    assert (a["cycle_steps"], a["cycle_rewards"]) == (5, [10.0, 0.0, 0.0, 0.0, 0.0])
    assert repeated_action_value(W, (0, 0), "north", gamma)["cycle_rewards"] == [-1.0]


def test_q3_study_records_the_cycles_and_cells_the_report_reads(study):
    v_uni, v_up = np.asarray(study["v_uniform"]), np.asarray(study["v_up"])
    assert study["compare_atol"] == COMPARE_ATOL
    assert study["up_vs_uniform"] == compare_cells(W, v_up, v_uni)
    assert study["uniform_edges"] == edges_below_inward(W, v_uni)
    assert study["extreme_cells"]["v_up"] == extreme_cells(v_up)
    assert study["cycles"]["b"]["value"] == pytest.approx(5 / (1 - 0.8**3), rel=1e-12)
    assert study["cycles"]["wall"]["value"] == pytest.approx(-1 / (1 - 0.8), rel=1e-12)


def test_q3_study_is_deterministic():
    assert dumps_json(run(PolicyEvaluationConfig())) == dumps_json(run(PolicyEvaluationConfig()))


def test_repeated_action_value_names_the_world_and_the_start_it_refuses():
    with pytest.raises(ValueError, match=r"^world must .*got 'grid' \(str\)"):
        repeated_action_value("grid", (0, 0), "north", 0.9)
    with pytest.raises(ValueError, match=r"^start must .*got \(5, 0\)"):
        repeated_action_value(W, (5, 0), "north", 0.9)
