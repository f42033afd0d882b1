"""The extra credit's claims: survivors of a fifth random mutation sample.

Three gaps: the "less than threefold up to lambda = 0.8" claim must read the variance AT
lambda = 0.8 (found by value, wherever it sits in the grid); "an intermediate n (lambda) is
best, neither end" must refuse the LAST grid point as well as the first; and every claim's
statement, as the claims log and a refusal quote it, must be the sentence the report asserts.
For the last, each statement is written out here by hand together with the phrase of
report/sections/ec.tex that asserts it, and that phrase is looked up in the .tex itself.

Uses the hand-made three-state fixture of ``test_ec_render.py``; each test calls the renderer.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import ec
from helpers import parse_macros, raises_exactly
from test_ec_render import results  # noqa: F401  (results is the fixture)

EC_TEX = Path(__file__).resolve().parents[1] / "report" / "sections" / "ec.tex"


def _refusal(name: str, statement: str, numbers: str) -> str:
    return (
        f"claim ec:{name} is contradicted by the data: the report says '{statement}', but {numbers}"
    )


def test_slow_then_steep_reads_the_variance_at_lambda_08_wherever_it_sits(results):  # noqa: F811
    # lambdas {0, 0.8, 0.9, 1}: 0.8 is index 1, not the middle index 4 // 2 = 2. With V = v_pi
    # the variance is 0.01, 0.02, 0.05, 0.3: at lambda = 0.8, 0.02 < 3 * 0.01 = 0.03 (slow) and
    # 0.3 > 10 * 0.02 = 0.2 (steep), so the claim holds; read at 0.9 instead, 0.05 > 0.03 and
    # it would not. The other claims still hold: the variance rises, no bias, and the MSE
    # (= the variance) is lowest at lambda = 0; the V = 0 and perturbed MSEs are lowest at
    # index 2 (0.9), an intermediate lambda, so the best lambda does not grow (0.9, 0.9, 0).
    bv = results["random_walk"]["bias_variance"]
    bv["config"]["lambdas"] = [0.0, 0.8, 0.9, 1.0]
    true = bv["estimates"]["true"]["lambda_return"]
    true["variance"] = [0.01, 0.02, 0.05, 0.3]
    true["mse"] = list(true["variance"])
    out = ec.render(results)
    m = parse_macros(out["ec_macros.tex"])
    assert m["ECBVMidLambda"] == "0.8"
    assert m["ECBVTrueVarLambdaZero"] == "0.010"
    assert m["ECBVTrueVarLambdaMid"] == "0.020"
    assert m["ECBVTrueVarLambdaOne"] == "0.300"
    # 0.5 is not in this grid: "lambda = 0.5" falls back to the middle, index 2 (0.9).
    assert m["ECBVHalfLambda"] == "0.9"
    # Made slow up to 0.8 no longer (0.035 > 0.03): refused, quoting the whole variance.
    true["variance"] = [0.01, 0.035, 0.05, 0.5]
    true["mse"] = list(true["variance"])
    raises_exactly(
        _refusal(
            "true_variance_slow_then_steep",
            STATEMENTS["true_variance_slow_then_steep"][0],
            "variance = [0.01, 0.035, 0.05, 0.5]",
        ),
        ec.render,
        results,
        exc=ClaimError,
    )


def test_learning_best_at_the_last_n_is_refused(results):  # noqa: F811
    # RMS by n = 1, 2, 4 made 0.3, 0.2, 0.1: the best n is 4, the last of the grid (an end).
    results["random_walk"]["n_step_best"]["4"]["rms"] = 0.1
    raises_exactly(
        _refusal(
            "learning_best_n_intermediate",
            STATEMENTS["learning_best_n_intermediate"][0],
            "rms = [0.3, 0.2, 0.1]",
        ),
        ec.render,
        results,
        exc=ClaimError,
    )


def test_learning_best_at_the_last_lambda_is_refused(results):  # noqa: F811
    # RMS by lambda = 0, 0.5, 1 made 0.3, 0.2, 0.1: the best lambda is 1 (Monte Carlo), an end.
    # (The n claims are decided first and hold: best n = 2 of {1, 2, 4}.)
    results["random_walk"]["lambda_return_best"]["1"]["rms"] = 0.1
    raises_exactly(
        _refusal(
            "learning_best_lambda_intermediate",
            STATEMENTS["learning_best_lambda_intermediate"][0],
            "rms = [0.3, 0.2, 0.1]",
        ),
        ec.render,
        results,
        exc=ClaimError,
    )


# Every required claim: (its statement, the phrase of ec.tex that asserts it). The phrases are
# copied from the report's prose; the statements say the same in words (LaTeX spelled out).
_BIAS_FALLS = r"the squared bias falls, within sampling noise, to 0 as $n$ or $\lambda$ grows"
_INTERMEDIATE = r"intermediate values win when $V$ is not yet good"
STATEMENTS: dict[str, tuple[str, str]] = {
    "mean_length_closed_form": (
        "the measured mean episode length agrees with E[T] = c(n+1-c) from the centre state c "
        "(within 4 standard errors)",
        r"$\E_i[T]=i(n+1-i)$",
    ),
    "true_no_bias": (
        "with V = v_pi there is no bias at all (within sampling noise)",
        r"with $V=v_\pi$ there is no bias at all",
    ),
    "true_lambda_variance_rises": (
        "with V = v_pi the variance of the lambda-return rises with lambda (as proved)",
        r"The variance grows with $\lambda$ when $V=v_\pi$.",
    ),
    "true_variance_slow_then_steep": (
        "with V = v_pi the variance of the lambda-return grows slowly for moderate lambda "
        "(less than threefold up to lambda = 0.8) and steeply near 1 (more than tenfold after)",
        r"the growth is slow for moderate $\lambda$",
    ),
    "best_lambda_perturbed_intermediate": (
        "with the perturbed estimate too an intermediate lambda wins, neither end",
        _INTERMEDIATE,
    ),
}
for _v in ("zero", "perturbed", "true"):
    for _kind in ("n_step", "lambda_return"):
        STATEMENTS[f"{_v}_{_kind}_bias_falls"] = (
            f"the measured squared bias of the {_kind} target falls as n or lambda grows "
            f"(V = {_v}, within sampling noise)",
            _BIAS_FALLS,
        )
        STATEMENTS[f"{_v}_{_kind}_mc_unbiased"] = (
            "the Monte Carlo end has no bias (within sampling noise)",
            _BIAS_FALLS,
        )
    STATEMENTS[f"{_v}_n_step_variance_rises"] = (
        f"the variance of G_(t:t+n) rises with n (V = {_v})",
        r"the variance of $G_{t:t+n}$ rises with $n$ for all three estimates",
    )
for _kind in ("n_step", "lambda_return"):
    STATEMENTS[f"best_{_kind}_moves_down"] = (
        "the n or lambda that minimizes the MSE does not grow as the estimate improves "
        "(V = 0, perturbed, v_pi)",
        r"the $n$ or $\lambda$ that minimizes the MSE does not grow as the estimate improves",
    )
    STATEMENTS[f"best_{_kind}_zero_intermediate"] = (
        "with V = 0 the MSE is lowest at an intermediate n or lambda, neither end",
        _INTERMEDIATE,
    )
for _tag in ("n", "lambda"):
    STATEMENTS[f"learning_best_{_tag}_intermediate"] = (
        "in the learning study an intermediate n (lambda) is best, neither end",
        r"in the learning study (\cref{fig:ec-n-step}) an intermediate $n=\ECBestN$ is best, "
        "neither end",
    )
    STATEMENTS[f"learning_{_tag}_alpha_never_grows"] = (
        "the best step size never grows with n (lambda)",
        r"The best step size never grows with $n$ or $\lambda$",
    )


def test_every_claim_statement_is_the_reports_sentence(results):  # noqa: F811
    record = json.loads(ec.render(results)["claims_ec.json"])
    required = {d["name"]: d["statement"] for d in record["claims"] if d["kind"] == "require"}
    assert sorted(required) == sorted(STATEMENTS)
    assert required == {name: statement for name, (statement, _) in STATEMENTS.items()}
    assert ec.LENGTH_SE == 4  # the "4 standard errors" of the statement
    prose = re.sub(r"\s+", " ", EC_TEX.read_text())
    for name, (_, phrase) in STATEMENTS.items():
        assert phrase in prose, name


@pytest.mark.parametrize(
    ("name", "path", "value", "numbers"),
    [
        # The best step size by lambda 0.5, 0.1, 0.1 made 0.5, 0.1, 0.2: it grows at lambda = 1.
        (
            "learning_lambda_alpha_never_grows",
            ("lambda_return_best", "1", "alpha"),
            0.2,
            "alphas = [0.5, 0.1, 0.2]",
        ),
        # V = v_pi's variance by n made 0.01, 0.005, 0.3: it falls between n = 1 and n = 2.
        (
            "true_n_step_variance_rises",
            ("bias_variance", "estimates", "true", "n_step", "variance"),
            [0.01, 0.005, 0.3],
            "variance = [0.01, 0.005, 0.3]",
        ),
    ],
)
def test_a_false_claim_is_refused_quoting_the_reports_sentence(
    results,  # noqa: F811
    name,
    path,
    value,
    numbers,
):
    node = results["random_walk"]
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    raises_exactly(_refusal(name, STATEMENTS[name][0], numbers), ec.render, results, exc=ClaimError)
