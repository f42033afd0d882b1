"""The extra credit's renderer on a hand-made three-state fixture; every claim flipped.

The fixture is small enough to read: three states (centre state 2, so E[T] = 2 * (4 - 2) = 4),
n in {1, 2, 4}, lambda in {0, 0.5, 0.8, 1}. Expected macros are worked out from it by hand.
"""

from __future__ import annotations

import copy
import json

import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import ec
from helpers import parse_macros


def _est(nb, nv, lb, lv):
    return {
        "n_step": {
            "squared_bias": nb,
            "variance": nv,
            "mse": [a + b for a, b in zip(nb, nv, strict=True)],
        },
        "lambda_return": {
            "squared_bias": lb,
            "variance": lv,
            "mse": [a + b for a, b in zip(lb, lv, strict=True)],
        },
    }


@pytest.fixture
def results() -> dict:
    return {
        "random_walk": {
            "config": {
                "alphas": [0.0, 0.1, 0.5],
                "lambdas": [0.0, 0.5, 1.0],
                "n_episodes": 10,
                "n_runs": 2,
                "n_states": 3,
                "ns": [1, 2, 4],
                "seed": 1,
            },
            "mean_episode_length": 4.1,
            "true_values": [-0.5, 0.0, 0.5],
            "n_step_best": {
                "1": {"alpha": 0.5, "rms": 0.3},
                "2": {"alpha": 0.5, "rms": 0.2},
                "4": {"alpha": 0.1, "rms": 0.25},
            },
            "lambda_return_best": {
                "0": {"alpha": 0.5, "rms": 0.3},
                "0.5": {"alpha": 0.1, "rms": 0.2},
                "1": {"alpha": 0.1, "rms": 0.28},
            },
            "bias_variance": {
                "config": {
                    "estimates": ["zero", "perturbed", "true"],
                    "lambdas": [0.0, 0.5, 0.8, 1.0],
                    "n_samples": 100,
                    "n_states": 3,
                    "noise_scale": 0.5,
                    "ns": [1, 2, 4],
                    "seed": 2,
                },
                "true_values": [-0.5, 0.0, 0.5],
                "estimates": {
                    "zero": _est(
                        [0.2, 0.1, 0.0],
                        [0.02, 0.05, 0.3],
                        [0.2, 0.15, 0.1, 0.0],
                        [0.02, 0.03, 0.05, 0.3],
                    ),
                    "perturbed": _est(
                        [0.05, 0.02, 0.0],
                        [0.1, 0.15, 0.3],
                        [0.05, 0.03, 0.01, 0.0],
                        [0.1, 0.06, 0.04, 0.3],
                    ),
                    "true": _est(
                        [0.0, 0.0, 0.0],
                        [0.01, 0.02, 0.3],
                        [0.0, 0.0, 0.0, 0.0],
                        [0.01, 0.015, 0.02, 0.3],
                    ),
                },  # fmt: skip
            },
        }
    }


def _macros(results):
    return parse_macros(ec.render(results)["ec_macros.tex"])


def test_ec_render_hand_computed_macros(results):
    m = _macros(results)
    assert m["ECBestN"] == "2"
    assert m["ECBestNAlpha"] == "0.5"
    assert m["ECBestNRMS"] == "0.200"
    assert m["ECBestLambda"] == "0.5"
    assert m["ECTDZeroRMS"] == "0.300"
    assert m["ECBVZeroBestN"] == "2"  # MSE 0.22, 0.15, 0.30
    assert m["ECBVZeroBestLambda"] == "0.8"  # MSE 0.22, 0.18, 0.15, 0.30
    assert m["ECBVPerturbedBestN"] == "1"
    assert m["ECBVTrueBestLambda"] == "0"
    assert m["ECExpectedLength"] == "4"
    assert m["ECCentre"] == "2"
    assert m["ECTrueStep"] == "2/4"
    assert m["ECBVPerturbedVarShape"] == "falls before it rises"
    assert m["ECBVPerturbedVarMinLambda"] == "0.8"
    assert m["ECBVPerturbedVarMin"] == "0.040"
    assert m["ECBVZeroBiasHalfWords"] == "more than half of it is still there"  # 0.15 > 0.1


def _set(path, value):
    def edit(rw):
        node = rw
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return edit


def _edit_list(path, change):
    """An edit replacing the list at ``path`` under random_walk by ``change(list)``."""

    def edit(rw):
        node = rw
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = change(list(node[path[-1]]))

    return edit


def _bv(name, kind, quantity):
    return ["bias_variance", "estimates", name, kind, quantity]


def _bump_second(x):
    # A rise in the middle, the Monte Carlo end untouched.
    return [x[0], x[0] + 0.1, *x[2:]]


def _shift(x):
    # The same shape, everything 0.1 higher: still falling, but the end is biased.
    return [v + 0.1 for v in x]


def _reversed(x):
    return x[::-1]


