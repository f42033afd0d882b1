"""Figures of the extra credit: RMS error against alpha, bias and variance against n and lambda.

Drawing only: every array comes from :mod:`bellman.experiments.random_walk`.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure


def plot_rms_vs_alpha(
    ax: Axes,
    alphas: Sequence[float],
    rms: np.ndarray,
    labels: Sequence[str],
    *,
    title: str | None = None,
    ylim: tuple[float, float] = (0.25, 0.55),
    ylabel: str = "average RMS error",
) -> Axes:
    """One curve per parameter (row of ``rms``) of the average RMS error against alpha.

    As in the textbook's Figures 7.2 and 12.3 the y-axis is clipped to ``ylim``: curves that
    leave it continue off the chart (their values are in results.json).
    """
    rms = np.asarray(rms, dtype=float)
    if rms.shape != (len(labels), len(alphas)):
        raise ValueError(
            f"rms must have shape (len(labels), len(alphas)) = {(len(labels), len(alphas))}, "
            f"got {rms.shape}"
        )
    colors = plt.cm.viridis(np.linspace(0.0, 0.92, len(labels)))
    for row, label, color in zip(rms, labels, colors, strict=True):
        ax.plot(alphas, row, marker=".", markersize=3, lw=1.2, color=color, label=label)
        best = int(np.argmin(row))
        ax.plot(alphas[best], row[best], "o", mfc="none", color=color, markersize=6)
    ax.set_xlim(0.0, max(alphas))
    ax.set_ylim(*ylim)
    ax.set_xlabel(r"step size $\alpha$")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if title:
        ax.set_title(title)
    return ax


def rms_figure(
    alphas: Sequence[float],
    rms: np.ndarray,
    labels: Sequence[str],
    title: str,
    ylim: tuple[float, float] = (0.25, 0.55),
    ylabel: str = "average RMS error",
) -> Figure:
    """A single-panel figure of :func:`plot_rms_vs_alpha`."""
    fig, ax = plt.subplots(figsize=(5.6, 3.4))
    plot_rms_vs_alpha(ax, alphas, rms, labels, title=title, ylim=ylim, ylabel=ylabel)
    fig.tight_layout()
    return fig


def bias_variance_figure(
    ns: Sequence[int],
    n_step: dict[str, dict[str, np.ndarray]],
    lambdas: Sequence[float],
    lambda_return: dict[str, dict[str, np.ndarray]],
    labels: dict[str, str],
) -> Figure:
    """Squared bias, variance and their sum (the MSE) against n (top) and lambda (bottom).

    ``n_step[name]`` and ``lambda_return[name]`` hold the state-averaged ``squared_bias``,
    ``variance`` and ``mse`` of the fixed estimate ``name`` (one line per estimate). The n
    axis is logarithmic; the lambda values are spaced evenly (they crowd near 1).
    """
    fig, axes = plt.subplots(2, 3, figsize=(7.2, 4.8), sharey="col")
    quantities = (("squared_bias", "squared bias"), ("variance", "variance"), ("mse", "MSE"))
    colors = dict(zip(labels, plt.cm.tab10(np.arange(len(labels))), strict=True))
    positions = np.arange(len(lambdas))
    rows = (
        (np.asarray(ns, dtype=float), n_step, r"$n$", r"$n$-step return $G^{(n)}_0$"),
        (positions, lambda_return, r"$\lambda$", r"$\lambda$-return $G^{\lambda}_0$"),
    )
    for row, (xs, data, xlabel, ylabel) in enumerate(rows):
        for col, (field, name) in enumerate(quantities):
            ax = axes[row, col]
            for est, label in labels.items():
                ax.plot(xs, data[est][field], marker=".", lw=1.2, color=colors[est], label=label)
            if row == 0:
                ax.set_xscale("log", base=2)
                ax.set_title(name)
            else:
                ax.set_xticks(positions, [f"{lam:g}" for lam in lambdas], rotation=90)
            ax.set_xlabel(xlabel)
            ax.grid(alpha=0.3)
        axes[row, 0].set_ylabel(ylabel)
    handles, names = axes[0, 0].get_legend_handles_labels()
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.94))
    fig.legend(handles, names, loc="upper center", ncol=len(names), frameon=False,
               title=r"fixed value estimate $V$", bbox_to_anchor=(0.5, 1.0))  # fmt: skip
    return fig
