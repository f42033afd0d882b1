"""Q3: value tables, the term-by-term recursion check, the policy comparison, the gamma sweep.

Every sentence of ``report/sections/q3.tex`` that states a property of these numbers stands
there as ``\\claim{q3-...}{...}`` and is decided here by that name
(:class:`bellman.reporting.claims.Claims`): the build refuses when the data contradict it.
The quantities the predicates read (best cells, the cells a policy improves, cycle values,
long-run income) are computed by :mod:`bellman.experiments.policy_evaluation`; this module
only formats them and states the predicates. The log is written to ``claims_q3.json``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.envs.gridworld import Gridworld
from bellman.reporting.claims import Claims
from bellman.reporting.tex import (
    RAGGED,
    escape,
    fmt,
    fmt_int,
    fmt_sci,
    grid_tabular,
    macro,
    tabular,
)
from bellman.schema import read

_WORLD = Gridworld()
MARKS = {_WORLD.a: "A", _WORLD.a_prime: "A'", _WORLD.b: "B", _WORLD.b_prime: "B'"}
_NAMES = {"uniform": "Uniform", "up": "Up", "uniform_at_a": "UniformAtA"}
#: The recursion's term sum counts as equal to the solved value when within this.
ROUNDING_ATOL = 1e-10
#: "The differences between cells become small": the spread is below this share of |mean|.
SMALL_SPREAD_SHARE = 0.2
#: "(1 - gamma) v tends to rho": within this relative distance at the largest gamma.
LIMIT_RTOL = 0.02


def _cells(cells: list[list[int]]) -> str:
    """``(0,0)``, ``(0,0) and (0,4)``, ``(0,0), (0,2) and (0,4)``."""
    text = [f"$({r},{c})$" for r, c in cells]
    return text[0] if len(text) == 1 else ", ".join(text[:-1]) + " and " + text[-1]


def _numbers(values: list[int]) -> str:
    """``1``, ``3 and 4``, ``0, 2 and 4``."""
    text = [str(v) for v in values]
    return text[0] if len(text) == 1 else ", ".join(text[:-1]) + " and " + text[-1]


def _cell(cell: Any) -> str:
    return f"({int(cell[0])},{int(cell[1])})"


def _values(results: dict[str, Any], policy: str) -> np.ndarray:
    """The checked value table of one policy of the comparison."""
    return read(results, ("gridworld", "policy_comparison", policy, "values"))


def _recursion_table(chk: dict[str, Any]) -> str:
    rows = []
    for t in chk["terms"]:
        r, c = t["next"]
        rows.append(
            [
                t["action"],
                f"${fmt(t['pi'], 2)}$",
                f"$({r},{c})$",
                f"${fmt(t['reward'], 0)}$",
                f"${fmt(t['v_next'], 4)}$",
                f"${fmt(t['term'], 4)}$",
            ]
        )
    rows.append(["\\midrule sum", "", "", "", "", f"${fmt(chk['sum'], 4)}$"])
    header = [
        "$a$",
        r"$\pi(a\mid s)$",
        r"$s'=\mathrm{next}(s,a)$",
        r"$R_a(s,s')$",
        r"$v_\pi(s')$",
        r"$\pi(a\mid s)[R_a(s,s')+\gamma v_\pi(s')]$",
    ]
    return tabular(header, rows, align="lrcrrr")


def _policy_table(results: dict[str, Any]) -> str:
    a, b = _WORLD.a, _WORLD.b
    comp = results["gridworld"]["policy_comparison"]
    rows = []
    # Rows from worst to best mean value (JSON keys are sorted, so impose an order here).
    for key in sorted(comp, key=lambda k: comp[k]["mean"]):
        row = comp[key]
        vals = _values(results, key)
        rows.append(
            [
                escape(row["label"]),
                f"${fmt(row['mean'], 2)}$",
                f"${fmt(row['min'], 2)}$",
                f"${fmt(row['max'], 2)}$",
                f"${fmt(vals[a], 2)}$",
                f"${fmt(vals[b], 2)}$",
                f"${row['states_above_uniform']}$",
            ]
        )
    header = [
        "policy",
        "mean $v$",
        "min $v$",
        "max $v$",
        "$v(\\mathrm{A})$",
        "$v(\\mathrm{B})$",
        "\\#cells above uniform",
    ]
    # The policies' names wrap in their column: on one line the table is wider than the page.
    return tabular(header, rows, align=f"{RAGGED}p{{4.3cm}}rrrrrr")


def _gamma_table(results: dict[str, Any]) -> str:
    a, b = _WORLD.a, _WORLD.b
    rows = []
    for key, row in results["gridworld"]["gamma_sweep"].items():
        for pol, label in (("v_uniform", "uniform"), ("v_up", "up-biased")):
            grid = read(results, ("gridworld", "gamma_sweep", key, pol))
            rows.append(
                [
                    f"${fmt(row['gamma'], 2)}$",
                    label,
                    f"${fmt(grid[a], 2)}$",
                    f"${fmt(grid[b], 2)}$",
                    f"${fmt(grid.min(), 2)}$",
                    f"${fmt(grid.max(), 2)}$",
                    f"${fmt(grid.mean(), 2)}$",
                ]
            )
    header = ["$\\gamma$", "policy", "$v(\\mathrm{A})$", "$v(\\mathrm{B})$", "min", "max", "mean"]
    return tabular(header, rows, align="llrrrrr")


def _long_run_table(lr: dict[str, Any]) -> str:
    rows = []
    gammas = sorted(lr["uniform"]["mean_value_by_gamma"].values(), key=lambda x: x["gamma"])
    for row in gammas:
        key = f"{row['gamma']:g}"
        up = lr["up"]["mean_value_by_gamma"][key]
        rows.append(
            [
                f"${key}$",
                f"${fmt(row['mean'], 2)}$",
                f"${fmt(row['rho_over_one_minus_gamma'], 2)}$",
                f"${fmt(row['min'], 2)}$",
                f"${fmt(row['max'], 2)}$",
                f"${fmt(up['mean'], 2)}$",
                f"${fmt(up['rho_over_one_minus_gamma'], 2)}$",
            ]
        )
    header = [
        r"$\gamma$",
        r"mean $v_{\text{unif}}$",
        r"$\rho_{\text{unif}}/(1-\gamma)$",
        r"min $v_{\text{unif}}$",
        r"max $v_{\text{unif}}$",
        r"mean $v_{\text{up}}$",
        r"$\rho_{\text{up}}/(1-\gamma)$",
    ]
    return tabular(header, rows, align="rrrrrrr")


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render Q3's macros and tables from ``results['gridworld']``."""
    g = results["gridworld"]
    out: dict[str, str] = {}
    # The value tables and the stationary distribution, read (and checked) once.
    tables = {
        key: read(results, f"gridworld.{key}")
        for key in ("v_uniform", "v_up", "v_uniform_enter", "v_up_enter")
    }
    stationary = read(results, "gridworld.long_run.uniform.stationary")
    rc = g["recursion_check"]
    cell = rc["uniform"]["cell"]
    m = [
        macro("QThreeGamma", fmt(g["gamma"], 2)),
        macro("QThreeCheckCell", _cell(cell)),
        macro("QThreeMaxResidualUniform", fmt_sci(rc["max_residual_uniform"], 1)),
        macro("QThreeMaxResidualUp", fmt_sci(rc["max_residual_up"], 1)),
        macro("QThreeIterSweeps", fmt_int(g["iterative_check"]["sweeps"])),
        macro("QThreeIterTol", fmt_sci(g["iterative_check"]["tol"], 0)),
        macro("QThreeIterMaxDiff", fmt_sci(g["iterative_check"]["max_difference"], 1)),
        macro("QThreeCompareTol", fmt_sci(g["compare_atol"], 0)),
        macro("QThreeRoundingTol", fmt_sci(ROUNDING_ATOL, 0)),
    ]
    probs = g["up_probabilities"]
    m.append(macro("QThreeUpNorth", fmt(probs["north"], 1)))
    m.append(macro("QThreeUpOther", fmt(probs["south"], 1)))
    for key, name in _NAMES.items():
        chk = rc[key]
        m.append(macro(f"QThreeRec{name}V", fmt(chk["v"], 4)))
        m.append(macro(f"QThreeRec{name}Sum", fmt(chk["sum"], 4)))
        diff = chk["difference"]
        m.append(macro(f"QThreeRec{name}Diff", fmt_sci(abs(diff), 0)))
        out[f"q3_recursion_{key}.tex"] = _recursion_table(chk)
    for key, grid in tables.items():
        out[f"q3_{key}.tex"] = grid_tabular(grid, digits=1, marks=MARKS)
    a, b = _WORLD.a, _WORLD.b
    extremes = g["extreme_cells"]
    for key, name in (
        ("v_uniform", "Uniform"),
        ("v_up", "Up"),
        ("v_uniform_enter", "UniformEnter"),
    ):
        grid = tables[key]
        m.append(macro(f"QThree{name}AtA", fmt(grid[a], 1)))
        m.append(macro(f"QThree{name}AtB", fmt(grid[b], 1)))
        m.append(macro(f"QThree{name}Min", fmt(grid.min(), 1)))
        m.append(macro(f"QThree{name}Max", fmt(grid.max(), 1)))
        m.append(macro(f"QThree{name}Mean", fmt(grid.mean(), 2)))
        m.append(macro(f"QThree{name}ArgMin", _cells(extremes[key]["argmin"])))
        m.append(macro(f"QThree{name}ArgMax", _cells(extremes[key]["argmax"])))
    comp = g["policy_comparison"]
    m.append(macro("QThreeNorthAbove", fmt_int(comp["north"]["states_above_uniform"])))
    m.append(macro("QThreeUpAbove", fmt_int(g["up_vs_uniform"]["better"])))
    out["q3_policies.tex"] = _policy_table(results)
    out["q3_gamma.tex"] = _gamma_table(results)
    out["q3_long_run.tex"] = _long_run_table(g["long_run"])
    out["q3_stationary.tex"] = grid_tabular(stationary, digits=3, marks=MARKS)
    c = Claims("q3")
    m += _values_claims(g, c, tables)
    m += _policies_claims(results, c)
    m += _gamma_claims(results, c, stationary)
    out["q3_macros.tex"] = "".join(m)
    out["claims_q3.json"] = c.record()
    return out


