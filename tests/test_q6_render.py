"""Q6's renderer on the study's own output: hand-computed macros, and claims flipped.

Hand values (gamma = 0.9, main interpretation): A' -> A takes 5 steps (4 moves north and the
action in A), so v*(A) = 10 / (1 - 0.9^5) = 10 / 0.40951 = 24.42; B' is 5 steps from A too, so
v*(B) = 5 + 0.9^5 * 24.42 = 19.42; A' = 0.9^4 v*(A) = 16.02.
"""

from __future__ import annotations

import copy
import json
import re

import pytest

from bellman.experiments.optimal_gridworld import run
from bellman.reporting.claims import ClaimError
from bellman.reporting.io import dumps_json
from bellman.reporting.sections import q6
from helpers import parse_macros


@pytest.fixture(scope="module")
def results() -> dict:
    return {"gridworld": json.loads(dumps_json(run().fragment()))}


def test_q6_render_hand_computed_macros(results):
    out = q6.render(results)
    m = parse_macros(out["q6_macros.tex"])
    assert m["QSixGamma"] == "0.9"
    assert m["QSixStepsAA"] == "5"
    assert m["QSixStepsAAless"] == "4"
    assert m["QSixWA"] == "24.42"
    assert m["QSixWB"] == "19.42"
    assert m["QSixVAprime"] == "16.02"
    assert m["QSixStepsAAEnter"] == "4"  # the fourth move north enters A
    assert m["QSixStepsBBEnter"] == "2"
    assert m["QSixTargetB"] == "A"
    assert m["QSixTargetBHalf"] == "B"  # at gamma = 0.5: 5/(1-0.5^3) beats 0.5^4 * 10/(1-0.5^5)
    record = json.loads(out["claims_q6.json"])
    assert all(d["holds"] for d in record["claims"])


def _flip(results, edit):
    r = copy.deepcopy(results)
    edit(r["gridworld"])
    return r


def _raise_error(g):
    e = g["vi_errors_by_gamma"]["0.9"]
    e[5] = 2 * e[5]


def _bump(g):
    g["trajectories"][0]["rewards"][0] = -1.0


def _no_tie(g):
    g["policy_star"][4][0] = ["north"]


def _b_wins_at_a_prime(g):
    g["closed_forms"]["in"]["target_by_gamma"]["0.5"]["B"] = "A"


_WORDS = {"0.5": "Half", "0.9": "Nine", "0.99": "NinetyNine"}


def _scale_error(key, t, factor):
    def edit(g):
        g["vi_errors_by_gamma"][key][t] *= factor

    return edit


def _set(path, value):
    def edit(g):
        node = g
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value

    return edit


def _no_residual(key):
    def edit(g):
        g["vi_residuals_by_gamma"][key] = [0.0] * len(g["vi_residuals_by_gamma"][key])

    return edit


def _first_reward_halved(start):
    # The walk from ``start`` collects +5 instead of +10 at its first reward.
    def edit(g):
        t = next(t for t in g["trajectories"] if t["start"] == list(start))
        i = next(i for i, x in enumerate(t["rewards"]) if x > 0)
        t["rewards"][i] = 5.0

    return edit


def _corner_worth_more_via_a(g):
    # At (0,4) both plans worth 99 and 100 (B still wins there), both above gamma v*(B).
    cf = g["closed_forms"]["in"]["value_via"]
    cf["A"][0][4], cf["B"][0][4] = 99.0, 100.0


def _longer_a_cycle(g):
    steps = g["closed_forms"]["in"]["steps"]
    steps["A'->A"] = 2 * steps["B'->B"]


def _b_prime_farther(g):
    g["closed_forms"]["in"]["steps"]["B'->A"] += 1


def _b_returns_to_b(g):
    g["closed_forms"]["in"]["target"]["B"] = "B"


