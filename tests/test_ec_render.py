"""The extra credit's renderer on a hand-made three-state fixture; every claim flipped.

The fixture is small enough to read: three states (centre state 2, so E[T] = 2 * (4 - 2) = 4),
n in {1, 2, 4}, lambda in {0, 0.5, 0.8, 1}. Expected macros are worked out from it by hand.
"""

from __future__ import annotations

import copy
import json

import numpy as np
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


def test_ec_render_every_macro_by_hand(results):
    """Every macro from the fixture, worked out by hand.

    Learning study: RMS by n 0.3, 0.2, 0.25 (best n = 2 at alpha 0.5), by lambda 0.3, 0.2,
    0.28 (best 0.5 at alpha 0.1); the smallest positive alpha is 0.1. Bias/variance (n = 1, 2,
    4; lambda = 0, 0.5, 0.8, 1): MSE = bias^2 + variance, e.g. V = 0 by n 0.22, 0.15, 0.30, by
    lambda 0.22, 0.18, 0.15, 0.30; perturbed by n 0.15, 0.17, 0.30, by lambda 0.15, 0.09,
    0.05, 0.30; true by n 0.01, 0.02, 0.30, by lambda 0.01, 0.015, 0.02, 0.30. Three states:
    centre 2, E[T] = 2 * (4 - 2) = 4, a true value step of 2/4.
    """
    assert _macros(results) == {
        "ECNumStates": "3",
        "ECNumRuns": "2",
        "ECNumEpisodes": "10",
        "ECSeed": "1",
        "ECNList": "1, 2, 4",
        "ECLambdaList": "0, 0.5, 1",
        "ECNumAlphas": "3",
        "ECAlphaMin": "0.1",
        "ECAlphaMax": "0.5",
        "ECMaxN": "4",
        "ECMeanEpisodeLength": "4.1",
        "ECTrueLeft": "-0.5",
        "ECTrueRight": "0.5",
        "ECBestN": "2",
        "ECBestNAlpha": "0.5",
        "ECBestNRMS": "0.200",
        "ECBestLambda": "0.5",
        "ECBestLambdaAlpha": "0.1",
        "ECBestLambdaRMS": "0.200",
        "ECTDZeroRMS": "0.300",
        "ECTDZeroAlpha": "0.5",
        "ECMaxNRMS": "0.250",
        "ECLambdaOneRMS": "0.280",
        "ECBVSamples": "100",
        "ECBVSeed": "2",
        "ECBVNoise": "0.5",
        "ECBVZeroBestN": "2",
        "ECBVZeroBestLambda": "0.8",
        "ECBVZeroBiasOne": "0.200",
        "ECBVZeroVarOne": "0.020",
        "ECBVZeroVarMC": "0.300",
        "ECBVPerturbedBestN": "1",
        "ECBVPerturbedBestLambda": "0.8",
        "ECBVPerturbedBiasOne": "0.050",
        "ECBVPerturbedVarOne": "0.100",
        "ECBVPerturbedVarMC": "0.300",
        "ECBVTrueBestN": "1",
        "ECBVTrueBestLambda": "0",
        "ECBVTrueBiasOne": "0.000",
        "ECBVTrueVarOne": "0.010",
        "ECBVTrueVarMC": "0.300",
        "ECTrueStep": "2/4",
        "ECCentre": "2",
        "ECExpectedLength": "4",
        "ECBVPerturbedVarShape": "falls before it rises",
        "ECBVPerturbedVarLambdaZero": "0.100",
        "ECBVPerturbedVarMinLambda": "0.8",
        "ECBVPerturbedVarMin": "0.040",
        "ECBVPerturbedVarLambdaOne": "0.300",
        "ECBVZeroBiasHalfWords": "more than half of it is still there",
        "ECBVZeroLambdaBiasZero": "0.200",
        "ECBVHalfLambda": "0.5",
        "ECBVZeroLambdaBiasHalf": "0.150",
        "ECBVTrueVarLambdaZero": "0.010",
        "ECBVMidLambda": "0.8",
        "ECBVTrueVarLambdaMid": "0.020",
        "ECBVTrueVarLambdaOne": "0.300",
    }