FLIPS = [
    ("mean_length_closed_form", _set(["mean_episode_length"], 8.0)),
    (
        "zero_n_step_bias_falls",
        _set(["bias_variance", "estimates", "zero", "n_step", "squared_bias"], [0.2, 0.25, 0.0]),
    ),
    (
        "true_lambda_variance_rises",
        _set(
            ["bias_variance", "estimates", "true", "lambda_return", "variance"],
            [0.01, 0.005, 0.02, 0.3],
        ),
    ),
    ("learning_n_alpha_never_grows", _set(["n_step_best", "4", "alpha"], 0.6)),
    ("learning_best_n_intermediate", _set(["n_step_best", "1", "rms"], 0.1)),
    (
        "true_no_bias",
        _set(
            ["bias_variance", "estimates", "true", "n_step", "squared_bias"],
            [0.004, 0.003, 0.001],
        ),
    ),
    ("zero_n_step_mc_unbiased", _edit_list(_bv("zero", "n_step", "squared_bias"), _shift)),
    (
        "zero_lambda_return_bias_falls",
        _edit_list(_bv("zero", "lambda_return", "squared_bias"), _bump_second),
    ),
    (
        "zero_lambda_return_mc_unbiased",
        _edit_list(_bv("zero", "lambda_return", "squared_bias"), _shift),
    ),
    ("zero_n_step_variance_rises", _edit_list(_bv("zero", "n_step", "variance"), _reversed)),
    (
        "perturbed_n_step_bias_falls",
        _edit_list(_bv("perturbed", "n_step", "squared_bias"), _bump_second),
    ),
    (
        "perturbed_n_step_mc_unbiased",
        _edit_list(_bv("perturbed", "n_step", "squared_bias"), _shift),
    ),
    (
        "perturbed_lambda_return_bias_falls",
        _edit_list(_bv("perturbed", "lambda_return", "squared_bias"), _bump_second),
    ),
    (
        "perturbed_lambda_return_mc_unbiased",
        _edit_list(_bv("perturbed", "lambda_return", "squared_bias"), _shift),
    ),
    (
        "perturbed_n_step_variance_rises",
        _edit_list(_bv("perturbed", "n_step", "variance"), _reversed),
    ),
    ("true_n_step_bias_falls", _edit_list(_bv("true", "n_step", "squared_bias"), _bump_second)),
    ("true_n_step_mc_unbiased", _edit_list(_bv("true", "n_step", "squared_bias"), _shift)),
    (
        "true_lambda_return_bias_falls",
        _edit_list(_bv("true", "lambda_return", "squared_bias"), _bump_second),
    ),
    (
        "true_lambda_return_mc_unbiased",
        _edit_list(_bv("true", "lambda_return", "squared_bias"), _shift),
    ),
    ("true_n_step_variance_rises", _edit_list(_bv("true", "n_step", "variance"), _reversed)),
    (
        "true_variance_slow_then_steep",
        _set(_bv("true", "lambda_return", "variance"), [0.01, 0.05, 0.06, 0.3]),
    ),
    # The MSE argmin per estimate (V = 0, perturbed, true) is n = 2, 1, 1 and lambda = 0.8, 0.8, 0.
    ("best_n_step_moves_down", _set(_bv("true", "n_step", "mse"), [0.02, 0.01, 0.3])),
    ("best_n_step_zero_intermediate", _set(_bv("zero", "n_step", "mse"), [0.3, 0.3, 0.1])),
    (
        "best_lambda_return_moves_down",
        _set(_bv("true", "lambda_return", "mse"), [0.5, 0.5, 0.5, 0.1]),
    ),
    (
        "best_lambda_perturbed_intermediate",
        _set(_bv("perturbed", "lambda_return", "mse"), [0.01, 0.09, 0.05, 0.3]),
    ),
    (
        "best_lambda_return_zero_intermediate",
        _set(_bv("zero", "lambda_return", "mse"), [0.3, 0.3, 0.3, 0.1]),
    ),
    ("learning_best_lambda_intermediate", _set(["lambda_return_best", "0", "rms"], 0.1)),
    ("learning_lambda_alpha_never_grows", _set(["lambda_return_best", "1", "alpha"], 0.6)),
]


#: Each worded claim, an edit that flips it, and its words before and after the edit.
WORDED = {
    "ECBVPerturbedVarShape": (
        _set(_bv("perturbed", "lambda_return", "variance"), [0.1, 0.15, 0.2, 0.3]),
        "falls before it rises",
        "rises from the start",
    ),
    "ECBVZeroBiasHalfWords": (
        _set(_bv("zero", "lambda_return", "squared_bias"), [0.2, 0.05, 0.02, 0.0]),
        "more than half of it is still there",  # 0.15 > 0.2 / 2
        "less than half of it is left",  # 0.05 < 0.2 / 2
    ),
}


@pytest.mark.parametrize("claim", sorted(WORDED))
def test_ec_render_words_follow_the_data(results, claim):
    edit, before, after = WORDED[claim]
    r = copy.deepcopy(results)
    edit(r["random_walk"])
    assert (_macros(results)[claim], _macros(r)[claim]) == (before, after)


@pytest.mark.parametrize(("claim", "edit"), FLIPS)
def test_ec_render_refuses_a_false_claim(results, claim, edit):
    r = copy.deepcopy(results)
    edit(r["random_walk"])
    with pytest.raises(ClaimError, match=f"ec:{claim} "):
        ec.render(r)


def test_ec_render_records_every_claim(results):
    record = json.loads(ec.render(results)["claims_ec.json"])
    assert record["section"] == "ec"
    assert all(d["holds"] for d in record["claims"] if d["kind"] == "require")


def test_ec_every_claim_has_a_flip_test(results):
    # A new claim in the renderer must come with a case above that makes it false, or (worded
    # claims) appear in test_ec_render_words_follow_the_data with both of its wordings.
    record = json.loads(ec.render(results)["claims_ec.json"])
    required = sorted(d["name"] for d in record["claims"] if d["kind"] == "require")
    worded = sorted(d["name"] for d in record["claims"] if d["kind"] == "choose")
    assert required == sorted(name for name, _ in FLIPS)
    assert worded == sorted(WORDED)
