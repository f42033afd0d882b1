"""Q7: the chain's q* against Q-learning, CartPole's hyperparameters, evaluation and ablation."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bellman.reporting.tex import escape, fmt, fmt_int, fmt_sci, macro, tabular

_VAR_TEX = {
    "cart_position": r"$x$",
    "cart_velocity": r"$\dot x$",
    "pole_angle": r"$\theta$",
    "pole_angular_velocity": r"$\dot\theta$",
}
_SCHEDULE_NAMES = {
    "constant": "constant",
    "linear": "linear decay",
    "exponential": "exponential decay",
    "logarithmic": "logarithmic decay",
    "inverse_time": "inverse-time decay",
}


def _num(x: float) -> str:
    """A hyperparameter as short as it is exact enough (``0.5``, ``0.99``, ``25``)."""
    x = float(x)
    if x == int(x) and abs(x) < 1e6:
        return fmt_int(x)
    return f"{x:.6g}"


def schedule_tex(spec: dict[str, Any]) -> str:
    """A schedule from results.json as LaTeX math (no ``$``) in the episode index ``t``."""
    kind = spec["kind"]
    if kind == "constant":
        return _num(spec["value"])
    if kind == "linear":
        return (
            rf"\max\bigl({_num(spec['end'])},\ {_num(spec['start'])} + "
            rf"({_num(spec['end'])} - {_num(spec['start'])})\,t/{_num(spec['steps'])}\bigr)"
        )
    if kind == "exponential":
        return (
            rf"\max({_num(spec['minimum'])},\ {_num(spec['start'])}\cdot "
            rf"{_num(spec['rate'])}^{{t}})"
        )
    if kind == "logarithmic":
        return (
            rf"\max\bigl({_num(spec['minimum'])},\ \min\bigl({_num(spec['start'])},\ "
            rf"1 - \log_{{10}}\tfrac{{t+1}}{{{_num(spec['ratio'])}}}\bigr)\bigr)"
        )
    if kind == "inverse_time":
        core = rf"{_num(spec['start'])}/(1 + t/{_num(spec['scale'])})^{{{_num(spec['power'])}}}"
        if spec.get("minimum"):
            core = rf"\max({_num(spec['minimum'])},\ {core})"
        return core
    raise ValueError(f"unknown schedule kind {kind!r}")


def _bins_tex(disc: dict[str, Any]) -> str:
    return r"\times".join(str(b) for b in disc["bins"])


def _bounds_tex(disc: dict[str, Any]) -> str:
    parts = []
    for var, b, lo, hi in zip(
        disc["variables"], disc["bins"], disc["low"], disc["high"], strict=True
    ):
        if b > 1:
            parts.append(f"{_VAR_TEX[var]}: $[{fmt(lo, 3)}, {fmt(hi, 3)}]$")
    return "; ".join(parts)


def _hyper_table(ours: dict[str, Any], peer: dict[str, Any]) -> str:
    rows = []

    def add(name: str, f: Any) -> None:
        rows.append([name, f(ours), f(peer)])

    add("variables binned", lambda h: ", ".join(_VAR_TEX[v] for v in h["discretizer"]["binned"]))
    add(
        r"bins ($x\times\dot x\times\theta\times\dot\theta$)",
        lambda h: f"${_bins_tex(h['discretizer'])}$",
    )
    add("states $|\\mathcal{S}|$", lambda h: f"${fmt_int(h['discretizer']['n_states'])}$")
    add("binned intervals (ends open)", lambda h: _bounds_tex(h["discretizer"]))
    add(r"discount $\gamma$", lambda h: f"${_num(h['gamma'])}$")
    add(r"initial $Q_0(s,a)$", lambda h: f"${fmt(h['q_init'], 2)}$")
    add(r"step size $\alpha_t$", lambda h: f"${schedule_tex(h['alpha'])}$")
    add(r"exploration $\varepsilon_t$", lambda h: f"${schedule_tex(h['epsilon'])}$")
    add("mirrored updates", lambda h: "yes" if h.get("mirror") else "no")
    add(
        "training episodes per seed",
        lambda h: (
            f"${fmt_int(h['n_episodes'])}$"
            + (" (stop when solved)" if h["stop_when_solved"] else "")
        ),
    )
    add(
        "training seeds",
        lambda h: f"${h['seeds'][0]}$--${h['seeds'][-1]}$ (${fmt_int(len(h['seeds']))}$)",
    )
    add("evaluation episodes per seed", lambda h: f"${fmt_int(h['eval_episodes'])}$")
    add(
        "evaluation reset seeds",
        lambda h: (
            f"${fmt_int(h['eval_seeds'][0])}$--${fmt_int(h['eval_seeds'][1])}$"
            if h["eval_episodes"]
            else "--"
        ),
    )
    for r in rows:
        r[1], r[2] = str(r[1]), str(r[2])
    return tabular(
        ["", "ours", "peer (re-implemented)"],
        rows,
        align="p{0.27\\linewidth}p{0.32\\linewidth}p{0.32\\linewidth}",
    )


def solve_stat(value: float | None, budget: int, digits: int = 1) -> str:
    """A statistic of episodes to solve as math: the number, or ``>budget`` when ``None``."""
    if value is None:
        return f">{fmt_int(budget)}"
    return fmt(value, digits) if digits else fmt_int(round(value))


def _summary_cells(summary: dict[str, Any], budget: int) -> list[str]:
    n, k = summary["n_seeds"], summary["n_solved"]
    best = summary["episodes_best"]
    steps = summary["steps_median"]
    return [
        f"${solve_stat(summary['episodes_median'], budget)}$",
        (
            f"${solve_stat(summary['episodes_q1'], budget)}$--"
            f"${solve_stat(summary['episodes_q3'], budget)}$"
            if summary["episodes_q1"] is not None
            else "--"
        ),
        f"${fmt_int(best)}$" if best is not None else "--",
        f"${solve_stat(summary['episodes_worst'], budget, 0)}$",
        f"${fmt_int(round(steps))}$" if steps is not None else "--",
        f"${k}/{n}$",
    ]


_SOLVE_HEADER = ["median", "IQR", "best", "worst", "median env.\\ steps", "solved"]
_EVAL_HEADER = ["eval.\\ min", "all ${\\ge}200$", "all $500$"]


def _seeds_at_least(summary: dict[str, Any], frames: int) -> int:
    """Seeds whose greedy policy lasts at least ``frames`` in every evaluation episode."""
    return int(sum(v >= frames for v in summary["eval_min_per_seed"]))


def _eval_cells(summary: dict[str, Any]) -> list[str]:
    n = summary["n_seeds"]
    return [
        f"${fmt_int(summary['eval_min'])}$",
        f"${_seeds_at_least(summary, 200)}/{n}$",
        f"${summary['eval_seeds_all_500']}/{n}$",
    ]


def _row(label: str, run: dict[str, Any]) -> list[str]:
    summ = run["summary"]
    return [label] + _summary_cells(summ, run["hyperparameters"]["n_episodes"]) + _eval_cells(summ)


def _compare_table(cp: dict[str, Any]) -> str:
    rows = [
        _row(f"ours, batched (${len(cp['seeds'])}$ seeds)", cp),
        _row(f"ours, scalar driver (${len(cp['scalar']['seeds'])}$ seeds)", cp["scalar"]),
        _row(f"peer, re-implemented (${len(cp['peer']['seeds'])}$ seeds)", cp["peer"]),
    ]
    return tabular(
        ["setup"] + _SOLVE_HEADER + _EVAL_HEADER,
        rows,
        align="p{0.2\\linewidth}rcrrrrrrr",
    )


def _ablation_table(cp: dict[str, Any]) -> str:
    rows = [_row("ours (reference)", cp)]
    for key in cp["ablation_order"]:
        ab = cp["ablation"][key]
        rows.append(_row(escape(ab["what"]), ab))
    return tabular(
        ["change from ours"] + _SOLVE_HEADER + _EVAL_HEADER,
        rows,
        align="p{0.22\\linewidth}rcrrrrrrr",
    )


def _sensitivity_macros(sens: dict[str, Any]) -> list[str]:
    med = sens["median_episodes"]
    solved = sens["n_solved"]
    cells = [(i, j) for i in range(len(med)) for j in range(len(med[i])) if med[i][j] is not None]
    best = min(cells, key=lambda ij: (med[ij[0]][ij[1]], ij))
    all_solved = sum(v == len(sens["seeds"]) for row in solved for v in row)
    letters = "ABCDEFGHIJ"
    per_cell = []
    for i, row in enumerate(med):
        for j, v in enumerate(row):
            tag = letters[i] + letters[j]  # \QSevenSensSolvedBD: row 2, column 4
            per_cell += [
                macro(f"QSevenSensSolved{tag}", fmt_int(solved[i][j])),
                macro(f"QSevenSensMedian{tag}", solve_stat(v, sens["n_episodes"])),
            ]
        per_cell.append(macro(f"QSevenSensBins{letters[i]}", _bins_tex({"bins": sens["bins"][i]})))
    for j, alpha in enumerate(sens["alpha"]):
        per_cell.append(macro(f"QSevenSensAlpha{letters[j]}", schedule_tex(alpha)))
    return per_cell + [
        macro("QSevenSensSeeds", fmt_int(len(sens["seeds"]))),
        macro("QSevenSensBudget", fmt_int(sens["n_episodes"])),
        macro("QSevenSensRows", fmt_int(len(med))),
        macro("QSevenSensCols", fmt_int(len(med[0]))),
        macro("QSevenSensCells", fmt_int(len(med) * len(med[0]))),
        macro("QSevenSensCellsAllSolved", fmt_int(all_solved)),
        macro("QSevenSensBestMedian", fmt(med[best[0]][best[1]], 1)),
        macro("QSevenSensBestBins", _bins_tex({"bins": sens["bins"][best[0]]})),
        macro("QSevenSensBestAlpha", schedule_tex(sens["alpha"][best[1]])),
        macro("QSevenSensMin", fmt(min(med[i][j] for i, j in cells), 1)),
        macro("QSevenSensMax", fmt(max(med[i][j] for i, j in cells), 1)),
    ]


def _eval_table(cp: dict[str, Any]) -> str:
    """Per seed of the single-environment driver's run: solving and greedy evaluation."""
    run = cp["scalar"]
    rows = []
    ev = np.asarray(run["greedy_eval_frames"], dtype=float)
    for i, seed in enumerate(run["seeds"]):
        k = run["episodes_to_solve"][i]
        steps = run["env_steps_to_solve"][i]
        rows.append(
            [
                f"${seed}$",
                f"${fmt_int(k)}$" if k is not None else "--",
                f"${fmt_int(steps)}$" if steps is not None else "--",
                f"${fmt_int(ev[i].min())}$",
                f"${fmt(ev[i].mean(), 1)}$",
                f"${fmt_int(int((ev[i] >= 500).sum()))}$",
            ]
        )
    header = [
        "seed",
        "episodes to solve",
        "env.\\ steps",
        "eval.\\ min",
        "eval.\\ mean",
        "eval.\\ at 500",
    ]
    return tabular(header, rows, align="r" * len(header))


