"""Q3's renderer, class by class: every number macro, every claim's refusal, every table's frame.

Written against survivors of a third random mutation sample of ``bellman.reporting.sections.q3``
(a claim's statement text, a number dropped from a claim's record, a macro's or a table
column's digits, a table header, a column alignment), aimed at the classes they stand for:

1. every number macro equals the number worked out from the fixture by a route of its own,
   with the decimals the report shows for it (the source of each precision is named in the
   table below);
2. every ``require``-d claim, made false, is refused with a message that quotes its statement,
   written out here as the report asserts it; and the claims log records each claim's
   statement and the numbers it was judged on (recomputed here);
3. every table's header cells, and an alignment spec with one column per cell and numbers
   right-aligned.

The fixture is the study's own output (``policy_evaluation.run()``), as in
``test_q3_render.py``, whose flips (``FLIPS``: one edit per claim that makes it false) are
reused for class 2.
"""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

import test_q3_render_sample_kills as _base
from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import q3
from helpers import fixed_by_hand as _fixed
from helpers import parse_macros
from helpers import sci_by_hand as _sci
from test_q3_render import FLIPS

results, out = _base.results, _base.out  # the fixtures (a study run once per module)

# The gridworld of the assignment's Figure 2: A = (0,1) -> A' = (4,1), B = (0,3) -> B' = (2,3).
A, A_PRIME, B = (0, 1), (4, 1), (0, 3)


# ---------------------------------------------------------------------------------------------
# 1. Number macros.

# Where the decimals come from:
GRID = 1  # the value grids print one decimal, like the assignment's Figure 2 (S&B Fig. 3.2)
TABLE = 2  # the policy, gamma and long-run tables print two decimals
RECURSION = 4  # the recursion tables print four decimals (term sums to compare with v)
RHO = 4  # rho, the A/B income and the wall cost are small per-step rates: four decimals
TOL = 0  # tolerances and round-off differences: one significant digit (as QThreeRoundingTol)
RESIDUAL = 1  # residuals of the solved system: two significant digits (1 decimal, fmt_sci)


def _expected_macros(g: dict) -> dict[str, str]:
    """Every number macro of the section, recomputed from results.json with its precision."""
    arr = {k: np.asarray(g[k], dtype=float) for k in ("v_uniform", "v_up", "v_uniform_enter")}
    exp: dict[str, str] = {
        "QThreeGamma": _fixed(g["gamma"], TABLE),  # the tables' gamma column: 0.90
        "QThreeUpNorth": _fixed(g["up_probabilities"]["north"], GRID),
        "QThreeUpOther": _fixed(g["up_probabilities"]["east"], GRID),
        "QThreeMaxResidualUniform": _sci(g["recursion_check"]["max_residual_uniform"], RESIDUAL),
        "QThreeMaxResidualUp": _sci(g["recursion_check"]["max_residual_up"], RESIDUAL),
        "QThreeIterTol": _sci(g["iterative_check"]["tol"], TOL),
        "QThreeIterMaxDiff": _sci(g["iterative_check"]["max_difference"], RESIDUAL),
        "QThreeIterSweeps": str(g["iterative_check"]["sweeps"]),  # below 1000: no separator
        "QThreeRoundingTol": "1 \\times 10^{-10}",  # ROUNDING_ATOL, by hand
    }
    for key, name in (("uniform", "Uniform"), ("up", "Up"), ("uniform_at_a", "UniformAtA")):
        chk = g["recursion_check"][key]
        exp[f"QThreeRec{name}V"] = _fixed(chk["v"], RECURSION)
        # The term sum recomputed from its terms (pi * [R + gamma v']), not read from "sum".
        total = sum(t["pi"] * (t["reward"] + g["gamma"] * t["v_next"]) for t in chk["terms"])
        exp[f"QThreeRec{name}Sum"] = _fixed(total, RECURSION)
    for key, name in (
        ("v_uniform", "Uniform"),
        ("v_up", "Up"),
        ("v_uniform_enter", "UniformEnter"),
    ):
        v = arr[key]
        exp[f"QThree{name}AtA"] = _fixed(v[A], GRID)  # as the grid shows it
        exp[f"QThree{name}AtB"] = _fixed(v[B], GRID)
        exp[f"QThree{name}Min"] = _fixed(min(v.ravel()), GRID)
        exp[f"QThree{name}Max"] = _fixed(max(v.ravel()), GRID)
        exp[f"QThree{name}Mean"] = _fixed(sum(v.ravel()) / 25, TABLE)  # the "mean v" column
    exp["QThreeUniformAtAprime"] = _fixed(arr["v_uniform"][A_PRIME], TABLE)
    comp = g["policy_comparison"]
    gamma = g["gamma"]
    # The hand-designed walk rides B -> B' -> north, north -> B: 5 / (1 - gamma^3).
    exp["QThreeHandAtB"] = _fixed(5 / (1 - gamma**3), TABLE)  # the table's v(B) column
    exp["QThreeNorthWallTop"] = _fixed(-1 / (1 - gamma), TABLE)  # bumping the wall forever
    exp["QThreeHandMean"] = _fixed(comp["toward_a"]["mean"], TABLE)
    # The small-gamma sentence: A, B and the range of the 23 other cells, as the gamma table.
    small = np.asarray(g["gamma_sweep"][min(g["gamma_sweep"], key=float)]["v_uniform"])
    rest = [small[r, c] for r in range(5) for c in range(5) if (r, c) not in (A, B)]
    exp["QThreeSmallGammaAtA"] = _fixed(small[A], TABLE)
    exp["QThreeSmallGammaAtB"] = _fixed(small[B], TABLE)
    exp["QThreeSmallGammaRestMin"] = _fixed(min(rest), TABLE)
    exp["QThreeSmallGammaRestMax"] = _fixed(max(rest), TABLE)
    lr = g["long_run"]
    d = np.asarray(lr["uniform"]["stationary"])
    rho = lr["uniform"]["average_reward"]
    income = 10 * d[A] + 5 * d[B]  # rho = 10 d(A) + 5 d(B) - (rate of wall bumps)
    exp["QThreeRhoUniform"] = _fixed(rho, RHO)
    exp["QThreeRhoUp"] = _fixed(lr["up"]["average_reward"], TABLE)
    exp["QThreeIncomeAB"] = _fixed(income, RHO)
    exp["QThreeWallCost"] = _fixed(rho - income, RHO)
    last = lr["uniform"]["mean_value_by_gamma"][
        max(lr["uniform"]["mean_value_by_gamma"], key=float)
    ]
    exp["QThreeLongRunMeanMax"] = _fixed(last["mean"], GRID)  # "-1234.5": the level, not cents
    return exp


