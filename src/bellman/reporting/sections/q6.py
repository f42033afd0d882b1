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
from bellman.reporting.claims import Claims
from bellman.reporting.results import lookup
from bellman.reporting.tex import fmt, fmt_int, fmt_sci, grid_tabular, macro, tabular

_ARROWS = {
    "north": r"$\uparrow$",
    "south": r"$\downarrow$",
    "east": r"$\rightarrow$",
    "west": r"$\leftarrow$",
}
#: The error/bound ratio is reported where the error is above this (below, round-off dominates).
RATIO_FLOOR = 1e-6
#: "The error sits on the bound": their relative gap above RATIO_FLOOR is below this.
ON_BOUND_RTOL = 1e-2
#: Round-off allowed when an inequality between computed values is checked.
ROUNDOFF = 1e-9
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


def _grid(world: Gridworld) -> tuple[int, int]:
    """The shape of a value table over ``world``'s cells (the reads check it)."""
    return (world.size, world.size)


def _q_table(q: np.ndarray, policy: list[list[list[str]]]) -> str:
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


def _trajectory_table(trajectories: list[dict[str, Any]], v: np.ndarray) -> str:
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


def _closed_form_table(closed: dict[str, Any], v_star: dict[str, np.ndarray]) -> str:
    rows = []
    labels = {"in": "main", "enter": "alternate"}
    for interp in ("in", "enter"):
        cf = closed[interp]
        world = Gridworld(interpretation=interp)
        v = v_star[interp]
        cfv = lookup(cf, "v_star", shape=_grid(world))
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
    v_star = lookup(g, "v_star", shape=_grid(world_in))
    v_enter = lookup(g, "v_star_enter", shape=_grid(world_enter))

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
    for key in sorted(g["vi_errors_by_gamma"], key=float):
        word = _gamma_word(key)
        e = lookup(g, ("vi_errors_by_gamma", key), ndim=1)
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
    via_a = lookup(closed, "in.value_via.A", shape=_grid(world_in))[corner]
    m.append(macro("QSixVCornerNEviaA", fmt(via_a, 2)))
    m.append(macro("QSixCornerPowA", fmt_int(closed["in"]["steps_to"]["A"][0][corner[1]] - 1)))

    c = Claims("q6")
    m += _claims(g, c, v_star, v_enter)
    return {
        "claims_q6.json": c.record(),
        "q6_macros.tex": "".join(m),
        "q6_vstar_table.tex": grid_tabular(v_star, digits=1, marks=_marks(world_in)),
        "q6_vstar_enter_table.tex": grid_tabular(v_enter, digits=1, marks=_marks(world_enter)),
        "q6_qstar_table.tex": _q_table(
            lookup(g, "q_star", shape=(world_in.size**2, len(ACTIONS))), g["policy_star"]
        ),
        "q6_trajectories_table.tex": _trajectory_table(g["trajectories"], v_star),
        "q6_trajectories_enter_table.tex": _trajectory_table(g["trajectories_enter"], v_enter),
        "q6_closed_forms_table.tex": _closed_form_table(closed, {"in": v_star, "enter": v_enter}),
    }


def _heads_for_b(cf: dict[str, Any], world: Gridworld) -> list[tuple[int, int]]:
    """Cells (B itself excepted) whose best plan is worth more via B than via A."""
    va = lookup(cf, "value_via.A", shape=_grid(world))
    vb = lookup(cf, "value_via.B", shape=_grid(world))
    cells = [tuple(int(i) for i in x) for x in np.argwhere(vb > va + ROUNDOFF)]
    return [x for x in cells if x != world.b]


