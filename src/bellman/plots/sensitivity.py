"""Q7's sensitivity heatmap: median episodes-to-solve over a grid of two hyperparameters.

Draws onto a given matplotlib ``Axes`` from the plain data of
:func:`bellman.experiments.cartpole_study.sensitivity_summary` (in results.json); computes nothing
that the report quotes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import Normalize
from matplotlib.patches import Rectangle


def plot_sensitivity(
    ax: Axes,
    median_episodes: Any,
    n_solved: Any,
    n_seeds: int,
    row_labels: Sequence[str],
    col_labels: Sequence[str],
    *,
    row_title: str = "bins",
    col_title: str = r"$\alpha$",
    cmap: str = "viridis_r",
    colorbar: bool = True,
) -> Axes:
    """Heatmap of median episodes-to-solve, each cell annotated ``median`` over ``solved/seeds``.

    A cell whose median is ``None`` (half or more of its seeds unsolved within the budget) is
    drawn hatched grey and annotated "unsolved"; its solved count is still shown.

    Parameters
    ----------
    ax
        Where to draw.
    median_episodes
        ``[row][col]`` medians (floats, ``None`` for unsolved cells).
    n_solved
        ``[row][col]`` integers: seeds solved within the budget.
    n_seeds
        Seeds per cell.
    row_labels, col_labels
        Tick labels of the rows (e.g. bin counts) and columns (e.g. step-size schedules).
    """
    med = np.array(
        [[np.nan if v is None else float(v) for v in row] for row in median_episodes], dtype=float
    )
    solved = np.asarray(n_solved, dtype=int)
    if med.ndim != 2 or med.shape != solved.shape:
        raise ValueError(
            f"median_episodes and n_solved must be 2-D of one shape, got {med.shape} and "
            f"{solved.shape}"
        )
    if med.shape != (len(row_labels), len(col_labels)):
        raise ValueError(
            f"labels must match the grid {med.shape}, got {len(row_labels)} rows and "
            f"{len(col_labels)} columns"
        )
    finite = med[np.isfinite(med)]
    norm = Normalize(*(finite.min(), finite.max()) if finite.size else (0.0, 1.0))
    if finite.size and norm.vmin == norm.vmax:
        norm = Normalize(norm.vmin - 1.0, norm.vmax + 1.0)
    image = ax.imshow(np.ma.masked_invalid(med), cmap=cmap, norm=norm, aspect="auto")
    colormap = image.get_cmap()
    for (r, c), v in np.ndenumerate(med):
        count = f"{solved[r, c]}/{n_seeds}"
        if np.isfinite(v):
            shade = colormap(norm(v))
            light = 0.299 * shade[0] + 0.587 * shade[1] + 0.114 * shade[2] > 0.5
            ax.text(
                c,
                r,
                f"{v:g}\n{count}",
                ha="center",
                va="center",
                fontsize=8,
                color="black" if light else "white",
            )
        else:
            ax.add_patch(
                Rectangle(
                    (c - 0.5, r - 0.5), 1, 1, facecolor="0.85", edgecolor="0.5", hatch="//", lw=0.0
                )
            )
            ax.text(c, r, f"unsolved\n{count}", ha="center", va="center", fontsize=8, color="black")
    ax.set_xticks(range(len(col_labels)), list(col_labels))
    ax.set_yticks(range(len(row_labels)), list(row_labels))
    ax.set_xlabel(col_title)
    ax.set_ylabel(row_title)
    if colorbar:
        ax.figure.colorbar(image, ax=ax, label="median episodes to solve")
    return ax


__all__ = ["plot_sensitivity"]
