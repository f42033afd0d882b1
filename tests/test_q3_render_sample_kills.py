"""Q3's renderer against the report that reads it, and its claims log on numbers worked by hand.

Written against survivors of a random mutation sample of ``bellman.reporting.sections.q3``: a
macro under another name than the one ``report/sections/q3.tex`` uses, a table written under
another file name than the one it ``\\input``-s, a header naming a cell other than A or B (the
grids' marks), a long-run header that is not the uniform one's twin, the "no cell" wording when
the up-biased policy improves every cell, a claim that drops a number it was judged on, and a
record that depends on how results.json spells a whole number.

The fixture is the study's own output (``policy_evaluation.run()``, under a second), as in
``test_q3_render.py``; every expected value below is worked out from the gridworld's definition
or recomputed from the fixture's inputs by a separate route, never read from the renderer.
"""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

from bellman import paths
from bellman.envs.gridworld import Gridworld
from bellman.experiments.optimal_gridworld import run as run_optimal
from bellman.experiments.policy_evaluation import run
from bellman.reporting.io import dumps_json
from bellman.reporting.sections import q3
from helpers import parse_macros

WORLD = Gridworld()
GAMMA = 0.9


@pytest.fixture(scope="module")
def results() -> dict:
    g = json.loads(dumps_json(run()))
    g["v_star"] = json.loads(dumps_json(run_optimal().fragment()))["v_star"]
    return {"gridworld": g}


@pytest.fixture(scope="module")
def out(results) -> dict[str, str]:
    return q3.render(copy.deepcopy(results))


def _report_text() -> str:
    return "".join(p.read_text(encoding="utf-8") for p in sorted(paths.REPORT.rglob("*.tex")))


def _body(table: str) -> tuple[list[str], list[list[str]]]:
    """Header cells and body rows of a booktabs ``tabular`` written by ``tex.tabular``."""
    lines = table.splitlines()
    top, mid, bottom = (
        lines.index("\\toprule"),
        lines.index("\\midrule"),
        lines.index("\\bottomrule"),
    )

    def cells(line: str) -> list[str]:
        assert line.endswith(" \\\\")
        return line[: -len(" \\\\")].split(" & ")

    assert mid == top + 2
    return cells(lines[top + 1]), [cells(x) for x in lines[mid + 1 : bottom]]


def _record(out: dict[str, str]) -> dict[str, dict]:
    return {d["name"]: d for d in json.loads(out["claims_q3.json"])["claims"]}


def test_q3_every_macro_the_report_uses_is_defined_under_its_name(out):
    used = set(re.findall(r"\\(QThree[A-Za-z]*)", _report_text()))
    defined = parse_macros(out["q3_macros.tex"])
    assert used, "the report uses Q3 macros"
    assert sorted(used - set(defined)) == []
    # Every macro of the section carries its prefix, spelled as the report spells it.
    assert all(k.startswith("QThree") for k in defined)


def test_q3_every_generated_file_the_report_inputs_is_written(out):
    inputs = set(re.findall(r"\\input\{generated/(q3_[A-Za-z_]+)\}", _report_text()))
    written = {k.removesuffix(".tex") for k in out if k.endswith(".tex")}
    assert inputs == written  # q3_macros is input by main.tex, every table by q3.tex
    assert set(out) == {f"{k}.tex" for k in written} | {"claims_q3.json"}


def test_q3_no_generated_text_carries_a_stray_marker(out):
    # No sentence, header or macro of the report contains "XX" (mutmut's string marker).
    assert [k for k, text in out.items() if "XX" in text or "XX" in k] == []


def test_q3_spread_and_first_negative_mean_macros_by_hand(results, out):
    # Recomputed from the long-run rows: spread = max - min of v_uniform at each gamma; the
    # first gamma (increasing) with a negative mean, and rho / (1 - gamma) there.
    lr = results["gridworld"]["long_run"]
    rows = sorted(lr["uniform"]["mean_value_by_gamma"].values(), key=lambda r: r["gamma"])
    spreads = [r["max"] - r["min"] for r in rows]
    first_negative = [r for r in rows if r["mean"] < 0][0]
    rho = lr["uniform"]["average_reward"]
    m = parse_macros(out["q3_macros.tex"])
    assert m["QThreeSpreadMin"] == f"{min(spreads):.1f}"
    assert m["QThreeSpreadMax"] == f"{max(spreads):.1f}"
    assert m["QThreeNegGamma"] == f"{first_negative['gamma']:g}"
    assert m["QThreeNegMean"] == f"{first_negative['mean']:.2f}"
    assert m["QThreeNegRho"] == f"{rho / (1 - first_negative['gamma']):.2f}"


def test_q3_policy_and_gamma_tables_name_the_cells_a_and_b_and_hold_their_values(results, out):
    g = results["gridworld"]
    marks = {WORLD.a: "A", WORLD.b: "B"}
    assert {q3.MARKS[c] for c in marks} == {"A", "B"}  # the grids' labels of the two cells
    header, rows = _body(out["q3_policies.tex"])
    by_mean = sorted(g["policy_comparison"].values(), key=lambda r: r["mean"])
    assert len(rows) == len(by_mean)
    for cell, name in marks.items():
        col = header.index(f"$v(\\mathrm{{{name}}})$")
        for row, pol in zip(rows, by_mean, strict=True):
            assert row[col] == f"${pol['values'][cell[0]][cell[1]]:.2f}$"
    header, rows = _body(out["q3_gamma.tex"])
    sweep = [(row, pol) for row in g["gamma_sweep"].values() for pol in ("v_uniform", "v_up")]
    assert len(rows) == len(sweep) == 6
    for cell, name in marks.items():
        col = header.index(f"$v(\\mathrm{{{name}}})$")
        for row, (data, pol) in zip(rows, sweep, strict=True):
            assert row[col] == f"${data[pol][cell[0]][cell[1]]:.2f}$"


