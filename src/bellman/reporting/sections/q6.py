"""LaTeX for Q6 (and the Q5 bound figure's numbers), from ``results["gridworld"]``.

Every sentence of ``report/sections/q6.tex`` about these numbers stands there as
``\\claim{q6-...}{...}`` and is decided here by that name; the quantities the predicates read
(the bound's excess and ratio gap, which cells head for B, the in-place sweeps, the optimal
actions' checks) are computed by :mod:`bellman.experiments.optimal_gridworld`.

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
from bellman.reporting.tex import RAGGED, fmt, fmt_int, fmt_sci, grid_tabular, macro, tabular
from bellman.schema import read

_ARROWS = {
    "north": r"$\uparrow$",
    "south": r"$\downarrow$",
    "east": r"$\rightarrow$",
    "west": r"$\leftarrow$",
}
#: "The error sits on the bound": their relative gap above the study's ratio floor is below this.
ON_BOUND_RTOL = 1e-2
#: "The error never rises above the bound beyond rounding": it exceeds it by at most this.
BOUND_ROUNDING = 1e-12
#: "T log(1/gamma) stays nearly constant": its largest value is below this factor of its least.
SWEEPS_LOG_FACTOR = 1.5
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
    align = f"rl{RAGGED}p{{0.37\\linewidth}}{RAGGED}p{{0.13\\linewidth}}rrr"
    return tabular(header, rows, align=align)


def _closed_form_table(results: dict[str, Any], v_star: dict[str, np.ndarray]) -> str:
    closed = results["gridworld"]["closed_forms"]
    rows = []
    labels = {"in": "main", "enter": "alternate"}
    for interp in ("in", "enter"):
        cf = closed[interp]
        world = Gridworld(interpretation=interp)
        v = v_star[interp]
        cfv = read(results, f"gridworld.closed_forms.{interp}.v_star")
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
    world_in, world_enter = Gridworld(), Gridworld(interpretation="enter")
    closed = g["closed_forms"]
    v_star = read(results, "gridworld.v_star")
    v_enter = read(results, "gridworld.v_star_enter")
    opt = g["optimality"]

    m = [
        macro("QSixGamma", fmt(float(g["v_star_gamma"]), 1)),
        macro("QSixTol", fmt_sci(g["vi_tol"], 0)),
        macro("QSixTieTol", fmt_sci(g["tie_atol"], 0)),
        macro("QSixIterations", fmt_int(g["vi_iterations"])),
        macro("QSixIterationsEnter", fmt_int(g["vi_iterations_enter"])),
        macro("QSixInPlaceIterations", fmt_int(opt["in"]["in_place"]["iterations"])),
        macro("QSixInPlaceIterationsEnter", fmt_int(opt["enter"]["in_place"]["iterations"])),
        macro("QSixInPlaceDiff", fmt_sci(opt["in"]["in_place"]["pi_max_diff"], 1)),
        macro("QSixInPlaceDiffEnter", fmt_sci(opt["enter"]["in_place"]["pi_max_diff"], 1)),
        macro("QSixPIIterations", fmt_int(g["pi_iterations"])),
        macro("QSixVIPIDiff", fmt_sci(g["vi_pi_max_diff"], 1)),
        macro("QSixVIPIDiffEnter", fmt_sci(g["vi_pi_max_diff_enter"], 1)),
        macro("QSixBellmanGap", fmt_sci(max(o["bellman_gap"] for o in opt.values()), 1)),
        macro("QSixHorizon", fmt_int(g["trajectory_horizon"])),
        macro("QSixSeed", str(int(g["trajectory_seed"]))),
        macro("QSixNStarts", fmt_int(len(g["trajectories"]))),
        macro("QSixOnBoundPercent", fmt_int(round(100 * ON_BOUND_RTOL))),
        macro("QSixBoundRounding", fmt_sci(BOUND_ROUNDING, 0)),
        macro("QSixSweepsLogFactor", fmt(SWEEPS_LOG_FACTOR, 1)),
    ]
    bounds = g["vi_bound_by_gamma"]
    m.append(macro("QSixRatioFloor", fmt_sci(next(iter(bounds.values()))["ratio_floor"], 0)))
    m.append(macro("QSixBoundExcessMax", fmt_sci(max(b["max_excess"] for b in bounds.values()), 1)))
    logs = [b["sweeps_times_log"] for b in bounds.values()]
    m += [
        macro("QSixSweepsLogMin", fmt(min(logs), 1)),
        macro("QSixSweepsLogMax", fmt(max(logs), 1)),
    ]
    for key in sorted(g["vi_errors_by_gamma"], key=float):
        word = _gamma_word(key)
        b = bounds[key]
        m += [
            macro(f"QSixGamma{word}", fmt(float(key), 2 if float(key) >= 0.95 else 1)),
            macro(f"QSixIterations{word}", fmt_int(g["vi_iterations_by_gamma"][key])),
            macro(f"QSixInPlace{word}", fmt_int(g["vi_in_place_iterations_by_gamma"][key])),
            macro(f"QSixFinalError{word}", fmt_sci(g["vi_final_error_by_gamma"][key], 1)),
            macro(f"QSixRatioGap{word}", fmt_sci(b["ratio_gap"], 0)),
            macro(f"QSixBoundAbove{word}", fmt_int(b["above_bound"])),
            macro(f"QSixIterates{word}", fmt_int(b["iterates"])),
            macro(f"QSixClosedDiff{word}", fmt_sci(closed["in"]["max_abs_diff_by_gamma"][key], 1)),
        ]
    for interp, suffix, v, world in (
        ("in", "", v_star, world_in),
        ("enter", "Enter", v_enter, world_enter),
    ):
        cf = closed[interp]
        m += [
            macro(f"QSixVAprime{suffix}", fmt(v[world.a_prime], 2)),
            macro(f"QSixVBprime{suffix}", fmt(v[world.b_prime], 2)),
            macro(f"QSixWA{suffix}", fmt(cf["worth"]["A"], 2)),
            macro(f"QSixWB{suffix}", fmt(cf["worth"]["B"], 2)),
            macro(f"QSixStepsAA{suffix}", fmt_int(cf["steps"]["A'->A"])),
            macro(f"QSixStepsAAless{suffix}", fmt_int(cf["steps"]["A'->A"] - 1)),
            macro(f"QSixStepsBA{suffix}", fmt_int(cf["steps"]["B'->A"])),
            macro(f"QSixStepsBB{suffix}", fmt_int(cf["steps"]["B'->B"])),
            macro(f"QSixClosedDiff{suffix}", fmt_sci(cf["max_abs_diff"], 1)),
        ]
    corner = (0, world_in.size - 1)
    m += [
        macro(
            "QSixVCornerNEviaB",
            fmt(read(results, "gridworld.closed_forms.in.value_via.B")[corner], 2),
        ),
        macro(
            "QSixVCornerNEviaA",
            fmt(read(results, "gridworld.closed_forms.in.value_via.A")[corner], 2),
        ),
        macro("QSixCornerPowA", fmt_int(closed["in"]["steps_to"]["A"][0][corner[1]] - 1)),
        macro("QSixCycleA", fmt_int(closed["in"]["steps"]["A'->A"])),
        macro("QSixCycleB", fmt_int(closed["in"]["steps"]["B'->B"])),
        macro("QSixCycleAEnter", fmt_int(closed["enter"]["steps"]["A'->A"])),
        macro("QSixCycleBEnter", fmt_int(closed["enter"]["steps"]["B'->B"])),
        macro("QSixHeadA", fmt_int(_count_heads(closed["in"], "A"))),
        macro("QSixHeadBMain", fmt_int(_count_heads(closed["in"], "B"))),
        macro("QSixHeadBEnter", fmt_int(_count_heads(closed["enter"], "B"))),
    ]

    c = Claims("q6")
    _method_claims(g, c)
    _bound_claims(g, c)
    _trajectory_claims(results, c, v_star, v_enter)
    _closed_form_claims(results, c)
    return {
        "claims_q6.json": c.record(),
        "q6_macros.tex": "".join(m),
        "q6_vstar_table.tex": grid_tabular(v_star, digits=1, marks=_marks(world_in)),
        "q6_vstar_enter_table.tex": grid_tabular(v_enter, digits=1, marks=_marks(world_enter)),
        "q6_qstar_table.tex": _q_table(read(results, "gridworld.q_star"), g["policy_star"]),
        "q6_trajectories_table.tex": _trajectory_table(g["trajectories"], v_star),
        "q6_trajectories_enter_table.tex": _trajectory_table(g["trajectories_enter"], v_enter),
        "q6_closed_forms_table.tex": _closed_form_table(results, {"in": v_star, "enter": v_enter}),
    }


def _count_heads(cf: dict[str, Any], target: str) -> int:
    """How many cells' best plan heads for ``target`` (``"A"`` or ``"B"``), the target included."""
    return sum(h == target for row in cf["heads_for"] for h in row)


