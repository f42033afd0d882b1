"""Q7(i): the chain's q* against Q-learning; the formatting helpers Q7(ii) shares.

Q7(ii), CartPole, is rendered by :mod:`bellman.reporting.sections.q7_cartpole`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.reporting.claims import Claims
from bellman.reporting.tex import fmt, fmt_int, fmt_sci, macro, tabular

VAR_TEX = {
    "cart_position": r"$x$",
    "cart_velocity": r"$\dot x$",
    "pole_angle": r"$\theta$",
    "pole_angular_velocity": r"$\dot\theta$",
}


def num(x: float) -> str:
    """A hyperparameter as short as it is exact enough (``0.5``, ``0.99``, ``25``)."""
    x = float(x)
    if x == int(x) and abs(x) < 1e6:
        return fmt_int(x)
    return f"{x:.6g}"


def schedule_tex(spec: dict[str, Any]) -> str:
    """A schedule from results.json as LaTeX math (no ``$``) in the episode index ``t``."""
    kind = spec["kind"]
    if kind == "constant":
        return num(spec["value"])
    if kind == "linear":
        return (
            rf"\max\bigl({num(spec['end'])},\ {num(spec['start'])} + "
            rf"({num(spec['end'])} - {num(spec['start'])})\,t/{num(spec['steps'])}\bigr)"
        )
    if kind == "exponential":
        return (
            rf"\max({num(spec['minimum'])},\ {num(spec['start'])}\cdot "
            rf"{num(spec['rate'])}^{{t}})"
        )
    if kind == "logarithmic":
        return (
            rf"\max\bigl({num(spec['minimum'])},\ \min\bigl({num(spec['start'])},\ "
            rf"1 - \log_{{10}}\tfrac{{t+1}}{{{num(spec['ratio'])}}}\bigr)\bigr)"
        )
    if kind == "inverse_time":
        core = rf"{num(spec['start'])}/(1 + t/{num(spec['scale'])})^{{{num(spec['power'])}}}"
        if spec.get("minimum"):
            core = rf"\max({num(spec['minimum'])},\ {core})"
        return core
    raise ValueError(f"unknown schedule kind {kind!r}")


def bins_tex(disc: dict[str, Any]) -> str:
    """Bin counts as ``3\\times3\\times6\\times6`` (math, no ``$``)."""
    return r"\times".join(str(b) for b in disc["bins"])


def bounds_tex(disc: dict[str, Any]) -> str:
    """The binned intervals of a discretizer as text with its own math."""
    parts = []
    for var, b, lo, hi in zip(
        disc["variables"], disc["bins"], disc["low"], disc["high"], strict=True
    ):
        if b > 1:
            parts.append(f"{VAR_TEX[var]}: $[{fmt(lo, 3)}, {fmt(hi, 3)}]$")
    return "; ".join(parts)


def solve_stat(value: float | None, budget: int, digits: int = 1) -> str:
    """A statistic of episodes to solve as math: the number, or ``>budget`` when ``None``."""
    if value is None:
        return f">{fmt_int(budget)}"
    return fmt(value, digits) if digits else fmt_int(round(value))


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
    """Render Q7(i)'s macros and table from ``results['chain']``."""
    out: dict[str, str] = {}
    m: list[str] = []
    ch = results["chain"]
    cfg = ch["config"]
    m += [
        macro("QSevenChainGamma", fmt(cfg["gamma"], 2)),
        macro("QSevenChainLeftReward", num(cfg["left_reward"])),
        macro("QSevenChainRightReward", num(cfg["right_reward"])),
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
    m.append(macro("QSevenChainStates", fmt_int(len(ch["states"]))))
    c = Claims("q7")
    untried = int(np.sum(np.asarray(ch["visits_no_exploration"]) == 0))
    c.require(
        "untried_without_exploration",
        "without exploration some pairs are never tried (condition 1 fails)",
        untried >= 1,
        untried=untried,
    )
    c.require(
        "exploration_converges_closer",
        "with exploration the error ends far below the error without it",
        ch["q_error_final"] < 1e-3 * ch["q_error_final_no_exploration"],
        explore=ch["q_error_final"],
        no_explore=ch["q_error_final_no_exploration"],
    )
    epsilon = cfg["epsilon"]
    c.require(
        "chain_epsilon_positive_constant",
        "the chain explores with a constant epsilon > 0 (the per-pair argument uses it)",
        epsilon["kind"] == "constant" and epsilon["value"] > 0,
        epsilon=epsilon,
    )
    out["q7_chain_q.tex"] = _chain_table(ch)
    out["q7_macros.tex"] = "".join(m)
    out["claims_q7.json"] = c.record()
    return out