def test_ec_render_tables_by_hand(results):
    out = ec.render(results)
    assert out["ec_best_alpha_table.tex"] == (
        "\\begin{tabular}{rrr@{\\qquad}rrr}\n\\toprule\n"
        "$n$ & best $\\alpha$ & RMS & $\\lambda$ & best $\\alpha$ & RMS \\\\\n\\midrule\n"
        "$1$ & $0.5$ & $0.300$ & $0$ & $0.5$ & $0.300$ \\\\\n"
        "$2$ & $0.5$ & $0.200$ & $0.5$ & $0.1$ & $0.200$ \\\\\n"
        "$4$ & $0.1$ & $0.250$ & $1$ & $0.1$ & $0.280$ \\\\\n"
        "\\bottomrule\n\\end{tabular}\n"
    )
    n_table = out["ec_bias_variance_n_table.tex"].splitlines()
    assert n_table[:4] == [
        "\\begin{tabular}{lrrr}",
        "\\toprule",
        "$n$ & $1$ & $2$ & $4$ \\\\",
        "\\midrule",
    ]
    assert n_table[4:8] == [
        "\\multicolumn{4}{l}{$V = 0$} \\\\",
        "\\quad bias$^2$ & $0.200$ & $0.100$ & $0.000$ \\\\",
        "\\quad variance & $0.020$ & $0.050$ & $0.300$ \\\\",
        "\\quad MSE & $0.220$ & $0.150$ & $0.300$ \\\\",
    ]
    assert n_table[8] == "\\multicolumn{4}{l}{$V = v_\\pi + \\epsilon$} \\\\"
    assert n_table[12] == "\\multicolumn{4}{l}{$V = v_\\pi$} \\\\"
    assert n_table[16:] == ["\\bottomrule", "\\end{tabular}"]
    l_table = out["ec_bias_variance_lambda_table.tex"].splitlines()
    assert l_table[0] == "\\begin{tabular}{lrrrr}"
    assert l_table[2] == "$\\lambda$ & $0$ & $0.5$ & $0.8$ & $1$ \\\\"
    assert l_table[8:12] == [
        "\\multicolumn{5}{l}{$V = v_\\pi + \\epsilon$} \\\\",
        "\\quad bias$^2$ & $0.050$ & $0.030$ & $0.010$ & $0.000$ \\\\",
        "\\quad variance & $0.100$ & $0.060$ & $0.040$ & $0.300$ \\\\",
        "\\quad MSE & $0.150$ & $0.090$ & $0.050$ & $0.300$ \\\\",
    ]
    assert len(l_table) == 18


def test_ec_render_tables_of_unequal_lengths_and_missing_estimates(results, claims_not_enforced):
    rw = copy.deepcopy(results["random_walk"])
    rw["config"]["lambdas"] = [0.0, 0.5]
    table = ec._best_table(rw).splitlines()
    assert table[4:7] == [
        "$1$ & $0.5$ & $0.300$ & $0$ & $0.5$ & $0.300$ \\\\",
        "$2$ & $0.5$ & $0.200$ & $0.5$ & $0.1$ & $0.200$ \\\\",
        "$4$ & $0.1$ & $0.250$ &  &  &  \\\\",
    ]
    rw["config"]["lambdas"] = [0.0, 0.5, 1.0]
    rw["config"]["ns"] = [2]
    table = ec._best_table(rw).splitlines()
    assert table[4:7] == [
        "$2$ & $0.5$ & $0.200$ & $0$ & $0.5$ & $0.300$ \\\\",
        " &  &  & $0.5$ & $0.1$ & $0.200$ \\\\",
        " &  &  & $1$ & $0.1$ & $0.280$ \\\\",
    ]
    bv = copy.deepcopy(rw["bias_variance"])
    del bv["estimates"]["zero"], bv["estimates"]["perturbed"]
    only_true = ec._bv_table(bv, "n_step", [1, 2, 4], "$n$").splitlines()
    assert only_true[4:8] == [
        "\\multicolumn{4}{l}{$V = v_\\pi$} \\\\",
        "\\quad bias$^2$ & $0.000$ & $0.000$ & $0.000$ \\\\",
        "\\quad variance & $0.010$ & $0.020$ & $0.300$ \\\\",
        "\\quad MSE & $0.010$ & $0.020$ & $0.300$ \\\\",
    ]
    assert len(only_true) == 10