def _heads_for_b(cf: dict[str, Any], world: Gridworld) -> list[list[int]]:
    """Cells (B itself excepted) whose best plan heads for B, from the study's record."""
    heads = cf["heads_for"]
    n = world.size
    return [[r, c] for r in range(n) for c in range(n) if heads[r][c] == "B" and (r, c) != world.b]


def _method_claims(g: dict[str, Any], c: Claims) -> None:
    """Decide the claims of the method paragraph and of the captions of the value tables."""
    tol = float(g["vi_tol"])
    opt = g["optimality"]
    c.require(
        "q6-vi-pi-agree",
        max(g["vi_pi_max_diff"], g["vi_pi_max_diff_enter"]) <= tol
        and all(o["same_actions_as_pi"] for o in opt.values()),
        main=g["vi_pi_max_diff"],
        enter=g["vi_pi_max_diff_enter"],
        same_actions={k: o["same_actions_as_pi"] for k, o in opt.items()},
        tol=tol,
    )
    sync = {"in": g["vi_iterations"], "enter": g["vi_iterations_enter"]}
    inp = {k: o["in_place"] for k, o in opt.items()}
    c.require(
        "q6-in-place-same-answer",
        all(inp[k]["iterations"] < sync[k] for k in sync)
        and all(x["same_actions_as_pi"] and x["pi_max_diff"] <= tol for x in inp.values()),
        synchronous=sync,
        in_place=inp,
        tol=tol,
    )
    star = g["policy_star"]
    world = Gridworld()
    special = [star[r][col] for r, col in (world.a, world.b)]
    c.require(
        "q6-every-action-optimal-in-a-b",
        all(sorted(x) == sorted(ACTIONS) for x in special),
        actions=special,
    )
    gap = opt["in"]["bellman_gap"]
    c.require("q6-bold-is-v-star", gap <= tol, bellman_gap=gap, tol=tol)
    c.require(
        "q6-optimality-equation",
        all(o["bellman_gap"] <= tol for o in opt.values()),
        bellman_gap={k: o["bellman_gap"] for k, o in opt.items()},
        tol=tol,
    )
    c.require(
        "q6-never-off-board",
        all(o["off_board_actions"] == 0 for o in opt.values()),
        off_board={k: o["off_board_actions"] for k, o in opt.items()},
    )
    ties = star[world.size - 1][0]
    c.require("q6-tie-at-bottom-left", "north" in ties and "east" in ties, actions=ties)


