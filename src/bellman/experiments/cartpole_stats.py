"""What the report says about a CartPole run, derived from its per-seed frames and evaluations.

Everything here is a pure function of a :class:`~bellman.experiments.cartpole.CartPoleResult`
(or of plain per-seed lists), so the renderer only formats: per seed the first training
episode reaching the bar and the episode from which it keeps it (:func:`first_reaching`,
:func:`keeping_from`), learning curves summarised over *all* seeds (:func:`curves`: a seed
that stopped training keeps, in every later episode, the mean of its last ``window``
episodes), and collapses (:func:`collapses`): a seed *collapses* when, after the mean of its
last ``window`` training episodes has reached the bar, that mean later falls to at most half
of the highest value it had reached.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from bellman.envs.cartpole import MAX_EPISODE_STEPS
from bellman.experiments.cartpole import SOLVED_WINDOW, CartPoleResult, solve_quantile
from bellman.validation import as_int

#: A collapse: the trailing mean falls to at most this fraction of its running peak.
COLLAPSE_FRACTION = 0.5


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
    if below.size and below[-1] == len(frames) - 1:
        return None
    return int(below[-1]) + 2 if below.size else 1


def trailing_mean(frames: Any, window: int = SOLVED_WINDOW) -> np.ndarray:
    """``m[k]`` = mean of episodes ``k - window + 1 .. k`` (0-based; fewer at the start).

    >>> trailing_mean([2, 4, 6, 8], 2).tolist()
    [2.0, 3.0, 5.0, 7.0]
    """
    x = np.asarray(frames, dtype=float)
    c = np.concatenate([[0.0], np.cumsum(x)])
    k = np.arange(1, x.size + 1)
    lo = np.maximum(0, k - window)
    return (c[k] - c[lo]) / (k - lo)


def curves(frames: Sequence[Any], budget: int, window: int = SOLVED_WINDOW) -> dict[str, Any]:
    """Per training episode 1..``budget``, statistics over every seed (no survivorship).

    A seed that stopped training before ``budget`` episodes counts, in each later episode,
    with the mean of its last ``window`` episodes (its frames and its trailing mean both).
    Returns ``frames_{median,q1,q3}`` (frames per episode), ``trailing_{median,q1,q3}`` (the
    trailing ``window``-episode mean), ``n_training`` (seeds still training) and ``window``.
    """
    budget = as_int(budget, "budget", minimum=1)
    raw = np.empty((len(frames), budget))
    trail = np.empty((len(frames), budget))
    training = np.zeros(budget, dtype=np.int64)
    for i, f in enumerate(frames):
        f = np.asarray(f, dtype=float)[:budget]
        m = trailing_mean(f, window)
        raw[i, : f.size], trail[i, : f.size] = f, m
        raw[i, f.size :] = trail[i, f.size :] = m[-1]
        training[: f.size] += 1
    out: dict[str, Any] = {"window": window, "n_training": training.tolist()}
    for name, data in (("frames", raw), ("trailing", trail)):
        q1, med, q3 = np.percentile(data, [25, 50, 75], axis=0)
        out |= {
            f"{name}_median": med.tolist(),
            f"{name}_q1": q1.tolist(),
            f"{name}_q3": q3.tolist(),
        }
    return out


def collapses(
    frames: Sequence[Any], seeds: Sequence[int], bar: int, window: int = SOLVED_WINDOW
) -> dict[str, Any]:
    """Which seeds collapse (see the module docstring), and how far.

    Only full windows count (episodes ``window`` on). Per seed: ``peak`` and ``trough`` of its
    deepest fall (the trailing mean ``trough`` at ``trough_episode``, 1-based, against the
    highest earlier value ``peak``, reached at ``peak_episode``), ``final`` (its last
    trailing mean) and ``collapsed``. Summary: ``n_collapsed``, ``collapsed_seeds``,
    ``largest`` (the collapsing seed of the largest ``peak - trough``, or None),
    ``n_recovered`` (collapsed seeds whose final trailing mean is back at ``bar`` or more).
    """
    per_seed = []
    for seed, f in zip(seeds, frames, strict=True):
        m = trailing_mean(f, window)[window - 1 :]
        if m.size == 0:
            per_seed.append({"seed": int(seed), "collapsed": False, "final": None})
            continue
        peak = np.maximum.accumulate(m)
        where = np.flatnonzero(peak >= bar)
        ratio = np.full(m.size, np.inf)
        ratio[where] = m[where] / peak[where]
        t = int(np.argmin(ratio))
        p = int(np.flatnonzero(m[: t + 1] == peak[t])[0])
        per_seed.append(
            {
                "seed": int(seed),
                "collapsed": bool(ratio[t] <= COLLAPSE_FRACTION),
                "peak": float(peak[t]),
                "peak_episode": p + window,
                "trough": float(m[t]),
                "trough_episode": t + window,
                "final": float(m[-1]),
            }
        )
    hit = [s for s in per_seed if s["collapsed"]]
    largest = max(hit, key=lambda s: (s["peak"] - s["trough"], -s["seed"])) if hit else None
    return {
        "fraction": COLLAPSE_FRACTION,
        "window": window,
        "per_seed": per_seed,
        "n_collapsed": len(hit),
        "collapsed_seeds": [s["seed"] for s in hit],
        "largest": largest,
        "n_recovered": sum(s["final"] >= bar for s in hit),
    }


def run_stats(res: CartPoleResult, bar: int) -> dict[str, Any]:
    """Everything the report prints about one run (beyond ``CartPoleResult.summary``).

    Per seed: the first episode reaching ``bar`` frames and the episode from which it keeps
    them; their medians over seeds (a seed that never does counts as beyond the budget);
    how many seeds' greedy policies last at least ``bar`` frames, and all of CartPole-v1's
    500, in every evaluation episode; the collapses (:func:`collapses`) and how many collapsed
    seeds' greedy policies still meet the bar.
    """
    first = [first_reaching(s.frames, bar) for s in res.seeds]
    keep = [keeping_from(s.frames, bar) for s in res.seeds]
    ev = np.asarray([s.eval_frames for s in res.seeds]).reshape(len(res.seeds), -1)
    mins = ev.min(axis=1) if ev.size else np.zeros(len(res.seeds), dtype=np.int64)
    seeds = [int(s.seed) for s in res.seeds]
    fall = collapses([s.frames for s in res.seeds], seeds, bar)
    meets = dict(zip(seeds, (mins >= bar).tolist(), strict=True))
    return {
        "first_reaching_bar": first,
        "keeping_bar_from": keep,
        "first_reaching_bar_median": solve_quantile(first, 0.5),
        "first_reaching_bar_worst": max(first) if None not in first else None,
        "n_reaching_bar": sum(f is not None for f in first),
        "keeping_bar_from_median": solve_quantile(keep, 0.5),
        "n_keeping_bar": sum(k is not None for k in keep),
        "seeds_meeting_bar": int((mins >= bar).sum()),
        "seeds_all_500": int((mins >= MAX_EPISODE_STEPS).sum()),
        "every_seed_meets_bar": bool((mins >= bar).all()),
        "failing_seeds": [s for s, m in zip(seeds, mins, strict=True) if m < bar],
        "eval_min": int(ev.min()) if ev.size else None,
        "eval_median_of_seed_means": float(np.median(ev.mean(axis=1))) if ev.size else None,
        "eval_mean": float(ev.mean()) if ev.size else None,
        "n_seeds": len(seeds),
        "training_steps": int(sum(int(s.frames.sum()) for s in res.seeds)),
        "training_episodes": int(sum(len(s.frames) for s in res.seeds)),
        "collapses": fall,
        "n_collapsed_meeting_bar": sum(meets[s] for s in fall["collapsed_seeds"]),
    }


def ratio(before: float | None, after: float | None) -> float | None:
    """``before / after`` (how many times fewer), None when either is beyond the budget."""
    if before is None or after is None or after == 0:
        return None
    return float(before) / float(after)


def path_rows(path: Sequence[tuple[str, str, CartPoleResult]], bar: int) -> dict[str, Any]:
    """The path's rows and, for each step, what it changed in the main statistics."""
    rows: list[dict[str, Any]] = []
    for key, what, res in path:
        st, sm = run_stats(res, bar), res.summary()
        row = {
            "key": key,
            "what": what,
            "hyperparameters": res.config.to_dict(),
            "summary": sm,
            "stats": st,
            "episodes_to_solve": res.episodes_to_solve,
        }
        if rows:
            prev = rows[-1]
            row["change"] = {
                "seeds_meeting_bar": st["seeds_meeting_bar"] - prev["stats"]["seeds_meeting_bar"],
                "seeds_all_500": st["seeds_all_500"] - prev["stats"]["seeds_all_500"],
                "n_solved": sm["n_solved"] - prev["summary"]["n_solved"],
                "solve_median_ratio": ratio(
                    prev["summary"]["episodes_median"], sm["episodes_median"]
                ),
                "steps_median_ratio": ratio(prev["summary"]["steps_median"], sm["steps_median"]),
                "first_reaching_bar_median_ratio": ratio(
                    prev["stats"]["first_reaching_bar_median"], st["first_reaching_bar_median"]
                ),
            }
        rows.append(row)
    return {"order": [r["key"] for r in rows], "rows": rows}


__all__ = [
    "COLLAPSE_FRACTION",
    "collapses",
    "curves",
    "first_reaching",
    "keeping_from",
    "path_rows",
    "ratio",
    "run_stats",
    "trailing_mean",
]
