"""Q3: value tables, the term-by-term recursion check, the policy comparison, the gamma sweep."""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.envs.gridworld import Gridworld
from bellman.reporting.tex import escape, fmt, fmt_int, fmt_sci, grid_tabular, macro, tabular

_WORLD = Gridworld()
MARKS = {_WORLD.a: "A", _WORLD.a_prime: "A'", _WORLD.b: "B", _WORLD.b_prime: "B'"}
_NAMES = {"uniform": "Uniform", "up": "Up", "uniform_at_a": "UniformAtA"}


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
        out[f"q3_{key}.tex"] = grid_tabular(g[key], digits=1, marks=MARKS)
    a, b = _WORLD.a, _WORLD.b
    for key, name in (
        ("v_uniform", "Uniform"),
        ("v_up", "Up"),
        ("v_uniform_enter", "UniformEnter"),
    ):
        grid = np.asarray(g[key])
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
        vals = np.asarray(row["values"])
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
    best = max(comp, key=lambda k: comp[k]["mean"])
    m.append(macro("QThreeBestPolicy", escape(comp[best]["label"])))
    m.append(macro("QThreeBestMean", fmt(comp[best]["mean"], 2)))
    m.append(macro("QThreeBestAbove", str(comp[best]["states_above_uniform"])))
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
        align="lrrrrrr",
    )
    rows = []
    for row in g["gamma_sweep"].values():
        for pol, label in (("v_uniform", "uniform"), ("v_up", "up-biased")):
            grid = np.asarray(row[pol])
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
    out["q3_macros.tex"] = "".join(m)
    return out