def test_q3_every_number_macro_by_hand_with_the_reports_precision(results, out):
    got = parse_macros(out["q3_macros.tex"])
    exp = _expected_macros(results["gridworld"])
    assert {k: got[k] for k in exp} == exp


def test_q3_greedy_hand_difference_printed_with_one_significant_digit(results):
    # The greedy step's values moved by 3e-12 in one cell (below SAME_VALUES_ATOL, so the claim
    # that they coincide still holds): the largest difference is 3e-12, printed like the other
    # round-off differences with one significant digit.
    r = copy.deepcopy(results)
    comp = r["gridworld"]["policy_comparison"]
    comp["greedy_uniform"]["values"] = copy.deepcopy(comp["toward_a"]["values"])
    comp["greedy_uniform"]["values"][2][2] += 3e-12
    got = parse_macros(q3.render(r)["q3_macros.tex"])["QThreeGreedyHandDiff"]
    assert got == "3 \\times 10^{-12}"
    # Identical values: the difference is written as a plain 0.
    comp["greedy_uniform"]["values"][2][2] = comp["toward_a"]["values"][2][2]
    assert parse_macros(q3.render(r)["q3_macros.tex"])["QThreeGreedyHandDiff"] == "0"


# ---------------------------------------------------------------------------------------------
# 2. Claims: the statements the report asserts, and the numbers they are judged on.

