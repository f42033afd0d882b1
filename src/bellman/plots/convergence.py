"""Convergence plots: the error of an iteration against the bound the report proves.

:func:`plot_error_bound` draws ``||V_t - V*||_inf`` and the Q5 bound
``gamma^t ||V_0 - V*||_inf`` on a log scale, so the bound is a straight line of slope
``log gamma`` and the error must stay on or below it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes


def plot_error_bound(
    ax: Axes,
    errors: Any,
    gamma: float,
    *,
    residuals: Any = None,
    tol: float | None = None,
    color: str = "tab:blue",
    label: str | None = None,
    floor: float = 1e-13,
) -> Axes:
    """Draw ``errors[t] = ||V_t - V*||_inf`` over the Q5 bound ``gamma^t errors[0]``.

    The bound is a broad grey band under the error curve (here they can coincide exactly);
    optionally the a-posteriori estimate ``gamma / (1 - gamma) ||V_t - V_{t-1}||_inf`` that
    the stopping rule compares with ``tol`` (dotted), and ``tol`` itself (thin horizontal).

    Parameters
    ----------
    ax
        Axes to draw on (set to a log ``y`` scale).
    errors
        ``(T + 1,)`` sup-norm errors for ``t = 0 .. T``.
    gamma
        Discount of the run; the bound's slope.
    residuals
        Optional ``(T,)`` residuals ``||V_t - V_{t-1}||_inf`` for ``t = 1 .. T``.
    tol
        Optional tolerance of the stopping rule.
    color, label
        Presentation; with a ``label`` every curve gets a legend entry.
    floor
        Values below this (floating-point round-off once converged) are not drawn, so the log
        axis is not stretched by zeros.

    Returns
    -------
    Axes
        ``ax``.
    """
    e = np.asarray(errors, dtype=float)
    if e.ndim != 1 or e.size == 0 or not np.all(np.isfinite(e)) or np.any(e < 0):
        raise ValueError(
            f"errors must be a non-empty 1-D array of finite non-negative numbers, got shape "
            f"{e.shape}"
        )
    t = np.arange(e.size)
    bound = e[0] * float(gamma) ** t
    legend = label is not None
    ax.semilogy(
        t[bound > floor],
        bound[bound > floor],
        "-",
        color="0.55",
        lw=5.0,
        alpha=0.45,
        solid_capstyle="butt",
        label=r"bound $\gamma^t\,\|V_0 - V^*\|_\infty$" if legend else None,
    )
    shown = e > floor
    ax.semilogy(t[shown], e[shown], "-", color=color, lw=1.3, label=label)
    if residuals is not None:
        res = np.asarray(residuals, dtype=float)
        if res.shape != (e.size - 1,):
            raise ValueError(f"residuals must have shape ({e.size - 1},), got {res.shape}")
        est = float(gamma) / (1.0 - float(gamma)) * res
        keep = est > floor
        ax.semilogy(
            t[1:][keep],
            est[keep],
            ":",
            color="black",
            lw=1.1,
            label=r"$\frac{\gamma}{1-\gamma}\|V_t - V_{t-1}\|_\infty$" if legend else None,
        )
    if tol is not None:
        ax.axhline(tol, color="tab:red", lw=0.8, label="tol" if legend else None)
    ax.set_xlabel("iteration $t$")
    ax.grid(True, which="major", alpha=0.3)
    return ax
