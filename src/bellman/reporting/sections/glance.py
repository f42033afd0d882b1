"""The "Answers at a glance" page and the conventions section: their numbers and claims.

``glance_macros.tex`` defines ``\\Glance...`` macros (the short answers whose numbers no other
section's renderer already provides in the form the page needs) and ``\\Conv...`` macros (the
conventions: the gridworld's layout, the chain of part 7, the random walks), all from
results.json or from the environment classes whose defaults every study uses. The sentences of
the page that state a property of numbers are decided in ``claims_glance.json``.

Q7 uses only the answer-key entries ``cartpole.seeds``, ``cartpole.greedy_eval_frames``,
``cartpole.assignment_setup`` (seeds and greedy evaluation), ``cartpole.assignment_setup_wide``
(seeds and shortest evaluation episode per seed), ``cartpole.study.bar_frames`` and ``chain.*``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.reporting.claims import Claims
from bellman.reporting.results import lookup
from bellman.reporting.tex import fmt, fmt_int, fmt_sci, macro

#: A learned Q counts as "equal to q* to round-off" below this sup-norm error.
CHAIN_CONVERGED = 1e-6


def _cell(cell: tuple[int, int]) -> str:
    return f"({int(cell[0])},{int(cell[1])})"


def _signed(x: float) -> str:
    """A reward as the text writes it, sign included: ``+10``, ``-1``, ``0``."""
    x = float(x)
    return "0" if x == 0 else f"{x:+g}"


def _conventions(results: dict[str, Any]) -> list[str]:
    world = Gridworld()
    g = results["gridworld"]
    m = [
        macro("ConvGridSize", fmt_int(world.size)),
        macro("ConvGridStates", fmt_int(world.n_states)),
        macro("ConvA", _cell(world.a)),
        macro("ConvAprime", _cell(world.a_prime)),
        macro("ConvB", _cell(world.b)),
        macro("ConvBprime", _cell(world.b_prime)),
        macro("ConvRewardA", _signed(world.reward_a)),
        macro("ConvRewardB", _signed(world.reward_b)),
        macro("ConvOffBoard", _signed(world.off_board)),
        macro("ConvActions", ", ".join(ACTIONS)),
        macro("ConvGamma", fmt(g["gamma"], 1)),
    ]
    ch = results["chain"]
    cfg = ch["config"]
    states = list(ch["states"])
    m += [
        macro("ConvChainStates", fmt_int(len(states))),
        macro("ConvChainFirst", states[0]),
        macro("ConvChainLast", states[-1]),
        macro("ConvChainLeftReward", _signed(cfg["left_reward"])),
        macro("ConvChainRightReward", _signed(cfg["right_reward"])),
        macro("ConvChainGamma", fmt(cfg["gamma"], 2)),
    ]
    rw = results["random_walk"]
    true = rw["true_values"]
    m += [
        macro("ConvWalkStates", fmt_int(rw["config"]["n_states"])),
        macro("ConvWalkLeft", fmt(true[0], 1)),
        macro("ConvWalkRight", fmt(true[-1], 1)),
    ]
    return m


def _frames(run: dict[str, Any]) -> list[np.ndarray]:
    """Each seed's greedy evaluation lengths (``run["greedy_eval_frames"]``), checked, flat."""
    n = len(run["greedy_eval_frames"])
    return [lookup(run, f"greedy_eval_frames.{i}", "array").ravel() for i in range(n)]


