"""Q7(ii), the whole CartPole study: one frozen config, ``run(study) -> StudyResult``.

Everything the Q7 part of the report prints about CartPole is computed by :func:`run` and
returned by :meth:`StudyResult.to_dict` (the ``cartpole`` section of results.json); the
notebook only runs it, draws and saves, and the renderer only formats. The runs, all on the
study's training seeds ``seeds`` (100, one agent each) and the same greedy evaluation
(``eval_episodes`` resets from ``eval_seed_base`` on, which training never uses), except where
said:

- the assignment's setup (:func:`~bellman.experiments.cartpole_setups.assignment_config`,
  chosen on tuning seeds disjoint from these by :mod:`~bellman.experiments.cartpole_search`),
  trained for its fixed budget: the headline answer; and the chosen candidate re-run on the
  tuning seeds, which must give the search's recorded numbers bit for bit;
- the path from it to ours, one change per row, each seed trained until it meets
  CartPole-v1's solved bar or for at most ``path_budget`` episodes (row 0 is the assignment's
  setup under that rule, shown beside the fixed budget);
- our setup and its twin without the mirror, ``ours_episodes`` episodes each;
- two public setups re-implemented, each seed until solved or ``public_budget`` episodes;
- the sensitivity grids of our setup with and without the mirror (:func:`sensitivity_configs`,
  ``sensitivity_seeds`` per cell, column ``j`` on those seeds plus ``j * column_seed_stride``,
  until solved or ``sensitivity_budget`` episodes, no evaluation).

Keys of the ``cartpole`` section (besides a run's own keys, :meth:`~bellman.experiments.
cartpole.CartPoleResult.to_dict`, at the top level for our setup): ``trainer``, ``study``
(:meth:`CartPoleStudy.to_dict`), ``assignment_setup`` (a run with ``stats`` and ``curves``),
``assignment_setup`` also has ``median_first_reaching`` (``bar``, ``full``: the first episodes
at which the median frames reach the bar and 500), ``edges`` (each variable's interior bin
edges), ``decay_episodes`` and ``collapses_during_decay`` (collapses whose trough comes while
the schedules still decay); ``assignment_search`` (the record of
:mod:`~bellman.experiments.cartpole_search`, its ``summary`` and ``rechecked``),
``no_mirror``, ``path`` (:func:`~bellman.experiments.cartpole_stats.path_rows`), ``public``
(``chan``, ``mutsch``: runs with ``source`` and ``curves``), ``public_order``,
``public_clips``, ``sensitivity`` (``mirror``, ``no_mirror``: :func:`sensitivity_summary`),
``curves`` (ours) and ``frames_total`` (training frames of every run of the study, the
search's re-run included, and the evaluation episodes played).
Each run's ``stats`` is :func:`~bellman.experiments.cartpole_stats.run_stats`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bellman.experiments import cartpole_search
from bellman.experiments.cartpole import (
    ASSIGNMENT_FRAMES,
    MAX_SEED,
    CartPoleConfig,
    CartPoleResult,
    episodes_to_solve,
    solve_quantile,
)
from bellman.experiments.cartpole_search import TUNING_EVAL_SEED_BASE, TUNING_SEEDS
from bellman.experiments.cartpole_setups import (
    CHAN,
    MUTSCH,
    PUBLIC_THETA_DOT,
    PUBLIC_X_DOT,
    assignment_config,
    chan_config,
    mutsch_config,
    path_configs,
    study_ours,
)
from bellman.experiments.cartpole_stats import curves, first_reaching, path_rows, run_stats
from bellman.experiments.cartpole_workers import run_many
from bellman.learning.schedules import Constant, Schedule
from bellman.validation import as_bool, as_int, as_int_sequence, fail


@dataclass(frozen=True)
class CartPoleStudy:
    """The Q7(ii) study: seeds, budgets, evaluation and the bar (recorded in results.json)."""

    seeds: tuple[int, ...] = tuple(range(100))
    """Training seeds of every run but the sensitivity grids (one agent each)."""
    eval_episodes: int = 100
    """Greedy evaluation episodes per trained agent."""
    eval_seed_base: int = 1_000_000
    """Evaluation episode j resets with seed ``eval_seed_base + j`` (above every training seed)."""
    bar_frames: int = ASSIGNMENT_FRAMES
    """The assignment's bar: the greedy policy lasts at least this many frames."""
    path_budget: int = 1500
    """Most training episodes per seed of each row of the path (each stops when solved)."""
    ours_episodes: int = 200
    """Training episodes per seed of our setup and its no-mirror twin (no stop)."""
    public_budget: int = 300
    """Most training episodes of a public setup (each seed stops when solved)."""
    sensitivity_bins: tuple[tuple[int, int, int, int], ...] = ((1, 1, 4, 4), (1, 3, 4, 4))
    """Rows of the sensitivity grid (bins of x, x_dot, theta, theta_dot), our setup otherwise."""
    sensitivity_alpha: tuple[Schedule, ...] = field(
        default_factory=lambda: (Constant(0.2), Constant(0.5))
    )
    """Columns of the sensitivity grid (step-size schedules)."""
    sensitivity_seeds: tuple[int, ...] = tuple(range(20))
    """Seeds of column 0 of the sensitivity grid (column j: ``+ j * column_seed_stride``)."""
    sensitivity_budget: int = 150
    """Most training episodes per seed in a sensitivity cell (each stops when solved)."""
    column_seed_stride: int = 10_000
    """Offset between the seeds of two neighbouring columns of the sensitivity grid."""
    workers: int | None = None
    """Processes (None: :data:`~bellman.experiments.cartpole_workers.WORKERS`); no number moves."""
    recheck: bool = True
    """Re-run the search's chosen candidate on the tuning seeds and require its recorded numbers."""

    def __post_init__(self) -> None:
        """Check the fields, naming the one that is wrong.

        Raises
        ------
        ValueError
            On a bad count or seed list, seeds that meet the tuning seeds of the search, or
            evaluation resets that meet the search's.
        """
        for name in ("seeds", "sensitivity_seeds"):
            seeds = as_int_sequence(getattr(self, name), name, minimum=0, unique=True)
            object.__setattr__(self, name, seeds)
        for name in (
            "eval_episodes",
            "bar_frames",
            "ours_episodes",
            "path_budget",
            "public_budget",
            "sensitivity_budget",
            "column_seed_stride",
        ):
            object.__setattr__(self, name, as_int(getattr(self, name), name, minimum=1))
        object.__setattr__(self, "recheck", as_bool(self.recheck, "recheck"))
        if self.workers is not None:
            object.__setattr__(self, "workers", as_int(self.workers, "workers", minimum=1))
        base = as_int(self.eval_seed_base, "eval_seed_base", minimum=1, maximum=MAX_SEED)
        if set(self.seeds) & set(TUNING_SEEDS):
            raise ValueError(
                f"seeds must not meet the search's tuning seeds {TUNING_SEEDS[0]}.."
                f"{TUNING_SEEDS[-1]} (the setup was chosen on those)"
            )
        tune = range(TUNING_EVAL_SEED_BASE, TUNING_EVAL_SEED_BASE + self.eval_episodes)
        if set(range(base, base + self.eval_episodes)) & set(tune):
            raise ValueError(
                f"eval_seed_base must keep the evaluation resets {base}.."
                f"{base + self.eval_episodes - 1} apart from the search's "
                f"{tune[0]}..{tune[-1]}"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain data for results.json."""
        return {
            "seeds": list(self.seeds),
            "eval_episodes": self.eval_episodes,
            "eval_seed_base": self.eval_seed_base,
            "bar_frames": self.bar_frames,
            "path_budget": self.path_budget,
            "ours_episodes": self.ours_episodes,
            "public_budget": self.public_budget,
            "sensitivity_bins": [list(b) for b in self.sensitivity_bins],
            "sensitivity_seeds": list(self.sensitivity_seeds),
            "sensitivity_budget": self.sensitivity_budget,
            "column_seed_stride": self.column_seed_stride,
            "tuning_seeds": list(TUNING_SEEDS),
            "tuning_eval_seed_base": TUNING_EVAL_SEED_BASE,
            "recheck": self.recheck,
        }


def sensitivity_configs(
    base: CartPoleConfig,
    bins_options: Sequence[tuple[int, int, int, int]],
    alpha_options: Sequence[Schedule],
    seeds: Sequence[int],
    n_episodes: int,
    column_seed_stride: int,
) -> list[list[CartPoleConfig]]:
    """The cells of a sensitivity grid, ``[row][col]``: ``base`` with bins and alpha replaced.

    Each cell trains with ``stop_when_solved=True`` and a budget of ``n_episodes`` episodes
    per seed, without evaluation; bounds, gamma, epsilon, q_init and mirror are those of
    ``base``. Column ``j`` trains the seeds ``seeds + j * column_seed_stride``, so that no two
    cells of a row train the same seed (a seed names an agent's random streams).

    Raises
    ------
    ValueError
        If ``base`` is not a config, the options are not non-empty sequences of bin counts
        and of Schedules, or a seed is at or above ``column_seed_stride`` (the columns' seeds
        would overlap).
    """
    if not isinstance(base, CartPoleConfig):
        raise fail("base", "a CartPoleConfig", base)
    if isinstance(bins_options, str | bytes) or not isinstance(bins_options, Sequence):
        raise fail("bins_options", "a sequence of bin counts (4 integers each)", bins_options)
    if not bins_options:
        raise fail("bins_options", "a non-empty sequence of bin counts", bins_options)
    bins_options = [
        as_int_sequence(b, f"bins_options[{i}]", minimum=1, length=4)
        for i, b in enumerate(bins_options)
    ]
    if isinstance(alpha_options, Schedule | str | bytes) or not isinstance(alpha_options, Sequence):
        raise fail("alpha_options", "a sequence of Schedule objects", alpha_options)
    alpha_options = list(alpha_options)
    if not alpha_options or not all(isinstance(a, Schedule) for a in alpha_options):
        raise fail("alpha_options", "a non-empty sequence of Schedule objects", alpha_options)
    stride = as_int(column_seed_stride, "column_seed_stride", minimum=1)
    seeds = as_int_sequence(seeds, "seeds", minimum=0, unique=True)
    if max(seeds) >= stride:
        raise ValueError(
            f"seeds must lie below column_seed_stride = {stride}, or the columns' seeds "
            f"overlap (column 1 would train seed {stride + min(seeds)} and column 0 seed "
            f"{max(seeds)}), got a largest seed of {max(seeds)}"
        )
    return [
        [
            base.replace(
                bins=bins,
                alpha=alpha,
                seeds=tuple(j * stride + k for k in seeds),
                n_episodes=n_episodes,
                stop_when_solved=True,
                eval_episodes=0,
                name=f"{base.name} bins={bins} alpha={j}",
            )
            for j, alpha in enumerate(alpha_options)
        ]
        for bins in bins_options
    ]


def sensitivity_summary(
    cells: list[list[CartPoleConfig]], trained: list[list[CartPoleResult]]
) -> dict[str, Any]:
    """Plain data for results.json from the trained cells of :func:`sensitivity_configs`.

    Per cell ``[row][col]``: ``median_episodes`` (median episodes-to-solve over its seeds, an
    unsolved seed counting as +infinity, so ``None`` when half or more are unsolved),
    ``n_solved``, ``episodes_to_solve`` (per seed) and ``training_steps``; and over the grid
    ``cells_all_solved``, ``n_cells``, ``best_cell`` (row, column of the smallest median),
    ``median_min``, ``median_max``, ``n_seeds`` (per cell).
    """
    first = cells[0][0]
    median, solved, per_seed, used = [], [], [], []
    for row in trained:
        eps = [[episodes_to_solve(s.frames) for s in cell.seeds] for cell in row]
        median.append([solve_quantile(e, 0.5) for e in eps])
        solved.append([sum(x is not None for x in e) for e in eps])
        per_seed.append(eps)
        used.append([int(sum(int(s.frames.sum()) for s in cell.seeds)) for cell in row])
    n_seeds = len(first.seeds)
    out: dict[str, Any] = {
        "bins": [list(r[0].bins) for r in cells],
        "alpha": [c.alpha.to_dict() for c in cells[0]],
        "alpha_formula": [c.alpha.describe() for c in cells[0]],
        "seeds": list(first.seeds),
        "n_seeds": n_seeds,
        "n_episodes": first.n_episodes,
        "median_episodes": median,
        "n_solved": solved,
        "episodes_to_solve": per_seed,
        "training_steps": used,
        "cells_all_solved": int(sum(v == n_seeds for row in solved for v in row)),
        "n_cells": int(sum(len(row) for row in median)),
    }
    found = [
        (v, (i, j)) for i, row in enumerate(median) for j, v in enumerate(row) if v is not None
    ]
    if found:
        best = min(found)
        out |= {
            "best_cell": list(best[1]),
            "median_min": float(best[0]),
            "median_max": float(max(v for v, _ in found)),
        }
    return out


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
    search: dict[str, Any]
    ours: CartPoleResult
    ours_no_mirror: CartPoleResult
    path: list[tuple[str, str, CartPoleResult]]
    public: dict[str, CartPoleResult]
    sensitivity: dict[str, dict[str, Any]]
    frames_total: dict[str, int]

    def to_dict(self) -> dict[str, Any]:
        """The ``cartpole`` section of results.json (keys in the module docstring)."""
        bar = self.study.bar_frames
        out = _run_dict(self.ours, bar)
        out["curves"] = curves(out["frames_per_episode"], self.ours.config.n_episodes)
        out["trainer"] = "compiled"
        out["study"] = self.study.to_dict()
        a = _run_dict(self.assignment, bar)
        config = self.assignment.config
        a["curves"] = curves(a["frames_per_episode"], config.n_episodes)
        full = int(a["hyperparameters"]["max_episode_steps"])
        a["median_first_reaching"] = {
            "bar": first_reaching(a["curves"]["frames_median"], bar),
            "full": first_reaching(a["curves"]["frames_median"], full),
        }
        a["edges"] = [e.tolist() for e in config.discretizer().edges]
        decay = max(getattr(config.alpha, "steps", 0), getattr(config.epsilon, "steps", 0))
        fall = a["stats"]["collapses"]
        a["decay_episodes"] = decay
        a["collapses_during_decay"] = sum(
            s["collapsed"] and s["trough_episode"] <= decay for s in fall["per_seed"]
        )
        out["assignment_setup"] = a
        out["assignment_search"] = self.search
        out["no_mirror"] = _run_dict(self.ours_no_mirror, bar, frames=False)
        out["path"] = path_rows(self.path, bar)
        out["public"] = {}
        for (key, res), src in zip(self.public.items(), (CHAN, MUTSCH), strict=True):
            d = _run_dict(res, bar, frames=False)
            frames = [s.frames for s in res.seeds]
            out["public"][key] = {
                **d,
                "source": src,
                "curves": curves(frames, res.config.n_episodes),
            }
        out["public_order"] = list(self.public)
        out["public_clips"] = {
            "x_dot": PUBLIC_X_DOT,
            "theta_dot_degrees": math.degrees(PUBLIC_THETA_DOT),
        }
        out["sensitivity"] = self.sensitivity
        out["frames_total"] = self.frames_total
        return out


def run(study: CartPoleStudy) -> StudyResult:
    """Run every part of the study, all configs as one batch of worker processes.

    Raises
    ------
    ValueError
        If ``study`` is not a :class:`CartPoleStudy`, or the search's record is stale (its
        chosen candidate, re-run on the tuning seeds, gives other numbers).
    """
    if not isinstance(study, CartPoleStudy):
        raise fail("study", "a CartPoleStudy", study)
    record = cartpole_search.load_record()
    common = dict(
        seeds=study.seeds, eval_seed_base=study.eval_seed_base, eval_episodes=study.eval_episodes
    )
    assignment = assignment_config(record, **common)
    recheck = [cartpole_search.candidate_config(record["chosen"])] if study.recheck else []
    ours = study_ours(**common, n_episodes=study.ours_episodes)
    twin = ours.replace(mirror=False, name="ours without the mirror")
    path = path_configs(assignment, ours, study.path_budget)
    public = {
        key: make(n_episodes=study.public_budget, stop_when_solved=True, **common)
        for key, make in (("chan", chan_config), ("mutsch", mutsch_config))
    }
    grids = {
        key: sensitivity_configs(
            ours.replace(mirror=mirror, name=f"ours, mirror={mirror}"),
            study.sensitivity_bins,
            study.sensitivity_alpha,
            study.sensitivity_seeds,
            study.sensitivity_budget,
            study.column_seed_stride,
        )
        for key, mirror in (("mirror", True), ("no_mirror", False))
    }
    cells = [c for grid in grids.values() for row in grid for c in row]
    configs = [*recheck, assignment, ours, twin, *(c for _, _, c in path), *public.values(), *cells]
    results = run_many(configs, workers=study.workers)
    done = iter(results)
    if recheck:
        cartpole_search.check_chosen(record, next(done))
    assignment_res, ours_res, twin_res = (next(done) for _ in range(3))
    path_res = [(key, what, next(done)) for key, what, _ in path]
    public_res = {key: next(done) for key in public}
    sens = {
        key: sensitivity_summary(grid, [[next(done) for _ in row] for row in grid])
        for key, grid in grids.items()
    }
    search = {**record, "summary": cartpole_search.summary(record), "rechecked": study.recheck}
    frames_total = {
        "training": int(sum(int(s.frames.sum()) for r in results for s in r.seeds)),
        "evaluation_episodes": int(
            sum(np.asarray(s.eval_frames).size for r in results for s in r.seeds)
        ),
        "runs": len(results),
        "agents": int(sum(len(r.seeds) for r in results)),
    }
    return StudyResult(
        study, assignment_res, search, ours_res, twin_res, path_res, public_res, sens, frames_total
    )


__all__ = ["CartPoleStudy", "StudyResult", "run", "sensitivity_configs", "sensitivity_summary"]