STATEMENTS = {
    "uniform_best_is_a": "under the uniform policy the best cell is A",
    "uniform_a_below_ten": "v(A) is worth less than its immediate +10",
    "uniform_a_prime_negative": "v(A') is negative",
    "uniform_b_above_five": "B is worth more than its +5",
    "uniform_worst_is_corner": "the worst cell is a corner",
    "uniform_edges_below_inward": (
        "below the top row, every edge cell is worth less than its neighbour toward the centre"
    ),
    "up_gain_almost_everywhere": (
        "the up-biased policy is better almost everywhere (in all but at most three cells)"
    ),
    "up_losers_top_row": (
        "the cells the up-biased policy does not improve are in the top row, "
        "where north bumps the wall"
    ),
    "up_losers_not_special": "none of those cells is A or B",
    "up_mean_above_uniform": "the up-biased policy has the larger mean value",
    "recursion_uniform_rounding": "the term sum equals the solved value up to rounding",
    "recursion_up_rounding": "the term sum equals the solved value up to rounding",
    "recursion_uniform_at_a_rounding": "the term sum equals the solved value up to rounding",
    "hand_is_deterministic": "the hand-designed policy is deterministic",
    "hand_columns_split": (
        "every column of the hand-designed policy reaches A or B first, "
        "the same special cell from every row"
    ),
    "hand_reaches_b": "the hand-designed walk enters B from some columns",
    "hand_b_cycle_value": "v(B) of the hand-designed policy is 5/(1-gamma^3)",
    "north_columns": (
        "always north rides A's cycle in A's column, B's in B's, and "
        "bumps the wall in every other column"
    ),
    "north_wall_value": "a top-row cell that bumps the wall forever is worth -1/(1-gamma)",
    "greedy_equals_hand": (
        "the greedy step's values coincide with the hand-designed policy's in every cell"
    ),
    "hand_and_greedy_best": (
        "the hand-designed and the greedy policy have the highest mean value of the policies tried"
    ),
    "hand_not_optimal": "the optimal values exceed the hand-designed policy's somewhere",
    "hand_never_above_optimal": "no policy beats the optimal values anywhere",
    "enter_max_next_to_a": "under the alternate reading the maximum sits next to A",
    "enter_a_not_max": "A itself is no longer the best cell",
    "small_gamma_ab_stand_out": "at the smallest gamma A and B are the two best cells",
    "walls_outweigh_ab": (
        "under the uniform policy the walls' -1's outweigh the income of A and B, so rho is "
        "negative and the mean value falls without bound as gamma -> 1 (the words 'negative' "
        "and 'falls without bound' are typed: given d >= 0 they say the same as this claim)"
    ),
    "up_rho_positive": "the up-biased policy's long-run average reward is positive",
    "scaled_mean_tends_to_rho": (
        "(1-gamma) times the mean value approaches rho: within 2% of it at the largest gamma"
    ),
    "spread_bounded": (
        "the spread max - min stays within a factor 1.5 over the gammas of the table "
        "while the mean moves by orders of magnitude"
    ),
    "spread_small_at_largest_gamma": (
        "at the largest gamma the spread is small against the common level "
        "(below a fifth of |mean|)"
    ),
    "uniform_mean_positive_at_gamma": (
        "the uniform policy's mean value is still positive at the main gamma"
    ),
    "uniform_mean_turns_negative": (
        "the uniform policy's mean value is negative at some gamma of the table"
    ),
}


@pytest.mark.parametrize(("claim", "edit"), FLIPS, ids=[name for name, _ in FLIPS])
def test_q3_false_claim_refused_quoting_its_statement(results, claim, edit):
    r = copy.deepcopy(results)
    edit(r["gridworld"])
    with pytest.raises(ClaimError) as info:
        q3.render(r)
    prefix = (
        f"claim q3:{claim} is contradicted by the data: the report says '{STATEMENTS[claim]}', but "
    )
    message = str(info.value)
    assert message.startswith(prefix)
    # ... followed by the numbers it was judged on, by name (their names do not depend on the
    # data: read them off the unflipped fixture), or "none" when it has none.
    names = list(_expected_numbers(results["gridworld"])[claim])
    rest = message[len(prefix) :]
    assert re.findall(r"(?:^|, )([a-z_]+) = ", rest) == names or (rest == "none" and not names)


