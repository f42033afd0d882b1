"""Q6's renderer (and Q5's bound figure's numbers): macros and tables print their data.

Every claim is decided by name and refuses the build when the data contradict it.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.reporting.claims import ClaimError
from bellman.reporting.results import ResultsError
from bellman.reporting.sections import q6

WORDS = {"0.5": "Half", "0.9": "Nine", "0.99": "NinetyNine"}
MAIN, ALT = Gridworld(), Gridworld(interpretation="enter")


def _g(r):
    return r["gridworld"]


def _bound(r, key, field):
    return _g(r)["vi_bound_by_gamma"][key][field]


def _opt(r, interp):
    return _g(r)["optimality"][interp]


def _cf(r, interp, *path):
    node = _g(r)["closed_forms"][interp]
    for key in path:
        node = node[key]
    return node


NUMBERS = {
    "QSixGamma": lambda r: _g(r)["v_star_gamma"],
    "QSixTol": lambda r: _g(r)["vi_tol"],
    "QSixTieTol": lambda r: _g(r)["tie_atol"],
    "QSixIterations": lambda r: _g(r)["vi_iterations"],
    "QSixIterationsEnter": lambda r: _g(r)["vi_iterations_enter"],
    "QSixInPlaceIterations": lambda r: _opt(r, "in")["in_place"]["iterations"],
    "QSixInPlaceIterationsEnter": lambda r: _opt(r, "enter")["in_place"]["iterations"],
    "QSixInPlaceDiff": lambda r: _opt(r, "in")["in_place"]["pi_max_diff"],
    "QSixInPlaceDiffEnter": lambda r: _opt(r, "enter")["in_place"]["pi_max_diff"],
    "QSixPIIterations": lambda r: _g(r)["pi_iterations"],
    "QSixVIPIDiff": lambda r: _g(r)["vi_pi_max_diff"],
    "QSixVIPIDiffEnter": lambda r: _g(r)["vi_pi_max_diff_enter"],
    "QSixBellmanGap": lambda r: max(_opt(r, k)["bellman_gap"] for k in ("in", "enter")),
    "QSixHorizon": lambda r: _g(r)["trajectory_horizon"],
    "QSixSeed": lambda r: _g(r)["trajectory_seed"],
    "QSixNStarts": lambda r: len(_g(r)["trajectories"]),
    "QSixOnBoundPercent": lambda r: 100 * q6.ON_BOUND_RTOL,
    "QSixBoundRounding": lambda r: q6.BOUND_ROUNDING,
    "QSixSweepsLogFactor": lambda r: q6.SWEEPS_LOG_FACTOR,
    "QSixRatioFloor": lambda r: _bound(r, "0.9", "ratio_floor"),
    "QSixBoundExcessMax": lambda r: max(_bound(r, k, "max_excess") for k in WORDS),
    "QSixSweepsLogMin": lambda r: min(_bound(r, k, "sweeps_times_log") for k in WORDS),
    "QSixSweepsLogMax": lambda r: max(_bound(r, k, "sweeps_times_log") for k in WORDS),
    "QSixVCornerNEviaB": lambda r: _cf(r, "in", "value_via", "B", 0, 4),
    "QSixVCornerNEviaA": lambda r: _cf(r, "in", "value_via", "A", 0, 4),
    "QSixCornerPowA": lambda r: _cf(r, "in", "steps_to", "A", 0, 4) - 1,
    "QSixCycleA": lambda r: _cf(r, "in", "steps", "A'->A"),
    "QSixCycleB": lambda r: _cf(r, "in", "steps", "B'->B"),
    "QSixCycleAEnter": lambda r: _cf(r, "enter", "steps", "A'->A"),
    "QSixCycleBEnter": lambda r: _cf(r, "enter", "steps", "B'->B"),
    "QSixHeadA": lambda r: sum(h == "A" for row in _cf(r, "in", "heads_for") for h in row),
    "QSixHeadBMain": lambda r: sum(h == "B" for row in _cf(r, "in", "heads_for") for h in row),
    "QSixHeadBEnter": lambda r: sum(h == "B" for row in _cf(r, "enter", "heads_for") for h in row),
}
for _key, _w in WORDS.items():
    NUMBERS[f"QSixGamma{_w}"] = lambda r, k=_key: float(k)
    NUMBERS[f"QSixIterations{_w}"] = lambda r, k=_key: _g(r)["vi_iterations_by_gamma"][k]
    NUMBERS[f"QSixInPlace{_w}"] = lambda r, k=_key: _g(r)["vi_in_place_iterations_by_gamma"][k]
    NUMBERS[f"QSixFinalError{_w}"] = lambda r, k=_key: _g(r)["vi_final_error_by_gamma"][k]
    NUMBERS[f"QSixRatioGap{_w}"] = lambda r, k=_key: _bound(r, k, "ratio_gap")
    NUMBERS[f"QSixBoundAbove{_w}"] = lambda r, k=_key: _bound(r, k, "above_bound")
    NUMBERS[f"QSixIterates{_w}"] = lambda r, k=_key: _bound(r, k, "iterates")
    NUMBERS[f"QSixClosedDiff{_w}"] = lambda r, k=_key: _cf(r, "in", "max_abs_diff_by_gamma", k)
for _interp, _s, _world in (("in", "", MAIN), ("enter", "Enter", ALT)):
    _v = "v_star" if _interp == "in" else "v_star_enter"
    for _name, _cell in (("Aprime", _world.a_prime), ("Bprime", _world.b_prime)):
        NUMBERS[f"QSixV{_name}{_s}"] = lambda r, v=_v, c=_cell: np.asarray(_g(r)[v])[c]
    for _t in "AB":
        NUMBERS[f"QSixW{_t}{_s}"] = lambda r, i=_interp, t=_t: _cf(r, i, "worth", t)
    for _name, _step in (("AA", "A'->A"), ("BA", "B'->A"), ("BB", "B'->B")):
        NUMBERS[f"QSixSteps{_name}{_s}"] = lambda r, i=_interp, k=_step: _cf(r, i, "steps", k)
    NUMBERS[f"QSixStepsAAless{_s}"] = lambda r, i=_interp: _cf(r, i, "steps", "A'->A") - 1
    NUMBERS[f"QSixClosedDiff{_s}"] = lambda r, i=_interp: _cf(r, i, "max_abs_diff")


def test_q6_every_macro_prints_its_datum(gridworld_results, macros, printed, prose):
    out = macros(q6.render(gridworld_results)["q6_macros.tex"])
    assert set(out) == set(NUMBERS)
    for name, datum in NUMBERS.items():
        printed(out[name], float(datum(gridworld_results)), name)
    used = set()
    for section in ("q5", "q6"):
        used |= set(re.findall(r"\\(QSix[A-Za-z]+)", prose(section)[1]))
    assert used <= set(out), f"the prose uses undefined macros: {used - set(out)}"


def test_q6_value_grids_and_q_table_print_their_data(gridworld_results, cells, printed):
    out, g = q6.render(gridworld_results), gridworld_results["gridworld"]
    for key, file in (
        ("v_star", "q6_vstar_table.tex"),
        ("v_star_enter", "q6_vstar_enter_table.tex"),
    ):
        world, grid = (MAIN if key == "v_star" else ALT), cells(out[file])
        marks = {world.a: "A", world.a_prime: "A$'$", world.b: "B", world.b_prime: "B$'$"}
        for (r, c), v in np.ndenumerate(np.asarray(g[key])):
            printed(grid[r][c], v, f"{key}[{r},{c}]")
            mark = marks.get((r, c))
            assert grid[r][c].startswith(f"\\textsuperscript{{{mark}}}") == (mark is not None)
    q, rows = np.asarray(g["q_star"]), cells(out["q6_qstar_table.tex"])
    half = len(rows)
    assert half == 13 and rows[-1][5:] == [""] * 5  # 25 cells in two columns, the last one short
    for s in range(25):
        row, col = (rows[s], 0) if s < half else (rows[s - half], 5)
        r, c = divmod(s, 5)
        assert row[col] == f"$({r},{c})$"
        for a, name in enumerate(ACTIONS):
            cell = row[col + 1 + a]
            printed(cell, q[s, a], f"q*[{s},{name}]")
            assert ("\\mathbf" in cell) == (name in g["policy_star"][r][c])


def test_q6_trajectory_and_closed_form_tables_print_their_data(gridworld_results, cells, printed):
    out, g = q6.render(gridworld_results), gridworld_results["gridworld"]
    for key, file, v in (
        ("trajectories", "q6_trajectories_table.tex", "v_star"),
        ("trajectories_enter", "q6_trajectories_enter_table.tex", "v_star_enter"),
    ):
        rows = cells(out[file])
        assert len(rows) == len(g[key])
        for i, (row, t) in enumerate(zip(rows, g[key], strict=True), start=1):
            assert row[:2] == [str(i), "({},{})".format(*t["start"])]
            assert row[2].startswith(" ".join("({},{})".format(*x) for x in t["cells"]))
            assert row[3] == " ".join(f"{x:.0f}" for x in t["rewards"])
            printed(row[4], t["discounted_return"], key)
            printed(row[5], t["bootstrapped_return"], key)
            printed(row[6], np.asarray(g[v])[tuple(t["start"])], key)
    rows = iter(cells(out["q6_closed_forms_table.tex"]))
    for interp, world, v in (("in", MAIN, "v_star"), ("enter", ALT, "v_star_enter")):
        cf, vi = g["closed_forms"][interp], np.asarray(g[v])
        for name, cell, prime in (("A", world.a, world.a_prime), ("B", world.b, world.b_prime)):
            row = next(rows)
            target = cf["target"][name]
            assert row[1:3] == [f"${name}'$", f"${target}$"]
            closed = np.asarray(cf["v_star"])
            want = [cf["steps"][f"{name}'->{target}"], cf["worth"][name], closed[prime]]
            want += [vi[prime], closed[cell], vi[cell]]
            for c, x in zip(row[3:], want, strict=True):
                printed(c, x, f"{interp} {name}")


def test_q6_render_decides_exactly_the_claims_the_prose_names(gridworld_results, prose, decisions):
    record = decisions(q6.render(gridworld_results))
    assert {d["name"] for d in record} == prose("q6")[0]
    assert all(d["holds"] and d["kind"] == "require" for d in record)
    assert all(v is not None for d in record for v in d["numbers"].values())


def _set(path, value):
    def edit(results):
        node = results["gridworld"]
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value(node[path[-1]]) if callable(value) else value

    return edit


def _both(*edits):
    def edit(results):
        for e in edits:
            e(results)

    return edit


_CF = "closed_forms"
#: For every claim, an edit of the data that makes it false (and no claim decided before it).
FLIPS = {
    "q6-vi-pi-agree": _set(("vi_pi_max_diff",), 2e-10),
    "q6-in-place-same-answer": _set(("optimality", "in", "in_place", "iterations"), 300),
    "q6-every-action-optimal-in-a-b": _set(("policy_star", 0, 1), ["north"]),
    "q6-bold-is-v-star": _set(("optimality", "in", "bellman_gap"), 2e-10),
    "q6-optimality-equation": _set(("optimality", "enter", "bellman_gap"), 2e-10),
    "q6-never-off-board": _set(("optimality", "enter", "off_board_actions"), 1),
    "q6-tie-at-bottom-left": _set(("policy_star", 4, 0), ["north"]),
    "q6-error-below-bound": _set(("vi_bound_by_gamma", "0.9", "max_excess"), 1e-11),
    "q6-error-on-bound": _set(("vi_bound_by_gamma", "0.99", "ratio_gap"), 0.02),
    "q6-initial-error-at-a": _set(("vi_bound_by_gamma", "0.5", "initial_error_cells"), [[0, 3]]),
    "q6-sweeps-like-one-over-log": _set(("vi_bound_by_gamma", "0.99", "sweeps_times_log"), 50.0),
    "q6-in-place-fewer-sweeps": _set(("vi_in_place_iterations_by_gamma", "0.5"), 38),
    "q6-estimate-above-error": _set(("vi_bound_by_gamma", "0.9", "estimate_margin"), -1e-12),
    "q6-stops-at-the-red-line": _set(("vi_bound_by_gamma", "0.9", "estimate_before_last"), 5e-11),
    "q6-distinct-starts": lambda r: r["gridworld"]["trajectories"][1].update(
        start=r["gridworld"]["trajectories"][0]["start"]
    ),
    "q6-bootstrap-gives-v-star": _set(
        ("trajectories_enter", 0, "bootstrapped_return"), lambda x: x + 1e-9
    ),
    "q6-starts-walk-to-a": _set(("trajectories", 0, "first_reward_step"), 7),
    "q6-no-bump": _set(("trajectories_enter", 2, "rewards", -1), -1.0),
    "q6-enter-loops-shorter": _set((_CF, "enter", "steps", "B'->B"), 3),
    "q6-main-closed-form": _set((_CF, "in", "steps", "B'->A"), 6),
    "q6-only-corner-heads-for-b": _set((_CF, "in", "heads_for", 1, 4), "B"),
    "q6-corner-b-wins": _set((_CF, "in", "steps_to", "B", 0, 4), 3),
    "q6-enter-closed-form": _set((_CF, "enter", "target", "B"), "A"),
    "q6-enter-right-columns-head-for-b": _set((_CF, "enter", "heads_for", 4, 3), "A"),
    "q6-closed-forms-agree": _set((_CF, "enter", "max_abs_diff_by_gamma", "0.99"), 2e-10),
    "q6-b-prime-changes-mind": _set((_CF, "in", "target_by_gamma", "0.5", "B"), "A"),
    "q6-enter-cycles-exactly-twice": _both(
        _set((_CF, "in", "steps", "B'->B"), 4), _set((_CF, "enter", "steps", "B'->B"), 3)
    ),
    "q6-a-pays-more": _both(
        _set((_CF, "in", "steps", "B'->B"), 2), _set((_CF, "enter", "steps", "B'->B"), 1)
    ),
}


def _sweeps_log_at_the_factor(results):
    b = results["gridworld"]["vi_bound_by_gamma"]
    b["0.99"]["sweeps_times_log"] = q6.SWEEPS_LOG_FACTOR * min(
        b[k]["sweeps_times_log"] for k in ("0.5", "0.9")
    )


#: More edits at a claim's boundary (the predicate's comparison is strict).
EDGES = [
    ("q6-sweeps-like-one-over-log", _sweeps_log_at_the_factor),
    ("q6-main-closed-form", _set((_CF, "in", "target", "B"), "B")),
    ("q6-sweeps-like-one-over-log", _set(("vi_iterations_by_gamma", "0.9"), 38)),
    ("q6-estimate-above-error", _set(("vi_bound_by_gamma", "0.9", "estimate_margin"), 0.0)),
]  # fmt: skip


def test_q6_every_claim_has_a_flip(gridworld_results, decisions):
    assert set(FLIPS) == {d["name"] for d in decisions(q6.render(gridworld_results))}


@pytest.mark.parametrize(("name", "edit"), [*sorted(FLIPS.items()), *EDGES])
def test_q6_claim_refused_when_the_data_contradict_it(gridworld_results, name, edit):
    edit(gridworld_results)
    with pytest.raises(ClaimError) as err:
        q6.render(gridworld_results)
    assert err.value.claim == name and err.value.section == "q6"


def test_q6_one_start_is_enough(gridworld_results, macros):
    for key in ("trajectories", "trajectories_enter"):
        del gridworld_results["gridworld"][key][1:]
    assert macros(q6.render(gridworld_results)["q6_macros.tex"])["QSixNStarts"] == "1"


def test_q6_refuses_an_unknown_discount_and_a_table_of_the_wrong_shape(gridworld_results):
    g = gridworld_results["gridworld"]
    g["vi_errors_by_gamma"]["0.7"] = g["vi_errors_by_gamma"]["0.5"]
    with pytest.raises(ValueError, match="gamma = 0.7.*_WORDS"):
        q6.render(gridworld_results)
    del g["vi_errors_by_gamma"]["0.7"]
    g["q_star"] = g["q_star"][:24]
    with pytest.raises(ResultsError, match=r"gridworld\.q_star.*\(25, 4\)"):
        q6.render(gridworld_results)


_Q = ["cell", "$\\uparrow$ north", "$\\downarrow$ south", "$\\rightarrow$ east",
      "$\\leftarrow$ west"]  # fmt: skip
#: Each table's header, and the decimals of each numeric column (the prose quotes them).
TABLES = {
    "q6_qstar_table.tex": (_Q + _Q, {1: 2, 2: 2, 3: 2, 4: 2, 6: 2, 7: 2, 8: 2, 9: 2}),
    "q6_trajectories_table.tex": (
        ["", "start", "cells visited, then the actions taken", "rewards",
         "$\\sum_{k<H} \\gamma^k r_{k+1}$", "$+\\,\\gamma^{H} v_*(s_H)$", "$v_*(s_0)$"],
        {4: 2, 5: 2, 6: 2},
    ),
    "q6_closed_forms_table.tex": (
        ["reading", "from", "heads for", "steps", "$W_T$", "closed $v_*(T')$", "VI $v_*(T')$",
         "closed $v_*(T)$", "VI $v_*(T)$"],
        {3: 0, 4: 4, 5: 4, 6: 4, 7: 4, 8: 4},
    ),
}  # fmt: skip


def test_q6_tables_name_their_columns_and_print_one_precision_each(
    gridworld_results, tables_printed
):
    tables_printed(
        q6.render(gridworld_results),
        TABLES,
        {"q6_vstar_table.tex": 1, "q6_vstar_enter_table.tex": 1},
    )


def test_q6_compared_numbers_are_printed_alike(gridworld_results, macros, digits):
    m = macros(q6.render(gridworld_results)["q6_macros.tex"])
    pairs = [("QSixVCornerNEviaB", "QSixVCornerNEviaA"), ("QSixVAprime", "QSixWA")]
    pairs += [("QSixVBprime", "QSixWB")]
    pairs += [("QSixVIPIDiff", "QSixVIPIDiffEnter"), ("QSixInPlaceDiff", "QSixInPlaceDiffEnter")]
    pairs += [("QSixSweepsLogMin", "QSixSweepsLogMax"), ("QSixClosedDiff", "QSixClosedDiffEnter")]
    pairs += [("QSixFinalErrorNine", "QSixVIPIDiff"), ("QSixVBprime", "QSixVAprime")]
    for a, b in pairs:
        assert digits(m[a]) == digits(m[b]), (a, b)


def _bootstrap_off_by_tol(results):
    """One bootstrapped return off v_* by exactly the tolerance (the tolerance set to the gap)."""
    g = results["gridworld"]
    t = g["trajectories"][0]
    v = np.asarray(g["v_star"])[tuple(t["start"])]
    t["bootstrapped_return"] = v + g["vi_tol"]
    g["vi_tol"] = abs(t["bootstrapped_return"] - v)


#: Edits onto a claim's boundary where its comparison is not strict: the claim still holds.
HOLDS_AT_EDGES = [
    ("q6-vi-pi-agree", lambda r: r["gridworld"].update(vi_pi_max_diff=r["gridworld"]["vi_tol"])),
    ("q6-bootstrap-gives-v-star", _bootstrap_off_by_tol),
    ("q6-stops-at-the-red-line", lambda r: _g(r)["vi_bound_by_gamma"]["0.9"].update(
        estimate_last=_g(r)["vi_tol"])),
]  # fmt: skip


@pytest.mark.parametrize(("name", "edit"), HOLDS_AT_EDGES)
def test_q6_claims_hold_at_their_edges(gridworld_results, name, edit, decisions):
    edit(gridworld_results)
    record = decisions(q6.render(gridworld_results))
    assert [d["holds"] for d in record if d["name"] == name] == [True]


def test_q6_claims_judged_against_a_tolerance_record_it(gridworld_results, recorded):
    tol = gridworld_results["gridworld"]["vi_tol"]
    limits = dict.fromkeys(
        ["q6-vi-pi-agree", "q6-in-place-same-answer", "q6-bold-is-v-star",
         "q6-optimality-equation", "q6-stops-at-the-red-line", "q6-bootstrap-gives-v-star"],
        tol,
    ) | {"q6-error-below-bound": q6.BOUND_ROUNDING}  # fmt: skip
    out = q6.render(gridworld_results)
    for name, limit in limits.items():
        recorded(out, name, limit)


def test_q6_the_cycle_claim_records_both_cycles_it_compares(gridworld_results, recorded):
    steps = gridworld_results["gridworld"]["closed_forms"]["in"]["steps"]
    recorded(q6.render(gridworld_results), "q6-a-pays-more", steps["A'->A"], steps["B'->B"])


def test_q6_the_walk_claim_records_the_cycle_it_steps_by(gridworld_results, recorded):
    steps = gridworld_results["gridworld"]["closed_forms"]["in"]["steps"]
    recorded(q6.render(gridworld_results), "q6-starts-walk-to-a", steps["A'->A"])


def test_q6_discounts_print_exactly_and_round_thresholds_without_zeros(gridworld_results, macros):
    g = gridworld_results["gridworld"]
    m = macros(q6.render(gridworld_results)["q6_macros.tex"])
    gammas = {f"QSixGamma{w}": float(k) for k, w in WORDS.items()}
    for name, gamma in {"QSixGamma": g["v_star_gamma"], **gammas}.items():
        assert float(m[name]) == gamma, (name, m[name])
    thresholds = {"QSixTol": g["vi_tol"], "QSixTieTol": g["tie_atol"],
                  "QSixBoundRounding": q6.BOUND_ROUNDING,
                  "QSixRatioFloor": _bound(gridworld_results, "0.9", "ratio_floor")}  # fmt: skip
    for name, x in thresholds.items():
        assert float(f"{x:.0e}") == x, f"{name}: {x!r} is not a one-digit number"
        assert "." not in m[name], (name, m[name])
