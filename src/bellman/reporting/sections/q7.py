"""Q7(i): the chain's q* against Q-learning.

Q7(ii), CartPole, is rendered by :mod:`bellman.reporting.sections.q7_cartpole`. The chain's
numbers are read with :func:`bellman.schema.read`; what the prose quotes of the runs (the
fewest visits, the untried pairs, the episodes to an error level) is computed by
:mod:`bellman.experiments.chain`, and the renderer only formats and states predicates.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.reporting.claims import Claims
from bellman.reporting.tex import fmt, fmt_int, fmt_param, fmt_sci, macro, schedule_tex, tabular
from bellman.schema import read


def _chain_table(results: dict[str, Any]) -> str:
    qs, ql, q0 = (
        read(results, f"chain.{k}") for k in ("q_star", "q_learned", "q_learned_no_exploration")
    )
    rows = []
    for i, s in enumerate(read(results, "chain.states")):
        cells = (qs[i, 0], qs[i, 1], ql[i, 0], ql[i, 1], q0[i, 0], q0[i, 1])
        rows.append([str(s)] + [f"${fmt(v, 4)}$" for v in cells])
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


#: The error levels the prose quotes, by macro name (``episodes_to_error`` keys them).
LEVELS = {"Two": 1e-2, "Six": 1e-6}


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render Q7(i)'s macros and table from ``results['chain']``; decide its claims.

    Every sentence of the Q7(i) part of ``report/sections/q7.tex`` (and the chain's paragraph of
    ``conventions.tex``) about these numbers is a ``\\claim{q7-chain-...}`` of the prose,
    decided here by its name (log in ``claims_q7.json``).
    """

    def get(*parts: str) -> Any:
        return read(results, ("chain", *parts))

    q_star = get("q_star")
    q_greedy = get("q_learned_no_exploration")
    untried = get("untried_no_exploration").astype(int).reshape(-1, 2)
    at_untried = tuple(untried.T)
    alpha = get("config", "alpha")
    m = [
        macro("QSevenChainGamma", fmt(get("config", "gamma"), 2)),
        macro("QSevenChainLeftReward", fmt_param(get("config", "left_reward"))),
        macro("QSevenChainRightReward", fmt_param(get("config", "right_reward"))),
        macro("QSevenChainQInit", fmt_param(get("config", "q_init"))),
        macro("QSevenChainEpisodes", fmt_int(get("config", "n_episodes"))),
        macro("QSevenChainMaxSteps", fmt_int(get("config", "max_steps"))),
        macro("QSevenChainSteps", fmt_int(get("steps"))),
        macro("QSevenChainAlpha", schedule_tex(alpha)),
        macro("QSevenChainEpsilon", schedule_tex(get("config", "epsilon"))),
        macro("QSevenChainSeed", str(get("config", "seed"))),
        macro("QSevenChainFinalError", fmt_sci(get("q_error_final"), 1)),
        macro("QSevenChainFinalErrorNoExplore", fmt(get("q_error_final_no_exploration"), 2)),
        macro("QSevenChainMinVisits", fmt_int(get("min_visits"))),
        macro("QSevenChainUntriedNoExplore", fmt_int(len(untried))),
        macro("QSevenChainVIIterations", fmt_int(get("vi_iterations"))),
        macro("QSevenChainPairs", fmt_int(q_star.size)),
        macro("QSevenChainStates", fmt_int(len(get("states")))),
    ]
    errors = get("q_error_per_episode")
    reached = {}
    for name, level in LEVELS.items():
        k = get("episodes_to_error", f"{level:g}")
        reached[level] = k
        m.append(macro(f"QSevenChainEpisodesToE{name}", fmt_int(k) if k else "--"))
        m.append(macro(f"QSevenChainLevel{name}", fmt_sci(level, 0).removeprefix("1 \\times ")))
    c = Claims("q7")
    c.require("q7-chain-optimal-moves-right", bool(np.all(q_star[:, 1] > q_star[:, 0])),
              q_star=q_star)  # fmt: skip
    c.require(
        "q7-chain-step-sizes",
        get("config", "alpha", "kind") == "inverse_time"
        and 0.5 < get("config", "alpha", "power") <= 1
        and not alpha.get("minimum")
        and 0 < get("config", "alpha", "start") <= 1
        and get("config", "alpha", "scale") > 0,
        alpha=alpha,
    )
    m.append(macro("QSevenChainAlphaPower", fmt_param(get("config", "alpha", "power"))))
    epsilon = get("config", "epsilon")
    c.require(
        "q7-chain-epsilon-constant",
        get("config", "epsilon", "kind") == "constant" and get("config", "epsilon", "value") > 0,
        epsilon=epsilon,
    )
    c.require(
        "q7-chain-error-levels",
        all(
            k is not None and bool(np.all(errors[k - 1 :] < level)) for level, k in reached.items()
        ),
        episodes={f"{level:g}": k for level, k in reached.items()},
    )
    c.require(
        "q7-chain-estimates-nonnegative",
        get("config", "q_init") == 0
        and get("config", "left_reward") >= 0
        and get("config", "right_reward") >= 0,
        q_init=get("config", "q_init"),
        left_reward=get("config", "left_reward"),
        right_reward=get("config", "right_reward"),
    )
    c.require(
        "q7-chain-untried-without-exploration",
        bool(len(untried) and np.all(q_greedy[at_untried] == 0) and np.all(q_star[at_untried] > 0)),
        untried=untried,
        q_at_untried=q_greedy[at_untried],
        q_star_at_untried=q_star[at_untried],
    )
    m += [
        macro("QSevenChainUntriedMinQStar", fmt(np.min(q_star[at_untried], initial=np.inf), 2)),
        macro("QSevenChainUntriedMaxQStar", fmt(np.max(q_star[at_untried], initial=-np.inf), 2)),
    ]
    return {
        "q7_chain_q.tex": _chain_table(results),
        "q7_macros.tex": "".join(m),
        "claims_q7.json": c.record(),
    }
