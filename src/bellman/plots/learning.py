"""Learning curves of Q7: the chain's error, CartPole's frames per episode over seeds.

Every function draws onto a given matplotlib ``Axes`` from arrays and computes nothing that
the report quotes; the numbers, the curves' medians and quartiles included, come from
results.json.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes


def plot_q_error(
    ax: Axes,
    errors: Any,
    *,
    label: str | None = None,
    color: str = "tab:blue",
    floor: float = 1e-12,
) -> Axes:
    """``||Q_k - q*||_inf`` against episode ``k`` (1-based) on a log scale.

    Values below ``floor`` (round-off once converged) are not drawn.
    """
    e = np.asarray(errors, dtype=float)
    if e.ndim != 1 or e.size == 0 or not np.all(np.isfinite(e)):
        raise ValueError(f"errors must be a non-empty 1-D array of finite numbers, got {e.shape}")
    k = np.arange(1, e.size + 1)
    shown = e > floor
    ax.semilogy(k[shown], e[shown], "-", color=color, lw=1.4, label=label)
    ax.set_xlabel("episode")
    ax.set_ylabel(r"$\|Q - q^*\|_\infty$")
    ax.grid(True, which="major", alpha=0.3)
    return ax


def plot_q_bars(
    ax: Axes,
    q_star: Any,
    q_learned: Any,
    states: Sequence[str],
    actions: Sequence[str],
    *,
    extra: Any = None,
    extra_label: str = "",
) -> Axes:
    """Grouped bars of ``q*`` (outlined) and learned ``Q`` (filled) per state and action."""
    qs, ql = np.asarray(q_star, dtype=float), np.asarray(q_learned, dtype=float)
    if qs.shape != ql.shape or qs.shape != (len(states), len(actions)):
        raise ValueError(
            f"q_star and q_learned must both be {(len(states), len(actions))}, got "
            f"{qs.shape} and {ql.shape}"
        )
    n_s, n_a = qs.shape
    n_series = 2 if extra is None else 3
    width = 0.8 / (n_a * n_series)
    colors = ["tab:orange", "tab:blue"]
    x = np.arange(n_s)
    for a in range(n_a):
        base = x - 0.4 + a * n_series * width + width / 2
        ax.bar(
            base,
            qs[:, a],
            width,
            facecolor="none",
            edgecolor=colors[a],
            lw=1.2,
            label=f"$q^*$({actions[a]})",
        )
        ax.bar(
            base + width, ql[:, a], width, color=colors[a], alpha=0.8, label=f"$Q$({actions[a]})"
        )
        if extra is not None:
            ex = np.asarray(extra, dtype=float)
            ax.bar(
                base + 2 * width,
                ex[:, a],
                width,
                color=colors[a],
                alpha=0.35,
                hatch="//",
                label=f"{extra_label} ({actions[a]})",
            )
    ax.set_xticks(x, list(states))
    ax.set_ylabel("action value")
    ax.grid(True, axis="y", alpha=0.3)
    return ax


def plot_curves(
    ax: Axes,
    curves: dict[str, Any],
    *,
    frames: Sequence[Any] | None = None,
    color: str = "tab:blue",
    label: str = "",
    kind: str = "frames",
    threshold: float | None = 200.0,
    solved: float | None = 475.0,
    seed_alpha: float = 0.04,
) -> Axes:
    """A run's learning curve over its seeds, from precomputed statistics.

    Parameters
    ----------
    ax
        Axes to draw on.
    curves
        :func:`bellman.experiments.cartpole_stats.curves` of the run: per episode the median
        and quartiles over every seed of ``kind`` (``"frames"`` per episode or the
        ``"trailing"`` mean), drawn as a line in a band; the median trailing mean is drawn
        dashed beside the frames.
    frames
        Optional per-seed frames, each seed drawn as a faint grey line.
    color, label
        Presentation of this run.
    threshold
        The assignment's bar (200 frames), a dashed black line; None to omit.
    solved
        CartPole-v1's solved bar (475, mean over the window), dotted; None to omit.
    seed_alpha
        Opacity of the individual seeds.
    """
    if kind not in ("frames", "trailing"):
        raise ValueError(f"kind must be 'frames' or 'trailing', got {kind!r}")
    med = np.asarray(curves[f"{kind}_median"], dtype=float)
    k = np.arange(1, med.size + 1)
    if frames is not None:
        for row in frames:
            ax.plot(np.arange(1, len(row) + 1), row, "-", color="0.45", lw=0.3, alpha=seed_alpha)
    q1 = np.asarray(curves[f"{kind}_q1"], dtype=float)
    q3 = np.asarray(curves[f"{kind}_q3"], dtype=float)
    what = "frames" if kind == "frames" else f"trailing {curves['window']}-episode mean"
    ax.fill_between(k, q1, q3, color=color, alpha=0.25, lw=0, label=f"{label} {what}, quartiles")
    ax.plot(k, med, "-", color=color, lw=1.4, label=f"{label} {what}, median")
    if kind == "frames":
        ax.plot(
            k,
            curves["trailing_median"],
            "--",
            color="black",
            lw=1.0,
            label=f"median of the trailing {curves['window']}-episode mean",
        )
    if threshold is not None:
        ax.axhline(threshold, color="black", ls="--", lw=0.9)
        ax.annotate(
            f"{threshold:g} frames",
            (k[-1], threshold),
            xytext=(-4, 3),
            textcoords="offset points",
            ha="right",
            va="bottom",
            fontsize=7,
        )
    if solved is not None:
        ax.axhline(solved, color="gray", ls=":", lw=0.9)
    ax.set_xlabel("training episode")
    ax.set_ylabel("frames per episode")
    ax.set_xlim(1, k[-1])
    ax.set_ylim(0, 520)
    ax.grid(True, alpha=0.3)
    return ax


def plot_solve_distribution(
    ax: Axes,
    values: Sequence[Sequence[Any]],
    labels: Sequence[str],
    *,
    budget: Sequence[int] | None = None,
    xlabel: str = "episodes to solve",
) -> Axes:
    """One row of dots per configuration (one dot per seed) with its median marked.

    ``None`` entries (not solved within the training budget) are drawn as crosses at the
    budget of their row, given by ``budget``. The median counts them as beyond the budget, so
    a row where half or more of the seeds do not solve has no median bar.
    """
    for i, (vals, _) in enumerate(zip(values, labels, strict=True)):
        got = np.asarray([v for v in vals if v is not None], dtype=float)
        n_fail = sum(v is None for v in vals)
        y = i + np.linspace(-0.18, 0.18, max(len(vals), 1))[: got.size]
        ax.plot(np.sort(got), y, "o", ms=3.5, color=f"C{i}", alpha=0.8)
        med = float(np.median([np.inf if v is None else float(v) for v in vals]))
        if np.isfinite(med):
            ax.plot([med] * 2, [i - 0.3, i + 0.3], "-", color="black", lw=1.5)
        if n_fail and budget is not None:
            ax.plot([budget[i]] * n_fail, i + np.linspace(-0.18, 0.18, n_fail), "x", color=f"C{i}")
    ax.set_yticks(range(len(labels)), list(labels))
    ax.invert_yaxis()
    ax.set_xlabel(xlabel)
    ax.grid(True, axis="x", alpha=0.3)
    return ax


def plot_eval_strip(
    ax: Axes,
    eval_min_per_seed: Sequence[Sequence[float]],
    labels: Sequence[str],
    *,
    bar: float = 200.0,
) -> Axes:
    """One row per setup: each seed's shortest greedy evaluation episode, as a dot."""
    if len(eval_min_per_seed) != len(labels):
        raise ValueError("one row of per-seed minima per label")
    for i, mins in enumerate(eval_min_per_seed):
        m = np.asarray(mins, dtype=float)
        y = i + np.linspace(-0.25, 0.25, max(m.size, 1))[: m.size]
        ax.plot(m, y, "o", ms=2.5, color=f"C{i}", alpha=0.7)
    ax.axvline(bar, color="black", ls="--", lw=0.9)
    ax.set_yticks(range(len(labels)), list(labels))
    ax.invert_yaxis()
    ax.set_xlim(0, 520)
    ax.set_xlabel("shortest greedy evaluation episode of a seed (frames)")
    ax.grid(True, axis="x", alpha=0.3)
    return ax