def test_ec_render_the_words_flip_with_the_data(results):
    r = copy.deepcopy(results)
    bv = r["random_walk"]["bias_variance"]["estimates"]
    bv["perturbed"]["lambda_return"]["variance"] = [0.04, 0.06, 0.1, 0.3]  # least at lambda = 0
    bv["zero"]["lambda_return"]["squared_bias"] = [0.2, 0.1, 0.05, 0.0]  # exactly half left
    m = _macros(r)
    assert m["ECBVPerturbedVarShape"] == "rises from the start"
    assert m["ECBVPerturbedVarMinLambda"] == "0" and m["ECBVPerturbedVarMin"] == "0.040"
    assert m["ECBVZeroBiasHalfWords"] == "less than half of it is left"
    assert m["ECBVZeroLambdaBiasHalf"] == "0.100"
    bv["perturbed"]["lambda_return"]["variance"] = [0.3, 0.2, 0.1, 0.04]  # least at lambda = 1
    assert _macros(r)["ECBVPerturbedVarShape"] == "rises from the start"


def test_ec_render_picks_lambda_half_and_mid_by_value_or_the_middle(results, claims_not_enforced):
    r = copy.deepcopy(results)
    rw = r["random_walk"]
    bv = rw["bias_variance"]
    bv["config"]["lambdas"] = [0.0, 0.3, 0.6, 0.9, 1.0]  # neither 0.5 nor 0.8: index 5 // 2 = 2
    for e in bv["estimates"].values():
        e["lambda_return"] = {
            "squared_bias": [0.2, 0.15, 0.12, 0.05, 0.0],
            "variance": [0.01, 0.015, 0.02, 0.1, 0.3],
            "mse": [0.21, 0.165, 0.14, 0.15, 0.3],
        }
    m = _macros(r)
    assert m["ECBVHalfLambda"] == "0.6" and m["ECBVZeroLambdaBiasHalf"] == "0.120"
    assert m["ECBVMidLambda"] == "0.6" and m["ECBVTrueVarLambdaMid"] == "0.020"
    assert m["ECBVZeroBestLambda"] == "0.6"


def test_ec_render_mean_length_within_four_standard_errors(results):
    """E[T] = 4, Var[T] = 4 (2^2 + 2^2 - 2) / 3 = 8, 20 episodes: SE = sqrt(0.4) = 0.632."""
    se = 0.4**0.5
    r = copy.deepcopy(results)
    r["random_walk"]["mean_episode_length"] = 4 + 3.99 * se
    ec.render(r)
    r["random_walk"]["mean_episode_length"] = 4 - 3.99 * se
    record = json.loads(ec.render(r)["claims_ec.json"])
    numbers = {d["name"]: d["numbers"] for d in record["claims"]}["mean_length_closed_form"]
    assert numbers["expected"] == 4 and numbers["episodes"] == 20
    assert numbers["standard_error"] == pytest.approx(se)
    r["random_walk"]["mean_episode_length"] = 4 + 4.01 * se
    with pytest.raises(ClaimError, match="ec:mean_length_closed_form "):
        ec.render(r)
    r["random_walk"]["mean_episode_length"] = 4 - 4.01 * se
    with pytest.raises(ClaimError, match="ec:mean_length_closed_form "):
        ec.render(r)


def test_ec_render_five_states_centre_and_length(results, claims_not_enforced):
    """Five states: centre 3, exits at 0 and 6, E[T] = 3 * 3 = 9, step 2/6."""
    r = copy.deepcopy(results)
    r["random_walk"]["config"]["n_states"] = 5
    m = _macros(r)
    assert m["ECCentre"] == "3" and m["ECExpectedLength"] == "9" and m["ECTrueStep"] == "2/6"
    assert m["ECNumStates"] == "5"
    r["random_walk"]["config"]["n_states"] = 4  # centre 5 // 2 = 2, E[T] = 2 * 3 = 6
    m = _macros(r)
    assert m["ECCentre"] == "2" and m["ECExpectedLength"] == "6" and m["ECTrueStep"] == "2/5"


