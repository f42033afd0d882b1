"""The extra credit's claims log: survivors of a seventh random mutation sample.

Three survivors (a claim recording no ``variance``, a word choice recording the squared bias at
the second lambda as ``at_zero``, a claim recording no ``best``) stand for one class: no test
checked that EVERY claim and word choice of ``claims_ec.json`` records exactly the numbers it
was judged on. Here the whole log (every entry's name, kind, verdict and numbers, none missing
or extra; the word choices' statements too) is worked out by hand from the hand-made
three-state fixture of ``test_ec_render.py``, and the two word choices once more on data that
flip them. Each test calls the renderer in its own body.
"""

from __future__ import annotations

import json

import pytest

from bellman.reporting.sections import ec
from test_ec_render import WORDED, results  # noqa: F401  (results is the fixture)

# The fixture's bias/variance study, by estimate (lambda grid 0, 0.5, 0.8, 1; n grid 1, 2, 4):
BIAS_N = {"zero": [0.2, 0.1, 0.0], "perturbed": [0.05, 0.02, 0.0], "true": [0.0, 0.0, 0.0]}
VAR_N = {"zero": [0.02, 0.05, 0.3], "perturbed": [0.1, 0.15, 0.3], "true": [0.01, 0.02, 0.3]}
BIAS_L = {
    "zero": [0.2, 0.15, 0.1, 0.0],
    "perturbed": [0.05, 0.03, 0.01, 0.0],
    "true": [0.0, 0.0, 0.0, 0.0],
}
VAR_L = {
    "zero": [0.02, 0.03, 0.05, 0.3],
    "perturbed": [0.1, 0.06, 0.04, 0.3],
    "true": [0.01, 0.015, 0.02, 0.3],
}


def _require(numbers: dict) -> dict:
    return {"kind": "require", "holds": True, "numbers": numbers}


def _expected_log() -> dict[str, dict]:
    """Every entry of claims_ec.json for the fixture, by hand (name -> kind, holds, numbers)."""
    # Three states, exits at 0 and 4, centre c = 2: E[T] = 2 * (4 - 2) = 4, Var[T] =
    # 4 * (2^2 + 2^2 - 2) / 3 = 8; 2 runs of 10 episodes: SE = sqrt(8 / 20) = sqrt(0.4).
    log = {
        "mean_length_closed_form": _require(
            {
                "measured": 4.1,
                "expected": 4,
                "standard_error": pytest.approx(0.4**0.5, rel=1e-12),
                "episodes": 20,
            }
        )
    }
    for name in ("zero", "perturbed", "true"):
        for kind, bias in (("n_step", BIAS_N[name]), ("lambda_return", BIAS_L[name])):
            # Judged on the whole squared-bias curve (and the noise allowed), then on its end.
            log[f"{name}_{kind}_bias_falls"] = _require({"squared_bias": bias, "tol": 0.002})
            log[f"{name}_{kind}_mc_unbiased"] = _require({"squared_bias": bias[-1]})
        log[f"{name}_n_step_variance_rises"] = _require({"variance": VAR_N[name]})
    log["true_no_bias"] = _require({"n_step": BIAS_N["true"], "lambda_return": BIAS_L["true"]})
    log["true_lambda_variance_rises"] = _require({"variance": VAR_L["true"]})
    # Perturbed lambda-return variance 0.1, 0.06, 0.04, 0.3: least at lambda = 0.8, inside.
    log["ECBVPerturbedVarShape"] = {
        "kind": "choose",
        "statement": "falls before it rises | rises from the start -> falls before it rises",
        "holds": True,
        "numbers": {"variance": VAR_L["perturbed"]},
    }
    # V = 0: squared bias 0.2 at lambda = 0, 0.15 at lambda = 0.5; 0.15 > 0.2 / 2.
    log["ECBVZeroBiasHalfWords"] = {
        "kind": "choose",
        "statement": (
            "more than half of it is still there | less than half of it is left"
            " -> more than half of it is still there"
        ),
        "holds": True,
        "numbers": {"at_zero": 0.2, "at_half": 0.15},
    }
    log["true_variance_slow_then_steep"] = _require({"variance": VAR_L["true"]})
    # MSE = bias^2 + variance. By n: V = 0 0.22, 0.15, 0.30 (best 2); perturbed 0.15, 0.17,
    # 0.30 (1); v_pi 0.01, 0.02, 0.30 (1). By lambda: V = 0 0.22, 0.18, 0.15, 0.30 (0.8);
    # perturbed 0.15, 0.09, 0.05, 0.30 (0.8); v_pi 0.01, 0.015, 0.02, 0.30 (0).
    log["best_n_step_moves_down"] = _require({"best": [2, 1, 1]})
    log["best_n_step_zero_intermediate"] = _require({"best": 2})
    log["best_lambda_return_moves_down"] = _require({"best": [0.8, 0.8, 0.0]})
    log["best_lambda_perturbed_intermediate"] = _require({"best": 0.8})
    log["best_lambda_return_zero_intermediate"] = _require({"best": 0.8})
    # The learning study: RMS and best step size by n = 1, 2, 4 and by lambda = 0, 0.5, 1.
    log["learning_best_n_intermediate"] = _require({"rms": [0.3, 0.2, 0.25]})
    log["learning_n_alpha_never_grows"] = _require({"alphas": [0.5, 0.5, 0.1]})
    log["learning_best_lambda_intermediate"] = _require({"rms": [0.3, 0.2, 0.28]})
    log["learning_lambda_alpha_never_grows"] = _require({"alphas": [0.5, 0.1, 0.1]})
    return log


def _log(record: dict) -> dict[str, dict]:
    """The record's entries by name, with the fields checked here (the statement for words)."""
    keys = {
        "require": ("kind", "holds", "numbers"),
        "choose": ("kind", "statement", "holds", "numbers"),
    }
    out = {}
    for d in record["claims"]:
        assert d["name"] not in out, d["name"]
        out[d["name"]] = {k: d[k] for k in keys[d["kind"]]}
    return out


def test_ec_claims_log_records_every_claim_and_word_on_its_numbers(results):  # noqa: F811
    record = json.loads(ec.render(results)["claims_ec.json"])
    assert record["section"] == "ec"
    got, expected = _log(record), _expected_log()
    assert sorted(got) == sorted(expected)  # none missing, none extra
    for name, entry in expected.items():
        assert got[name] == entry, name


def test_ec_flipped_word_choices_record_the_numbers_they_were_judged_on(results):  # noqa: F811
    # The edits of test_ec_render.WORDED: the perturbed variance made 0.1, 0.15, 0.2, 0.3
    # (least at lambda = 0, an end: it rises from the start) and V = 0's squared bias made
    # 0.2, 0.05, 0.02, 0 (at lambda = 0.5 it is 0.05 < 0.2 / 2: less than half is left).
    for edit, _, _ in WORDED.values():
        edit(results["random_walk"])
    got = _log(json.loads(ec.render(results)["claims_ec.json"]))
    assert got["ECBVPerturbedVarShape"] == {
        "kind": "choose",
        "statement": "falls before it rises | rises from the start -> rises from the start",
        "holds": False,
        "numbers": {"variance": [0.1, 0.15, 0.2, 0.3]},
    }
    assert got["ECBVZeroBiasHalfWords"] == {
        "kind": "choose",
        "statement": (
            "more than half of it is still there | less than half of it is left"
            " -> less than half of it is left"
        ),
        "holds": False,
        "numbers": {"at_zero": 0.2, "at_half": 0.05},
    }
