"""The extra credit's renderer (bellman.reporting.sections.ec) on a hand-made three-state walk.

Through ``render``: every macro parses back to its datum at its printed precision, every table
cell equals its datum, every claim of ec.tex is decided and flips (an edit of the fixture that
makes it false stops the render, naming it), every word choice follows the data.
"""

from __future__ import annotations

import copy
import operator
import re
from collections.abc import Callable
from functools import reduce
from typing import Any

import numpy as np
import pytest

from bellman import paths
from bellman.reporting.claims import ClaimError, prose_claims
from bellman.reporting.results import ResultsError
from bellman.reporting.sections import ec


def _est(nb, nv, lb, lv, n_least, l_least, l_var_least):
    def target(b, v, least, var_least):
        mse = [x + y for x, y in zip(b, v, strict=True)]
        return {"squared_bias": b, "variance": v, "mse": mse, "least_mse_at": least,
                "least_variance_at": var_least}  # fmt: skip

    return {
        "n_step": target(nb, nv, n_least, [1]),
        "lambda_return": target(lb, lv, l_least, l_var_least),
    }


def fixture() -> dict[str, Any]:
    alphas = [round(0.05 * k, 2) for k in range(21)] + [0.005]
    return {"random_walk": {
        "config": {"alphas": sorted(alphas), "lambdas": [0.0, 0.5, 1.0], "n_episodes": 10,
                   "n_runs": 2, "n_states": 3, "ns": [1, 2, 4], "seed": 1},
        "mean_episode_length": 4.1,
        "true_values": [-0.5, 0.0, 0.5],
        "n_step_best": {"1": {"alpha": 0.5, "rms": 0.3}, "2": {"alpha": 0.5, "rms": 0.2},
                        "4": {"alpha": 0.1, "rms": 0.25}},
        "lambda_return_best": {"0": {"alpha": 0.5, "rms": 0.3}, "0.5": {"alpha": 0.1, "rms": 0.2},
                               "1": {"alpha": 0.05, "rms": 0.28}},
        "best_n": {"n": [2], "alpha": 0.5, "rms": 0.2},
        "best_lambda": {"lambda": [0.5], "alpha": 0.1, "rms": 0.2},
        "shared_best_alpha": {"n_step": [[1, 2]], "lambda_return": []},
        "max_n_monte_carlo_gap": 2e-4,
        "smallest_positive_alpha": 0.005,
        "true_values_gap": 0.0,
        "episode_length": {"start_position": 2, "expected": 4.0, "variance": 8.0,
                           "n_episodes": 20, "standard_error": 0.632, "z": 0.158},
        "bias_variance": {
            "config": {"estimates": ["zero", "perturbed", "true"], "lambdas": [0.0, 0.5, 0.8, 1.0],
                       "n_samples": 100, "n_states": 3, "noise_scale": 0.5, "ns": [1, 2, 4],
                       "seed": 2},
            "true_values": [-0.5, 0.0, 0.5],
            "monte_carlo_variance": 0.8333,
            "estimates": {
                "zero": _est([0.2, 0.1, 0.0], [0.02, 0.05, 0.83], [0.2, 0.15, 0.1, 0.0],
                             [0.02, 0.03, 0.05, 0.83], [2], [0.8], [0.0]),
                "perturbed": _est([0.05, 0.02, 0.0], [0.1, 0.15, 0.83], [0.05, 0.03, 0.01, 0.0],
                                  [0.1, 0.06, 0.04, 0.83], [1], [0.8], [0.8]),
                "true": _est([0.0, 0.0, 0.0], [0.01, 0.02, 0.83], [0.0, 0.0, 0.0, 0.0],
                             [0.01, 0.015, 0.02, 0.83], [1], [0.0], [0.0]),
            },
        },
    }}  # fmt: skip


def macros(results: dict) -> dict[str, str]:
    text = ec.render(results)["ec_macros.tex"]
    found = re.findall(r"^\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}$", text, flags=re.M)
    assert len(found) == len(dict(found)) == text.count("\n"), "one macro a line, none twice"
    return dict(found)