def test_ec_render_noise_tolerance_of_the_bias_and_variance_claims(results):
    """A squared bias may rise by NOISE_TOL = 2e-3 and still count as falling; not by more."""
    r = copy.deepcopy(results)
    bv = r["random_walk"]["bias_variance"]["estimates"]
    bv["zero"]["n_step"]["squared_bias"] = [0.2, 0.2019, 0.0]
    bv["true"]["n_step"]["squared_bias"] = [0.0019, 0.0, -0.0019]
    ec.render(r)
    bv["zero"]["n_step"]["squared_bias"] = [0.2, 0.2021, 0.0]
    with pytest.raises(ClaimError, match="ec:zero_n_step_bias_falls "):
        ec.render(r)
    r = copy.deepcopy(results)
    bv = r["random_walk"]["bias_variance"]["estimates"]
    bv["true"]["n_step"]["squared_bias"] = [0.0021, 0.0021, 0.0021]
    with pytest.raises(ClaimError, match="ec:true_n_step_mc_unbiased "):
        ec.render(r)
    r = copy.deepcopy(results)
    bv = r["random_walk"]["bias_variance"]["estimates"]
    bv["perturbed"]["n_step"]["variance"] = [0.1, 0.0981, 0.3]  # dips by less than 2e-3
    ec.render(r)
    bv["perturbed"]["n_step"]["variance"] = [0.1, 0.0979, 0.3]
    with pytest.raises(ClaimError, match="ec:perturbed_n_step_variance_rises "):
        ec.render(r)
    assert ec.NOISE_TOL == 2e-3 and ec.LENGTH_SE == 4


def test_ec_render_best_step_size_may_stay_but_never_grow(results):
    r = copy.deepcopy(results)
    r["random_walk"]["n_step_best"]["4"]["alpha"] = 0.5  # equal to the one before: allowed
    ec.render(r)
    r["random_walk"]["n_step_best"]["4"]["alpha"] = 0.5000001
    with pytest.raises(ClaimError, match="ec:learning_n_alpha_never_grows "):
        ec.render(r)


def test_ec_render_variance_slow_then_steep_at_its_edges(results):
    """Tv = 0.01, 0.015, tv[mid], 0.3: below threefold at 0.8 (< 0.03), tenfold after."""
    r = copy.deepcopy(results)
    tv = r["random_walk"]["bias_variance"]["estimates"]["true"]["lambda_return"]
    tv["variance"] = [0.01, 0.015, 0.0299, 0.3]
    tv["mse"] = tv["variance"]
    ec.render(r)
    tv["variance"] = [0.01, 0.015, 0.02, 0.2001]  # more than tenfold: 0.2001 > 0.2
    tv["mse"] = tv["variance"]
    ec.render(r)
    tv["variance"] = [0.01, 0.015, 0.02, 0.2]
    tv["mse"] = tv["variance"]
    with pytest.raises(ClaimError, match="ec:true_variance_slow_then_steep "):
        ec.render(r)
    tv["variance"] = [0.01, 0.015, 0.03, 0.31]
    tv["mse"] = tv["variance"]
    with pytest.raises(ClaimError, match="ec:true_variance_slow_then_steep "):
        ec.render(r)


def test_ec_render_helpers_write_numbers_as_the_text_does():
    assert ec._num(0.975) == "0.975" and ec._num(1.0) == "1" and ec._num(512) == "512"
    assert ec._key(np.float64(0.5)) == "0.5"
    assert ec._list([1, 2.5, 0.0]) == "1, 2.5, 0"
    assert ec._monotone([0.1, 0.1, 0.2], rising=True, tol=0.0)
    assert not ec._monotone([0.2, 0.1], rising=True, tol=0.0)
    assert ec._monotone([0.2, 0.1], rising=True, tol=0.1)
    assert ec._monotone([0.3, 0.3, 0.1], rising=False, tol=0.0)
    assert not ec._monotone([0.1, 0.2], rising=False, tol=0.0)
    assert ec._monotone([0.1, 0.2], rising=False, tol=0.1)
    assert ec._monotone([1, 2], rising=True) is True