def _bound_claims(g: dict[str, Any], c: Claims) -> None:
    """Decide the claims about the Q5 bound and the error curves."""
    tol = float(g["vi_tol"])
    bounds = g["vi_bound_by_gamma"]
    keys = sorted(bounds, key=float)
    excess = {k: bounds[k]["max_excess"] for k in keys}
    c.require(
        "q6-error-below-bound",
        max(excess.values()) <= BOUND_ROUNDING,
        max_excess=excess,
        above={k: bounds[k]["above_bound"] for k in keys},
        rounding=BOUND_ROUNDING,
    )
    gaps = {k: bounds[k]["ratio_gap"] for k in keys}
    c.require("q6-error-on-bound", max(gaps.values()) < ON_BOUND_RTOL, gaps=gaps)
    a = list(Gridworld().a)
    cells = {k: bounds[k]["initial_error_cells"] for k in keys}
    c.require("q6-initial-error-at-a", all(x == [a] for x in cells.values()), cells=cells)
    sweeps = [int(g["vi_iterations_by_gamma"][k]) for k in keys]
    logs = [bounds[k]["sweeps_times_log"] for k in keys]
    c.require(
        "q6-sweeps-like-one-over-log",
        all(x < y for x, y in zip(sweeps, sweeps[1:], strict=False))
        and max(logs) < SWEEPS_LOG_FACTOR * min(logs),
        sweeps=sweeps,
        sweeps_times_log=logs,
    )
    in_place = [int(g["vi_in_place_iterations_by_gamma"][k]) for k in keys]
    c.require(
        "q6-in-place-fewer-sweeps",
        all(x < y for x, y in zip(in_place, sweeps, strict=True)),
        in_place=in_place,
        synchronous=sweeps,
    )
    margins = {k: bounds[k]["estimate_margin"] for k in keys}
    c.require("q6-estimate-above-error", min(margins.values()) > 0, margins=margins)
    final = {k: float(g["vi_final_error_by_gamma"][k]) for k in keys}
    crossing = {k: [bounds[k]["estimate_before_last"], bounds[k]["estimate_last"]] for k in keys}
    c.require(
        "q6-stops-at-the-red-line",
        all(before is not None and last <= tol < before for before, last in crossing.values())
        and max(final.values()) <= tol,
        estimates=crossing,
        final=final,
        tol=tol,
    )