def _expected_numbers(g: dict) -> dict[str, dict]:
    """The numbers each claim is judged on, recomputed from results.json (in argument order)."""
    v = np.asarray(g["v_uniform"], dtype=float)
    up = np.asarray(g["v_up"], dtype=float)
    comp = g["policy_comparison"]
    hand = np.asarray(comp["toward_a"]["values"], dtype=float)
    greedy = np.asarray(comp["greedy_uniform"]["values"], dtype=float)
    north = np.asarray(comp["north"]["values"], dtype=float)
    star = np.asarray(g["v_star"], dtype=float)
    enter = np.asarray(g["v_uniform_enter"], dtype=float)
    gamma = g["gamma"]
    losers = [[r, c] for r in range(5) for c in range(5) if not up[r, c] > v[r, c] + 1e-9]
    small = np.asarray(g["gamma_sweep"][min(g["gamma_sweep"], key=float)]["v_uniform"])
    rest = [small[r, c] for r in range(5) for c in range(5) if (r, c) not in (A, B)]
    lr = g["long_run"]
    d = np.asarray(lr["uniform"]["stationary"])
    rho = lr["uniform"]["average_reward"]
    income = 10 * d[A] + 5 * d[B]
    rows = sorted(lr["uniform"]["mean_value_by_gamma"].values(), key=lambda x: x["gamma"])
    spreads = [x["max"] - x["min"] for x in rows]
    first = comp["toward_a"]["first_jump"]
    cols = {t: [c for c in range(5) if all(row[c] == t for row in first)] for t in "AB"}
    nfirst = comp["north"]["first_jump"]
    ncols = {t: [c for c in range(5) if all(row[c] == t for row in nfirst)] for t in "AB"}
    ncols["none"] = [c for c in range(5) if all(row[c] == "none" for row in nfirst)]
    argmax_enter = [int(i) for i in np.unravel_index(np.argmax(enter), enter.shape)]
    exp = {
        "uniform_best_is_a": {
            "argmax": [int(i) for i in np.unravel_index(np.argmax(v), v.shape)],
            "a": list(A),
        },
        "uniform_a_below_ten": {"v_a": v[A]},
        "uniform_a_prime_negative": {"v_a_prime": v[A_PRIME]},
        "uniform_b_above_five": {"v_b": v[B]},
        "uniform_worst_is_corner": {
            "argmin": [int(i) for i in np.unravel_index(np.argmin(v), v.shape)]
        },
        "uniform_edges_below_inward": {"lower": 11, "edge_cells": 11},  # rows 1-3: 2, row 4: 5
        "up_gain_almost_everywhere": {"losers": losers},
        "up_losers_top_row": {"losers": losers},
        "up_losers_not_special": {"losers": losers},
        "up_mean_above_uniform": {"up": up.sum() / 25, "uniform": v.sum() / 25},
        "hand_is_deterministic": {},
        "hand_columns_split": {"to_a": cols["A"], "to_b": cols["B"]},
        "hand_reaches_b": {"to_b": cols["B"]},
        "hand_b_cycle_value": {"v_b": hand[B], "closed_form": 5 / (1 - gamma**3)},
        "north_columns": {"to_a": ncols["A"], "to_b": ncols["B"], "to_wall": ncols["none"]},
        "north_wall_value": {
            "values": [north[0, c] for c in ncols["none"]],
            "closed_form": -1 / (1 - gamma),
        },
        "greedy_equals_hand": {"max_difference": np.abs(greedy - hand).max()},
        "hand_and_greedy_best": {
            "hand": comp["toward_a"]["mean"],
            "best": max(p["mean"] for p in comp.values()),
        },
        "hand_not_optimal": {"cells_above": int(np.sum(star > hand + 1e-9))},
        "hand_never_above_optimal": {"max_excess": (hand - star).max()},
        "enter_max_next_to_a": {"argmax": argmax_enter},
        "enter_a_not_max": {"v_a": enter[A], "max": enter.max()},
        "small_gamma_ab_stand_out": {"v_a": small[A], "v_b": small[B], "rest_max": max(rest)},
        "walls_outweigh_ab": {"income": income, "walls": rho - income},
        "up_rho_positive": {"rho_up": lr["up"]["average_reward"]},
        "scaled_mean_tends_to_rho": {"scaled": rows[-1]["scaled_mean"], "rho": rho},
        "spread_bounded": {"spreads": spreads},
        "spread_small_at_largest_gamma": {"spread": spreads[-1], "mean": rows[-1]["mean"]},
        "uniform_mean_positive_at_gamma": {
            "gamma": gamma,
            "mean": lr["uniform"]["mean_value_by_gamma"][f"{gamma:g}"]["mean"],
        },
        "uniform_mean_turns_negative": {"means": [x["mean"] for x in rows]},
    }
    for key in ("uniform", "up", "uniform_at_a"):
        diff = abs(g["recursion_check"][key]["difference"])
        exp[f"recursion_{key}_rounding"] = {"difference": diff, "atol": 1e-10}
    return exp


