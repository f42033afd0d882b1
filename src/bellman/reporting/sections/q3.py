"""Q3: value tables, the term-by-term recursion check, the policy comparison, the gamma sweep.

Every sentence of ``report/sections/q3.tex`` that states a property of these numbers is
decided here (:class:`bellman.reporting.claims.Claims`): the unconditional ones are
``require``-d (the build refuses when the data contradict them), the rest are worded from
the data. The log is written to ``claims_q3.json``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.envs.gridworld import Gridworld
from bellman.reporting.claims import Claims
from bellman.reporting.results import lookup
from bellman.reporting.tex import escape, fmt, fmt_int, fmt_sci, grid_tabular, macro, tabular

_WORLD = Gridworld()
#: The shape of a value table over the board's cells (the reads check it).
_GRID = (_WORLD.size, _WORLD.size)
MARKS = {_WORLD.a: "A", _WORLD.a_prime: "A'", _WORLD.b: "B", _WORLD.b_prime: "B'"}
_NAMES = {"uniform": "Uniform", "up": "Up", "uniform_at_a": "UniformAtA"}
#: Two solved value vectors count as the same when they agree to this (LU round-off is 1e-14).
SAME_VALUES_ATOL = 1e-9
#: The recursion's term sum counts as equal to the solved value when within this.
ROUNDING_ATOL = 1e-10


def _cells(cells: list[tuple[int, int]]) -> str:
    """``(0,0)``, ``(0,0) and (0,4)``, ``(0,0), (0,2) and (0,4)``."""
    text = [f"$({r},{c})$" for r, c in cells]
    return text[0] if len(text) == 1 else ", ".join(text[:-1]) + " and " + text[-1]


def _numbers(values: list[int]) -> str:
    """``1``, ``3 and 4``, ``0, 2 and 4``."""
    text = [str(v) for v in values]
    return text[0] if len(text) == 1 else ", ".join(text[:-1]) + " and " + text[-1]


def _columns(first: list[list[str]], target: str) -> list[int]:
    """Columns in which every start reaches ``target`` first (``"A"``, ``"B"`` or ``"none"``)."""
    grid = np.asarray(first)
    return [int(c) for c in range(grid.shape[1]) if np.all(grid[:, c] == target)]


def _inward(cell: tuple[int, int], n: int) -> tuple[int, int]:
    """The neighbour of a boundary cell one step toward the centre (diagonal at a corner)."""
    mid = (n - 1) / 2
    r, c = cell
    r2 = r - int(np.sign(r - mid)) if r in (0, n - 1) else r
    c2 = c - int(np.sign(c - mid)) if c in (0, n - 1) else c
    return r2, c2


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


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render Q3's macros and tables from ``results['gridworld']``."""
    g = results["gridworld"]
    out: dict[str, str] = {}
    # The value tables and the stationary distribution, read (and checked) once.
    tables = {
        key: lookup(g, key, shape=_GRID)
        for key in ("v_uniform", "v_up", "v_uniform_enter", "v_up_enter")
    }
    tables["stationary"] = lookup(g, "long_run.uniform.stationary", shape=_GRID)
    rc = g["recursion_check"]
    cell = rc["uniform"]["cell"]
    m = [
        macro("QThreeGamma", fmt(g["gamma"], 2)),
        macro("QThreeCheckCell", f"({cell[0]},{cell[1]})"),
        macro("QThreeMaxResidualUniform", fmt_sci(rc["max_residual_uniform"], 1)),
        macro("QThreeMaxResidualUp", fmt_sci(rc["max_residual_up"], 1)),
        macro("QThreeIterSweeps", fmt_int(g["iterative_check"]["sweeps"])),
        macro("QThreeIterTol", fmt_sci(g["iterative_check"]["tol"], 0)),
        macro("QThreeIterMaxDiff", fmt_sci(g["iterative_check"]["max_difference"], 1)),
    ]
    probs = g["up_probabilities"]
    m.append(macro("QThreeUpNorth", fmt(probs["north"], 1)))
    m.append(macro("QThreeUpOther", fmt(probs["south"], 1)))
    for key, name in _NAMES.items():
        chk = rc[key]
        m.append(macro(f"QThreeRec{name}V", fmt(chk["v"], 4)))
        m.append(macro(f"QThreeRec{name}Sum", fmt(chk["sum"], 4)))
        m.append(
            macro(
                f"QThreeRec{name}Diff",
                fmt_sci(abs(chk["difference"]), 0) if chk["difference"] else "0",
            )
        )
        out[f"q3_recursion_{key}.tex"] = _recursion_table(chk)
    for key in ("v_uniform", "v_up", "v_uniform_enter", "v_up_enter"):
        out[f"q3_{key}.tex"] = grid_tabular(tables[key], digits=1, marks=MARKS)
    a, b = _WORLD.a, _WORLD.b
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
        lo = np.unravel_index(np.argmin(grid), grid.shape)
        m.append(macro(f"QThree{name}ArgMin", f"({lo[0]},{lo[1]})"))
    rows = []
    # Rows from worst to best mean value (JSON keys are sorted, so impose an order here).
    for row in sorted(g["policy_comparison"].values(), key=lambda r: r["mean"]):
        vals = lookup(row, "values", shape=_GRID)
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
    comp = g["policy_comparison"]
    m.append(macro("QThreeNorthAbove", str(comp["north"]["states_above_uniform"])))
    m.append(macro("QThreeUpAbove", str(comp["up"]["states_above_uniform"])))
    out["q3_policies.tex"] = tabular(
        [
            "policy",
            "mean $v$",
            "min $v$",
            "max $v$",
            "$v(\\mathrm{A})$",
            "$v(\\mathrm{B})$",
            "\\#cells above uniform",
        ],
        rows,
        # The policies' names wrap in their column: on one line the table is wider than the page.
        align=r">{\raggedright\arraybackslash}p{4.3cm}rrrrrr",
    )
    rows = []
    for row in g["gamma_sweep"].values():
        for pol, label in (("v_uniform", "uniform"), ("v_up", "up-biased")):
            grid = lookup(row, pol, shape=_GRID)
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
    out["q3_gamma.tex"] = tabular(
        ["$\\gamma$", "policy", "$v(\\mathrm{A})$", "$v(\\mathrm{B})$", "min", "max", "mean"],
        rows,
        align="llrrrrr",
    )
    m += _claims(g, c := Claims("q3"), tables)
    out.update(_long_run_tables(g, tables["stationary"]))
    out["q3_macros.tex"] = "".join(m)
    out["claims_q3.json"] = c.record()
    return out