def _glance(results: dict[str, Any], c: Claims) -> list[str]:
    m: list[str] = []
    # Q7(i): the chain.
    ch = results["chain"]
    errors = lookup(ch, "q_error_per_episode", ndim=1)
    final = float(errors[-1])
    q_star = lookup(ch, "q_star", ndim=2)
    q_learned = lookup(ch, "q_learned", ndim=2)
    n = min(q_star.shape[0], q_learned.shape[0])
    direct = float(np.max(np.abs(q_learned[:n] - q_star[:n])))
    c.require(
        "chain_error_recorded",
        "the final error on the page is ||Q - q*||_inf of the learned table",
        abs(direct - final) <= 1e-12 + 1e-9 * abs(final),
        recorded=final,
        recomputed=direct,
    )
    m.append(
        c.word(
            "GlanceChainVerdict",
            final < CHAIN_CONVERGED,
            "Q-learning recovers $q_*$",
            "Q-learning approaches $q_*$",
            final_error=final,
            threshold=CHAIN_CONVERGED,
        )
    )
    right = int(np.argmax(q_star[0]))
    m += [
        macro("GlanceChainEpisodes", fmt_int(len(errors))),
        macro("GlanceChainFinalError", fmt_sci(final, 1)),
        macro("GlanceChainOptimalAction", str(ch["actions"][right])),
    ]
    all_right = bool(np.all(np.argmax(q_star[: len(ch["states"])], axis=1) == right))
    c.require(
        "chain_optimal_one_direction",
        "the optimal action is the same in every state of the chain",
        all_right,
        q_star=q_star,
    )
    # Q7(ii): CartPole, the main run.
    cp = results["cartpole"]
    frames = _frames(cp)
    flat = np.concatenate(frames) if frames else np.zeros(0)
    c.require(
        "cartpole_eval_per_seed",
        "there is one greedy evaluation per seed",
        len(frames) == len(cp["seeds"]) and flat.size > 0,
        seeds=len(cp["seeds"]),
        evaluations=len(frames),
    )
    lo, hi = int(flat.min()), int(flat.max())
    m.append(
        c.word(
            "GlanceCartEvalRange",
            lo == hi,
            f"for ${fmt_int(lo)}$ frames in every episode",
            f"for between ${fmt_int(lo)}$ and ${fmt_int(hi)}$ frames "
            f"(median ${fmt(float(np.median(flat)), 0)}$)",
            min=lo,
            max=hi,
        )
    )
    m += [
        macro("GlanceCartSeeds", fmt_int(len(cp["seeds"]))),
        macro("GlanceCartEvalEpisodes", fmt_int(int(flat.size // max(len(frames), 1)))),
    ]
    # Q7(ii): the assignment's own setup, judged by the assignment's bar on every seed.
    a = cp["assignment_setup"]
    bar = int(cp["study"]["bar_frames"])
    shortest = [int(np.min(f)) for f in _frames(a)]
    meeting = sum(x >= bar for x in shortest)
    n = len(a["seeds"])
    c.require(
        "assignment_eval_per_seed",
        "the assignment's setup has one greedy evaluation per seed",
        len(shortest) == n and n > 0,
        seeds=n,
        evaluations=len(shortest),
    )
    m += [
        macro("GlanceAssignSeeds", fmt_int(n)),
        macro("GlanceAssignBar", fmt_int(bar)),
        macro("GlanceAssignShortest", fmt_int(min(shortest))),
        c.word(
            "GlanceAssignMeeting",
            meeting == n,
            "every seed",
            f"${fmt_int(meeting)}$ of the ${fmt_int(n)}$ seeds",
            meeting=meeting,
            seeds=n,
            shortest_per_seed=shortest,
        ),
    ]
    # ... and on the wider set of seeds it is also judged on (the study's among them).
    wide = cp["assignment_setup_wide"]
    wide_shortest = [int(x) for x in wide["summary"]["eval_min_per_seed"]]
    wide_n = len(wide["seeds"])
    wide_meeting = sum(x >= bar for x in wide_shortest)
    c.require(
        "assignment_wide_eval_per_seed",
        "the assignment's setup on the wide seeds has one greedy evaluation per seed",
        len(wide_shortest) == wide_n and wide_n > 0,
        seeds=wide_n,
        evaluations=len(wide_shortest),
    )
    m += [
        macro("GlanceAssignWideSeeds", fmt_int(wide_n)),
        c.word(
            "GlanceAssignWideMeeting",
            wide_meeting == wide_n,
            "every one of them",
            f"${fmt_int(wide_meeting)}$ of them",
            meeting=wide_meeting,
            seeds=wide_n,
        ),
    ]
    return m


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render ``glance_macros.tex`` (``\\Glance...``, ``\\Conv...``) and ``claims_glance.json``."""
    c = Claims("glance")
    m = _conventions(results) + _glance(results, c)
    return {"glance_macros.tex": "".join(m), "claims_glance.json": c.record()}
