"""Q3's renderer: survivors of a fifth random mutation sample, covered class by class.

The survivors (a claim recording ``argmin=None``, a long-run and a gamma-table header in
capitals, the recursion table's term column with five decimals, the ``ArgMin`` macros printing
the column twice, the gamma table's "up-biased" label spoiled) were all checked by earlier tests
that read a module-scoped ``out`` fixture, which mutmut credits to the first test using it only,
or were not checked at all (the argmin/argmax macros, the bodies of the recursion, gamma,
long-run and policy tables). Every test here calls ``q3.render`` in its own body and checks a
whole class:

1. every macro of the section (the complete set), recomputed from results.json by a route of
   its own, at the precision the report prints it;
2. every cell macro (argmin, argmax, the checked cell) names (row, column), on data spoiled so
   that no expected cell lies on the diagonal, where row and column could be swapped unseen;
3. the claims log: every statement and the numbers each claim was judged on (the test of
   ``test_q3_render_sample3_kills.py``, which now renders in its own body);
4. every table: its header cells, and under each header the quantity it names, recomputed
   (the recursion terms from the gridworld's rules, the gamma and policy tables' statistics
   from the value grids, rho / (1 - gamma) from rho), with the table's decimals.

The study's output (plain JSON) is computed once per module by the fixture of
``test_q3_render_sample_kills.py``; the expected-value helpers of
``test_q3_render_sample3_kills.py`` are reused, not copied.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from bellman.reporting.sections import q3
from helpers import figure2_step as _step
from helpers import parse_macros
from test_q3_render_sample3_kills import (
    A_PRIME,
    HEADERS,
    RECURSION,
    TABLE,
    TOL,
    A,
    _expected_macros,
    _fixed,
    _sci,
    _table,
    results,  # noqa: F401  (fixture)
)

# Figure 2 of the assignment: B = (0,3) jumps to B' = (2,3) paying +5, A = (0,1) to A' paying
# +10; a move off the 5x5 grid stays put and pays -1, every other move pays 0.
B, B_PRIME = (0, 3), (2, 3)
N = 5
ATOL = 1e-9  # "improves a cell": more than round-off (the values differ by 0.5 or more)
MOVES = {"north": (-1, 0), "south": (1, 0), "east": (0, 1), "west": (0, -1)}
MARKS = {A: "A", A_PRIME: "A'", B: "B", B_PRIME: "B'"}


def _cells(grid) -> list[tuple[float, int, int]]:
    return [(float(x), r, c) for r, row in enumerate(grid) for c, x in enumerate(row)]


def _argmin(grid) -> str:
    # The first cell in reading order (row by row) among the smallest: min of (v, r, c).
    _, r, c = min(_cells(grid))
    return f"({r},{c})"


def _argmax(grid) -> str:
    _, r, c = max((v, -r, -c) for v, r, c in _cells(grid))
    return f"({-r},{-c})"


def _words(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _render(res: dict) -> dict[str, str]:
    return q3.render(copy.deepcopy(res))


def _above(values, uniform) -> int:
    """Cells where a policy's values beat the uniform policy's by more than round-off."""
    return int(np.sum(np.asarray(values, dtype=float) > np.asarray(uniform, dtype=float) + ATOL))


# ---------------------------------------------------------------------------------------------
# 1. Every macro.


def _all_macros(g: dict) -> dict[str, str]:
    exp = _expected_macros(g)  # ~50 number macros, each by its own route
    u = g["v_uniform"]
    comp = g["policy_comparison"]
    rc = g["recursion_check"]
    exp["QThreeCheckCell"] = "({},{})".format(*rc["uniform"]["cell"])
    for key, name in (("uniform", "Uniform"), ("up", "Up"), ("uniform_at_a", "UniformAtA")):
        d = abs(rc[key]["difference"])
        exp[f"QThreeRec{name}Diff"] = _sci(d, TOL) if d else "0"
    for key, name in (
        ("v_uniform", "Uniform"),
        ("v_up", "Up"),
        ("v_uniform_enter", "UniformEnter"),
    ):
        exp[f"QThree{name}ArgMin"] = _argmin(g[key])
    exp["QThreeUniformEnterArgMax"] = _argmax(g["v_uniform_enter"])

    exp["QThreeNorthAbove"] = str(_above(comp["north"]["values"], u))
    exp["QThreeUpAbove"] = str(_above(g["v_up"], u))
    exp["QThreeEdgeCells"] = "11"  # below the top row: rows 1-3 two edge cells each, row 4 five
    losers = [f"$({r},{c})$" for x, r, c in _cells(g["v_up"]) if not x > u[r][c] + ATOL]
    exp["QThreeUpLosers"] = _words(losers) if losers else "no cell"
    # The hand-designed walk goes north, then along row 0 toward A: from columns 0-2 it
    # enters A first, from column 3 (B itself) and 4 (west through B) B; always north reaches
    # A in A's column 1, B in column 3, and bumps the wall in the others.
    exp["QThreeHandAColumns"] = "0, 1 and 2"
    exp["QThreeHandBColumns"] = "3 and 4"
    exp["QThreeHandBColumnsWord"] = "columns"
    exp["QThreeNorthWallColumns"] = "0, 2 and 4"
    hand = np.asarray(comp["toward_a"]["values"], dtype=float)
    diff = float(np.abs(np.asarray(comp["greedy_uniform"]["values"]) - hand).max())
    exp["QThreeGreedyHandDiff"] = _sci(diff, TOL) if diff else "0"
    star = np.asarray(g["v_star"], dtype=float)
    exp["QThreeStarAboveHand"] = str(int(np.sum(star > hand + ATOL)))
    hand_above = _above(comp["toward_a"]["values"], u)
    exp["QThreeHandAboveWords"] = "every one" if hand_above == N * N else str(hand_above)
    exp["QThreeSmallGamma"] = f"{min(float(k) for k in g['gamma_sweep']):g}"
    lr = g["long_run"]["uniform"]
    rows = sorted(lr["mean_value_by_gamma"].values(), key=lambda r: r["gamma"])
    spreads = [r["max"] - r["min"] for r in rows]
    exp["QThreeSpreadMin"] = _fixed(min(spreads), 1)
    exp["QThreeSpreadMax"] = _fixed(max(spreads), 1)
    exp["QThreeLongRunGammaMax"] = f"{rows[-1]['gamma']:g}"
    neg = [r for r in rows if r["mean"] < 0][0]
    exp["QThreeNegGamma"] = f"{neg['gamma']:g}"
    exp["QThreeNegMean"] = _fixed(neg["mean"], TABLE)
    exp["QThreeNegRho"] = _fixed(lr["average_reward"] / (1 - neg["gamma"]), TABLE)
    return exp


def test_q3_every_macro_of_the_section_by_its_own_route(results):  # noqa: F811
    got = parse_macros(_render(results)["q3_macros.tex"])
    assert got == _all_macros(results["gridworld"])


# ---------------------------------------------------------------------------------------------
# 2. Cell macros: (row, column), never a diagonal cell where the two could be swapped unseen.


def test_q3_cell_macros_name_row_then_column_off_the_diagonal(results):  # noqa: F811
    r = copy.deepcopy(results)
    g = r["gridworld"]
    # Move the uniform grids' minimum from the corner (4,4) to the corner (4,0): -3 is below
    # every other value (-1.98 the lowest) and still below its inward neighbour (3,1).
    g["v_uniform"][4][0] = -3.0
    g["v_uniform_enter"][4][0] = -3.0
    # The up-biased grid's minimum is (0,4) already; the checked cell becomes (3,1).
    g["recursion_check"]["uniform"]["cell"] = [3, 1]
    out = q3.render(r)
    m = parse_macros(out["q3_macros.tex"])
    assert m["QThreeUniformArgMin"] == "(4,0)"
    assert m["QThreeUniformEnterArgMin"] == "(4,0)"
    assert m["QThreeUpArgMin"] == "(0,4)"  # 0.86, the top-right corner bumping the wall
    assert m["QThreeUniformEnterArgMax"] == "(0,2)"  # 5.07, east of A, next to it
    assert m["QThreeCheckCell"] == "(3,1)"
    record = {d["name"]: d for d in json.loads(out["claims_q3.json"])["claims"]}
    assert record["uniform_worst_is_corner"]["numbers"] == {"argmin": [4, 0]}
    assert record["enter_max_next_to_a"]["numbers"] == {"argmax": [0, 2]}
    # A third cell of the top row, (0,2), made the up-biased grid's worst (0.5 < 0.86); it
    # becomes the third cell the up-biased policy does not improve, still allowed.
    g["v_up"][0][2] = 0.5
    m = parse_macros(q3.render(r)["q3_macros.tex"])
    assert m["QThreeUpArgMin"] == "(0,2)"
    assert m["QThreeUpLosers"] == "$(0,0)$, $(0,2)$ and $(0,4)$"


# ---------------------------------------------------------------------------------------------
# 3. The claims log: ``test_q3_claims_log_records_each_statement_and_its_numbers`` of
#    ``test_q3_render_sample3_kills.py`` (it renders in its own body since this sample).


# ---------------------------------------------------------------------------------------------
# 4. Tables: the header cells, and under each header the quantity it names.


def _money(x: float) -> str:
    return f"${_fixed(x, TABLE)}$"


def _check(text: str, header: list[str], rows: list[dict[str, str]]) -> None:
    """The table's header is ``header``; its rows are ``rows`` (header cell -> text)."""
    _, got_header, body = _table(text)
    assert got_header == header
    assert [dict(zip(header, row, strict=True)) for row in body] == rows