def _claims(g: dict[str, Any], c: Claims, v_star: np.ndarray, v_enter: np.ndarray) -> list[str]:
    """Decide every sentence of q6.tex (and of Q5's bound figure text) about these numbers.

    ``v_star`` and ``v_enter`` are the checked value tables of the two readings.
    """
    m: list[str] = []
    tol = float(g["vi_tol"])
    c.require(
        "vi_pi_agree",
        "policy iteration's values agree with value iteration's to the tolerance",
        bool(max(g["vi_pi_max_diff"], g["vi_pi_max_diff_enter"]) <= tol),
        main=g["vi_pi_max_diff"],
        enter=g["vi_pi_max_diff_enter"],
        tol=tol,
    )
    iters = []
    for key in sorted(g["vi_errors_by_gamma"], key=float):
        gamma = float(key)
        e = lookup(g, ("vi_errors_by_gamma", key), ndim=1)
        t = np.arange(e.size)
        bound = e[0] * gamma**t
        c.require(
            f"error_below_bound_{_gamma_word(key)}",
            "the error never rises above the bound gamma^t ||V_0 - v*||",
            bool(np.all(e <= bound * (1 + ROUNDOFF) + ROUNDOFF)),
            gamma=gamma,
            worst_excess=float(np.max(e - bound)),
        )
        keep = e > RATIO_FLOOR
        gap = float(np.max(np.abs(e[keep] / bound[keep] - 1.0)))
        c.require(
            f"error_on_bound_{_gamma_word(key)}",
            "the error sits on the bound (relative gap below 1%) while above the floor",
            gap < ON_BOUND_RTOL,
            gamma=gamma,
            gap=gap,
        )
        res = lookup(g, ("vi_residuals_by_gamma", key), ndim=1)
        estimate = gamma / (1 - gamma) * res
        c.require(
            f"a_posteriori_above_error_{_gamma_word(key)}",
            "the a-posteriori estimate stays above the error",
            bool(np.all(estimate >= e[1 : res.size + 1] - ROUNDOFF)),
            gamma=gamma,
            worst=float(np.min(estimate - e[1 : res.size + 1])),
        )
        final = float(g["vi_final_error_by_gamma"][key])
        c.require(
            f"final_error_below_tol_{_gamma_word(key)}",
            "the final error is below the tolerance",
            final <= tol,
            gamma=gamma,
            final=final,
            tol=tol,
        )
        iters.append(int(g["vi_iterations_by_gamma"][key]))
    c.require(
        "sweeps_grow_with_gamma",
        "the sweeps needed grow with gamma",
        all(a < b for a, b in zip(iters, iters[1:], strict=False)),
        sweeps=iters,
    )
    gammas = sorted(float(k) for k in g["vi_errors_by_gamma"])
    scaled = [t * np.log(1 / gm) for t, gm in zip(iters, gammas, strict=True)]
    c.require(
        "sweeps_like_one_over_log",
        "the sweeps grow like 1/log(1/gamma): T log(1/gamma) stays within a factor 1.5",
        bool(max(scaled) <= 1.5 * min(scaled)),
        sweeps_times_log=scaled,
    )
    c.require(
        "initial_error_is_v_star_a",
        "||V_0 - v*|| = v*(A) (V_0 = 0, and A has the largest optimal value)",
        bool(
            abs(g["vi_errors"][0] - np.max(v_star)) < ROUNDOFF
            and np.argmax(v_star) == Gridworld().state(Gridworld().a)
        ),
        error_zero=g["vi_errors"][0],
        v_star_max=float(np.max(v_star)),
    )
    # Trajectories.
    for name, trajs, v in (
        ("main", g["trajectories"], v_star),
        ("enter", g["trajectories_enter"], v_enter),
    ):
        rewards = [x for t in trajs for x in t["rewards"]]
        c.require(
            f"no_bump_{name}",
            "no trajectory ever bumps into the edge (no reward -1)",
            min(rewards) >= 0,
            min_reward=min(rewards),
        )
        worst = max(abs(t["bootstrapped_return"] - v[t["start"][0], t["start"][1]]) for t in trajs)
        c.require(
            f"bootstrap_gives_v_{name}",
            "the discounted rewards plus gamma^H v*(s_H) give back v* of the start",
            worst < ROUNDOFF,
            worst=worst,
        )
    world, world_enter = Gridworld(), Gridworld(interpretation="enter")
    cf, cfe = g["closed_forms"]["in"], g["closed_forms"]["enter"]
    steps_a = lookup(cf, "steps_to.A", shape=_grid(world))
    to_b = _heads_for_b(cf, world)
    for t in g["trajectories"]:
        r, col = t["start"]
        if tuple(t["start"]) in to_b or tuple(t["start"]) == world.b:
            continue
        first = next(i for i, x in enumerate(t["rewards"]) if x > 0) + 1
        c.require(
            f"shortest_path_from_{r}_{col}",
            "every start walks a shortest path to A and collects +10 there",
            first == int(steps_a[r, col]) and t["rewards"][first - 1] == 10,
            start=[r, col],
            first_reward_step=first,
            shortest=int(steps_a[r, col]),
        )
    corner = (0, world.size - 1)
    c.require(
        "only_corner_heads_for_b",
        "the corner (0,4) is the only cell (besides B) that heads for B",
        to_b == [corner],
        cells=to_b,
    )
    to_b_enter = _heads_for_b(cfe, world_enter)
    right = sorted(
        (r, col)
        for r in range(world.size)
        for col in (world.size - 2, world.size - 1)
        if (r, col) != world_enter.b
    )
    c.require(
        "enter_right_columns_head_for_b",
        "in the alternate reading the cells of the two right-hand columns (B excepted) head for "
        "B, the others for A",
        sorted(to_b_enter) == right,
        cells=to_b_enter,
    )
    steps = cf["steps"]
    c.require(
        "a_cycle_not_twice_b",
        "A pays twice as much on a cycle that is not twice as long",
        steps["A'->A"] < 2 * steps["B'->B"],
        a_cycle=steps["A'->A"],
        b_cycle=steps["B'->B"],
    )
    c.require(
        "b_prime_as_far_as_a_prime",
        "B' is as far from A as A' is",
        steps["B'->A"] == steps["A'->A"],
        b_prime=steps["B'->A"],
        a_prime=steps["A'->A"],
    )
    gamma = float(g["v_star_gamma"])
    via_a = lookup(cf, "value_via.A", shape=_grid(world))[corner]
    c.require(
        "corner_b_wins",
        "at the corner (0,4) going to B beats going round it to A",
        bool(gamma * v_star[world.b] > via_a + ROUNDOFF),
        via_b=gamma * v_star[world.b],
        via_a=via_a,
    )
    worth = cf["worth"]
    c.require(
        "return_to_b_worth_less",
        "from B', returning to B is worth less than heading for A",
        cf["target"]["B"] == "A",
        target=cf["target"]["B"],
        worth=worth,
    )
    tb = cf["target_by_gamma"]
    keys = sorted(tb, key=float)
    c.require(
        "b_prime_changes_mind",
        "at the smallest gamma B' heads elsewhere than at the main gamma",
        tb[keys[0]]["B"] != cf["target"]["B"],
        by_gamma=tb,
    )
    ties = g["policy_star"][world.size - 1][0]
    c.require(
        "tie_at_bottom_left",
        "from (4,0) both north and east are optimal",
        "north" in ties and "east" in ties,
        actions=ties,
    )
    for name, diff in (("main", cf["max_abs_diff"]), ("enter", cfe["max_abs_diff"])):
        c.require(
            f"closed_forms_agree_{name}",
            "the closed forms agree with value iteration to within the tolerance",
            bool(diff <= 10 * tol),
            max_abs_diff=diff,
            tol=tol,
        )
    return m
