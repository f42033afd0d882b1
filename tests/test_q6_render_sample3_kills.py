"""Q6's renderer: its tolerance macros by hand, and its claims refused with their statements.

Written against survivors of a third random sample of ``bellman.reporting.sections.q6``: a
tolerance macro that lost its value, claims that drop or blank a number they were judged on or
shout their statement, a corner value read without its float dtype. Each test renders the
section itself (no module-scoped render: mutmut credits a fixture's calls to the first test that
uses it only); the study's fragment is computed once, as plain JSON, outside the renderer.

Refusal messages follow :meth:`Claims.require`: ``claim q6:<name> is contradicted by the data:
the report says '<statement>', but <k> = <json of v>, ...`` with the numbers in call order. The
statements are the sentences of report/q6.tex, written out here from the report's wording.
Hand values (gamma = 0.9, main reading): v*(B) = 5 + 0.9^5 * 10 / (1 - 0.9^5) = 19.4194, so
going west from the corner (0,4) into B is worth 0.9 v*(B) = 17.4775.
"""

from __future__ import annotations

import copy
import json

import pytest

from bellman.experiments.optimal_gridworld import run
from bellman.reporting.claims import ClaimError
from bellman.reporting.io import dumps_json
from bellman.reporting.sections import q6
from helpers import parse_macros, raises_exactly


@pytest.fixture(scope="module")
def fragment() -> dict:
    return json.loads(dumps_json(run().fragment()))


@pytest.fixture
def results(fragment) -> dict:
    return {"gridworld": copy.deepcopy(fragment)}


def _refusal(name: str, statement: str, numbers: str) -> str:
    return (
        f"claim q6:{name} is contradicted by the data: the report says '{statement}', but {numbers}"
    )


def test_q6_tolerance_macros_by_hand(results):
    # fmt_sci(x, 0) (tex.py): a one-digit mantissa, no decimals, "m \times 10^{e}". A larger
    # tolerance than the study's only loosens the claims judged against it.
    g = results["gridworld"]
    g["vi_tol"] = 2e-6
    g["tie_atol"] = 3e-9
    m = parse_macros(q6.render(results)["q6_macros.tex"])
    assert m["QSixTol"] == r"2 \times 10^{-6}"
    assert m["QSixTieTol"] == r"3 \times 10^{-9}"
    assert m["QSixRatioFloor"] == r"1 \times 10^{-6}"  # RATIO_FLOOR = 1e-6, documented in q6.py


def test_q6_vi_pi_refusal_names_both_readings_and_the_tolerance(results):
    g = results["gridworld"]
    g["vi_tol"] = 1e-6
    g["vi_pi_max_diff"] = 0.5  # the main reading disagrees; the alternate one agrees
    g["vi_pi_max_diff_enter"] = 0.25e-6
    raises_exactly(
        _refusal(
            "vi_pi_agree",
            "policy iteration's values agree with value iteration's to the tolerance",
            "main = 0.5, enter = 2.5e-07, tol = 1e-06",
        ),
        q6.render,
        results,
        exc=ClaimError,
    )


def test_q6_bootstrap_refusal_names_the_worst_start(results):
    # A bootstrapped return of 0 at the first start: it misses v* there by v* itself
    # (|0 - v| = v exactly), far more than every other start's round-off.
    g = results["gridworld"]
    r, col = g["trajectories"][0]["start"]
    worst = g["v_star"][r][col]
    assert worst > 1.0
    g["trajectories"][0]["bootstrapped_return"] = 0.0
    raises_exactly(
        _refusal(
            "bootstrap_gives_v_main",
            "the discounted rewards plus gamma^H v*(s_H) give back v* of the start",
            f"worst = {json.dumps(worst)}",
        ),
        q6.render,
        results,
        exc=ClaimError,
    )


def test_q6_corner_refusal_quotes_an_integer_value_via_a_as_a_real_number(results):
    # results.json may spell whole values without a decimal point. Values via A of 20 everywhere
    # and via B of 10 except 30 at the corner: still only the corner heads for B (B's own cell is
    # excepted), but going west into B (0.9 v*(B) = 17.4775) no longer beats 20 via A.
    g = results["gridworld"]
    cf = g["closed_forms"]["in"]
    cf["value_via"]["A"] = [[20] * 5 for _ in range(5)]
    cf["value_via"]["B"] = [[10] * 5 for _ in range(5)]
    cf["value_via"]["B"][0][4] = 30
    via_b = 0.9 * g["v_star"][0][3]
    assert via_b == pytest.approx(0.9 * (5 + 0.9**5 * 10 / (1 - 0.9**5)), abs=1e-8)
    raises_exactly(
        _refusal(
            "corner_b_wins",
            "at the corner (0,4) going to B beats going round it to A",
            f"via_b = {json.dumps(via_b)}, via_a = 20.0",
        ),
        q6.render,
        results,
        exc=ClaimError,
    )


def test_q6_closed_forms_refusal_quotes_its_statement(results):
    g = results["gridworld"]
    g["vi_tol"] = 1e-6
    g["closed_forms"]["in"]["max_abs_diff"] = 0.5  # above 10 * tol
    raises_exactly(
        _refusal(
            "closed_forms_agree_main",
            "the closed forms agree with value iteration to within the tolerance",
            "max_abs_diff = 0.5, tol = 1e-06",
        ),
        q6.render,
        results,
        exc=ClaimError,
    )
    g["closed_forms"]["in"]["max_abs_diff"] = 1e-6
    g["closed_forms"]["enter"]["max_abs_diff"] = 1.5e-5  # 10 * tol = 1e-5 exceeded
    raises_exactly(
        _refusal(
            "closed_forms_agree_enter",
            "the closed forms agree with value iteration to within the tolerance",
            "max_abs_diff = 1.5e-05, tol = 1e-06",
        ),
        q6.render,
        results,
        exc=ClaimError,
    )