def _grid_rows(grid, digits: int) -> list[list[str]]:
    return [
        [
            (f"\\textsuperscript{{{MARKS[(r, c)]}}}\\," if (r, c) in MARKS else "")
            + f"${_fixed(x, digits)}$"
            for c, x in enumerate(row)
        ]
        for r, row in enumerate(grid)
    ]


@pytest.mark.parametrize("key", ["uniform", "up", "uniform_at_a"])
def test_q3_recursion_table_terms_from_the_gridworlds_rules(results, key):  # noqa: F811
    g = results["gridworld"]
    chk = g["recursion_check"][key]
    cell = tuple(chk["cell"])
    assert cell == ((0, 1) if key == "uniform_at_a" else (2, 2))  # A, and the centre cell
    v = g["v_up"] if key == "up" else g["v_uniform"]
    pi = g["up_probabilities"] if key == "up" else dict.fromkeys(MOVES, 0.25)
    head = HEADERS[f"q3_recursion_{key}.tex"]
    rows, total = [], 0.0
    for action in ("north", "south", "east", "west"):
        (r, c), reward = _step(cell, action)
        term = pi[action] * (reward + g["gamma"] * v[r][c])
        total += term
        values = [action, f"${pi[action]:.2f}$", f"$({r},{c})$", f"${reward:.0f}$"]
        values += [f"${_fixed(v[r][c], RECURSION)}$", f"${_fixed(term, RECURSION)}$"]
        rows.append(dict(zip(head, values, strict=True)))
    # The last row: the sum of the terms, under the term column only.
    last = ["\\midrule sum", "", "", "", "", f"${_fixed(total, RECURSION)}$"]
    rows.append(dict(zip(head, last, strict=True)))
    _check(_render(results)[f"q3_recursion_{key}.tex"], head, rows)


