"""Q7(ii), the whole CartPole study: one frozen config, ``run(study) -> StudyResult``.

Everything the Q7 part of the report prints about CartPole is defined here and computed by
:func:`run`: the seeds and the evaluation, the assignment's own setup and the bar it is
judged by, the path from it to our setup one change at a time, our setup on the
single-environment driver as a cross-check of the batched trainer, two public tabular setups
re-implemented exactly, and the sensitivity grid. The notebook only runs it, draws and saves;
the renderer only formats what :meth:`StudyResult.to_dict` returns.

The setups
----------
*The assignment's setup* (:func:`assignment_config`) follows the assignment's tips: the cart
position and the pole angle are binned (and both velocities, see below), every Q starts at 0,
epsilon-greedy exploration starts fully random (epsilon = 1) and decays linearly to 0.01, the
step size decays, gamma = 0.99, no mirrored updates, no optimism. The velocities are binned
because the two positions alone are not a Markov state: the same (x, theta) is followed by a
fall to the left or to the right depending on which way the pole is already turning, so no
table over (x, theta) can hold the value of pushing left. Its bins and schedules were chosen
by :func:`search_assignment` over the candidates of :func:`assignment_candidates` on *tuning*
seeds (training seeds and evaluation resets disjoint from the study's), never on the
evaluation seeds the report judges it by.

*The path* (:func:`path_configs`) changes one thing at a time from the assignment's setup to
ours: drop the random actions (epsilon = 0), start optimistically (exploration by optimism
instead of by chance), keep alpha constant, drop the position bins, and learn every
transition also in its mirror image. The mirror uses what we know about CartPole
-- its equations of motion are odd under reflecting the state and the push -- which an agent
told nothing about its environment does not have; so every mirrored result has the same setup
without the mirror beside it (the path's last two rows, and the headline run's twin).

*Public setups* (:func:`chan_config`, :func:`mutsch_config`): two published tabular agents,
re-implemented from their descriptions and run by us on the same seeds and evaluation
(the numbers are our measurements, not theirs):

- Matthew Chan, "Cart-Pole Balancing with Q-Learning",
  https://medium.com/@tuzzer/cart-pole-balancing-with-q-learning-b54c6068d947
- Ferdinand Mütsch, "CartPole with Q-Learning - First experiences with OpenAI Gym",
  https://dev.to/n1try/cartpole-with-q-learning---first-experiences-with-openai-gym

Both map a value to bucket ``round((n - 1) (v - lo) / (hi - lo))`` clipped to ``[0, n - 1]``:
end buckets half as wide as the inner ones. That is exactly an equal-width grid of ``n``
bins on ``[lo - h, hi + h]`` with ``h = (hi - lo) / (2 (n - 1))`` (:func:`rounding_bounds`),
which is how they are re-implemented (up to values exactly on an edge, where Python's round
goes to the even bucket; probability 0). Two differences stay and are stated in the report:
their code ran CartPole-v0 (200-frame episodes) and bootstrapped from the state after a fall;
ours runs CartPole-v1 (500 frames) and stops the bootstrap at a termination, as everywhere in
this study.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bellman.envs.cartpole import THETA_THRESHOLD
from bellman.experiments import cartpole
from bellman.experiments.cartpole import (
    ASSIGNMENT_FRAMES,
    CartPoleConfig,
    CartPoleResult,
    _fields,
    ours_config,
    solve_quantile,
)
from bellman.experiments.cartpole_batched import (
    run_batched,
    run_many,
    sensitivity_configs,
    sensitivity_summary,
)
from bellman.learning.schedules import Constant, LinearDecay, LogarithmicDecay, Schedule
from bellman.validation import as_int, as_int_sequence

#: The observation space's bounds of x and theta (gymnasium's CartPole-v1: 2 x 2.4 and 2 x 12 deg).
OBS_X = 4.8
OBS_THETA = 2 * THETA_THRESHOLD
#: Chan's and Mütsch's clips of the velocities: x_dot to +-0.5, theta_dot to +-50 deg/s.
PUBLIC_X_DOT = 0.5
PUBLIC_THETA_DOT = math.radians(50)

CHAN = {
    "author": "Matthew Chan",
    "title": "Cart-Pole Balancing with Q-Learning",
    "url": "https://medium.com/@tuzzer/cart-pole-balancing-with-q-learning-b54c6068d947",
    "original_env": "CartPole-v0",
    "original_max_frames": 200,
}
MUTSCH = {
    "author": "Ferdinand Mütsch",
    "title": "CartPole with Q-Learning -- First experiences with OpenAI Gym",
    "url": "https://dev.to/n1try/cartpole-with-q-learning---first-experiences-with-openai-gym",
    "original_env": "CartPole-v0",
    "original_max_frames": 200,
}


def rounding_bounds(
    bins: Sequence[int], low: Sequence[float], high: Sequence[float]
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Bounds of the equal-width grid that buckets values as ``round((n-1)(v-lo)/(hi-lo))``.

    The rounding rule puts interior edges at ``lo + (j - 1/2) w`` for ``j = 1..n-1`` with
    ``w = (hi - lo) / (n - 1)``: ``n`` bins whose end bins are open. An equal-width grid of
    ``n`` bins on ``[lo - w/2, hi + w/2]`` has its interior edges at the same places. A
    variable with one bin is left as it is.

    Examples
    --------
    >>> rounding_bounds((1, 1, 6, 3), (0, 0, 0, -1), (0, 0, 1, 1))
    ((0.0, 0.0, -0.1, -1.5), (0.0, 0.0, 1.1, 1.5))
    """
    bins = as_int_sequence(bins, "bins", minimum=1)
    lo_out, hi_out = [], []
    for n, lo, hi in zip(bins, low, high, strict=True):
        lo, hi = float(lo), float(hi)
        half = (hi - lo) / (2 * (n - 1)) if n > 1 else 0.0
        lo_out.append(lo - half)
        hi_out.append(hi + half)
    return tuple(lo_out), tuple(hi_out)


