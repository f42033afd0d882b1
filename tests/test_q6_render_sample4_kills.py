"""Q6's renderer: hand-built error curves, claims' recorded numbers, the q* table's header.

Written against survivors of a fourth random sample of ``bellman.reporting.sections.q6``: the
ratio floor taken as inclusive, the ratio-gap macro's bound started from e[1], a digit more on
the VI/PI difference, claims that drop a number they were judged on, and a stray marker in the q*
header. Each test renders the section
itself (mutmut credits a module-scoped fixture's calls to the first test that uses it only);
the study's fragment is computed once, as plain JSON, outside the renderer.
"""

from __future__ import annotations

import json

import pytest

import test_q6_render_sample3_kills as _base
from bellman.envs.gridworld import ACTIONS
from bellman.reporting.sections import q6
from helpers import parse_macros

fragment, results = _base.fragment, _base.results  # the fixtures


def _record(out: dict[str, str]) -> dict[str, dict]:
    return {d["name"]: d for d in json.loads(out["claims_q6.json"])["claims"]}


def _key(g: dict, gamma: float) -> str:
    (key,) = [k for k in g["vi_errors_by_gamma"] if float(k) == gamma]
    return key


def _set_curve(g: dict, gamma: float, errors: list[float]) -> None:
    # A hand-made error curve for one gamma, with residuals of 1 (so that the a-posteriori
    # estimate gamma / (1 - gamma) * 1 = 1 at gamma = 0.5 stays above every error after e[0]).
    key = _key(g, gamma)
    g["vi_errors_by_gamma"][key] = errors
    g["vi_residuals_by_gamma"][key] = [1.0] * (len(errors) - 1)


def test_q6_error_at_the_floor_is_not_above_it(results):
    # gamma = 0.5, errors 1, 0.5, then exactly RATIO_FLOOR = 1e-6. The bound is 1, 0.5, 0.25:
    # the first two sit on it (ratio 1), the last is not *above* the floor, so it is left out
    # of the ratio ("while above the floor"): the gap is 0 and the claim holds. Counting it
    # would give a ratio of 4e-6, a gap of ~1, and a refusal.
    g = results["gridworld"]
    _set_curve(g, 0.5, [1.0, 0.5, q6.RATIO_FLOOR])
    out = q6.render(results)
    rec = _record(out)["error_on_bound_Half"]
    assert rec["numbers"] == {"gamma": 0.5, "gap": 0.0}
    assert parse_macros(out["q6_macros.tex"])["QSixRatioGapHalf"] == "0"  # fmt_sci(0.0) = "0"


def test_q6_ratio_gap_macro_measures_against_the_bound_from_e0(results):
    # gamma = 0.5, errors 1, 0.5, 0.249: bound e[0] * 0.5^t = 1, 0.5, 0.25, ratios 1, 1, 0.996,
    # largest |ratio - 1| = 0.004 -> fmt_sci(0.004, 0) = "4 \times 10^{-3}".
    g = results["gridworld"]
    _set_curve(g, 0.5, [1.0, 0.5, 0.249])
    out = q6.render(results)
    assert parse_macros(out["q6_macros.tex"])["QSixRatioGapHalf"] == r"4 \times 10^{-3}"
    assert _record(out)["error_on_bound_Half"]["numbers"]["gap"] == pytest.approx(0.004)


def test_q6_vi_pi_difference_macro_has_one_decimal(results):
    # fmt_sci(x, 1): one decimal in the mantissa; 3e-7 -> "3.0 \times 10^{-7}".
    g = results["gridworld"]
    g["vi_pi_max_diff"] = 3e-7
    g["vi_tol"] = 1e-6
    out = q6.render(results)
    assert parse_macros(out["q6_macros.tex"])["QSixVIPIDiff"] == r"3.0 \times 10^{-7}"


def test_q6_claims_record_cells_and_targets_by_gamma(results):
    g = results["gridworld"]
    out = q6.render(results)
    rec = _record(out)
    # Alternate reading: columns 3 and 4, every row, B = (0,3) excepted: nine cells.
    right = [[r, c] for r in range(5) for c in (3, 4) if (r, c) != (0, 3)]
    assert sorted(rec["enter_right_columns_head_for_b"]["numbers"]["cells"]) == right
    # B' changes its mind: judged on the targets by gamma, recorded as given.
    by_gamma = g["closed_forms"]["in"]["target_by_gamma"]
    assert rec["b_prime_changes_mind"]["numbers"] == {"by_gamma": by_gamma}


def test_q6_qstar_table_header_by_hand(results):
    # Header: "cell", then arrow + action name for each action in ACTIONS order; the table is
    # printed in two halves side by side, so the header appears twice on one line.
    out = q6.render(results)
    arrows = {
        "north": r"$\uparrow$",
        "south": r"$\downarrow$",
        "east": r"$\rightarrow$",
        "west": r"$\leftarrow$",
    }
    half = ["cell", *[f"{arrows[a]} {a}" for a in ACTIONS]]
    line = " & ".join(half + half) + r" \\"
    assert out["q6_qstar_table.tex"].splitlines()[2] == line