def test_q3_gamma_table_columns_hold_what_their_headers_name(results):  # noqa: F811
    g = results["gridworld"]
    rows = []
    for gamma in sorted(g["gamma_sweep"], key=float):
        entry = g["gamma_sweep"][gamma]
        # The report calls the two policies "uniform" and "up-biased" (q3.tex's captions).
        for pol, label in (("v_uniform", "uniform"), ("v_up", "up-biased")):
            flat = [x for row in entry[pol] for x in row]
            rows.append(
                {
                    "$\\gamma$": f"${float(gamma):.2f}$",
                    "policy": label,
                    "$v(\\mathrm{A})$": _money(entry[pol][A[0]][A[1]]),
                    "$v(\\mathrm{B})$": _money(entry[pol][B[0]][B[1]]),
                    "min": _money(min(flat)),
                    "max": _money(max(flat)),
                    "mean": _money(sum(flat) / len(flat)),
                }
            )
    _check(_render(results)["q3_gamma.tex"], HEADERS["q3_gamma.tex"], rows)


def test_q3_long_run_table_columns_hold_what_their_headers_name(results):  # noqa: F811
    lr = results["gridworld"]["long_run"]
    rho, rho_up = lr["uniform"]["average_reward"], lr["up"]["average_reward"]
    rows = []
    for key in sorted(lr["uniform"]["mean_value_by_gamma"], key=float):
        uni, up, gamma = (
            lr["uniform"]["mean_value_by_gamma"][key],
            lr["up"]["mean_value_by_gamma"][key],
            float(key),
        )
        rows.append(
            {
                "$\\gamma$": f"${gamma:g}$",
                "mean $v_{\\text{unif}}$": _money(uni["mean"]),
                "$\\rho_{\\text{unif}}/(1-\\gamma)$": _money(rho / (1 - gamma)),
                "min $v_{\\text{unif}}$": _money(uni["min"]),
                "max $v_{\\text{unif}}$": _money(uni["max"]),
                "mean $v_{\\text{up}}$": _money(up["mean"]),
                "$\\rho_{\\text{up}}/(1-\\gamma)$": _money(rho_up / (1 - gamma)),
            }
        )
    # At the main gamma the uniform row's statistics are those of the solved grid.
    flat = [x for row in results["gridworld"]["v_uniform"] for x in row]
    main = rows[
        [float(k) for k in sorted(lr["uniform"]["mean_value_by_gamma"], key=float)].index(0.9)
    ]
    assert main["min $v_{\\text{unif}}$"] == _money(min(flat))
    assert main["max $v_{\\text{unif}}$"] == _money(max(flat))
    _check(_render(results)["q3_long_run.tex"], HEADERS["q3_long_run.tex"], rows)