def _trajectory_claims(
    results: dict[str, Any], c: Claims, v_star: np.ndarray, v_enter: np.ndarray
) -> None:
    """Decide the claims about the trajectories of both readings."""
    g = results["gridworld"]
    tol = float(g["vi_tol"])
    world, world_enter = Gridworld(), Gridworld(interpretation="enter")
    trajs, trajs_enter = g["trajectories"], g["trajectories_enter"]
    starts = [tuple(t["start"]) for t in trajs]
    c.require("q6-distinct-starts", len(set(starts)) == len(starts) > 0, starts=starts)
    worst = {
        name: max(abs(t["bootstrapped_return"] - v[t["start"][0], t["start"][1]]) for t in ts)
        for name, ts, v in (("main", trajs, v_star), ("enter", trajs_enter, v_enter))
    }
    c.require("q6-bootstrap-gives-v-star", max(worst.values()) <= tol, worst=worst, tol=tol)
    cf, cfe = g["closed_forms"]["in"], g["closed_forms"]["enter"]
    steps_a = read(results, "gridworld.closed_forms.in.steps_to.A")
    cycle = cf["steps"]["A'->A"]
    walks = []
    for t in trajs:
        r, col = t["start"]
        first = t["first_reward_step"]
        paid = [k for k, x in enumerate(t["rewards"], start=1) if x != 0]
        expected = list(range(first, len(t["rewards"]) + 1, cycle)) if first else []
        walks.append(
            first == int(steps_a[r, col])
            and paid == expected
            and all(t["rewards"][k - 1] == world.reward_a for k in paid)
        )
    c.require("q6-starts-walk-to-a", all(walks), walks=walks, cycle=cycle)
    rewards = [x for t in trajs + trajs_enter for x in t["rewards"]]
    c.require("q6-no-bump", min(rewards) >= 0, min_reward=min(rewards))
    heads = cfe["heads_for"]
    loops = [
        (t["rewards"][t["first_reward_step"] - 1] if t["first_reward_step"] else None)
        == (
            world_enter.reward_b
            if heads[t["start"][0]][t["start"][1]] == "B"
            else world_enter.reward_a
        )
        for t in trajs_enter
    ]
    steps, steps_enter = cf["steps"], cfe["steps"]
    a_out = cfe["steps_to"]["A"][world_enter.a[0]][world_enter.a[1]]
    c.require(
        "q6-enter-loops-shorter",
        all(loops)
        and steps_enter["A'->A"] == steps["A'->A"] - 1
        and steps_enter["B'->B"] == steps["B'->B"] - 1
        and a_out == 2,
        loops=loops,
        steps=steps,
        steps_enter=steps_enter,
        a_to_a=a_out,
    )


