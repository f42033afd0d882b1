"""Q3's renderer: macros and table cells print their data, and every claim flips.

Every claim is decided by name and refuses the build when the data contradict it; the words
follow the data.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from bellman.envs.gridworld import Gridworld
from bellman.reporting.claims import ClaimError
from bellman.reporting.results import ResultsError
from bellman.reporting.sections import q3

W = Gridworld()
A, B, AP, BP = W.a, W.b, W.a_prime, W.b_prime


def _g(results):
    return results["gridworld"]


def _grid(results, key):
    return np.asarray(_g(results)[key])


def _long(results, pol, gamma_key, field):
    return _g(results)["long_run"][pol]["mean_value_by_gamma"][gamma_key][field]


def _rows(results, pol="uniform"):
    rows = _g(results)["long_run"][pol]["mean_value_by_gamma"].values()
    return sorted(rows, key=lambda r: r["gamma"])


def _comp(results, key):
    return _g(results)["policy_comparison"][key]


#: Every numeric macro and the datum it prints (read independently of the renderer).
NUMBERS = {
    "QThreeGamma": lambda r: _g(r)["gamma"],
    "QThreeMaxResidualUniform": lambda r: _g(r)["recursion_check"]["max_residual_uniform"],
    "QThreeMaxResidualUp": lambda r: _g(r)["recursion_check"]["max_residual_up"],
    "QThreeIterSweeps": lambda r: _g(r)["iterative_check"]["sweeps"],
    "QThreeIterTol": lambda r: _g(r)["iterative_check"]["tol"],
    "QThreeIterMaxDiff": lambda r: _g(r)["iterative_check"]["max_difference"],
    "QThreeCompareTol": lambda r: _g(r)["compare_atol"],
    "QThreeRoundingTol": lambda r: q3.ROUNDING_ATOL,
    "QThreeUpNorth": lambda r: _g(r)["up_probabilities"]["north"],
    "QThreeUpOther": lambda r: _g(r)["up_probabilities"]["south"],
    "QThreeNorthAbove": lambda r: _comp(r, "north")["states_above_uniform"],
    "QThreeUpAbove": lambda r: _g(r)["up_vs_uniform"]["better"],
    "QThreeUniformAtAprime": lambda r: _grid(r, "v_uniform")[AP],
    "QThreeUniformAtBprime": lambda r: _grid(r, "v_uniform")[BP],
    "QThreeEdgeCells": lambda r: _g(r)["uniform_edges"]["edge_cells"],
    "QThreeACycleValue": lambda r: _g(r)["cycles"]["a"]["value"],
    "QThreeACycleSteps": lambda r: _g(r)["cycles"]["a"]["cycle_steps"],
    "QThreeACycleMoves": lambda r: _g(r)["cycles"]["a"]["cycle_steps"] - 1,
    "QThreeUpMiddleUp": lambda r: _grid(r, "v_up")[0, 2],
    "QThreeUpMiddleUniform": lambda r: _grid(r, "v_uniform")[0, 2],
    "QThreeBCycleSteps": lambda r: _g(r)["cycles"]["b"]["cycle_steps"],
    "QThreeHandAtB": lambda r: np.asarray(_comp(r, "toward_a")["values"])[B],
    "QThreeNorthWallTop": lambda r: _g(r)["cycles"]["wall"]["value"],
    "QThreeHandMean": lambda r: _comp(r, "toward_a")["mean"],
    "QThreeGreedyHandDiff": lambda r: _g(r)["greedy_vs_hand_max_difference"],
    "QThreeStarAboveHand": lambda r: _comp(r, "toward_a")["cells_below_optimal"],
    "QThreeSmallGamma": lambda r: min(x["gamma"] for x in _g(r)["gamma_sweep"].values()),
    "QThreeSmallGammaAtA": lambda r: np.asarray(_g(r)["gamma_sweep"]["0.5"]["v_uniform"])[A],
    "QThreeSmallGammaAtB": lambda r: np.asarray(_g(r)["gamma_sweep"]["0.5"]["v_uniform"])[B],
    "QThreeSmallGammaRestMin": lambda r: _g(r)["gamma_sweep"]["0.5"]["v_uniform_rest"]["min"],
    "QThreeSmallGammaRestMax": lambda r: _g(r)["gamma_sweep"]["0.5"]["v_uniform_rest"]["max"],
    "QThreeRhoUniform": lambda r: _g(r)["long_run"]["uniform"]["average_reward"],
    "QThreeRhoUp": lambda r: _g(r)["long_run"]["up"]["average_reward"],
    "QThreeIncomeAB": lambda r: _g(r)["long_run"]["uniform"]["income_ab"],
    "QThreeWallCost": lambda r: -_g(r)["long_run"]["uniform"]["wall_cost"],
    "QThreeWallOverAB": lambda r: _g(r)["long_run"]["uniform"]["wall_over_ab_visits"],
    "QThreeSpreadMin": lambda r: min(x["spread"] for x in _rows(r)),
    "QThreeSpreadMax": lambda r: max(x["spread"] for x in _rows(r)),
    "QThreeSpreadShare": lambda r: _rows(r)[-1]["spread_share"],
    "QThreeSmallSpreadShare": lambda r: q3.SMALL_SPREAD_SHARE,
    "QThreeLimitPercent": lambda r: 100 * q3.LIMIT_RTOL,
    "QThreeLongRunGammaMax": lambda r: _rows(r)[-1]["gamma"],
    "QThreeLongRunMeanMax": lambda r: _rows(r)[-1]["mean"],
    "QThreeLongRunRhoMax": lambda r: _rows(r)[-1]["rho_over_one_minus_gamma"],
    "QThreeNegGamma": lambda r: _g(r)["long_run"]["uniform"]["first_negative_mean_gamma"],
    "QThreeNegMean": lambda r: _long(r, "uniform", "0.999", "mean"),
    "QThreeNegRho": lambda r: _long(r, "uniform", "0.999", "rho_over_one_minus_gamma"),
}
for _key, _name in (("uniform", "Uniform"), ("up", "Up"), ("uniform_at_a", "UniformAtA")):
    NUMBERS[f"QThreeRec{_name}V"] = lambda r, k=_key: _g(r)["recursion_check"][k]["v"]
    NUMBERS[f"QThreeRec{_name}Sum"] = lambda r, k=_key: _g(r)["recursion_check"][k]["sum"]
    NUMBERS[f"QThreeRec{_name}Diff"] = lambda r, k=_key: abs(
        _g(r)["recursion_check"][k]["difference"]
    )
for _key, _name in (("v_uniform", "Uniform"), ("v_up", "Up"), ("v_uniform_enter", "UniformEnter")):
    for _suffix, _f in (
        ("AtA", lambda v: v[A]),
        ("AtB", lambda v: v[B]),
        ("Min", np.min),
        ("Max", np.max),
        ("Mean", np.mean),
    ):
        NUMBERS[f"QThree{_name}{_suffix}"] = lambda r, k=_key, f=_f: f(_grid(r, k))


def _cells_text(cells):
    text = [f"$({r},{c})$" for r, c in cells]
    return text[0] if len(text) == 1 else ", ".join(text[:-1]) + " and " + text[-1]


def _list_text(values):
    text = [str(v) for v in values]
    return text[0] if len(text) == 1 else ", ".join(text[:-1]) + " and " + text[-1]


#: The macros that print cells, columns or words, and what they must say.
TEXTS = {
    "QThreeCheckCell": lambda r: "({},{})".format(*_g(r)["recursion_check"]["uniform"]["cell"]),
    "QThreeUpLosers": lambda r: _cells_text(_g(r)["up_vs_uniform"]["worse"]),
    "QThreeHandAColumns": lambda r: _list_text(_comp(r, "toward_a")["columns_first_reaching"]["A"]),
    "QThreeHandBColumns": lambda r: _list_text(_comp(r, "toward_a")["columns_first_reaching"]["B"]),
    "QThreeNorthWallColumns": lambda r: _list_text(
        _comp(r, "north")["columns_first_reaching"]["none"]
    ),
    "QThreeUpMiddle": lambda r: "(0,2)",
    "QThreeHandBColumnsWord": lambda r: "columns",
    "QThreeHandAboveWords": lambda r: "every one",
}
for _key, _name in (("v_uniform", "Uniform"), ("v_up", "Up"), ("v_uniform_enter", "UniformEnter")):
    for _which, _suffix in (("argmin", "ArgMin"), ("argmax", "ArgMax")):
        TEXTS[f"QThree{_name}{_suffix}"] = lambda r, k=_key, w=_which: _cells_text(
            _g(r)["extreme_cells"][k][w]
        )


def test_q3_every_macro_prints_its_datum(gridworld_results, macros, printed, prose):
    out = macros(q3.render(gridworld_results)["q3_macros.tex"])
    assert set(out) == set(NUMBERS) | set(TEXTS)
    for name, datum in NUMBERS.items():
        printed(out[name], float(datum(gridworld_results)), name)
    for name, text in TEXTS.items():
        assert out[name] == text(gridworld_results), name
    _, tex = prose("q3")
    used = set(re.findall(r"\\(QThree[A-Za-z]+)", tex))
    assert used <= set(out), f"the prose uses undefined macros: {used - set(out)}"


def test_q3_value_grids_print_every_cell_with_the_marks(gridworld_results, cells, printed):
    out = q3.render(gridworld_results)
    for key, digits_file in (
        ("v_uniform", "q3_v_uniform.tex"),
        ("v_up", "q3_v_up.tex"),
        ("v_uniform_enter", "q3_v_uniform_enter.tex"),
        ("v_up_enter", "q3_v_up_enter.tex"),
    ):
        grid = cells(out[digits_file])
        values = _grid(gridworld_results, key)
        assert np.shape(grid) == values.shape
        for (r, c), v in np.ndenumerate(values):
            printed(grid[r][c], v, f"{key}[{r},{c}]")
            mark = q3.MARKS.get((r, c))
            assert (f"\\textsuperscript{{{mark}}}" in grid[r][c]) == (mark is not None)
    d = np.asarray(_g(gridworld_results)["long_run"]["uniform"]["stationary"])
    for (r, c), v in np.ndenumerate(d):
        printed(cells(out["q3_stationary.tex"])[r][c], v, "stationary")


def test_q3_recursion_tables_print_every_term(gridworld_results, cells, printed):
    out = q3.render(gridworld_results)
    for key in ("uniform", "up", "uniform_at_a"):
        chk = _g(gridworld_results)["recursion_check"][key]
        rows = cells(out[f"q3_recursion_{key}.tex"])
        assert len(rows) == len(chk["terms"]) + 1
        for row, t in zip(rows, chk["terms"], strict=False):
            assert row[0] == t["action"] and row[2] == "$({},{})$".format(*t["next"])
            for i, x in ((1, t["pi"]), (3, t["reward"]), (4, t["v_next"]), (5, t["term"])):
                printed(row[i], x, key)
        printed(rows[-1][-1], chk["sum"], f"{key} sum")


def test_q3_policy_table_rows_worst_to_best_print_their_values(gridworld_results, cells, printed):
    rows = cells(q3.render(gridworld_results)["q3_policies.tex"])
    comp = _g(gridworld_results)["policy_comparison"]
    ordered = sorted(comp.values(), key=lambda x: x["mean"])
    assert len(rows) == len(ordered)
    for row, data in zip(rows, ordered, strict=True):
        v = np.asarray(data["values"])
        assert row[0] == data["label"].replace("&", "\\&")
        for cell, x in zip(row[1:6], [data["mean"], v.min(), v.max(), v[A], v[B]], strict=True):
            printed(cell, x, data["label"])
        assert row[6] == f"${data['states_above_uniform']}$"


def test_q3_gamma_and_long_run_tables_print_their_values(gridworld_results, cells, printed):
    out = q3.render(gridworld_results)
    rows = iter(cells(out["q3_gamma.tex"]))
    for entry in _g(gridworld_results)["gamma_sweep"].values():
        for pol in ("v_uniform", "v_up"):
            row, v = next(rows), np.asarray(entry[pol])
            for cell, x in zip(
                [row[0], *row[2:]],
                [entry["gamma"], v[A], v[B], v.min(), v.max(), v.mean()],
                strict=True,
            ):
                printed(cell, x, pol)
    long_rows = cells(out["q3_long_run.tex"])
    both = zip(_rows(gridworld_results), _rows(gridworld_results, "up"), strict=True)
    for row, (uni, up) in zip(long_rows, both, strict=True):
        want = [uni["gamma"], uni["mean"], uni["rho_over_one_minus_gamma"], uni["min"]]
        want += [uni["max"], up["mean"], up["rho_over_one_minus_gamma"]]
        for cell, x in zip(row, want, strict=True):
            printed(cell, x, "long run")


#: Each table's header, and the decimals of each numeric column (the prose quotes them).
TABLES = {
    "q3_policies.tex": (
        ["policy", "mean $v$", "min $v$", "max $v$", "$v(\\mathrm{A})$", "$v(\\mathrm{B})$",
         "\\#cells above uniform"],
        {1: 2, 2: 2, 3: 2, 4: 2, 5: 2, 6: 0},
    ),
    "q3_gamma.tex": (
        ["$\\gamma$", "policy", "$v(\\mathrm{A})$", "$v(\\mathrm{B})$", "min", "max", "mean"],
        {0: 2, 2: 2, 3: 2, 4: 2, 5: 2, 6: 2},
    ),
    "q3_long_run.tex": (
        ["$\\gamma$", "mean $v_{\\text{unif}}$", "$\\rho_{\\text{unif}}/(1-\\gamma)$",
         "min $v_{\\text{unif}}$", "max $v_{\\text{unif}}$", "mean $v_{\\text{up}}$",
         "$\\rho_{\\text{up}}/(1-\\gamma)$"],
        {1: 2, 2: 2, 3: 2, 4: 2, 5: 2, 6: 2},
    ),
    "q3_recursion_uniform.tex": (
        ["$a$", "$\\pi(a\\mid s)$", "$s'=\\mathrm{next}(s,a)$", "$R_a(s,s')$", "$v_\\pi(s')$",
         "$\\pi(a\\mid s)[R_a(s,s')+\\gamma v_\\pi(s')]$"],
        {1: 2, 3: 0, 4: 4, 5: 4},
    ),
}  # fmt: skip


def test_q3_tables_name_their_columns_and_print_one_precision_each(
    gridworld_results, tables_printed
):
    tables_printed(
        q3.render(gridworld_results),
        TABLES,
        {"q3_v_uniform.tex": 1, "q3_v_up_enter.tex": 1, "q3_stationary.tex": 3},
    )


def test_q3_compared_numbers_are_printed_alike(gridworld_results, macros, digits):
    m = macros(q3.render(gridworld_results)["q3_macros.tex"])
    pairs = [(f"QThreeRec{n}Sum", f"QThreeRec{n}V") for n in ("Uniform", "Up", "UniformAtA")]
    pairs += [("QThreeNegMean", "QThreeNegRho"), ("QThreeLongRunMeanMax", "QThreeLongRunRhoMax")]
    pairs += [("QThreeUpMean", "QThreeUniformMean"), ("QThreeUpAtA", "QThreeUniformAtA")]
    pairs += [("QThreeNorthWallTop", "QThreeHandAtB")]  # two cycles' closed-form values
    pairs += [
        ("QThreeSmallGammaAtB", "QThreeSmallGammaRestMax"),
        ("QThreeSpreadMin", "QThreeSpreadMax"),
    ]
    pairs += [
        ("QThreeMaxResidualUniform", "QThreeMaxResidualUp"),
        ("QThreeIterTol", "QThreeRoundingTol"),
    ]
    for a, b in pairs:
        assert digits(m[a]) == digits(m[b]), (a, b)


def test_q3_render_decides_exactly_the_claims_the_prose_names(gridworld_results, prose, decisions):
    record = decisions(q3.render(gridworld_results))
    named, tex = prose("q3")
    required = {d["name"] for d in record if d["kind"] == "require"}
    words = {d["name"] for d in record if d["kind"] == "choose"}
    assert required == named
    assert all(f"\\{w}" in tex for w in words)
    assert all(d["holds"] for d in record)
    assert all(v is not None for d in record for v in d["numbers"].values())


def _set(path, value):
    def edit(results):
        node = results["gridworld"]
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value(node[path[-1]]) if callable(value) else value

    return edit


def _set_cell(path, cell, value):
    def edit(results):
        node = results["gridworld"]
        for key in path:
            node = node[key]
        node[cell[0]][cell[1]] = value

    return edit


#: For every claim, an edit of the data that makes it false (and no claim decided before it).
FLIPS = {
    "q3-uniform-best-is-a": _set(("extreme_cells", "v_uniform", "argmax"), [[0, 3]]),
    "q3-uniform-a-below-reward": _set_cell(("v_uniform",), A, 10.5),
    "q3-uniform-b-above-reward": _set_cell(("v_uniform",), BP, -0.1),
    "q3-uniform-worst-bottom-corner": _set(("extreme_cells", "v_uniform", "argmin"), [[0, 0]]),
    "q3-uniform-edges-below-inward": _set(("uniform_edges", "below_inward"), lambda n: n - 1),
    "q3-up-better-almost-everywhere": _set(("up_vs_uniform", "tied"), [[1, 1]]),
    "q3-up-losers-beside-a-b": _set(("up_vs_uniform", "worse_borders"), lambda x: [[], *x[1:]]),
    "q3-up-middle-gains": _set_cell(("v_up",), (0, 2), 0.0),
    "q3-up-rides-a-part-time": _set(("cycles", "a", "value"), 14.0),
    "q3-enter-best-next-to-a": _set(("extreme_cells", "v_uniform_enter", "argmax"), [[2, 2]]),
    "q3-recursion-centre": _set(("recursion_check", "uniform", "difference"), 1e-9),
    "q3-recursion-more": _set(("recursion_check", "uniform_at_a", "difference"), -1e-9),
    "q3-iterative-within-tol": _set(("iterative_check", "max_difference"), 2e-10),
    "q3-three-more-policies": lambda r: r["gridworld"]["policy_comparison"].pop("up"),
    "q3-hand-enters-b": _set(("policy_comparison", "toward_a", "columns_first_reaching", "B"), []),
    "q3-north-fewer-than-half": _set(("policy_comparison", "north", "states_above_uniform"), 13),
    "q3-north-columns": _set(
        ("policy_comparison", "north", "columns_first_reaching", "none"), [0, 2]
    ),
    "q3-hand-greedy-tie-best": _set(
        ("policy_comparison", "greedy_uniform", "mean"), lambda m: m - 0.01
    ),
    "q3-greedy-equals-hand": _set(("greedy_vs_hand_max_difference",), 1e-12),
    "q3-hand-not-optimal": _set(("policy_comparison", "toward_a", "cells_below_optimal"), 0),
    "q3-small-gamma-a-b-best": _set(("gamma_sweep", "0.5", "v_uniform_rest", "max"), 3.0),
    "q3-stationary-positive": _set_cell(("long_run", "uniform", "stationary"), (0, 0), 0.0),
    "q3-walls-outweigh-a-b": _set(("long_run", "uniform", "wall_cost"), -0.1),
    "q3-uniform-mean-falls": _set(
        ("long_run", "uniform", "mean_value_by_gamma", "0.9999", "mean"), 0.0
    ),
    "q3-uniform-mean-turns-negative": _set(
        ("long_run", "uniform", "first_negative_mean_gamma"), 0.99
    ),
    "q3-spread-small": _set(
        ("long_run", "uniform", "mean_value_by_gamma", "0.9999", "spread_share"), 0.3
    ),
    "q3-up-rho-positive": _set(("long_run", "up", "average_reward"), -0.1),
}


#: More edits at a claim's boundary: the predicate's comparison is strict.
EDGES = [
    ("q3-walls-outweigh-a-b", _set(("long_run", "uniform", "average_reward"), 0.0)),
    (
        "q3-walls-outweigh-a-b",
        lambda r: _g(r)["long_run"]["uniform"].update(
            wall_cost=-_g(r)["long_run"]["uniform"]["income_ab"]
        ),
    ),
    ("q3-uniform-a-below-reward", _set_cell(("v_uniform",), AP, 0.0)),
    (
        "q3-uniform-edges-below-inward",
        _set(("uniform_edges",), {"edge_cells": 0, "below_inward": 0}),
    ),
    (
        "q3-spread-small",
        _set(
            ("long_run", "uniform", "mean_value_by_gamma", "0.9999", "spread_share"),
            q3.SMALL_SPREAD_SHARE,
        ),
    ),
    (
        "q3-small-gamma-a-b-best",
        lambda r: _g(r)["gamma_sweep"]["0.5"]["v_uniform_rest"].update(
            max=min(NUMBERS["QThreeSmallGammaAtA"](r), NUMBERS["QThreeSmallGammaAtB"](r)) / 2
        ),
    ),
    ("q3-hand-enters-b", _set(("policy_comparison", "toward_a", "columns_first_reaching"), None)),
    (
        "q3-hand-enters-b",
        _set(("policy_comparison", "toward_a", "columns_first_reaching", "A"), []),
    ),
]


def test_q3_every_claim_has_a_flip(gridworld_results, decisions):
    record = decisions(q3.render(gridworld_results))
    assert set(FLIPS) == {d["name"] for d in record if d["kind"] == "require"}


@pytest.mark.parametrize(("name", "edit"), [*sorted(FLIPS.items()), *EDGES])
def test_q3_claim_refused_when_the_data_contradict_it(gridworld_results, name, edit):
    edit(gridworld_results)
    with pytest.raises(ClaimError) as err:
        q3.render(gridworld_results)
    assert err.value.claim == name and err.value.section == "q3"


def test_q3_claims_record_the_numbers_they_compare(gridworld_results, recorded):
    g = _g(gridworld_results)
    uni = g["long_run"]["uniform"]
    rows = sorted(uni["mean_value_by_gamma"].values(), key=lambda x: x["gamma"])
    out = q3.render(gridworld_results)
    recorded(out, "q3-uniform-mean-falls", uni["average_reward"], [x["mean"] for x in rows])
    means = [_comp(gridworld_results, k)["mean"] for k in ("toward_a", "greedy_uniform")]
    recorded(out, "q3-hand-greedy-tie-best", g["best_mean_policies"], *means)


def test_q3_words_follow_the_data(gridworld_results, macros, decisions):
    cols = gridworld_results["gridworld"]["policy_comparison"]["toward_a"]
    cols["columns_first_reaching"] = {"A": [0, 1, 2, 3], "B": [4], "none": []}
    cols["states_above_uniform"] = 24
    out = q3.render(gridworld_results)
    m = macros(out["q3_macros.tex"])
    assert (m["QThreeHandBColumnsWord"], m["QThreeHandAboveWords"]) == ("column", "24")
    words = [d for d in decisions(out) if d["kind"] == "choose"]
    assert len(words) == 2 and not any(d["holds"] for d in words)


def test_q3_refuses_a_value_table_of_the_wrong_shape(gridworld_results):
    gridworld_results["gridworld"]["v_up"] = [[0.0] * 5] * 4
    with pytest.raises(ResultsError, match=r"gridworld\.v_up.*\(5, 5\)"):
        q3.render(gridworld_results)