def test_q3_policy_table_columns_hold_what_their_headers_name(results):  # noqa: F811
    comp = results["gridworld"]["policy_comparison"]
    u = comp["uniform"]["values"]
    expected = {}
    for pol in comp.values():
        flat = [x for row in pol["values"] for x in row]
        above = _above(pol["values"], u)
        expected[pol["label"]] = {
            "policy": pol["label"],
            "mean $v$": _money(sum(flat) / len(flat)),
            "min $v$": _money(min(flat)),
            "max $v$": _money(max(flat)),
            "$v(\\mathrm{A})$": _money(pol["values"][A[0]][A[1]]),
            "$v(\\mathrm{B})$": _money(pol["values"][B[0]][B[1]]),
            "\\#cells above uniform": f"${above}$",
        }
    header = HEADERS["q3_policies.tex"]
    _, got_header, body = _table(_render(results)["q3_policies.tex"])
    assert got_header == header
    got = [dict(zip(header, row, strict=True)) for row in body]
    assert sorted(got, key=lambda x: x["policy"]) == sorted(
        expected.values(), key=lambda x: x["policy"]
    )
    # Worst to best mean value, down the table.
    means = [float(x["mean $v$"].strip("$")) for x in got]
    assert means == sorted(means)


def test_q3_value_grids_one_decimal_stationary_three_with_the_marks(results):  # noqa: F811
    g = results["gridworld"]
    out = _render(results)
    for key in ("v_uniform", "v_up", "v_uniform_enter", "v_up_enter"):
        kinds, header, body = _table(out[f"q3_{key}.tex"])
        assert header is None and kinds == ["r"] * N
        assert body == _grid_rows(g[key], 1), key  # like Figure 2: one decimal
    # d is a distribution over 25 cells (about 0.04 each): three decimals.
    _, header, body = _table(out["q3_stationary.tex"])
    assert header is None
    assert body == _grid_rows(g["long_run"]["uniform"]["stationary"], 3)