def _closed_form_claims(results: dict[str, Any], c: Claims) -> None:
    """Decide the claims about the closed forms and what they explain."""
    g = results["gridworld"]
    tol = float(g["vi_tol"])
    world, world_enter = Gridworld(), Gridworld(interpretation="enter")
    cf, cfe = g["closed_forms"]["in"], g["closed_forms"]["enter"]
    steps = cf["steps"]
    c.require(
        "q6-main-closed-form",
        cf["target"] == {"A": "A", "B": "A"} and steps["B'->A"] == steps["A'->A"],
        target=cf["target"],
        steps=steps,
    )
    corner = [0, world.size - 1]
    to_b = _heads_for_b(cf, world)
    c.require("q6-only-corner-heads-for-b", to_b == [corner], cells=to_b)
    via_a = read(results, "gridworld.closed_forms.in.value_via.A")[tuple(corner)]
    via_b = read(results, "gridworld.closed_forms.in.value_via.B")[tuple(corner)]
    c.require(
        "q6-corner-b-wins",
        bool(via_b > via_a) and cf["steps_to"]["B"][0][corner[1]] == 2,
        via_b=via_b,
        via_a=via_a,
        steps_to_b=cf["steps_to"]["B"][0][corner[1]],
    )
    c.require(
        "q6-enter-closed-form",
        cfe["target"] == {"A": "A", "B": "B"},
        target=cfe["target"],
    )
    to_b_enter = _heads_for_b(cfe, world_enter)
    right = sorted(
        [r, col]
        for r in range(world.size)
        for col in (world.size - 2, world.size - 1)
        if (r, col) != world_enter.b
    )
    c.require("q6-enter-right-columns-head-for-b", sorted(to_b_enter) == right, cells=to_b_enter)
    diffs = {
        name: [x["max_abs_diff"], *x["max_abs_diff_by_gamma"].values()]
        for name, x in (("main", cf), ("enter", cfe))
    }
    c.require(
        "q6-closed-forms-agree",
        max(max(d) for d in diffs.values()) <= tol,
        max_abs_diff=diffs,
        tol=tol,
    )
    tb = cf["target_by_gamma"]
    keys = sorted(tb, key=float)
    c.require(
        "q6-b-prime-changes-mind",
        tb[keys[0]]["B"] == "B" and cf["target"]["B"] == "A",
        by_gamma=tb,
    )
    c.require(
        "q6-a-pays-more",
        world.reward_a == 2 * world.reward_b and steps["A'->A"] < 2 * steps["B'->B"],
        rewards=[world.reward_a, world.reward_b],
        a_cycle=steps["A'->A"],
        b_cycle=steps["B'->B"],
    )
    se = cfe["steps"]
    c.require(
        "q6-enter-cycles-exactly-twice",
        se["A'->A"] == 2 * se["B'->B"],
        a_cycle=se["A'->A"],
        b_cycle=se["B'->B"],
    )
