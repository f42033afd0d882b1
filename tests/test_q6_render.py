"""Q6's renderer on the study's own output: hand-computed macros, and claims flipped.

Hand values (gamma = 0.9, main interpretation): A' -> A takes 5 steps (4 moves north and the
action in A), so v*(A) = 10 / (1 - 0.9^5) = 10 / 0.40951 = 24.42; B' is 5 steps from A too, so
v*(B) = 5 + 0.9^5 * 24.42 = 19.42; A' = 0.9^4 v*(A) = 16.02.
"""

from __future__ import annotations

import copy
import json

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


@pytest.mark.parametrize(
    ("claim", "edit"),
    [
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
    ],
)
def test_q6_render_refuses_a_false_claim(results, claim, edit):
    with pytest.raises(ClaimError, match=f"q6:{claim} "):
        q6.render(_flip(results, edit))
