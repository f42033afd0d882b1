"""Q3's renderer: survivors of a fourth random mutation sample.

A corner of the worst-cell claim, the digits of the long-run table's rho/(1-gamma) columns and
of the recursion check's difference macro. Each test calls the renderer itself (not only
through a fixture).

Fixtures (the study's own output) come from ``test_q3_render_sample3_kills.py``.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import q3
from helpers import parse_macros
from test_q3_render_sample3_kills import _sci, results  # noqa: F401  (fixture)


def test_q3_worst_cell_next_to_a_corner_is_no_corner(results):  # noqa: F811
    # (1, 0) is on the west edge but not a corner of the 5x5 grid: making it the minimum
    # must be refused as "the worst cell is a corner".
    r = copy.deepcopy(results)
    r["gridworld"]["v_uniform"][1][0] = -50.0
    with pytest.raises(ClaimError) as info:
        q3.render(r)
    assert str(info.value).startswith(
        "claim q3:uniform_worst_is_corner is contradicted by the data: "
        "the report says 'the worst cell is a corner'"
    )


def test_q3_long_run_rho_columns_have_two_decimals(results):  # noqa: F811
    # The long-run table prints two decimals (like every column of it): 1.23456 -> 1.23 and
    # 6.54321 -> 6.54, never a third decimal.
    g = copy.deepcopy(results["gridworld"])
    for row in g["long_run"]["uniform"]["mean_value_by_gamma"].values():
        row["rho_over_one_minus_gamma"] = 1.23456
    for row in g["long_run"]["up"]["mean_value_by_gamma"].values():
        row["rho_over_one_minus_gamma"] = 6.54321
    stationary = np.asarray(g["long_run"]["uniform"]["stationary"])
    table = q3._long_run_tables(g, stationary)["q3_long_run.tex"]
    n_rows = len(g["long_run"]["uniform"]["mean_value_by_gamma"])
    assert table.count("$1.23$") == n_rows and "$1.235$" not in table
    assert table.count("$6.54$") == n_rows and "$6.543$" not in table


def test_q3_recursion_difference_macro_one_significant_digit(results):  # noqa: F811
    # A rounding-level difference is printed as a power of ten with one significant digit:
    # |-2.6e-15| -> 3 \times 10^{-15} (fmt_sci with 0 mantissa decimals).
    r = copy.deepcopy(results)
    r["gridworld"]["recursion_check"]["uniform"]["difference"] = -2.6e-15
    macros = parse_macros(q3.render(r)["q3_macros.tex"])
    name = q3._NAMES["uniform"]
    assert macros[f"QThreeRec{name}Diff"] == _sci(2.6e-15, 0) == "3 \\times 10^{-15}"