FLIPS = [
    ("error_below_bound_Nine", _raise_error),
    ("no_bump_main", _bump),
    ("tie_at_bottom_left", _no_tie),
    ("b_prime_changes_mind", _b_wins_at_a_prime),
    ("vi_pi_agree", lambda g: g.__setitem__("vi_pi_max_diff", 1e-3)),
    (
        "a_posteriori_above_error_Half",
        lambda g: g["vi_residuals_by_gamma"].__setitem__(
            "0.5", [0.0] * len(g["vi_residuals_by_gamma"]["0.5"])
        ),
    ),
    (
        "final_error_below_tol_NinetyNine",
        lambda g: g["vi_final_error_by_gamma"].__setitem__("0.99", 1e-3),
    ),
    ("sweeps_grow_with_gamma", lambda g: g["vi_iterations_by_gamma"].__setitem__("0.99", 1)),
    (
        "bootstrap_gives_v_enter",
        lambda g: g["trajectories_enter"][1].__setitem__("bootstrapped_return", 0.0),
    ),
    (
        "only_corner_heads_for_b",
        lambda g: g["closed_forms"]["in"]["value_via"]["B"][4].__setitem__(4, 99.0),
    ),
    (
        "closed_forms_agree_enter",
        lambda g: g["closed_forms"]["enter"].__setitem__("max_abs_diff", 1e-3),
    ),
    ("error_below_bound_Half", _scale_error("0.5", 5, 2.0)),
    ("error_on_bound_Half", _scale_error("0.5", 3, 0.9)),
    ("final_error_below_tol_Half", _set(["vi_final_error_by_gamma", "0.5"], 1.0)),
    ("error_on_bound_Nine", _scale_error("0.9", 3, 0.9)),
    ("a_posteriori_above_error_Nine", _no_residual("0.9")),
    ("final_error_below_tol_Nine", _set(["vi_final_error_by_gamma", "0.9"], 1.0)),
    ("error_below_bound_NinetyNine", _scale_error("0.99", 5, 2.0)),
    ("error_on_bound_NinetyNine", _scale_error("0.99", 3, 0.9)),
    ("a_posteriori_above_error_NinetyNine", _no_residual("0.99")),
    ("sweeps_like_one_over_log", _set(["vi_iterations_by_gamma", "0.5"], 2)),
    (
        "initial_error_is_v_star_a",
        lambda g: g["vi_errors"].__setitem__(0, g["vi_errors"][0] + 1.0),
    ),
    ("no_bump_enter", lambda g: g["trajectories_enter"][0]["rewards"].__setitem__(0, -1.0)),
    (
        "bootstrap_gives_v_main",
        lambda g: g["trajectories"][0].__setitem__("bootstrapped_return", 0.0),
    ),
    ("shortest_path_from_2_4", _first_reward_halved((2, 4))),
    ("shortest_path_from_1_3", _first_reward_halved((1, 3))),
    ("shortest_path_from_3_3", _first_reward_halved((3, 3))),
    ("shortest_path_from_0_1", _first_reward_halved((0, 1))),
    (
        "enter_right_columns_head_for_b",
        lambda g: g["closed_forms"]["enter"]["value_via"]["B"][0].__setitem__(0, 99.0),
    ),
    ("a_cycle_not_twice_b", _longer_a_cycle),
    ("b_prime_as_far_as_a_prime", _b_prime_farther),
    ("corner_b_wins", _corner_worth_more_via_a),
    ("return_to_b_worth_less", _b_returns_to_b),
    ("closed_forms_agree_main", _set(["closed_forms", "in", "max_abs_diff"], 1.0)),
]


@pytest.mark.parametrize(("claim", "edit"), FLIPS)
def test_q6_render_refuses_a_false_claim(results, claim, edit):
    with pytest.raises(ClaimError, match=f"q6:{claim} "):
        q6.render(_flip(results, edit))


def test_q6_every_claim_has_a_flip_test(results):
    # A new claim in the renderer must come with a case above that makes it false.
    record = json.loads(q6.render(results)["claims_q6.json"])
    assert all(d["kind"] == "require" for d in record["claims"])
    assert sorted(d["name"] for d in record["claims"]) == sorted(name for name, _ in FLIPS)


def test_q6_render_v_star_table_is_sutton_and_barto_figure_3_5(results):
    """The optimal values as printed in Sutton & Barto (2nd ed.), Figure 3.5, one decimal."""
    table = q6.render(results)["q6_vstar_table.tex"]
    rows = [line.removesuffix(" \\\\ \\hline") for line in table.splitlines()[2:7]]
    plain = [
        [re.findall(r"\$(-?[0-9.]+)\$", cell)[-1] for cell in row.split(" & ")] for row in rows
    ]
    assert plain == [
        ["22.0", "24.4", "22.0", "19.4", "17.5"],
        ["19.8", "22.0", "19.8", "17.8", "16.0"],
        ["17.8", "19.8", "17.8", "16.0", "14.4"],
        ["16.0", "17.8", "16.0", "14.4", "13.0"],
        ["14.4", "16.0", "14.4", "13.0", "11.7"],
    ]
    assert rows[0].split(" & ")[1].endswith("$24.4$") and "A" in rows[0].split(" & ")[1]


def test_q6_render_corner_value_by_hand(results):
    """The north-east corner (0,4) is worth 0.9 v*(B): its west neighbour is B.

    0.9 * 19.42 = 17.48 (Figure 3.5 prints 17.5). Reaching A instead means going round B:
    five moves to A's cell, (1,4), (1,3), (1,2), (1,1) or (0,2), then (0,1), worth
    0.9^5 v*(A) = 0.59049 * 24.42 = 14.42.
    """
    m = parse_macros(q6.render(results)["q6_macros.tex"])
    assert m["QSixVCornerNE"] == "17.48"
    assert m["QSixVCornerNEviaA"] == "14.42"
    assert m["QSixCornerPowA"] == "5"
