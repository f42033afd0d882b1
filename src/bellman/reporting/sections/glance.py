"""The "Answers at a glance" page and the conventions section: their numbers and claims.

``glance_macros.tex`` defines ``\\Glance...`` macros (the short answers whose numbers no other
section's renderer already provides in the form the page needs) and ``\\Conv...`` macros (the
conventions: the gridworld's layout, the chain of part 7, the random walks), all from
results.json or from the environment classes whose defaults every study uses. The sentences of
the page that state a property of numbers are ``\\claim{glance-...}`` of the prose, decided here
by name, or words chosen here (``claims_glance.json``).

Q7 uses only the answer-key entries ``chain.*``, ``cartpole.assignment_setup`` (its
hyperparameters and greedy evaluation), ``cartpole.assignment_search`` (its summary and
candidates), ``cartpole.hyperparameters``, ``cartpole.seeds``, ``cartpole.greedy_eval_frames``
and ``cartpole.study.bar_frames``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.reporting.claims import Claims
from bellman.reporting.results import lookup
from bellman.reporting.sections.q7_cartpole import bins_tex
from bellman.reporting.tex import fmt, fmt_int, fmt_param, fmt_sci, macro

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


def _chain(results: dict[str, Any], c: Claims) -> list[str]:
    """Q7(i): the chain's final error and its optimal action."""
    ch = results["chain"]
    errors = lookup(ch, "q_error_per_episode", ndim=1)
    final = float(errors[-1])
    q_star = lookup(ch, "q_star", ndim=2)
    q_learned = lookup(ch, "q_learned", ndim=2)
    n = min(q_star.shape[0], q_learned.shape[0])
    direct = float(np.max(np.abs(q_learned[:n] - q_star[:n])))
    if abs(direct - final) > 1e-12 + 1e-9 * abs(final):
        raise ValueError(
            f"chain.q_error_per_episode must end at ||q_learned - q_star||_inf = {direct!r}, "
            f"got {final!r}"
        )
    right = int(np.argmax(q_star[0]))
    every = bool(np.all(np.argmax(q_star[: len(ch["states"])], axis=1) == right))
    c.require("glance-chain-one-action-everywhere", every, q_star=q_star)
    return [
        c.word(
            "GlanceChainVerdict",
            final < CHAIN_CONVERGED,
            "Q-learning recovers $q_*$",
            "Q-learning approaches $q_*$",
            final_error=final,
            threshold=CHAIN_CONVERGED,
        ),
        macro("GlanceChainEpisodes", fmt_int(len(errors))),
        macro("GlanceChainFinalError", fmt_sci(final, 1)),
        macro("GlanceChainOptimalAction", str(ch["actions"][right])),
    ]


def _shortest(run: dict[str, Any], name: str) -> list[int]:
    """Each seed's shortest greedy evaluation episode, one per seed (checked)."""
    frames = lookup(run, "greedy_eval_frames", "array")
    if frames.ndim != 2 or frames.shape[0] != len(run["seeds"]) or frames.shape[1] == 0:
        raise ValueError(
            f"cartpole.{name}greedy_eval_frames must hold one non-empty row per seed "
            f"({len(run['seeds'])}), got shape {frames.shape}"
        )
    return [int(x) for x in frames.min(axis=1)]


def _cartpole(results: dict[str, Any], c: Claims) -> list[str]:
    """Q7(ii): the assignment's setup first, then ours and the knowledge it adds."""
    cp = results["cartpole"]
    a, bar = cp["assignment_setup"], int(cp["study"]["bar_frames"])
    ahp, hp = a["hyperparameters"], cp["hyperparameters"]
    shortest = _shortest(a, "assignment_setup.")
    n, meeting = len(shortest), sum(x >= bar for x in shortest)
    eps, alpha = ahp["epsilon"], ahp["alpha"]
    tips = (
        ahp["q_init"] == 0.0
        and eps.get("start") == 1.0
        and eps.get("end", 1.0) < 1.0
        and alpha.get("end", alpha.get("value")) < alpha.get("start", 0.0)
        and not ahp["mirror"]
        and not ahp["stop_when_solved"]
    )
    c.require(
        "glance-assign-follows-the-tips", tips, epsilon=eps, alpha=alpha, q_init=ahp["q_init"]
    )
    binned = ahp["discretizer"]["binned"]
    c.require("glance-assign-bins-all-four", len(binned) == 4, binned=binned)
    ours = hp["mirror"] and hp["q_init"] > 0 and hp["epsilon"] == {"kind": "constant", "value": 0.0}
    c.require("glance-ours-adds-knowledge", ours, mirror=hp["mirror"], q_init=hp["q_init"])
    search = cp["assignment_search"]
    sm, tip = search["summary"], search["candidates"][0]
    c.require(
        "glance-search-tip-falls-short",
        sm["tip_binned"] == ["cart_position", "pole_angle"]
        and tip["hyperparameters"]["discretizer"]["binned"] == sm["tip_binned"]
        and tip["seeds_meeting_bar"] == sm["tip_meeting"] < tip["n_seeds"],
        binned=sm["tip_binned"],
        meeting=tip["seeds_meeting_bar"],
        seeds=tip["n_seeds"],
    )
    flat = [x for row in lookup(cp, "greedy_eval_frames", "array").tolist() for x in row]
    lo, hi = min(flat), max(flat)
    return [
        macro("GlanceAssignSeeds", fmt_int(n)),
        macro("GlanceAssignBins", bins_tex(ahp["discretizer"])),
        macro("GlanceAssignGamma", fmt_param(ahp["gamma"])),
        macro("GlanceAssignXBound", fmt_param(ahp["discretizer"]["high"][0])),
        macro("GlanceSearchCandidates", fmt_int(sm["n_candidates"])),
        macro("GlanceSearchChosen", fmt_int(search["chosen"])),
        macro("GlanceSearchTipMeet", fmt_int(sm["tip_meeting"])),
        macro("GlanceSearchTuneSeeds", fmt_int(tip["n_seeds"])),
        macro("GlanceAssignEpisodes", fmt_int(ahp["n_episodes"])),
        macro("GlanceAssignBar", fmt_int(bar)),
        macro("GlanceAssignEvalEpisodes", fmt_int(ahp["eval_episodes"])),
        macro("GlanceAssignShortest", fmt_int(min(shortest))),
        c.word(
            "GlanceAssignMeeting",
            meeting == n,
            f"every one of the ${fmt_int(n)}$ agents",
            f"${fmt_int(meeting)}$ of the ${fmt_int(n)}$ agents",
            meeting=meeting,
            seeds=n,
        ),
        macro("GlanceCartSeeds", fmt_int(len(cp["seeds"]))),
        c.word(
            "GlanceCartEvalRange",
            lo == hi,
            f"for ${fmt_int(lo)}$ frames in every episode",
            f"for between ${fmt_int(lo)}$ and ${fmt_int(hi)}$ frames",
            min=lo,
            max=hi,
        ),
    ]


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render ``glance_macros.tex`` (``\\Glance...``, ``\\Conv...``) and ``claims_glance.json``."""
    c = Claims("glance")
    m = _conventions(results) + _chain(results, c) + _cartpole(results, c)
    return {"glance_macros.tex": "".join(m), "claims_glance.json": c.record()}