def _values_claims(g: dict[str, Any], c: Claims, tables: dict[str, np.ndarray]) -> list[str]:
    """Decide the claims about the uniform, up-biased and alternate value tables."""
    world = _WORLD
    n = world.size
    a, b, a_prime, b_prime = world.a, world.b, world.a_prime, world.b_prime
    v_uni, v_up, v_enter = tables["v_uniform"], tables["v_up"], tables["v_uniform_enter"]
    ext = g["extreme_cells"]
    c.require("q3-uniform-best-is-a", ext["v_uniform"]["argmax"] == [list(a)], **ext["v_uniform"])
    c.require(
        "q3-uniform-a-below-reward",
        bool(v_uni[a] < world.reward_a and v_uni[a_prime] < 0),
        v_a=v_uni[a],
        v_a_prime=v_uni[a_prime],
    )
    c.require(
        "q3-uniform-b-above-reward",
        bool(v_uni[b] > world.reward_b and v_uni[b_prime] > 0),
        v_b=v_uni[b],
        v_b_prime=v_uni[b_prime],
    )
    worst = ext["v_uniform"]["argmin"]
    corners = [[n - 1, 0], [n - 1, n - 1]]
    c.require(
        "q3-uniform-worst-bottom-corner", len(worst) == 1 and worst[0] in corners, worst=worst
    )
    edges = g["uniform_edges"]
    c.require(
        "q3-uniform-edges-below-inward",
        edges["below_inward"] == edges["edge_cells"] > 0,
        **edges,
    )
    m = [
        macro("QThreeUniformAtAprime", fmt(v_uni[a_prime], 2)),
        macro("QThreeUniformAtBprime", fmt(v_uni[b_prime], 2)),
        macro("QThreeEdgeCells", fmt_int(edges["edge_cells"])),
    ]

    # The up-biased policy against the uniform one.
    up = g["up_vs_uniform"]
    worse = up["worse"]
    c.require(
        "q3-up-better-almost-everywhere",
        bool(v_up.mean() > v_uni.mean())
        and 0 < len(worse) <= 3
        and not up["tied"]
        and up["better"] + len(worse) == n * n,
        up_mean=v_up.mean(),
        uniform_mean=v_uni.mean(),
        **up,
    )
    c.require(
        "q3-up-losers-beside-a-b",
        bool(worse)
        and all(r == 0 for r, _ in worse)
        and list(a) not in worse
        and list(b) not in worse
        and all(len(x) > 0 for x in up["worse_borders"]),
        worse=worse,
        borders=up["worse_borders"],
    )
    both = [
        (0, col)
        for col in range(n)
        if (0, col) not in (tuple(a), tuple(b))
        and {(0, col - 1), (0, col + 1)} == {tuple(a), tuple(b)}
    ]
    c.require(
        "q3-up-middle-gains",
        len(both) == 1
        and bool(v_up[both[0]] > v_uni[both[0]])
        and all(len(x) == 1 for x in up["worse_borders"])
        and all(col in (0, n - 1) for _, col in worse),
        between=both,
        v_up=[float(v_up[x]) for x in both],
        v_uniform=[float(v_uni[x]) for x in both],
        worse=worse,
        borders=up["worse_borders"],
    )
    middle = [
        macro("QThreeUpMiddle", f"({both[0][0]},{both[0][1]})"),
        macro("QThreeUpMiddleUp", fmt(v_up[both[0]], 2)),
        macro("QThreeUpMiddleUniform", fmt(v_uni[both[0]], 2)),
    ]
    m.append(macro("QThreeUpLosers", _cells(worse)))
    cycle = g["cycles"]["a"]
    c.require(
        "q3-up-rides-a-part-time",
        bool(v_uni[a] < v_up[a] < cycle["value"]),
        uniform=v_uni[a],
        up=v_up[a],
        cycle=cycle["value"],
    )
    m += [
        macro("QThreeACycleValue", fmt(cycle["value"], 2)),
        macro("QThreeACycleSteps", fmt_int(cycle["cycle_steps"])),
        macro("QThreeACycleMoves", fmt_int(cycle["cycle_steps"] - 1)),
    ] + middle

    # The alternate interpretation.
    best = ext["v_uniform_enter"]["argmax"]
    c.require(
        "q3-enter-best-next-to-a",
        len(best) == 1
        and abs(best[0][0] - a[0]) + abs(best[0][1] - a[1]) == 1
        and bool(v_enter[a] < v_enter.max()),
        argmax=best,
        v_a=v_enter[a],
    )
    return m