def _chain_table(ch: dict[str, Any]) -> str:
    qs, ql, q0 = (np.asarray(ch[k]) for k in ("q_star", "q_learned", "q_learned_no_exploration"))
    rows = []
    for i, s in enumerate(ch["states"]):
        rows.append(
            [s]
            + [
                f"${fmt(v, 4)}$"
                for v in (qs[i, 0], qs[i, 1], ql[i, 0], ql[i, 1], q0[i, 0], q0[i, 1])
            ]
        )
    header = [
        "state",
        r"$q^*(s,\mathrm{left})$",
        r"$q^*(s,\mathrm{right})$",
        r"$Q(s,\mathrm{left})$",
        r"$Q(s,\mathrm{right})$",
        r"$Q_{\varepsilon=0}(s,\mathrm{left})$",
        r"$Q_{\varepsilon=0}(s,\mathrm{right})$",
    ]
    return tabular(header, rows, align="lrrrrrr")


def _first_below(errors: list[float], level: float) -> int | None:
    for k, e in enumerate(errors):
        if e < level:
            return k + 1
    return None


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render Q7's macros and tables from ``results['chain']`` and ``results['cartpole']``."""
    out: dict[str, str] = {}
    m: list[str] = []
    ch = results["chain"]
    cfg = ch["config"]
    m += [
        macro("QSevenChainGamma", fmt(cfg["gamma"], 2)),
        macro("QSevenChainLeftReward", _num(cfg["left_reward"])),
        macro("QSevenChainRightReward", _num(cfg["right_reward"])),
        macro("QSevenChainEpisodes", fmt_int(cfg["n_episodes"])),
        macro("QSevenChainMaxSteps", fmt_int(cfg["max_steps"])),
        macro("QSevenChainSteps", fmt_int(ch["steps"])),
        macro("QSevenChainAlpha", schedule_tex(cfg["alpha"])),
        macro("QSevenChainEpsilon", schedule_tex(cfg["epsilon"])),
        macro("QSevenChainSeed", str(cfg["seed"])),
        macro("QSevenChainFinalError", fmt_sci(ch["q_error_final"], 1)),
        macro("QSevenChainFinalErrorNoExplore", fmt(ch["q_error_final_no_exploration"], 2)),
        macro("QSevenChainMinVisits", fmt_int(int(np.min(ch["visits"])))),
        macro(
            "QSevenChainUntriedNoExplore",
            fmt_int(int(np.sum(np.asarray(ch["visits_no_exploration"]) == 0))),
        ),
        macro("QSevenChainVIIterations", fmt_int(ch["vi_iterations"])),
    ]
    for level, name in ((1e-2, "Two"), (1e-6, "Six")):
        k = _first_below(ch["q_error_per_episode"], level)
        m.append(macro(f"QSevenChainEpisodesToE{name}", fmt_int(k) if k else "--"))
        m.append(macro(f"QSevenChainLevel{name}", fmt_sci(level, 0).replace("1 \\times ", "")))
    m.append(macro("QSevenChainPairs", fmt_int(np.asarray(ch["q_star"]).size)))
    out["q7_chain_q.tex"] = _chain_table(ch)

    cp = results["cartpole"]
    hp = cp["hyperparameters"]
    s = cp["summary"]
    peer = cp["peer"]
    ps = peer["summary"]
    disc = hp["discretizer"]
    m += [
        macro("QSevenSeeds", fmt_int(len(cp["seeds"]))),
        macro("QSevenSeedFirst", str(cp["seeds"][0])),
        macro("QSevenSeedLast", str(cp["seeds"][-1])),
        macro("QSevenGamma", _num(hp["gamma"])),
        macro("QSevenQInit", fmt(hp["q_init"], 2)),
        macro("QSevenAlpha", schedule_tex(hp["alpha"])),
        macro("QSevenEpsilon", schedule_tex(hp["epsilon"])),
        macro("QSevenBins", _bins_tex(disc)),
        macro("QSevenStates", fmt_int(disc["n_states"])),
        macro("QSevenBounds", _bounds_tex(disc)),
        macro("QSevenEpisodes", fmt_int(hp["n_episodes"])),
        macro("QSevenEvalEpisodes", fmt_int(hp["eval_episodes"])),
        macro("QSevenEvalSeedFirst", fmt_int(hp["eval_seeds"][0])),
        macro("QSevenEvalSeedLast", fmt_int(hp["eval_seeds"][1])),
        macro("QSevenSolvedThreshold", fmt_int(hp["solved_threshold"])),
        macro("QSevenSolvedWindow", fmt_int(hp["solved_window"])),
        macro("QSevenAssignmentFrames", fmt_int(hp["assignment_frames"])),
        macro("QSevenMaxFrames", fmt_int(hp["max_episode_steps"])),
        macro("QSevenThetaDeg", fmt(hp["theta_threshold_degrees"], 0)),
        macro("QSevenXThreshold", fmt(hp["x_threshold"], 1)),
        macro("QSevenSolvedCount", fmt_int(s["n_solved"])),
        macro("QSevenPeerSeeds", fmt_int(len(peer["seeds"]))),
        macro("QSevenPeerSolvedCount", fmt_int(ps["n_solved"])),
        macro("QSevenPeerEpisodes", fmt_int(peer["hyperparameters"]["n_episodes"])),
        macro("QSevenPeerAlpha", schedule_tex(peer["hyperparameters"]["alpha"])),
        macro("QSevenPeerBins", _bins_tex(peer["hyperparameters"]["discretizer"])),
        macro("QSevenPeerGamma", _num(peer["hyperparameters"]["gamma"])),
    ]
    sc = cp["scalar"]
    m += [
        macro("QSevenScalarSeeds", fmt_int(len(sc["seeds"]))),
        macro("QSevenScalarSeedFirst", str(sc["seeds"][0])),
        macro("QSevenScalarSeedLast", str(sc["seeds"][-1])),
        macro("QSevenScalarSolvedCount", fmt_int(sc["summary"]["n_solved"])),
    ]
    for prefix, summ, budget in (
        ("QSeven", s, hp["n_episodes"]),
        ("QSevenPeer", ps, peer["hyperparameters"]["n_episodes"]),
        ("QSevenScalar", sc["summary"], sc["hyperparameters"]["n_episodes"]),
    ):
        steps_budget = budget * int(hp["max_episode_steps"])
        m += [
            macro(f"{prefix}SolveMedian", solve_stat(summ["episodes_median"], budget)),
            macro(f"{prefix}SolveWorst", solve_stat(summ["episodes_worst"], budget, 0)),
            macro(f"{prefix}SolveBest", solve_stat(summ["episodes_best"], budget, 0)),
            macro(f"{prefix}SolveQOne", solve_stat(summ["episodes_q1"], budget)),
            macro(f"{prefix}SolveQThree", solve_stat(summ["episodes_q3"], budget)),
            macro(f"{prefix}StepsMedian", solve_stat(summ["steps_median"], steps_budget, 0)),
            macro(f"{prefix}StepsWorst", solve_stat(summ["steps_worst"], steps_budget, 0)),
        ]
        if "eval_min" in summ:
            m.append(macro(f"{prefix}EvalMin", fmt_int(summ["eval_min"])))
            m.append(macro(f"{prefix}EvalMean", fmt(summ["eval_mean"], 1)))
            m.append(macro(f"{prefix}EvalSeedsAllFiveHundred", fmt_int(summ["eval_seeds_all_500"])))
            m.append(macro(f"{prefix}EvalSeedsAllTwoHundred", fmt_int(_seeds_at_least(summ, 200))))
    bar = (
        "met"
        if all(
            x["all_solved"]
            and x["episodes_median"] <= 150
            and x["episodes_worst"] <= 200
            and x["eval_all_500"]
            for x in (s, sc["summary"])
        )
        else "not met"
    )
    m.append(macro("QSevenBarMet", bar))
    for key in cp["ablation_order"]:
        ab = cp["ablation"][key]
        name = "".join(w.capitalize() for w in key.split("_"))
        summ = ab["summary"]
        m.append(macro(f"QSevenAbl{name}Solved", fmt_int(summ["n_solved"])))
        m.append(
            macro(
                f"QSevenAbl{name}Median",
                solve_stat(summ["episodes_median"], ab["hyperparameters"]["n_episodes"]),
            )
        )
        m.append(macro(f"QSevenAbl{name}Budget", fmt_int(ab["hyperparameters"]["n_episodes"])))
        m.append(macro(f"QSevenAbl{name}EvalMin", fmt_int(summ["eval_min"])))
        m.append(
            macro(f"QSevenAbl{name}EvalSeedsAllFiveHundred", fmt_int(summ["eval_seeds_all_500"]))
        )
    speedup = (
        ps["episodes_median"] / s["episodes_median"]
        if s["episodes_median"] is not None and ps["episodes_median"] is not None
        else math.nan
    )
    m.append(macro("QSevenSpeedup", fmt(speedup, 1) if math.isfinite(speedup) else r"\text{n/a}"))
    m += _sensitivity_macros(cp["sensitivity"])
    pub = peer["published"]
    m += [
        macro("QSevenPubSeeds", fmt_int(pub["seeds"])),
        macro("QSevenPubMedian", fmt_int(pub["episodes_median"])),
        macro("QSevenPubWorst", fmt_int(pub["episodes_worst"])),
        macro("QSevenPubSteps", fmt_int(pub["env_steps_about"])),
    ]
    out["q7_macros.tex"] = "".join(m)
    out["q7_hyper_table.tex"] = _hyper_table(hp, peer["hyperparameters"])
    out["q7_compare_table.tex"] = _compare_table(cp)
    out["q7_ablation_table.tex"] = _ablation_table(cp)
    out["q7_eval_table.tex"] = _eval_table(cp)
    return out