RW = "random_walk"
BV = (RW, "bias_variance")
EST = (*BV, "estimates")


def at(*path: Any) -> Callable[[dict], Any]:
    return lambda results: reduce(operator.getitem, path, results)


#: Every number macro and the datum it shows (a list: the macro lists them).
NUMBERS: dict[str, Callable[[dict], Any]] = {
    "ECNumStates": at(RW, "config", "n_states"), "ECNumRuns": at(RW, "config", "n_runs"),
    "ECNumEpisodes": at(RW, "config", "n_episodes"), "ECSeed": at(RW, "config", "seed"),
    "ECNList": at(RW, "config", "ns"), "ECLambdaList": at(RW, "config", "lambdas"),
    "ECNumAlphas": lambda r: len(r[RW]["config"]["alphas"]),
    "ECAlphaMin": at(RW, "smallest_positive_alpha"),
    "ECAlphaMax": lambda r: max(r[RW]["config"]["alphas"]),
    "ECMaxN": lambda r: max(r[RW]["config"]["ns"]),
    "ECMeanEpisodeLength": at(RW, "mean_episode_length"),
    "ECTrueLeft": lambda r: r[RW]["true_values"][0],
    "ECTrueRight": lambda r: r[RW]["true_values"][-1],
    "ECCentre": at(RW, "episode_length", "start_position"),
    "ECExpectedLength": at(RW, "episode_length", "expected"),
    "ECLengthEpisodes": at(RW, "episode_length", "n_episodes"),
    "ECLengthStdErr": at(RW, "episode_length", "standard_error"),
    "ECLengthZ": at(RW, "episode_length", "z"),
    "ECBestN": at(RW, "best_n", "n"), "ECBestNAlpha": at(RW, "best_n", "alpha"),
    "ECBestNRMS": at(RW, "best_n", "rms"), "ECBestLambda": at(RW, "best_lambda", "lambda"),
    "ECBestLambdaAlpha": at(RW, "best_lambda", "alpha"),
    "ECBestLambdaRMS": at(RW, "best_lambda", "rms"),
    "ECTDZeroRMS": at(RW, "n_step_best", "1", "rms"),
    "ECTDZeroAlpha": at(RW, "n_step_best", "1", "alpha"),
    "ECMaxNRMS": at(RW, "n_step_best", "4", "rms"),
    "ECLambdaOneRMS": at(RW, "lambda_return_best", "1", "rms"),
    "ECMaxNMonteCarloGap": at(RW, "max_n_monte_carlo_gap"),
    "ECBVSamples": at(*BV, "config", "n_samples"), "ECBVSeed": at(*BV, "config", "seed"),
    "ECBVNoise": at(*BV, "config", "noise_scale"),
    "ECBVMaxN": lambda r: max(r[RW]["bias_variance"]["config"]["ns"]),
    "ECMCVarClosedForm": at(*BV, "monte_carlo_variance"),
    "ECBVPerturbedVarLambdaZero": at(*EST, "perturbed", "lambda_return", "variance", 0),
    "ECBVPerturbedVarMinLambda": at(*EST, "perturbed", "lambda_return", "least_variance_at"),
    "ECBVPerturbedVarMin": at(*EST, "perturbed", "lambda_return", "variance", 2),
    "ECBVPerturbedVarLambdaOne": at(*EST, "perturbed", "lambda_return", "variance", 3),
    "ECBVZeroLambdaBiasZero": at(*EST, "zero", "lambda_return", "squared_bias", 0),
    "ECBVZeroLambdaBiasHalf": at(*EST, "zero", "lambda_return", "squared_bias", 1),
    "ECBVTrueVarLambdaZero": at(*EST, "true", "lambda_return", "variance", 0),
    "ECBVTrueVarLambdaMid": at(*EST, "true", "lambda_return", "variance", 2),
    "ECBVTrueVarLambdaOne": at(*EST, "true", "lambda_return", "variance", 3),
    "ECNoiseTol": lambda r: ec.NOISE_TOL, "ECLengthSE": lambda r: ec.LENGTH_SE,
    "ECMonteCarloTol": lambda r: ec.MONTE_CARLO_TOL, "ECMCVarTol": lambda r: ec.MC_VARIANCE_TOL,
    "ECExactTol": lambda r: ec.EXACT_TOL, "ECBVHalfLambda": lambda r: ec.HALF_LAMBDA,
    "ECBVMidLambda": lambda r: ec.MID_LAMBDA,
    **{f"ECBV{tag}{name}": at(*EST, est, kind, field, i)
       for est, (tag, _) in ec.ESTIMATES.items()
       for name, kind, field, i in (("BiasOne", "n_step", "squared_bias", 0),
                                    ("VarOne", "n_step", "variance", 0),
                                    ("VarMC", "lambda_return", "variance", -1))},
    **{f"ECBV{tag}Best{name}": at(*EST, est, kind, "least_mse_at")
       for est, (tag, _) in ec.ESTIMATES.items()
       for name, kind in (("N", "n_step"), ("Lambda", "lambda_return"))},
}  # fmt: skip
WORDS = {"ECBVZeroBiasHalfWords", "ECBestAlphaTieWords"}
TEXT = {"ECTrueStep": "2/4"}
#: The decimals the text prints (errors, biases and variances to three).
DECIMALS = {**{n: 3 for n in NUMBERS if re.search("RMS|Var[A-Z]|Bias[A-Z]|Closed", n)
               and not n.endswith("Lambda")}, "ECMeanEpisodeLength": 2, "ECTrueLeft": 1,
            "ECTrueRight": 1, "ECLengthStdErr": 2, "ECLengthZ": 2, "ECBVNoise": 1,
            "ECMCVarTol": 2}  # fmt: skip