def _long_run_tables(g: dict[str, Any], d: np.ndarray) -> dict[str, str]:
    """The long-run table and the grid of ``d``, the uniform policy's stationary distribution."""
    lr = g["long_run"]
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
    return {
        "q3_long_run.tex": tabular(header, rows, align="rrrrrrr"),
        "q3_stationary.tex": grid_tabular(d, digits=3, marks=MARKS),
    }


def _claims(g: dict[str, Any], c: Claims, tables: dict[str, np.ndarray]) -> list[str]:
    """Decide every sentence of q3.tex about these numbers; return the macros they need.

    ``tables`` holds the checked value tables of :func:`render` and the stationary distribution.
    """
    world = _WORLD
    n = world.size
    a, b, a_prime = world.a, world.b, world.a_prime
    v_uni, v_up = tables["v_uniform"], tables["v_up"]
    m: list[str] = []

    # "Do these values make sense?" -- the uniform policy.
    top = tuple(int(i) for i in np.unravel_index(np.argmax(v_uni), v_uni.shape))
    c.require(
        "uniform_best_is_a",
        "under the uniform policy the best cell is A",
        top == a,
        argmax=top,
        a=a,
    )
    c.require(
        "uniform_a_below_ten",
        "v(A) is worth less than its immediate +10",
        bool(v_uni[a] < 10),
        v_a=v_uni[a],
    )
    c.require(
        "uniform_a_prime_negative",
        "v(A') is negative",
        bool(v_uni[a_prime] < 0),
        v_a_prime=v_uni[a_prime],
    )
    c.require(
        "uniform_b_above_five", "B is worth more than its +5", bool(v_uni[b] > 5), v_b=v_uni[b]
    )
    m.append(macro("QThreeUniformAtAprime", fmt(v_uni[a_prime], 2)))
    lo = tuple(int(i) for i in np.unravel_index(np.argmin(v_uni), v_uni.shape))
    corners = {(0, 0), (0, n - 1), (n - 1, 0), (n - 1, n - 1)}
    c.require("uniform_worst_is_corner", "the worst cell is a corner", lo in corners, argmin=lo)
    boundary = [
        (r, col) for r in range(1, n) for col in range(n) if r == n - 1 or col in (0, n - 1)
    ]
    lower = [cell for cell in boundary if v_uni[cell] < v_uni[_inward(cell, n)]]
    c.require(
        "uniform_edges_below_inward",
        "below the top row, every edge cell is worth less than its neighbour toward the centre",
        len(lower) == len(boundary),
        lower=len(lower),
        edge_cells=len(boundary),
    )
    m.append(macro("QThreeEdgeCells", fmt_int(len(boundary))))

    # The up-biased policy against the uniform one.
    gain = v_up > v_uni + SAME_VALUES_ATOL
    losers = [tuple(int(i) for i in x) for x in np.argwhere(~gain)]
    # The words "almost everywhere" are typed: at most three losers is required (a choice of
    # words would be vacuous, since the two claims below confine the losers to the top row's
    # three cells other than A and B).
    c.require(
        "up_gain_almost_everywhere",
        "the up-biased policy is better almost everywhere (in all but at most three cells)",
        len(losers) <= 3,
        losers=losers,
    )
    if losers:
        c.require(
            "up_losers_top_row",
            "the cells the up-biased policy does not improve are in "
            "the top row, where north bumps the wall",
            all(r == 0 for r, _ in losers),
            losers=losers,
        )
        c.require(
            "up_losers_not_special",
            "none of those cells is A or B",
            a not in losers and b not in losers,
            losers=losers,
        )
        m.append(macro("QThreeUpLosers", _cells(losers)))
    else:
        m.append(macro("QThreeUpLosers", "no cell"))
    c.require(
        "up_mean_above_uniform",
        "the up-biased policy has the larger mean value",
        bool(v_up.mean() > v_uni.mean()),
        up=v_up.mean(),
        uniform=v_uni.mean(),
    )

    # The recursion check.
    for key in ("uniform", "up", "uniform_at_a"):
        diff = abs(g["recursion_check"][key]["difference"])
        c.require(
            f"recursion_{key}_rounding",
            "the term sum equals the solved value up to rounding",
            diff < ROUNDING_ATOL,
            difference=diff,
            atol=ROUNDING_ATOL,
        )
    m.append(macro("QThreeRoundingTol", fmt_sci(ROUNDING_ATOL, 0)))

    # Other policies.
    comp = g["policy_comparison"]
    hand, greedy, north = comp["toward_a"], comp["greedy_uniform"], comp["north"]
    hand_first = hand["first_jump"]
    north_first = north["first_jump"]
    c.require(
        "hand_is_deterministic",
        "the hand-designed policy is deterministic",
        hand_first is not None and north_first is not None,
    )
    hand_a, hand_b = _columns(hand_first, "A"), _columns(hand_first, "B")
    c.require(
        "hand_columns_split",
        "every column of the hand-designed policy reaches A or B "
        "first, the same special cell from every row",
        len(hand_a) + len(hand_b) == n,
        to_a=hand_a,
        to_b=hand_b,
    )
    c.require(
        "hand_reaches_b",
        "the hand-designed walk enters B from some columns",
        len(hand_b) > 0,
        to_b=hand_b,
    )
    m.append(macro("QThreeHandAColumns", _numbers(hand_a)))
    m.append(macro("QThreeHandBColumns", _numbers(hand_b)))
    m.append(c.word("QThreeHandBColumnsWord", len(hand_b) > 1, "columns", "column", to_b=hand_b))
    hand_v = lookup(hand, "values", shape=_GRID)
    gamma = float(g["gamma"])
    b_cycle = 5.0 / (1.0 - gamma**3)
    c.require(
        "hand_b_cycle_value",
        "v(B) of the hand-designed policy is 5/(1-gamma^3)",
        bool(abs(hand_v[b] - b_cycle) < SAME_VALUES_ATOL),
        v_b=hand_v[b],
        closed_form=b_cycle,
    )
    m.append(macro("QThreeHandAtB", fmt(hand_v[b], 2)))
    na, nb, nnone = (_columns(north_first, t) for t in ("A", "B", "none"))
    c.require(
        "north_columns",
        "always north rides A's cycle in A's column, B's in B's, and "
        "bumps the wall in every other column",
        na == [a[1]] and nb == [b[1]] and len(nnone) == n - 2,
        to_a=na,
        to_b=nb,
        to_wall=nnone,
    )
    m.append(macro("QThreeNorthWallColumns", _numbers(nnone)))
    north_v = lookup(north, "values", shape=_GRID)
    m.append(macro("QThreeNorthWallTop", fmt(north_v[0, nnone[0]], 2)))
    wall = -1.0 / (1.0 - gamma)
    c.require(
        "north_wall_value",
        "a top-row cell that bumps the wall forever is worth -1/(1-gamma)",
        bool(np.allclose(north_v[0, nnone], wall, atol=SAME_VALUES_ATOL)),
        values=north_v[0, nnone],
        closed_form=wall,
    )
    greedy_v = lookup(greedy, "values", shape=_GRID)
    same = float(np.max(np.abs(greedy_v - hand_v)))
    c.require(
        "greedy_equals_hand",
        "the greedy step's values coincide with the hand-designed policy's in every cell",
        same < SAME_VALUES_ATOL,
        max_difference=same,
    )
    m.append(macro("QThreeGreedyHandDiff", fmt_sci(same, 0) if same else "0"))
    best_mean = max(r["mean"] for r in comp.values())
    c.require(
        "hand_and_greedy_best",
        "the hand-designed and the greedy policy have the highest mean value of the policies tried",
        bool(hand["mean"] >= best_mean - SAME_VALUES_ATOL),
        hand=hand["mean"],
        best=best_mean,
    )
    m.append(macro("QThreeHandMean", fmt(hand["mean"], 2)))
    v_star = lookup(g, "v_star", shape=_GRID)
    star_above = int(np.sum(v_star > hand_v + SAME_VALUES_ATOL))
    c.require(
        "hand_not_optimal",
        "the optimal values exceed the hand-designed policy's somewhere",
        star_above > 0,
        cells_above=star_above,
    )
    c.require(
        "hand_never_above_optimal",
        "no policy beats the optimal values anywhere",
        bool(np.all(hand_v <= v_star + SAME_VALUES_ATOL)),
        max_excess=float(np.max(hand_v - v_star)),
    )
    m.append(macro("QThreeStarAboveHand", fmt_int(star_above)))
    above = int(hand["states_above_uniform"])
    m.append(c.word("QThreeHandAboveWords", above == n * n, "every one", f"{above}", above=above))

    # The alternate interpretation.
    v_enter = tables["v_uniform_enter"]
    hi = tuple(int(i) for i in np.unravel_index(np.argmax(v_enter), v_enter.shape))
    c.require(
        "enter_max_next_to_a",
        "under the alternate reading the maximum sits next to A",
        abs(hi[0] - a[0]) + abs(hi[1] - a[1]) == 1,
        argmax=hi,
    )
    c.require(
        "enter_a_not_max",
        "A itself is no longer the best cell",
        bool(v_enter[a] < v_enter.max()),
        v_a=v_enter[a],
        max=v_enter.max(),
    )
    m.append(macro("QThreeUniformEnterArgMax", f"({hi[0]},{hi[1]})"))

    # How the values move with gamma.
    sweep = sorted(g["gamma_sweep"].values(), key=lambda r: r["gamma"])
    small = lookup(sweep[0], "v_uniform", shape=_GRID)
    others = np.delete(small.ravel(), [world.state(a), world.state(b)])
    c.require(
        "small_gamma_ab_stand_out",
        "at the smallest gamma A and B are the two best cells",
        bool(min(small[a], small[b]) > others.max()),
        v_a=small[a],
        v_b=small[b],
        rest_max=others.max(),
    )
    m += [
        macro("QThreeSmallGamma", f"{sweep[0]['gamma']:g}"),
        macro("QThreeSmallGammaAtA", fmt(small[a], 2)),
        macro("QThreeSmallGammaAtB", fmt(small[b], 2)),
        macro("QThreeSmallGammaRestMin", fmt(others.min(), 2)),
        macro("QThreeSmallGammaRestMax", fmt(others.max(), 2)),
    ]
    lr = g["long_run"]
    rho = float(lr["uniform"]["average_reward"])
    rho_up = float(lr["up"]["average_reward"])
    rows = sorted(lr["uniform"]["mean_value_by_gamma"].values(), key=lambda x: x["gamma"])
    means = [r["mean"] for r in rows]
    m += [macro("QThreeRhoUniform", fmt(rho, 4)), macro("QThreeRhoUp", fmt(rho_up, 2))]
    d = tables["stationary"]
    income = world.reward_a * d[a] + world.reward_b * d[b]
    walls = rho - income
    c.require(
        "walls_outweigh_ab",
        "under the uniform policy the walls' -1's outweigh the income of A and B, so rho is "
        "negative and the mean value falls without bound as gamma -> 1 (the words 'negative' "
        "and 'falls without bound' are typed: given d >= 0 they say the same as this claim)",
        bool(walls < 0 and abs(walls) > income),
        income=income,
        walls=walls,
    )
    m += [macro("QThreeIncomeAB", fmt(income, 4)), macro("QThreeWallCost", fmt(walls, 4))]
    c.require(
        "up_rho_positive",
        "the up-biased policy's long-run average reward is positive",
        rho_up > 0,
        rho_up=rho_up,
    )
    last = rows[-1]
    c.require(
        "scaled_mean_tends_to_rho",
        "(1-gamma) times the mean value approaches rho: within 2% of it at the largest gamma",
        bool(abs(last["scaled_mean"] - rho) <= 0.02 * abs(rho)),
        scaled=last["scaled_mean"],
        rho=rho,
    )
    spreads = [r["max"] - r["min"] for r in rows]
    c.require(
        "spread_bounded",
        "the spread max - min stays within a factor 1.5 over the "
        "gammas of the table while the mean moves by orders of magnitude",
        bool(max(spreads) <= 1.5 * min(spreads)),
        spreads=spreads,
    )
    c.require(
        "spread_small_at_largest_gamma",
        "at the largest gamma the spread is small "
        "against the common level (below a fifth of |mean|)",
        bool(spreads[-1] < abs(means[-1]) / 5),
        spread=spreads[-1],
        mean=means[-1],
    )
    at_gamma = lr["uniform"]["mean_value_by_gamma"][f"{gamma:g}"]["mean"]
    c.require(
        "uniform_mean_positive_at_gamma",
        "the uniform policy's mean value is still positive at the main gamma",
        at_gamma > 0,
        gamma=gamma,
        mean=at_gamma,
    )
    neg = next((r for r in rows if r["mean"] < 0), None)
    c.require(
        "uniform_mean_turns_negative",
        "the uniform policy's mean value is negative at some gamma of the table",
        neg is not None,
        means=means,
    )
    m += [
        macro("QThreeSpreadMin", fmt(min(spreads), 1)),
        macro("QThreeSpreadMax", fmt(max(spreads), 1)),
        macro("QThreeLongRunGammaMax", f"{last['gamma']:g}"),
        macro("QThreeLongRunMeanMax", fmt(last["mean"], 1)),
        macro("QThreeNegGamma", f"{neg['gamma']:g}"),
        macro("QThreeNegMean", fmt(neg["mean"], 2)),
        macro("QThreeNegRho", fmt(neg["rho_over_one_minus_gamma"], 2)),
    ]
    return m