def test_q3_claims_log_records_each_statement_and_its_numbers(results):
    # Rendered here, in the test (mutmut links a test to the code its body runs).
    record = json.loads(q3.render(copy.deepcopy(results))["claims_q3.json"])
    assert record["section"] == "q3"
    required = {d["name"]: d for d in record["claims"] if d["kind"] == "require"}
    assert sorted(required) == sorted(STATEMENTS)
    expected = _expected_numbers(results["gridworld"])
    for name, d in required.items():
        assert d["statement"] == STATEMENTS[name], name
        assert d["holds"] is True, name
        assert list(d["numbers"]) == sorted(expected[name]), name  # the record's keys sorted
        for key, value in expected[name].items():
            got = d["numbers"][key]
            assert got is not None and np.shape(got) == np.shape(value), (name, key)
            np.testing.assert_allclose(got, value, rtol=1e-12, atol=1e-12, err_msg=name)


# ---------------------------------------------------------------------------------------------
# 3. Tables: header cells, and one right-aligned column spec per numeric column.

_COLUMN = re.compile(r"(>\{[^{}]*\})?([lrc]|p\{[^{}]*\})|\|")
_NUMBER = re.compile(r"^\$-?\d+(\.\d+)?\$$")


def _columns(spec: str) -> list[str]:
    """One letter per column of a tabular spec (``p{..}`` counts as ``p``); ``|`` ignored."""
    pos, kinds = 0, []
    while pos < len(spec):
        m = _COLUMN.match(spec, pos)
        assert m, f"not a column spec at {spec[pos:]!r}"
        if m.group(2):
            kinds.append(m.group(2)[0])
        pos = m.end()
    return kinds


def _table(text: str) -> tuple[list[str], list[str] | None, list[list[str]]]:
    """Column kinds, header cells (None for a headerless grid) and body rows of a tabular."""
    lines = text.splitlines()
    spec = re.fullmatch(r"\\begin\{tabular\}\{(.*)\}", lines[0]).group(1)
    body = [x for x in lines[1:] if x.endswith((" \\\\", " \\\\ \\hline"))]
    cells = [re.sub(r" \\\\( \\hline)?$", "", x).split(" & ") for x in body]
    if "\\midrule" in lines and lines.index("\\midrule") == 3:
        return _columns(spec), cells[0], cells[1:]
    return _columns(spec), None, cells


HEADERS = {
    "q3_policies.tex": [
        "policy",
        "mean $v$",
        "min $v$",
        "max $v$",
        "$v(\\mathrm{A})$",
        "$v(\\mathrm{B})$",
        "\\#cells above uniform",
    ],
    "q3_gamma.tex": [
        "$\\gamma$",
        "policy",
        "$v(\\mathrm{A})$",
        "$v(\\mathrm{B})$",
        "min",
        "max",
        "mean",
    ],
    "q3_long_run.tex": [
        "$\\gamma$",
        "mean $v_{\\text{unif}}$",
        "$\\rho_{\\text{unif}}/(1-\\gamma)$",
        "min $v_{\\text{unif}}$",
        "max $v_{\\text{unif}}$",
        "mean $v_{\\text{up}}$",
        "$\\rho_{\\text{up}}/(1-\\gamma)$",
    ],
}
_RECURSION_HEADER = [
    "$a$",
    "$\\pi(a\\mid s)$",
    "$s'=\\mathrm{next}(s,a)$",
    "$R_a(s,s')$",
    "$v_\\pi(s')$",
    "$\\pi(a\\mid s)[R_a(s,s')+\\gamma v_\\pi(s')]$",
]
for _key in ("uniform", "up", "uniform_at_a"):
    HEADERS[f"q3_recursion_{_key}.tex"] = _RECURSION_HEADER


@pytest.mark.parametrize("name", sorted(HEADERS))
def test_q3_table_header_cells(out, name):
    _, header, _ = _table(out[name])
    assert header == HEADERS[name]


def test_q3_every_table_has_one_column_spec_per_cell_and_numbers_right_aligned(out):
    tables = [k for k, text in out.items() if text.startswith("\\begin{tabular}")]
    assert len(tables) == 11  # 5 value grids (incl. stationary d), 3 recursion tables, 3 more
    for name in tables:
        kinds, header, rows = _table(out[name])
        assert rows, name
        for row in ([header] if header else []) + rows:
            assert len(row) == len(kinds), name
        # A column whose every (non-empty) body cell is a number is right-aligned; the first
        # column is the row's key (gamma in q3_gamma is a label, not a quantity) and exempt.
        grid = header is None
        for col in range(0 if grid else 1, len(kinds)):
            cells = [re.sub(r"^\\textsuperscript\{[^}]*\}\\,", "", r[col]) for r in rows]
            cells = [c for c in cells if c]
            if cells and all(_NUMBER.match(c) for c in cells):
                assert kinds[col] == "r", (name, col)