def test_q3_long_run_table_labels_the_up_columns_like_the_uniform_ones(results, out):
    header, rows = _body(out["q3_long_run.tex"])
    assert header[0] == r"$\gamma$"
    # Columns 2-5 are the uniform policy's, 6-7 the up-biased one's: the same two quantities
    # (mean value, rho / (1 - gamma)) with "unif" for "up".
    twin = {1: 5, 2: 6}
    for u, p in twin.items():
        assert r"{\text{unif}}" in header[u]
        assert header[p] == header[u].replace(r"{\text{unif}}", r"{\text{up}}")
    lr = results["gridworld"]["long_run"]
    rho_up = lr["up"]["average_reward"]
    gammas = sorted(float(k) for k in lr["uniform"]["mean_value_by_gamma"])
    assert [r[0] for r in rows] == [f"${x:g}$" for x in gammas]
    for row, gm in zip(rows, gammas, strict=True):
        assert row[6] == f"${rho_up / (1 - gm):.2f}$"  # rho_up / (1 - gamma), by hand


def _up_above_uniform_except(g: dict, cells: list[tuple[int, int]]) -> None:
    """v_up = v_uniform + 1 everywhere, except equal to v_uniform in ``cells``."""
    g["v_up"] = [
        [v + (0.0 if (r, c) in cells else 1.0) for c, v in enumerate(row)]
        for r, row in enumerate(g["v_uniform"])
    ]


@pytest.mark.parametrize(
    ("losers", "words"),
    [
        ([], "no cell"),
        ([(0, 2)], "$(0,2)$"),
        ([(0, 0), (0, 4)], "$(0,0)$ and $(0,4)$"),
        ([(0, 0), (0, 2), (0, 4)], "$(0,0)$, $(0,2)$ and $(0,4)$"),
    ],
)
def test_q3_up_losers_worded_from_the_cells_not_improved(results, losers, words):
    r = copy.deepcopy(results)
    _up_above_uniform_except(r["gridworld"], losers)
    out = q3.render(r)
    assert parse_macros(out["q3_macros.tex"])["QThreeUpLosers"] == words
    record = _record(out)
    # The two claims about the losers are decided only when there are losers.
    assert ("up_losers_top_row" in record) == bool(losers)
    assert ("up_losers_not_special" in record) == bool(losers)
    if losers:
        assert record["up_losers_top_row"]["numbers"] == {"losers": [list(x) for x in losers]}


def test_q3_claims_record_the_numbers_they_were_judged_on(out):
    rec = _record(out)
    # Hand-designed policy: B -> B' -> north, north -> B, a 3-step cycle paying 5:
    # v(B) = 5 / (1 - 0.9^3) = 18.4502; the claim names the value and the closed form.
    b_cycle = 5 / (1 - GAMMA**3)
    nums = rec["hand_b_cycle_value"]["numbers"]
    assert set(nums) == {"v_b", "closed_form"}
    assert nums["v_b"] == pytest.approx(b_cycle, abs=1e-9)
    assert nums["closed_form"] == pytest.approx(b_cycle, rel=1e-15)
    # Always north: the top-row cells of columns 0, 2, 4 bump the wall, -1 / (1 - 0.9) = -10.
    nums = rec["north_wall_value"]["numbers"]
    assert set(nums) == {"values", "closed_form"}
    assert nums["values"] == pytest.approx([-10.0] * 3, abs=1e-9)
    assert nums["closed_form"] == pytest.approx(-10.0, rel=1e-15)
    assert rec["north_columns"]["numbers"] == {"to_a": [1], "to_b": [3], "to_wall": [0, 2, 4]}
    assert rec["hand_columns_split"]["numbers"] == {"to_a": [0, 1, 2], "to_b": [3, 4]}
    # Below the top row: rows 1-3 have two edge cells each, row 4 five: 11, all below inward.
    assert rec["uniform_edges_below_inward"]["numbers"] == {"lower": 11, "edge_cells": 11}
    assert rec["uniform_best_is_a"]["numbers"] == {"argmax": [0, 1], "a": [0, 1]}
    for key in ("uniform", "up", "uniform_at_a"):
        nums = rec[f"recursion_{key}_rounding"]["numbers"]
        assert set(nums) == {"difference", "atol"} and nums["atol"] == 1e-10


def test_q3_output_does_not_depend_on_how_json_spells_a_whole_number(results):
    # Two routes to the same numbers: the alternate-reading grids as floats (3.0) and as JSON
    # integers (3). Every file, the claims log included, must be the same text.
    as_float, as_int = copy.deepcopy(results), copy.deepcopy(results)
    for key in ("v_uniform_enter", "v_up_enter"):
        grid = np.round(100 * np.asarray(results["gridworld"][key]))
        as_float["gridworld"][key] = [[float(x) for x in row] for row in grid]
        as_int["gridworld"][key] = [[int(x) for x in row] for row in grid]
    a, b = q3.render(as_float), q3.render(as_int)
    assert a == b
    # The claims on that grid were judged on (and record) the values as numbers.
    enter = _record(a)["enter_a_not_max"]["numbers"]
    g = as_float["gridworld"]["v_uniform_enter"]
    assert enter == {"v_a": g[0][1], "max": max(max(row) for row in g)}
    assert all(isinstance(v, float) for v in enter.values())
