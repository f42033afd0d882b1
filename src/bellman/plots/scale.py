"""Cost against the number of states: the appendix figure of planning at scale.

:func:`plot_scale_costs` draws, on log-log axes, deterministic cost measures of the dense
solve, the sparse solve and value iteration (see :mod:`bellman.experiments.scale`): the
arithmetic work on one axes and the numbers stored on the other. A measure computed from a
formula at a size where the method was not run is drawn dashed, with open markers.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes

_STYLE = {
    "dense": {"color": "tab:red", "marker": "s", "label": "dense LU solve"},
    "splu": {"color": "tab:blue", "marker": "o", "label": "sparse LU solve"},
    "gmres": {"color": "tab:purple", "marker": "^", "label": "GMRES"},
    "vi": {"color": "tab:green", "marker": "D", "label": "value iteration"},
}


def _curve(
    ax: Axes, x: np.ndarray, y: np.ndarray, run: np.ndarray, key: str, suffix: str = ""
) -> None:
    st = _STYLE[key]
    label = st["label"] + suffix
    if np.any(run):
        ax.plot(x[run], y[run], color=st["color"], marker=st["marker"], ms=4, label=label)
    if np.any(~run):
        # Join the extrapolation to the last measured point, dashed, open markers.
        first = int(np.flatnonzero(~run)[0])
        lo = max(first - 1, 0)
        ax.plot(
            x[lo:],
            y[lo:],
            color=st["color"],
            ls="--",
            marker=st["marker"],
            ms=4,
            mfc="none",
            # One legend entry per method; the caption says what dashed means.
            label="_nolegend_" if np.any(run) else label,
        )


def plot_scale_costs(
    ax_work: Axes,
    ax_storage: Axes,
    rows: list[dict[str, Any]],
    exponents: dict[str, float | None] | None = None,
) -> None:
    """Draw work and storage against the number of states from the study's ``rows``.

    Parameters
    ----------
    ax_work
        Axes for arithmetic work, in multiply-adds: dense LU ``~ S^3 / 3``, sparse LU
        (from its factors), GMRES ``matvecs * nnz(A)``, value iteration ``sweeps * S * A``.
    ax_storage
        Axes for numbers stored: dense ``S^2``, sparse LU ``nnz(L) + nnz(U)``, value
        iteration ``2 S A + 2 S``.
    rows
        One dict per grid size, as returned by :func:`bellman.experiments.scale.run`.
    exponents
        Optional fitted growth exponents by measure (the study's ``growth_exponents``),
        shown in the legend as ``~ S^p``.
    """
    exponents = exponents or {}
    s = np.array([r["states"] for r in rows], dtype=float)
    dense_run = np.array([bool(r["dense_run"]) for r in rows])
    everywhere = np.ones(s.size, dtype=bool)

    def draw(ax: Axes, key: str, measure: str) -> None:
        have = np.array([measure in r for r in rows])
        y = np.array([float(r[measure]) for r in rows if measure in r])
        run = dense_run[have] if key == "dense" else everywhere[have]
        p = exponents.get(measure)
        suffix = "" if p is None else f", $\\sim S^{{{p:.2f}}}$"
        _curve(ax, s[have], y, run, key, suffix)

    for key, measure in (
        ("dense", "dense_work"),
        ("splu", "splu_work"),
        ("gmres", "gmres_work"),
        ("vi", "vi_work"),
    ):
        draw(ax_work, key, measure)
    for key, measure in (
        ("dense", "dense_storage"),
        ("splu", "splu_factor_nnz"),
        ("vi", "vi_storage"),
    ):
        draw(ax_storage, key, measure)
    for ax, title, ylabel in (
        (ax_work, "arithmetic work", "multiply-adds"),
        (ax_storage, "storage", "numbers stored"),
    ):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("number of states $S = N^2$")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, which="major", alpha=0.3)
        # Below the axes: the curves fill the plot from corner to corner.
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.24), ncol=1, frameon=False)