def test_ec_every_macro_parses_back_to_its_datum(number):
    results = fixture()
    m = macros(results)
    assert set(m) == set(NUMBERS) | WORDS | set(TEXT)
    for name, datum in NUMBERS.items():
        want = np.atleast_1d(datum(results))
        shown = re.split(r", | and ", m[name])
        assert len(shown) == len(want), name
        for text, value in zip(shown, want, strict=True):
            got, half = number(text)
            assert abs(got - value) <= half * (1 + 1e-9), (name, m[name], value)
        if name in DECIMALS:
            assert re.fullmatch(rf"-?\d+\.\d{{{DECIMALS[name]}}}", m[name]), (name, m[name])
    assert {k: m[k] for k in TEXT} == TEXT


def rows(table: str) -> list[list[str]]:
    body = table.split("\\midrule\n")[1].split("\\bottomrule")[0]
    return [[c.strip().strip("$") for c in line.removesuffix(r" \\").split(" & ")]
            for line in body.strip().splitlines()]  # fmt: skip


def test_ec_every_table_cell_equals_its_datum():
    results = fixture()
    out = ec.render(results)
    rw = results[RW]
    assert all(v.endswith("\\end{tabular}\n") for k, v in out.items() if k.endswith("table.tex"))
    for i, row in enumerate(rows(out["ec_best_alpha_table.tex"])):
        for params, best, cells in (
            (rw["config"]["ns"], "n_step_best", row[:3]),
            (rw["config"]["lambdas"], "lambda_return_best", row[3:]),
        ):
            if i >= len(params):
                assert cells == ["", "", ""]
                continue
            b = rw[best][f"{params[i]:g}"]
            assert [float(c) for c in cells[:2]] == [params[i], b["alpha"]]
            assert abs(float(cells[2]) - b["rms"]) <= 5e-4 and re.fullmatch(r"\d\.\d{3}", cells[2])
    for kind, name in (("n_step", "n"), ("lambda_return", "lambda")):
        table = rows(out[f"ec_bias_variance_{name}_table.tex"])
        assert len(table) == 4 * len(ec.ESTIMATES)
        for k, est in enumerate(ec.ESTIMATES):
            assert ec.ESTIMATES[est][1] in table[4 * k][0]
            for j, field in enumerate(("squared_bias", "variance", "mse")):
                cells = [float(c) for c in table[4 * k + 1 + j][1:]]
                want = rw["bias_variance"]["estimates"][est][kind][field]
                np.testing.assert_allclose(cells, want, rtol=0, atol=5e-4 + 1e-12)