def _policies_claims(results: dict[str, Any], c: Claims) -> list[str]:
    """Decide the claims about the recursion check and the comparison of policies."""
    g = results["gridworld"]
    world = _WORLD
    n = world.size
    atol = float(g["compare_atol"])
    rc = g["recursion_check"]
    diffs = {key: abs(rc[key]["difference"]) for key in _NAMES}
    c.require("q3-recursion-centre", diffs["uniform"] < ROUNDING_ATOL, difference=diffs["uniform"])
    c.require(
        "q3-recursion-more",
        max(diffs["up"], diffs["uniform_at_a"]) < ROUNDING_ATOL,
        up=diffs["up"],
        uniform_at_a=diffs["uniform_at_a"],
    )
    it = g["iterative_check"]
    c.require(
        "q3-iterative-within-tol",
        it["max_difference"] <= it["tol"],
        max_difference=it["max_difference"],
        tol=it["tol"],
    )
    comp = g["policy_comparison"]
    c.require("q3-three-more-policies", len(comp) == 5, policies=sorted(comp))
    hand, north = comp["toward_a"], comp["north"]
    hand_cols, north_cols = hand["columns_first_reaching"], north["columns_first_reaching"]
    hand_v = _values(results, "toward_a")
    cycle_b = g["cycles"]["b"]
    c.require(
        "q3-hand-enters-b",
        hand_cols is not None
        and len(hand_cols["A"]) + len(hand_cols["B"]) == n
        and len(hand_cols["B"]) > 0 < len(hand_cols["A"])
        and cycle_b["cycle_rewards"][0] == world.reward_b
        and bool(abs(hand_v[world.b] - cycle_b["value"]) <= atol),
        columns=hand_cols,
        v_b=hand_v[world.b],
        cycle=cycle_b,
    )
    to_b = hand_cols["B"]
    m = [
        macro("QThreeHandAColumns", _numbers(hand_cols["A"])),
        macro("QThreeHandBColumns", _numbers(to_b)),
        c.word("QThreeHandBColumnsWord", len(to_b) > 1, "columns", "column", to_b=to_b),
        macro("QThreeHandAtB", fmt(hand_v[world.b], 2)),
        macro("QThreeBCycleSteps", fmt_int(cycle_b["cycle_steps"])),
    ]
    c.require(
        "q3-north-fewer-than-half",
        2 * north["states_above_uniform"] < n * n,
        above=north["states_above_uniform"],
    )
    north_v = _values(results, "north")
    wall = g["cycles"]["wall"]
    walls = north_cols["none"] if north_cols else []
    c.require(
        "q3-north-columns",
        north_cols is not None
        and north_cols["A"] == [world.a[1]]
        and north_cols["B"] == [world.b[1]]
        and len(walls) == n - 2
        and wall["cycle_rewards"] == [world.off_board]
        and bool(np.all(np.abs(north_v[0, walls] - wall["value"]) <= atol)),
        columns=north_cols,
        top_row=north_v[0, walls],
        closed_form=wall["value"],
    )
    m.append(macro("QThreeNorthWallColumns", _numbers(walls)))
    m.append(macro("QThreeNorthWallTop", fmt(wall["value"], 2)))
    greedy = comp["greedy_uniform"]
    others = [r["mean"] for k, r in comp.items() if k not in ("toward_a", "greedy_uniform")]
    c.require(
        "q3-hand-greedy-tie-best",
        g["best_mean_policies"] == ["greedy_uniform", "toward_a"]
        and hand["mean"] == greedy["mean"]
        and hand["mean"] > max(others),
        best=g["best_mean_policies"],
        hand=hand["mean"],
        greedy=greedy["mean"],
        others=others,
    )
    above = int(hand["states_above_uniform"])
    m += [
        macro("QThreeHandMean", fmt(hand["mean"], 2)),
        c.word("QThreeHandAboveWords", above == n * n, "every one", fmt_int(above), above=above),
    ]
    same = float(g["greedy_vs_hand_max_difference"])
    c.require("q3-greedy-equals-hand", same == 0.0, max_difference=same)
    m.append(macro("QThreeGreedyHandDiff", fmt_sci(same, 0)))
    c.require(
        "q3-hand-not-optimal",
        hand["cells_below_optimal"] > 0 and hand["max_above_optimal"] <= atol,
        cells_below=hand["cells_below_optimal"],
        max_above=hand["max_above_optimal"],
        atol=atol,
    )
    m.append(macro("QThreeStarAboveHand", fmt_int(hand["cells_below_optimal"])))
    return m


