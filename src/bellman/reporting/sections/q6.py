"""LaTeX for Q6 (and the Q5 bound figure's numbers), from ``results["gridworld"]``.

Files written to ``build/generated/``:

- ``q6_macros.tex`` -- ``\\QSix...`` macros: discount, value-iteration counts and accuracies,
  closed-form values and step counts, trajectory settings;
- ``q6_vstar_table.tex``, ``q6_vstar_enter_table.tex`` -- ``v*`` grids like Figure 2;
- ``q6_qstar_table.tex`` -- ``q*`` by cell and action, optimal actions in bold;
- ``q6_trajectories_table.tex``, ``q6_trajectories_enter_table.tex`` -- the trajectories;
- ``q6_closed_forms_table.tex`` -- closed forms against value iteration.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.reporting.tex import fmt, fmt_int, fmt_sci, grid_tabular, macro, tabular

_ARROWS = {
    "north": r"$\uparrow$",
    "south": r"$\downarrow$",
    "east": r"$\rightarrow$",
    "west": r"$\leftarrow$",
}
#: The error/bound ratio is reported where the error is above this (below, round-off dominates).
RATIO_FLOOR = 1e-6
_WORDS = {0.5: "Half", 0.9: "Nine", 0.99: "NinetyNine"}


def _marks(world: Gridworld) -> dict[tuple[int, int], str]:
    return {world.a: "A", world.a_prime: "A$'$", world.b: "B", world.b_prime: "B$'$"}


def _cell(cell: Any) -> str:
    return f"({int(cell[0])},{int(cell[1])})"


def _gamma_word(key: str) -> str:
    g = float(key)
    if g in _WORDS:
        return _WORDS[g]
    raise ValueError(f"no macro name for gamma = {key}; add it to _WORDS")


def _q_table(q: Any, policy: list[list[list[str]]]) -> str:
    q = np.asarray(q, dtype=float)
    n = len(policy)
    header = ["cell", *[_ARROWS[a] + " " + a for a in ACTIONS]]
    rows = []
    for s in range(n * n):
        r, c = divmod(s, n)
        cells = [f"${_cell((r, c))}$"]
        for a, name in enumerate(ACTIONS):
            text = f"${fmt(q[s, a], 2)}$"
            if name in policy[r][c]:
                text = f"$\\mathbf{{{fmt(q[s, a], 2)}}}$"
            cells.append(text)
        rows.append(cells)
    half = (len(rows) + 1) // 2
    left, right = rows[:half], rows[half:]
    right = right + [[""] * len(header)] * (len(left) - len(right))
    joined = [lft + rgt for lft, rgt in zip(left, right, strict=True)]
    return tabular(header + header, joined, align="l" + "r" * 4 + "l" + "r" * 4)


def _trajectory_table(trajectories: list[dict[str, Any]], v_star: Any) -> str:
    v = np.asarray(v_star, dtype=float)
    rows = []
    for i, t in enumerate(trajectories, start=1):
        # Text mode with spaces, so the paragraph columns can break the lines.
        path = " ".join(_cell(c) for c in t["cells"])
        moves = "".join(_ARROWS[a] for a in t["actions"])
        rewards = " ".join(fmt(x, 0) for x in t["rewards"])
        start = t["start"]
        rows.append(
            [
                str(i),
                _cell(start),
                f"{path}\\newline {moves}",
                rewards,
                f"${fmt(t['discounted_return'], 2)}$",
                f"${fmt(t['bootstrapped_return'], 2)}$",
                f"${fmt(v[start[0], start[1]], 2)}$",
            ]
        )
    header = [
        "",
        "start",
        "cells visited, then the actions taken",
        "rewards",
        r"$\sum_{k<H} \gamma^k r_{k+1}$",
        r"$+\,\gamma^{H} v_*(s_H)$",
        r"$v_*(s_0)$",
    ]
    ragged = r">{\raggedright\arraybackslash}"
    align = f"rl{ragged}p{{0.37\\linewidth}}{ragged}p{{0.13\\linewidth}}rrr"
    return tabular(header, rows, align=align)


def _closed_form_table(closed: dict[str, Any], v_star: dict[str, Any]) -> str:
    rows = []
    labels = {"in": "main", "enter": "alternate"}
    for interp in ("in", "enter"):
        cf = closed[interp]
        world = Gridworld(interpretation=interp)
        v = np.asarray(v_star[interp], dtype=float)
        cfv = np.asarray(cf["v_star"], dtype=float)
        for name, cell, prime in (("A", world.a, world.a_prime), ("B", world.b, world.b_prime)):
            k = cf["steps"][f"{name}'->{cf['target'][name]}"]
            rows.append(
                [
                    labels[interp],
                    f"${name}'$",
                    f"${cf['target'][name]}$",
                    f"${fmt_int(k)}$",
                    f"${fmt(cf['worth'][name], 4)}$",
                    f"${fmt(cfv[prime], 4)}$",
                    f"${fmt(v[prime], 4)}$",
                    f"${fmt(cfv[cell], 4)}$",
                    f"${fmt(v[cell], 4)}$",
                ]
            )
    header = [
        "reading",
        "from",
        "heads for",
        "steps",
        "$W_T$",
        r"closed $v_*(T')$",
        r"VI $v_*(T')$",
        r"closed $v_*(T)$",
        r"VI $v_*(T)$",
    ]
    return tabular(header, rows, align="lllrrrrrr")


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render Q6's macros and tables from the merged ``results`` (``results["gridworld"]``)."""
    g = results["gridworld"]
    cfg_gamma = float(g["v_star_gamma"])
    world_in, world_enter = Gridworld(), Gridworld(interpretation="enter")
    closed = g["closed_forms"]
    v_star = np.asarray(g["v_star"], dtype=float)
    v_enter = np.asarray(g["v_star_enter"], dtype=float)

    m = []
    m.append(macro("QSixGamma", fmt(cfg_gamma, 1)))
    m.append(macro("QSixTol", fmt_sci(g["vi_tol"], 0)))
    m.append(macro("QSixTieTol", fmt_sci(g["tie_atol"], 0)))
    m.append(macro("QSixRatioFloor", fmt_sci(RATIO_FLOOR, 0)))
    m.append(macro("QSixIterations", fmt_int(g["vi_iterations"])))
    m.append(macro("QSixIterationsEnter", fmt_int(g["vi_iterations_enter"])))
    m.append(macro("QSixPIIterations", fmt_int(g["pi_iterations"])))
    m.append(macro("QSixVIPIDiff", fmt_sci(g["vi_pi_max_diff"], 1)))
    m.append(macro("QSixVIPIDiffEnter", fmt_sci(g["vi_pi_max_diff_enter"], 1)))
    m.append(macro("QSixHorizon", fmt_int(g["trajectory_horizon"])))
    m.append(macro("QSixSeed", str(int(g["trajectory_seed"]))))
    m.append(macro("QSixNStarts", fmt_int(len(g["trajectories"]))))
    errors = np.asarray(g["vi_errors"], dtype=float)
    m.append(macro("QSixErrorZero", fmt(errors[0], 2)))
    m.append(macro("QSixFinalError", fmt_sci(errors[-1], 1)))
    for key, e in sorted(g["vi_errors_by_gamma"].items(), key=lambda kv: float(kv[0])):
        word = _gamma_word(key)
        e = np.asarray(e, dtype=float)
        t = np.arange(e.size)
        bound = e[0] * float(key) ** t
        # Ratio error / bound over the iterations where the error is well above round-off.
        keep = e > RATIO_FLOOR
        ratio = e[keep] / bound[keep]
        m.append(macro(f"QSixGamma{word}", fmt(float(key), 2 if float(key) >= 0.95 else 1)))
        m.append(macro(f"QSixIterations{word}", fmt_int(g["vi_iterations_by_gamma"][key])))
        m.append(macro(f"QSixFinalError{word}", fmt_sci(g["vi_final_error_by_gamma"][key], 1)))
        m.append(macro(f"QSixRatioGap{word}", fmt_sci(float(np.max(np.abs(ratio - 1.0))), 0)))
        m.append(
            macro(f"QSixClosedDiff{word}", fmt_sci(closed["in"]["max_abs_diff_by_gamma"][key], 1))
        )
        m.append(
            macro(
                f"QSixClosedDiffEnter{word}",
                fmt_sci(closed["enter"]["max_abs_diff_by_gamma"][key], 1),
            )
        )
        m.append(macro(f"QSixTargetB{word}", closed["in"]["target_by_gamma"][key]["B"]))
    for interp, suffix, v, world in (
        ("in", "", v_star, world_in),
        ("enter", "Enter", v_enter, world_enter),
    ):
        cf = closed[interp]
        m.append(macro(f"QSixVA{suffix}", fmt(v[world.a], 2)))
        m.append(macro(f"QSixVAprime{suffix}", fmt(v[world.a_prime], 2)))
        m.append(macro(f"QSixVB{suffix}", fmt(v[world.b], 2)))
        m.append(macro(f"QSixVBprime{suffix}", fmt(v[world.b_prime], 2)))
        m.append(macro(f"QSixWA{suffix}", fmt(cf["worth"]["A"], 2)))
        m.append(macro(f"QSixWB{suffix}", fmt(cf["worth"]["B"], 2)))
        m.append(macro(f"QSixStepsAA{suffix}", fmt_int(cf["steps"]["A'->A"])))
        m.append(macro(f"QSixStepsAAless{suffix}", fmt_int(cf["steps"]["A'->A"] - 1)))
        m.append(macro(f"QSixStepsBA{suffix}", fmt_int(cf["steps"]["B'->A"])))
        m.append(macro(f"QSixStepsBB{suffix}", fmt_int(cf["steps"]["B'->B"])))
        m.append(macro(f"QSixClosedDiff{suffix}", fmt_sci(cf["max_abs_diff"], 1)))
        m.append(macro(f"QSixTargetB{suffix}", cf["target"]["B"]))
    m.append(macro("QSixVCornerNE", fmt(v_star[0, 4], 2)))
    corner = (0, world_in.size - 1)
    via_a = np.asarray(closed["in"]["value_via"]["A"], dtype=float)[corner]
    m.append(macro("QSixVCornerNEviaA", fmt(via_a, 2)))
    m.append(macro("QSixCornerPowA", fmt_int(closed["in"]["steps_to"]["A"][0][corner[1]] - 1)))

    return {
        "q6_macros.tex": "".join(m),
        "q6_vstar_table.tex": grid_tabular(v_star, digits=1, marks=_marks(world_in)),
        "q6_vstar_enter_table.tex": grid_tabular(v_enter, digits=1, marks=_marks(world_enter)),
        "q6_qstar_table.tex": _q_table(g["q_star"], g["policy_star"]),
        "q6_trajectories_table.tex": _trajectory_table(g["trajectories"], v_star),
        "q6_trajectories_enter_table.tex": _trajectory_table(g["trajectories_enter"], v_enter),
        "q6_closed_forms_table.tex": _closed_form_table(
            closed, {"in": g["v_star"], "enter": g["v_star_enter"]}
        ),
    }