def test_ec_the_prose_names_every_decision_and_nothing_else(decisions):
    tex = (paths.REPORT / "sections" / "ec.tex").read_text(encoding="utf-8")
    record = decisions(ec.render(fixture()))
    decided = [d["name"] for d in record]
    assert all(d["numbers"] and None not in d["numbers"].values() for d in record)
    required = {d for d in decided if d.startswith("ec-")}
    assert set(prose_claims(tex)) == required == set(FLIPS)
    assert set(decided) - required == WORDS
    used = set(re.findall(r"\\(EC[A-Za-z]+)", tex))
    assert used <= set(macros(fixture())), sorted(used - set(macros(fixture())))


def edit(path: tuple, value: Any) -> Callable[[dict], None]:
    return lambda results: operator.setitem(at(*path[:-1])(results), path[-1], value)


ZERO_L = (*EST, "zero", "lambda_return")
PERT_L = (*EST, "perturbed", "lambda_return")
TRUE_L = (*EST, "true", "lambda_return")
#: For every claim, an edit of the fixture that makes it false.
FLIPS: dict[str, Callable[[dict], None]] = {
    "ec-true-values-evenly-spaced": edit((RW, "true_values_gap"), 2 * ec.EXACT_TOL),
    "ec-mean-length-closed-form": edit((RW, "episode_length", "z"), ec.LENGTH_SE + 0.01),
    "ec-n-step-bias-falls": edit((*EST, "perturbed", "n_step", "squared_bias"),
                                 [0.05, 0.05 + 1.01 * ec.NOISE_TOL, 0.0]),
    "ec-lambda-bias-falls": edit((*ZERO_L, "squared_bias"), [0.2, 0.15, 0.16, 0.0]),
    "ec-monte-carlo-unbiased": edit((*TRUE_L, "squared_bias"), [0.0, 0.0, 0.0, -0.001]),
    "ec-n-step-variance-rises": edit((*EST, "true", "n_step", "variance"), [0.01, 0.01, 0.83]),
    "ec-true-no-bias": edit((*EST, "true", "n_step", "squared_bias"), [0.0006, 0.0, 0.0]),
    "ec-true-lambda-variance-rises": edit((*TRUE_L, "variance"), [0.01, 0.015, 0.015, 0.83]),
    "ec-monte-carlo-variance": edit((*BV, "monte_carlo_variance"), 0.8199),
    "ec-perturbed-lambda-variance-falls-then-rises": edit((*PERT_L, "variance"),
                                                          [0.1, 0.06, 0.07, 0.83]),
    "ec-true-lambda-variance-slow-then-steep": edit((*TRUE_L, "variance"),
                                                    [0.01, 0.02, 0.03, 0.83]),
    "ec-best-moves-down": edit((*EST, "true", "n_step", "least_mse_at"), [2]),
    "ec-bv-intermediate-lambda-wins": edit((*ZERO_L, "least_mse_at"), [1.0]),
    "ec-alpha-grid": edit((RW, "config", "alphas"), [0.0, 0.1, 0.25, 1.0]),
    "ec-learning-best-n-intermediate": edit((RW, "best_n", "n"), [4]),
    "ec-learning-best-lambda-intermediate": edit((RW, "best_lambda", "lambda"), [0.5, 1.0]),
    "ec-learning-alpha-never-grows": edit((RW, "lambda_return_best", "1", "alpha"), 0.1),
    "ec-max-n-nearly-monte-carlo": edit((RW, "max_n_monte_carlo_gap"), 1.01 * ec.MONTE_CARLO_TOL),
}  # fmt: skip


@pytest.mark.parametrize(
    ("claim", "change"),
    [*FLIPS.items(), ("ec-learning-alpha-never-grows", edit((RW, "config", "ns"), [1, 4, 4]))],
)
def test_ec_every_claim_flips(claim, change):
    results = fixture()
    change(results)
    with pytest.raises(ClaimError, match=re.escape(claim)) as err:
        ec.render(results)
    assert (err.value.claim, err.value.section) == (claim, "ec")