def _gamma_claims(results: dict[str, Any], c: Claims, d: np.ndarray) -> list[str]:
    """Decide the claims about the gamma sweep and the long run (``d``: stationary grid)."""
    g = results["gridworld"]
    world = _WORLD
    a, b = world.a, world.b
    gamma = float(g["gamma"])
    first = min(g["gamma_sweep"], key=lambda k: g["gamma_sweep"][k]["gamma"])
    sweep = [g["gamma_sweep"][first]]
    small = read(results, ("gridworld", "gamma_sweep", first, "v_uniform"))
    rest = sweep[0]["v_uniform_rest"]
    c.require(
        "q3-small-gamma-a-b-best",
        bool(min(small[a], small[b]) > 2 * rest["max"]),
        v_a=small[a],
        v_b=small[b],
        rest=rest,
    )
    m = [
        macro("QThreeSmallGamma", f"{sweep[0]['gamma']:g}"),
        macro("QThreeSmallGammaAtA", fmt(small[a], 2)),
        macro("QThreeSmallGammaAtB", fmt(small[b], 2)),
        macro("QThreeSmallGammaRestMin", fmt(rest["min"], 2)),
        macro("QThreeSmallGammaRestMax", fmt(rest["max"], 2)),
    ]
    c.require("q3-stationary-positive", bool(np.all(d > 0)), min_d=float(d.min()))
    lr, uni = g["long_run"], g["long_run"]["uniform"]
    rho = float(uni["average_reward"])
    income, walls = uni["income_ab"], uni["wall_cost"]
    c.require(
        "q3-walls-outweigh-a-b",
        rho < 0 < income and walls < -income,
        rho=rho,
        income=income,
        walls=walls,
    )
    m += [
        macro("QThreeRhoUniform", fmt(rho, 4)),
        macro("QThreeIncomeAB", fmt(income, 4)),
        macro("QThreeWallCost", fmt(-walls, 4)),
        macro("QThreeWallOverAB", fmt(uni["wall_over_ab_visits"], 1)),
    ]
    rows = sorted(uni["mean_value_by_gamma"].values(), key=lambda x: x["gamma"])
    means = [r["mean"] for r in rows]
    c.require(
        "q3-uniform-mean-falls",
        rho < 0 and all(y < x for x, y in zip(means, means[1:], strict=False)),
        rho=rho,
        means=means,
    )
    neg, last = uni["first_negative_mean_gamma"], rows[-1]
    at_gamma = uni["mean_value_by_gamma"][f"{gamma:g}"]["mean"]
    neg_row = next((r for r in rows if r["gamma"] == neg), None)
    c.require(
        "q3-uniform-mean-turns-negative",
        at_gamma > 0
        and neg_row is not None
        and neg_row["mean"] < 0
        and all(r["mean"] > 0 for r in rows if r["gamma"] < neg)
        and bool(abs(last["scaled_mean"] - rho) <= LIMIT_RTOL * abs(rho)),
        mean_at_gamma=at_gamma,
        first_negative=neg,
        scaled=last["scaled_mean"],
        rho=rho,
    )
    spreads = [r["spread"] for r in rows]
    c.require(
        "q3-spread-small",
        last["spread_share"] < SMALL_SPREAD_SHARE,
        share=last["spread_share"],
        below=SMALL_SPREAD_SHARE,
    )
    rho_up = float(lr["up"]["average_reward"])
    up_rows = sorted(lr["up"]["mean_value_by_gamma"].values(), key=lambda x: x["gamma"])
    up_means = [r["mean"] for r in up_rows]
    c.require(
        "q3-up-rho-positive",
        rho_up > 0 and all(y > x for x, y in zip(up_means, up_means[1:], strict=False)),
        rho_up=rho_up,
        means=up_means,
    )
    m += [
        macro("QThreeRhoUp", fmt(rho_up, 2)),
        macro("QThreeSpreadMin", fmt(min(spreads), 2)),
        macro("QThreeSpreadMax", fmt(max(spreads), 2)),
        macro("QThreeSpreadShare", fmt(last["spread_share"], 2)),
        macro("QThreeSmallSpreadShare", fmt(SMALL_SPREAD_SHARE, 1)),
        macro("QThreeLimitPercent", fmt_int(round(100 * LIMIT_RTOL))),
        macro("QThreeLongRunGammaMax", f"{last['gamma']:g}"),
        macro("QThreeLongRunMeanMax", fmt(last["mean"], 1)),
        macro("QThreeLongRunRhoMax", fmt(last["rho_over_one_minus_gamma"], 1)),
        macro("QThreeNegGamma", f"{neg:g}"),
        macro("QThreeNegMean", fmt(neg_row["mean"], 2)),
        macro("QThreeNegRho", fmt(neg_row["rho_over_one_minus_gamma"], 2)),
    ]
    return m