def _public_config(bins: tuple[int, int, int, int], **kw: Any) -> CartPoleConfig:
    low, high = rounding_bounds(
        bins,
        (-OBS_X, -PUBLIC_X_DOT, -OBS_THETA, -PUBLIC_THETA_DOT),
        (OBS_X, PUBLIC_X_DOT, OBS_THETA, PUBLIC_THETA_DOT),
    )
    return CartPoleConfig(bins=bins, low=low, high=high, q_init=0.0, mirror=False, **kw)


def chan_config(**overrides: Any) -> CartPoleConfig:
    """Matthew Chan's setup (see the module docstring for the citation), re-implemented.

    Buckets (1, 1, 6, 3) on (x, x_dot, theta, theta_dot) by rounding, x_dot clipped to +-0.5,
    theta_dot to +-50 deg/s, theta within the observation space's +-24 deg;
    ``alpha_t = max(0.1, min(0.5, 1 - log10((t+1)/25)))``,
    ``epsilon_t = max(0.01, min(1, 1 - log10((t+1)/25)))`` in episode t; gamma = 0.99; Q0 = 0.
    """
    base = dict(
        gamma=0.99,
        alpha=LogarithmicDecay(minimum=0.1, ratio=25, start=0.5),
        epsilon=LogarithmicDecay(minimum=0.01, ratio=25),
        name="chan",
    )
    return _public_config((1, 1, 6, 3), **{**base, **overrides})


def mutsch_config(**overrides: Any) -> CartPoleConfig:
    """Ferdinand Mütsch's setup (see the module docstring for the citation), re-implemented.

    Buckets (1, 1, 6, 12) by rounding on the bounds of :func:`chan_config`;
    ``alpha_t = epsilon_t = max(0.1, min(1, 1 - log10((t+1)/25)))``; gamma = 1; Q0 = 0.
    """
    base = dict(
        gamma=1.0,
        alpha=LogarithmicDecay(minimum=0.1, ratio=25),
        epsilon=LogarithmicDecay(minimum=0.1, ratio=25),
        name="mutsch",
    )
    return _public_config((1, 1, 6, 12), **{**base, **overrides})


#: The assignment's setup as chosen by :func:`search_assignment` (see the module docstring).
ASSIGNMENT_BINS = (3, 3, 4, 4)
ASSIGNMENT_LOW = (-2.4, -1.0, -THETA_THRESHOLD, -1.0)
ASSIGNMENT_HIGH = (2.4, 1.0, THETA_THRESHOLD, 1.0)
ASSIGNMENT_GAMMA = 0.99
ASSIGNMENT_DECAY_EPISODES = 1000
ASSIGNMENT_ALPHA = LinearDecay(start=0.5, end=0.05, steps=ASSIGNMENT_DECAY_EPISODES)
ASSIGNMENT_EPSILON = LinearDecay(start=1.0, end=0.01, steps=ASSIGNMENT_DECAY_EPISODES)


