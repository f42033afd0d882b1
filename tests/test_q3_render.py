"""Q3's renderer on the study's own output: hand-computed macros, and every claim flipped.

The fixture is ``policy_evaluation.run()`` (25 states, solved in milliseconds). The expected
values are worked out by hand from the gridworld's definition, not read from the renderer: e.g.
the hand-designed policy from column 3 goes north into B and then rides B -> B' -> north, north
-> B, so v(B) = 5 / (1 - 0.9^3) = 5 / 0.271 = 18.45; a top-row cell under always-north bumps
the wall forever, v = -1 / (1 - 0.9) = -10.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.envs.gridworld import Gridworld
from bellman.experiments.optimal_gridworld import run as run_optimal
from bellman.experiments.policy_evaluation import run, stationary_distribution
from bellman.mdp import FiniteMDP, uniform_policy
from bellman.reporting.claims import ClaimError
from bellman.reporting.io import dumps_json
from bellman.reporting.sections import q3
from helpers import parse_macros


@pytest.fixture(scope="module")
def results() -> dict:
    g = json.loads(dumps_json(run()))
    g["v_star"] = json.loads(dumps_json(run_optimal().fragment()))["v_star"]
    return {"gridworld": g}


def _render(results: dict) -> tuple[dict[str, str], dict]:
    out = q3.render(results)
    return parse_macros(out["q3_macros.tex"]), json.loads(out["claims_q3.json"])


def test_q3_render_hand_computed_macros(results):
    m, record = _render(results)
    assert m["QThreeGamma"] == "0.90"
    assert m["QThreeCheckCell"] == "(2,2)"
    assert m["QThreeHandAColumns"] == "0, 1 and 2"
    assert m["QThreeHandBColumns"] == "3 and 4"
    assert m["QThreeHandBColumnsWord"] == "columns"
    assert m["QThreeHandAtB"] == "18.45"  # 5 / (1 - 0.729)
    assert m["QThreeNorthWallColumns"] == "0, 2 and 4"
    assert m["QThreeNorthWallTop"] == "-10.00"  # -1 / (1 - 0.9)
    assert m["QThreeUpLosers"] == "$(0,0)$ and $(0,4)$"
    assert m["QThreeHandAboveWords"] == "every one"
    assert m["QThreeSmallGamma"] == "0.5"
    assert m["QThreeEdgeCells"] == "11"  # rows 1-3: 2 edge cells each, row 4: 5
    assert all(d["holds"] for d in record["claims"] if d["kind"] == "require")


def test_q3_stationary_distribution_two_state_chain_by_hand():
    # Two states, each action: stay with 1 - p (resp. 1 - q), switch with p (resp. q);
    # d = (q, p) / (p + q).
    p, q = 0.2, 0.6
    P = np.array([[[1 - p, p]], [[q, 1 - q]]])
    mdp = FiniteMDP(P=P, R=np.zeros((2, 1)), gamma=0.9, action_names=("any",))
    assert_allclose(stationary_distribution(mdp, uniform_policy(mdp)), [0.75, 0.25], atol=1e-12)


def test_q3_long_run_average_reward_is_the_limit_of_scaled_values(results):
    # Independent route: (1 - gamma) v_gamma -> rho; at gamma = 0.9999 the mean is within 2%.
    lr = results["gridworld"]["long_run"]["uniform"]
    rho = lr["average_reward"]
    row = lr["mean_value_by_gamma"]["0.9999"]
    assert rho < 0
    assert_allclose(row["scaled_mean"], rho, rtol=0.02)
    d = np.asarray(lr["stationary"])
    assert_allclose(d.sum(), 1.0, atol=1e-12)
    assert np.all(d > 0)


def _flip(results: dict, edit) -> dict:
    r = copy.deepcopy(results)
    edit(r["gridworld"])
    return r


def _lower_up(cells, by=1.0):
    """The up-biased policy worse than uniform by ``by`` in ``cells`` (others unchanged)."""

    def edit(g):
        for r, col in cells:
            g["v_up"][r][col] = g["v_uniform"][r][col] - by

    return edit


def _set_enter_a_to_the_top(g):
    # A ties with a new maximum at (0,0), next to A: argmax stays next to A, A is no longer below.
    g["v_uniform_enter"][0][0] = 99.0
    g["v_uniform_enter"][0][1] = 99.0


def _widen_every_spread(g):
    # Every row's spread the same (the spread stays bounded), but wide against the last mean.
    rows = g["long_run"]["uniform"]["mean_value_by_gamma"].values()
    wide = max(abs(r["mean"]) for r in rows)
    for r in rows:
        r["max"] = r["min"] + wide


def _widen_one_spread(g):
    row = g["long_run"]["uniform"]["mean_value_by_gamma"]["0.9"]
    row["max"] = row["min"] + 10 * (row["max"] - row["min"])


FLIPS = [
    ("uniform_best_is_a", lambda g: g["v_uniform"][2].__setitem__(2, 99.0)),
    ("uniform_b_above_five", lambda g: g["v_uniform"][0].__setitem__(3, 4.0)),
    (
        "greedy_equals_hand",
        lambda g: g["policy_comparison"]["greedy_uniform"]["values"][4].__setitem__(4, 0.0),
    ),
    (
        "hand_reaches_b",
        lambda g: g["policy_comparison"]["toward_a"].__setitem__(
            "first_jump", [["A"] * 5 for _ in range(5)]
        ),
    ),
    (
        "walls_outweigh_ab",
        lambda g: g["long_run"].__setitem__("uniform", g["long_run"]["up"]),
    ),
    (
        "uniform_mean_turns_negative",
        lambda g: [
            row.__setitem__("mean", abs(row["mean"]))
            for row in g["long_run"]["uniform"]["mean_value_by_gamma"].values()
        ],
    ),
    ("uniform_worst_is_corner", lambda g: g["v_uniform"][2].__setitem__(2, -50.0)),
    ("uniform_edges_below_inward", lambda g: g["v_uniform"][2].__setitem__(0, 5.0)),
    ("up_losers_top_row", lambda g: g["v_up"][3].__setitem__(2, -5.0)),
    (
        "recursion_up_rounding",
        lambda g: g["recursion_check"]["up"].__setitem__("difference", 1e-6),
    ),
    (
        "hand_b_cycle_value",
        lambda g: g["policy_comparison"]["toward_a"]["values"][0].__setitem__(3, 18.0),
    ),
    (
        "north_columns",
        lambda g: g["policy_comparison"]["north"]["first_jump"][2].__setitem__(3, "none"),
    ),
    (
        "hand_not_optimal",
        lambda g: g.__setitem__("v_star", g["policy_comparison"]["toward_a"]["values"]),
    ),
    (
        "scaled_mean_tends_to_rho",
        lambda g: g["long_run"]["uniform"]["mean_value_by_gamma"]["0.9999"].__setitem__(
            "scaled_mean", -0.02
        ),
    ),
    (
        "enter_max_next_to_a",
        lambda g: g["v_uniform_enter"][4].__setitem__(4, 99.0),
    ),
    (
        "small_gamma_ab_stand_out",
        lambda g: g["gamma_sweep"]["0.5"]["v_uniform"][4].__setitem__(4, 50.0),
    ),
    ("uniform_a_below_ten", lambda g: g["v_uniform"][0].__setitem__(1, 10.0)),
    ("uniform_a_prime_negative", lambda g: g["v_uniform"][4].__setitem__(1, 0.5)),
    ("up_gain_almost_everywhere", _lower_up([(0, 0), (0, 2), (0, 4), (1, 0)])),
    ("up_losers_not_special", _lower_up([(0, 1)])),
    ("up_mean_above_uniform", _lower_up([(0, 0)], by=1000.0)),
    (
        "recursion_uniform_rounding",
        lambda g: g["recursion_check"]["uniform"].__setitem__("difference", 1e-6),
    ),
    (
        "recursion_uniform_at_a_rounding",
        lambda g: g["recursion_check"]["uniform_at_a"].__setitem__("difference", -1e-6),
    ),
    (
        "hand_is_deterministic",
        lambda g: g["policy_comparison"]["toward_a"].__setitem__("first_jump", None),
    ),
    (
        "hand_columns_split",
        lambda g: g["policy_comparison"]["toward_a"]["first_jump"][0].__setitem__(0, "none"),
    ),
    (
        "north_wall_value",
        lambda g: g["policy_comparison"]["north"]["values"][0].__setitem__(0, -9.0),
    ),
    (
        "hand_and_greedy_best",
        lambda g: g["policy_comparison"]["up"].__setitem__("mean", 100.0),
    ),
    (
        "hand_never_above_optimal",
        lambda g: g["v_star"][2].__setitem__(
            2, g["policy_comparison"]["toward_a"]["values"][2][2] - 1.0
        ),
    ),
    ("enter_a_not_max", _set_enter_a_to_the_top),
    ("up_rho_positive", lambda g: g["long_run"]["up"].__setitem__("average_reward", -0.01)),
    ("spread_bounded", _widen_one_spread),
    ("spread_small_at_largest_gamma", _widen_every_spread),
    (
        "uniform_mean_positive_at_gamma",
        lambda g: g["long_run"]["uniform"]["mean_value_by_gamma"]["0.9"].__setitem__("mean", -0.5),
    ),
]


@pytest.mark.parametrize(("claim", "edit"), FLIPS)
def test_q3_render_refuses_a_false_claim(results, claim, edit):
    with pytest.raises(ClaimError, match=f"q3:{claim} "):
        q3.render(_flip(results, edit))


def _fewer_above(g):
    g["policy_comparison"]["toward_a"]["states_above_uniform"] = 20


def _one_column_to_b(g):
    # Column 4 of the hand-designed walk reaches A first: only column 3 is left for B.
    for row in g["policy_comparison"]["toward_a"]["first_jump"]:
        row[4] = "A"


#: Each worded claim, an edit that flips it, and its words before and after the edit.
WORDINGS = [
    ("QThreeHandAboveWords", _fewer_above, "every one", "20"),
    ("QThreeHandBColumnsWord", _one_column_to_b, "columns", "column"),
]


@pytest.mark.parametrize(("claim", "edit", "before", "after"), WORDINGS)
def test_q3_render_words_follow_the_data(results, claim, edit, before, after):
    m, record = _render(results)
    m2, record2 = _render(_flip(results, edit))
    assert (m[claim], m2[claim]) == (before, after)
    holds = {d["name"]: d["holds"] for d in record["claims"]}
    holds2 = {d["name"]: d["holds"] for d in record2["claims"]}
    assert holds[claim] != holds2[claim]


def test_q3_every_claim_has_a_flip_test(results):
    # A new claim in the renderer must come with a case above that makes it false.
    _, record = _render(results)
    required = sorted(d["name"] for d in record["claims"] if d["kind"] == "require")
    worded = sorted(d["name"] for d in record["claims"] if d["kind"] == "choose")
    assert required == sorted(name for name, _ in FLIPS)
    assert worded == sorted(name for name, *_ in WORDINGS)


def test_q3_world_is_the_one_the_renderer_marks():
    w = Gridworld()
    assert q3.MARKS == {w.a: "A", w.a_prime: "A'", w.b: "B", w.b_prime: "B'"}


def test_q3_render_uniform_values_are_those_of_sutton_and_barto_figure_3_2(results):
    """The uniform policy's table, as printed in Sutton & Barto (2nd ed.), Figure 3.2.

    Top row 3.3 8.8 4.4 5.3 1.5, bottom row -1.9 -1.3 -1.2 -1.4 -2.0: v(A) = 8.8 is the
    maximum, v(B) = 5.3, the minimum -2.0 is in the corner (4,4), and v(A') = v(4,1) = -1.3.
    """
    m, _ = _render(results)
    assert m["QThreeUniformAtA"] == "8.8"
    assert m["QThreeUniformAtB"] == "5.3"
    assert m["QThreeUniformMax"] == "8.8"
    assert m["QThreeUniformMin"] == "-2.0"
    assert m["QThreeUniformArgMin"] == "(4,4)"
    assert -1.35 <= float(m["QThreeUniformAtAprime"]) < -1.25  # two decimals of -1.3
    table = q3.render(results)["q3_v_uniform.tex"].splitlines()
    assert table[2] == (
        "$3.3$ & \\textsuperscript{A}\\,$8.8$ & $4.4$ & \\textsuperscript{B}\\,$5.3$ & $1.5$ "
        "\\\\ \\hline"
    )
    assert table[6] == (
        "$-1.9$ & \\textsuperscript{A'}\\,$-1.3$ & $-1.2$ & $-1.4$ & $-2.0$ \\\\ \\hline"
    )


def test_q3_render_list_helpers_by_hand():
    assert q3._cells([(0, 0)]) == "$(0,0)$"
    assert q3._cells([(0, 0), (0, 4)]) == "$(0,0)$ and $(0,4)$"
    assert q3._cells([(0, 0), (0, 2), (1, 4)]) == "$(0,0)$, $(0,2)$ and $(1,4)$"
    assert q3._numbers([1]) == "1"
    assert q3._numbers([3, 4]) == "3 and 4"
    assert q3._numbers([0, 2, 4]) == "0, 2 and 4"
    first = [["A", "B", "none"], ["A", "A", "none"]]
    assert q3._columns(first, "A") == [0]
    assert q3._columns(first, "none") == [2]
    assert q3._columns(first, "B") == []


def test_q3_render_inward_neighbour_by_hand():
    # 5 x 5, centre (2, 2): edges step one cell toward it, corners diagonally.
    assert q3._inward((0, 0), 5) == (1, 1)
    assert q3._inward((4, 4), 5) == (3, 3)
    assert q3._inward((4, 0), 5) == (3, 1)
    assert q3._inward((4, 2), 5) == (3, 2)
    assert q3._inward((2, 0), 5) == (2, 1)
    assert q3._inward((1, 4), 5) == (1, 3)
    assert q3._inward((2, 2), 5) == (2, 2)  # not on the boundary: unchanged
    assert q3._inward((0, 1), 4) == (1, 1)