@pytest.mark.parametrize(
    ("word", "change", "before", "after"),
    [
        ("ECBVZeroBiasHalfWords", edit((*ZERO_L, "squared_bias"), [0.2, 0.09, 0.05, 0.0]),
         "more than half", "less than half"),
        ("ECBVZeroBiasHalfWords", edit((*ZERO_L, "squared_bias"), [0.2, 0.1, 0.05, 0.0]),
         "more than half", "less than half"),  # exactly half is not more than half
        ("ECBestAlphaTieWords", edit((RW, "shared_best_alpha", "n_step"), []), "share", ""),
    ],
)  # fmt: skip
def test_ec_every_word_follows_the_data(word, change, before, after):
    results = fixture()
    assert before in macros(results)[word]
    change(results)
    assert before not in macros(results)[word] and after in macros(results)[word]
    assert bool(after) or macros(results)[word] == ""


def test_ec_the_half_bias_word_records_both_biases_it_compares(recorded):
    results = fixture()
    biases = at(*ZERO_L, "squared_bias")(results)
    recorded(ec.render(results), "ECBVZeroBiasHalfWords", biases[0], biases[1])


def test_ec_ties_are_listed_as_ties():
    results = fixture()
    edit((RW, "shared_best_alpha", "n_step"), [[1, 2, 4]])(results)
    assert "$n=1$, $n=2$ and $n=4$ share $\\alpha=0.5$" in macros(results)["ECBestAlphaTieWords"]
    edit((*EST, "zero", "n_step", "least_mse_at"), [2, 4])(results)
    assert macros(results)["ECBVZeroBestN"] == "2 and 4"


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda r: r[RW].pop("best_n"), "random_walk.best_n"),
        (edit((RW, "episode_length", "z"), "0.1"), "random_walk.episode_length.z"),
        (edit((*PERT_L, "variance"), [[0.1, 0.06, 0.04, 0.8]]), "perturbed.lambda_return.variance"),
        (edit((*BV, "config", "lambdas"), [0.0, 0.4, 0.8, 1.0]), "0.5"),
    ],
)  # fmt: skip
def test_ec_a_missing_or_ill_typed_key_is_named(change, match):
    results = copy.deepcopy(fixture())
    change(results)
    with pytest.raises((ResultsError, ValueError), match=re.escape(match)):
        ec.render(results)


def test_ec_the_no_bias_claim_records_the_largest_bias_of_the_true_values(recorded):
    results = fixture()
    biases = at(*EST, "true", "lambda_return", "squared_bias")(results)
    biases[1] = ec.NOISE_TOL / 2
    true = at(*EST, "true")(results)
    worst = max(abs(b) for kind in ec.KINDS for b in true[kind]["squared_bias"])
    recorded(ec.render(results), "ec-true-no-bias", worst)


def test_ec_the_n_step_variance_claim_records_each_estimates_smallest_rise(recorded):
    results = fixture()
    est = at(*EST)(results)
    smallest = {e: float(np.min(np.diff(est[e]["n_step"]["variance"]))) for e in est}
    recorded(ec.render(results), "ec-n-step-variance-rises", smallest)


def test_ec_a_tolerance_prints_as_its_round_number(number):
    m = macros(fixture())
    tolerances = {"ECNoiseTol": ec.NOISE_TOL, "ECMonteCarloTol": ec.MONTE_CARLO_TOL,
                  "ECExactTol": ec.EXACT_TOL}  # fmt: skip
    for name, tol in tolerances.items():
        assert "." not in m[name], (name, m[name])  # no trailing zeros on a constant
        assert number(m[name])[0] == pytest.approx(tol, rel=1e-12), (name, m[name])
        power = re.fullmatch(r"1e-?\d+", f"{tol:.0e}")
        assert m[name].startswith("10^") == bool(power), (name, m[name])


def test_ec_the_monte_carlo_variance_claim_records_its_closed_form_and_tolerance(recorded):
    results = fixture()
    mc = at(*BV, "monte_carlo_variance")(results)
    recorded(ec.render(results), "ec-monte-carlo-variance", mc, ec.MC_VARIANCE_TOL)