@dataclass(frozen=True)
class CartPoleStudy:
    """The Q7(ii) study: seeds, budgets, evaluation and the bar (recorded in results.json)."""

    seeds: tuple[int, ...] = tuple(range(20))
    """Training seeds of every batched run (one agent each)."""
    scalar_seeds: tuple[int, ...] = tuple(range(2))
    """Seeds also trained one at a time by the single-environment driver (our setup)."""
    eval_episodes: int = 100
    """Greedy evaluation episodes per trained agent."""
    eval_seed_base: int = 1_000_000
    """Evaluation episode j resets with seed ``eval_seed_base + j`` (above every training seed)."""
    bar_frames: int = ASSIGNMENT_FRAMES
    """The assignment's bar: the greedy policy lasts at least this many frames."""
    path_budget: int = 2000
    """Most training episodes per seed of the assignment's setup and of every step of the path:
    each seed trains until it meets CartPole-v1's solved bar or for this many episodes."""
    ours_episodes: int = 200
    """Training episodes per seed of our setup's headline run and its no-mirror twin (no stop)."""
    public_budget: int = 300
    """Most training episodes of a public setup (each seed stops when solved)."""
    sensitivity_bins: tuple[tuple[int, int, int, int], ...] = ((1, 1, 4, 4), (1, 3, 4, 4))
    """Rows of the sensitivity grid (bins of x, x_dot, theta, theta_dot), our setup otherwise."""
    sensitivity_alpha: tuple[Schedule, ...] = field(
        default_factory=lambda: (Constant(0.2), Constant(0.5))
    )
    """Columns of the sensitivity grid (step-size schedules)."""
    sensitivity_seeds: tuple[int, ...] = tuple(range(5))
    """Seeds per cell of the sensitivity grid."""
    sensitivity_budget: int = 150
    """Most training episodes per seed in a sensitivity cell (each stops when solved)."""
    assignment_wide_seeds: tuple[int, ...] = tuple(range(100))
    """Seeds the assignment's setup is also judged on, its bar checked beyond the study's
    seeds: they include ``seeds``, whose agents are the very ones of the path's first row
    (an agent is its seed's run, whatever else trains beside it)."""
    tuning_seeds: tuple[int, ...] = tuple(range(1000, 1020))
    """Training seeds :func:`search_assignment` chose the assignment's setup on."""
    tuning_eval_seed_base: int = 2_000_000
    """Evaluation resets of the search: ``tuning_eval_seed_base + j``, disjoint from the study's."""

    def __post_init__(self) -> None:
        for name in (
            "seeds",
            "scalar_seeds",
            "sensitivity_seeds",
            "assignment_wide_seeds",
            "tuning_seeds",
        ):
            seeds = as_int_sequence(getattr(self, name), name, minimum=0, unique=True)
            object.__setattr__(self, name, seeds)
        for name in (
            "eval_episodes",
            "bar_frames",
            "ours_episodes",
            "path_budget",
            "public_budget",
            "sensitivity_budget",
        ):
            object.__setattr__(self, name, as_int(getattr(self, name), name, minimum=1))
        missing = sorted(set(self.seeds) - set(self.assignment_wide_seeds))
        if missing:
            raise ValueError(
                "assignment_wide_seeds must include every training seed of the study, "
                f"missing {missing[:5]}"
            )
        base = as_int(self.eval_seed_base, "eval_seed_base", minimum=1)
        tune = as_int(self.tuning_eval_seed_base, "tuning_eval_seed_base", minimum=1)
        study_eval = set(range(base, base + self.eval_episodes))
        if study_eval & set(range(tune, tune + self.eval_episodes)) or study_eval & set(
            self.tuning_seeds
        ):
            raise ValueError(
                "the tuning seeds and tuning evaluation resets must be disjoint from the "
                f"study's evaluation resets {base}..{base + self.eval_episodes - 1}"
            )

    def common(self) -> dict[str, Any]:
        """The fields every batched run of the study shares: seeds and evaluation."""
        return dict(
            seeds=self.seeds, eval_episodes=self.eval_episodes, eval_seed_base=self.eval_seed_base
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain data for results.json."""
        return {
            "seeds": list(self.seeds),
            "scalar_seeds": list(self.scalar_seeds),
            "eval_episodes": self.eval_episodes,
            "eval_seed_base": self.eval_seed_base,
            "bar_frames": self.bar_frames,
            "ours_episodes": self.ours_episodes,
            "path_budget": self.path_budget,
            "public_budget": self.public_budget,
            "sensitivity_seeds": list(self.sensitivity_seeds),
            "sensitivity_budget": self.sensitivity_budget,
            "assignment_wide_seeds": list(self.assignment_wide_seeds),
            "tuning_seeds": list(self.tuning_seeds),
            "tuning_eval_seed_base": self.tuning_eval_seed_base,
        }


def assignment_config(study: CartPoleStudy, **overrides: Any) -> CartPoleConfig:
    """The assignment's setup on the study's seeds (see the module docstring)."""
    base = dict(
        bins=ASSIGNMENT_BINS,
        low=ASSIGNMENT_LOW,
        high=ASSIGNMENT_HIGH,
        gamma=ASSIGNMENT_GAMMA,
        alpha=ASSIGNMENT_ALPHA,
        epsilon=ASSIGNMENT_EPSILON,
        q_init=0.0,
        mirror=False,
        n_episodes=study.path_budget,
        stop_when_solved=True,
        name="assignment",
        **study.common(),
    )
    return CartPoleConfig(**{**base, **overrides})


def study_ours(study: CartPoleStudy, **overrides: Any) -> CartPoleConfig:
    """Our setup (:func:`~bellman.experiments.cartpole.ours_config`) on the study's seeds."""
    return ours_config(**{"n_episodes": study.ours_episodes, **study.common(), **overrides})


def path_configs(study: CartPoleStudy) -> list[tuple[str, str, CartPoleConfig]]:
    """The path from the assignment's setup to ours: ``[(key, what changed, config), ...]``.

    Row 0 is the assignment's setup; each later row changes one thing of the row before it:
    no random actions, then the optimistic start (exploration by optimism instead of by
    chance), a constant step size, no cart-position bins (our grid), and last the mirrored
    updates, which reaches our setup. Every row trains as the assignment's setup does: each
    seed until it meets CartPole-v1's solved bar, or for at most ``study.path_budget``
    episodes; so the last two rows are our setup with and without the mirror under one rule.
    """
    ours = study_ours(study)
    a = assignment_config(study)
    steps: list[tuple[str, str, dict[str, Any]]] = [
        ("no_epsilon", "no random actions (epsilon = 0)", dict(epsilon=ours.epsilon)),
        ("optimistic", "optimistic start Q0 = 1/(1-gamma)", dict(q_init=ours.q_init)),
        ("constant_alpha", "constant step size", dict(alpha=ours.alpha)),
        (
            "no_position_bins",
            "no cart-position bins",
            dict(bins=ours.bins, low=ours.low, high=ours.high),
        ),
        ("mirror", "mirrored updates (uses CartPole's symmetry)", dict(mirror=True)),
    ]
    rows = [("assignment", "the assignment's setup", a)]
    current = _fields(a)
    for key, what, change in steps:
        current = {**current, **change, "name": key}
        rows.append((key, what, CartPoleConfig(**current)))
    for f in ("bins", "low", "high", "gamma", "alpha", "epsilon", "q_init", "mirror"):
        if current[f] != getattr(ours, f):  # the path must end in ours
            raise RuntimeError(f"the path does not reach our setup: {f} differs")
    return rows


def assignment_candidates(study: CartPoleStudy) -> list[CartPoleConfig]:
    """The settings :func:`search_assignment` tried on the tuning seeds, in the order tried.

    Every candidate keeps the assignment's tips (Q0 = 0, epsilon from 1 decayed linearly over
    ``ASSIGNMENT_DECAY_EPISODES`` episodes, alpha decayed, gamma = 0.99, no mirror, no
    optimism). The first five train a fixed number of episodes and differ in the grid, the
    velocity bounds, epsilon's floor and alpha's end; the last trains each seed until it
    meets CartPole-v1's solved bar (at most ``study.path_budget`` episodes): the first
    candidate of the list whose every tuning seed met the bar, and the one the study uses.
    """
    th = THETA_THRESHOLD

    def grid(bins: tuple[int, int, int, int], v: float = 1.0, w: float = 1.0) -> dict:
        return dict(bins=bins, low=(-2.4, -v, -th, -w), high=(2.4, v, th, w))

    def lin(start: float, end: float, steps: int) -> LinearDecay:
        return LinearDecay(start=start, end=end, steps=steps)

    d = ASSIGNMENT_DECAY_EPISODES
    tried: list[dict[str, Any]] = [
        dict(grid((3, 3, 4, 4)), n_episodes=1500),
        dict(grid((3, 3, 6, 6)), n_episodes=1500),
        dict(grid((3, 3, 6, 6), 2.0, 2.0), n_episodes=1500),
        dict(grid((3, 3, 6, 6)), n_episodes=d, epsilon=lin(1, 0.1, d), alpha=lin(0.5, 0.01, d)),
        dict(grid((3, 3, 6, 12), 1.0, 2.0), n_episodes=d, epsilon=lin(1, 0.1, d)),
        dict(grid(ASSIGNMENT_BINS), n_episodes=study.path_budget, stop_when_solved=True),
    ]
    base = dict(
        gamma=ASSIGNMENT_GAMMA,
        alpha=ASSIGNMENT_ALPHA,
        epsilon=ASSIGNMENT_EPSILON,
        q_init=0.0,
        seeds=study.tuning_seeds,
        eval_episodes=study.eval_episodes,
        eval_seed_base=study.tuning_eval_seed_base,
    )
    return [
        CartPoleConfig(**{**base, **change, "name": f"candidate {k}"})
        for k, change in enumerate(tried)
    ]


def search_assignment(study: CartPoleStudy, progress: bool = True) -> list[dict[str, Any]]:
    """Run every candidate on the tuning seeds: how many meet the bar in every episode.

    Not run by the notebook (it takes minutes); it documents how
    :data:`ASSIGNMENT_BINS` and the schedules were chosen: the first candidate whose every
    tuning seed met the bar.
    """
    rows = []
    for cfg in assignment_candidates(study):
        res = run_batched(cfg, progress=progress)
        mins = res.summary()["eval_min_per_seed"]
        rows.append(
            {
                "name": cfg.name,
                "hyperparameters": cfg.to_dict(),
                "seeds_meeting_bar": int(sum(m >= study.bar_frames for m in mins)),
                "eval_min_per_seed": mins,
            }
        )
    return rows


def first_reaching(frames: Any, bar: int) -> int | None:
    """The first training episode (1-based) with at least ``bar`` frames; None if none.

    >>> first_reaching([10, 250, 90, 300], 200)
    2
    """
    hit = np.flatnonzero(np.asarray(frames) >= bar)
    return int(hit[0]) + 1 if hit.size else None


def keeping_from(frames: Any, bar: int) -> int | None:
    """The episode (1-based) from which every later training episode has ``>= bar`` frames.

    None if the last episode falls short.

    >>> keeping_from([10, 250, 90, 300, 210], 200)
    4
    >>> keeping_from([250, 300], 200)
    1
    """
    below = np.flatnonzero(np.asarray(frames) < bar)
    n = len(frames)
    if below.size and below[-1] == n - 1:
        return None
    return int(below[-1]) + 2 if below.size else 1


def run_stats(res: CartPoleResult, bar: int) -> dict[str, Any]:
    """Everything the report prints about one run (beyond ``CartPoleResult.summary``).

    Per seed: the first episode reaching ``bar`` frames and the episode from which it keeps
    them; their medians over seeds (a seed that never does counts as beyond the budget);
    how many seeds' greedy policies last at least ``bar`` frames, and all of CartPole-v1's
    500, in every evaluation episode.
    """
    first = [first_reaching(s.frames, bar) for s in res.seeds]
    keep = [keeping_from(s.frames, bar) for s in res.seeds]
    ev = np.asarray([s.eval_frames for s in res.seeds])
    mins = ev.min(axis=1)
    full = int(res.config.to_dict()["max_episode_steps"])  # CartPole-v1's cut, 500 frames
    n = len(res.seeds)
    return {
        "first_reaching_bar": first,
        "keeping_bar_from": keep,
        "first_reaching_bar_median": solve_quantile(first, 0.5),
        "first_reaching_bar_worst": max(first) if None not in first else None,
        "n_reaching_bar": sum(f is not None for f in first),
        "keeping_bar_from_median": solve_quantile(keep, 0.5),
        "n_keeping_bar": sum(k is not None for k in keep),
        "seeds_meeting_bar": int((mins >= bar).sum()),
        "seeds_all_500": int((mins >= full).sum()),
        "every_seed_meets_bar": bool((mins >= bar).all()),
        "failing_seeds": [int(s.seed) for s, m in zip(res.seeds, mins, strict=True) if m < bar],
        "eval_min": int(ev.min()),
        "eval_median_of_seed_means": float(np.median(ev.mean(axis=1))),
        "eval_mean": float(ev.mean()),
        "n_seeds": n,
        "training_steps": int(sum(int(s.frames.sum()) for s in res.seeds)),
        "training_episodes": int(sum(len(s.frames) for s in res.seeds)),
    }


def _run_dict(res: CartPoleResult, bar: int, *, frames: bool = True) -> dict[str, Any]:
    d = res.to_dict()
    d["stats"] = run_stats(res, bar)
    if not frames:
        del d["frames_per_episode"], d["greedy_eval_frames"]
    return d


@dataclass(frozen=True)
class StudyResult:
    """Every run of a :class:`CartPoleStudy`; :meth:`to_dict` derives what the report prints."""

    study: CartPoleStudy
    assignment: CartPoleResult
    ours: CartPoleResult
    ours_no_mirror: CartPoleResult
    scalar: CartPoleResult
    path: list[tuple[str, str, CartPoleResult]]
    public: dict[str, CartPoleResult]
    sensitivity: dict[str, dict[str, Any]]
    """The sensitivity grid of our setup with (``"mirror"``) and without (``"no_mirror"``)."""
    assignment_wide: CartPoleResult | None = None
    """The assignment's setup on ``study.assignment_wide_seeds`` (None: not run)."""

    def to_dict(self) -> dict[str, Any]:
        """The ``cartpole`` section of results.json."""
        bar = self.study.bar_frames
        out = _run_dict(self.ours, bar)
        out["trainer"] = "batched"
        out["study"] = self.study.to_dict()
        out["assignment_setup"] = _run_dict(self.assignment, bar)
        if self.assignment_wide is not None:
            out["assignment_setup_wide"] = _run_dict(self.assignment_wide, bar, frames=False)
        out["no_mirror"] = _run_dict(self.ours_no_mirror, bar, frames=False)
        out["scalar"] = _run_dict(self.scalar, bar)
        out["path"] = _path_dict(self.path, bar)
        out["public"] = {
            key: {**_run_dict(res, bar, frames=False), "source": src}
            for (key, res), src in zip(self.public.items(), (CHAN, MUTSCH), strict=True)
        }
        out["public_order"] = list(self.public)
        out["public_clips"] = {
            "x_dot": PUBLIC_X_DOT,
            "theta_dot_degrees": math.degrees(PUBLIC_THETA_DOT),
        }
        out["study"]["n_candidates"] = len(assignment_candidates(self.study))
        out["sensitivity"] = {
            key: grid | _sensitivity_stats(grid) for key, grid in self.sensitivity.items()
        }
        return out


def _path_dict(path: list[tuple[str, str, CartPoleResult]], bar: int) -> dict[str, Any]:
    """The path's rows and, for each step, what it changed in the main statistics."""
    rows = []
    prev: dict[str, Any] | None = None
    for key, what, res in path:
        st = run_stats(res, bar)
        sm = res.summary()
        row = {
            "key": key,
            "what": what,
            "hyperparameters": res.config.to_dict(),
            "summary": sm,
            "stats": st,
            "episodes_to_solve": res.episodes_to_solve,
        }
        if prev is not None:
            row["change"] = {
                "seeds_meeting_bar": st["seeds_meeting_bar"] - prev["stats"]["seeds_meeting_bar"],
                "seeds_all_500": st["seeds_all_500"] - prev["stats"]["seeds_all_500"],
                "n_solved": sm["n_solved"] - prev["summary"]["n_solved"],
                "solve_median_ratio": _ratio(
                    prev["summary"]["episodes_median"], sm["episodes_median"]
                ),
                "steps_median_ratio": _ratio(prev["summary"]["steps_median"], sm["steps_median"]),
                "first_reaching_bar_median_ratio": _ratio(
                    prev["stats"]["first_reaching_bar_median"], st["first_reaching_bar_median"]
                ),
            }
        rows.append(row)
        prev = row
    return {"order": [r["key"] for r in rows], "rows": rows}


def _ratio(before: float | None, after: float | None) -> float | None:
    """``before / after`` (how many times fewer), None when either is beyond the budget."""
    if before is None or after is None or after == 0:
        return None
    return float(before) / float(after)


def _sensitivity_stats(sens: dict[str, Any]) -> dict[str, Any]:
    med = sens["median_episodes"]
    cells = [(i, j) for i, row in enumerate(med) for j, v in enumerate(row) if v is not None]
    n_seeds = len(sens["seeds"])
    out: dict[str, Any] = {
        "cells_all_solved": int(sum(v == n_seeds for row in sens["n_solved"] for v in row)),
        "n_cells": int(sum(len(row) for row in med)),
    }
    if cells:
        best = min(cells, key=lambda ij: (med[ij[0]][ij[1]], ij))
        out |= {
            "best_cell": list(best),
            "median_min": float(min(med[i][j] for i, j in cells)),
            "median_max": float(max(med[i][j] for i, j in cells)),
        }
    return out


#: Processes the study's batched runs are dealt out to: two where the machine has them.
WORKERS = min(2, os.cpu_count() or 1)


def run(study: CartPoleStudy, progress: bool = True, workers: int | None = None) -> StudyResult:
    """Run every part of the study: the batched runs as one batch, the scalar cross-check beside.

    The path, our setup and its no-mirror twin, the public setups and every cell of both
    sensitivity grids are trained together by :func:`~bellman.experiments.cartpole_batched.
    run_many`, their seeds dealt out to ``workers`` processes (default :data:`WORKERS`). Each
    agent is its scalar run whatever its batch or process, so this only saves time: a
    sub-environment freed by any finished agent takes the next waiting one, and the results
    are the same bits for any ``workers``.
    """
    workers = WORKERS if workers is None else as_int(workers, "workers", minimum=1)
    path = path_configs(study)
    ours = study_ours(study)
    ours_no_mirror = study_ours(study, mirror=False, name="ours without the mirror")
    public = {
        key: make(n_episodes=study.public_budget, stop_when_solved=True, **study.common())
        for key, make in (("chan", chan_config), ("mutsch", mutsch_config))
    }
    grids = {
        key: sensitivity_configs(
            study_ours(study, mirror=mirror, name=f"ours, mirror={mirror}"),
            study.sensitivity_bins,
            study.sensitivity_alpha,
            seeds=study.sensitivity_seeds,
            n_episodes=study.sensitivity_budget,
        )
        for key, mirror in (("mirror", True), ("no_mirror", False))
    }
    cells = [c for grid in grids.values() for row in grid for c in row]
    # The path's first row, the assignment's setup, trains on the wide seeds; the row keeps
    # the study's seeds of it (the same agents: each is its seed's run).
    wide = CartPoleConfig(**{**_fields(path[0][2]), "seeds": study.assignment_wide_seeds})
    configs = [wide] + [cfg for _, _, cfg in path[1:]]
    configs += [ours, ours_no_mirror, *public.values(), *cells]
    # The single-environment cross-check runs here while the worker processes train.
    cross_check: dict[str, CartPoleResult] = {}

    def scalar_run() -> None:
        cross_check["scalar"] = cartpole.run(
            study_ours(study, seeds=study.scalar_seeds, name="ours, scalar driver"),
            progress=progress,
        )

    done = iter(run_many(configs, progress=progress, workers=workers, meanwhile=scalar_run))
    wide_res = next(done)
    by_seed = {r.seed: r for r in wide_res.seeds}
    first = CartPoleResult(path[0][2], [by_seed[k] for k in path[0][2].seeds])
    path_res = [(path[0][0], path[0][1], first)]
    path_res += [(key, what, next(done)) for key, what, _ in path[1:]]
    ours_res, no_mirror_res = next(done), next(done)
    public_res = {key: next(done) for key in public}
    sens = {
        key: sensitivity_summary(grid, [[next(done).seeds for _ in row] for row in grid])
        for key, grid in grids.items()
    }
    scalar = cross_check["scalar"]
    return StudyResult(
        study,
        path_res[0][2],
        ours_res,
        no_mirror_res,
        scalar,
        path_res,
        public_res,
        sens,
        assignment_wide=wide_res,
    )


__all__ = [
    "CHAN",
    "MUTSCH",
    "CartPoleStudy",
    "StudyResult",
    "assignment_candidates",
    "assignment_config",
    "chan_config",
    "first_reaching",
    "keeping_from",
    "mutsch_config",
    "path_configs",
    "rounding_bounds",
    "run",
    "run_stats",
    "search_assignment",
    "study_ours",
]
