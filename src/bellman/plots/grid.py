"""Value grids drawn like the homework's Figure 2: one square per cell, A, A', B, B' marked.

The grid is indexed ``[row][col]`` with row 0 at the top (north), as everywhere in the project.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from bellman.envs.gridworld import MOVES, Gridworld


def plot_value_grid(
    ax: Axes,
    values: np.ndarray,
    world: Gridworld,
    *,
    title: str | None = None,
    digits: int = 1,
    policy: np.ndarray | None = None,
    cmap: str = "RdYlGn",
    vmin: float | None = None,
    vmax: float | None = None,
    show_values: bool = True,
    colorbar: bool = True,
) -> Axes:
    """Draw ``values`` (``(n, n)`` or ``(n*n,)``) as a heatmap with the special cells marked.

    Parameters
    ----------
    ax
        Axes to draw on.
    values
        State values, ``[row][col]`` or flat in state order.
    world
        The gridworld (for its size and special cells).
    title, digits, cmap, vmin, vmax, show_values, colorbar
        Presentation.
    policy
        Optional ``(n*n, 4)`` boolean mask of optimal actions: each is drawn as an arrow
        from the cell's centre (several arrows where actions tie).
    """
    grid = np.asarray(values, dtype=float).reshape(world.size, world.size)
    n = world.size
    image = ax.imshow(grid, cmap=cmap, vmin=vmin, vmax=vmax, origin="upper")
    ax.set_xticks(range(n))
    ax.set_yticks(range(n))
    ax.set_xticks(np.arange(-0.5, n, 1), minor=True)
    ax.set_yticks(np.arange(-0.5, n, 1), minor=True)
    ax.grid(which="minor", color="black", linewidth=0.6)
    ax.tick_params(which="minor", length=0)
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    labels = {world.a: "A", world.a_prime: "A'", world.b: "B", world.b_prime: "B'"}
    small = n > 10
    for r in range(n):
        for c in range(n):
            if (r, c) in labels and not small:
                ax.text(
                    c - 0.42,
                    r - 0.42,
                    labels[(r, c)],
                    ha="left",
                    va="top",
                    fontsize=7,
                    fontweight="bold",
                    color="navy",
                )
            if show_values and not small:
                offset = 0.22 if policy is not None else 0.0
                ax.text(
                    c,
                    r + offset,
                    f"{grid[r, c]:.{digits}f}",
                    ha="center",
                    va="center",
                    fontsize=7 if policy is not None else 8,
                )
    if policy is not None:
        mask = np.asarray(policy, dtype=bool).reshape(n * n, len(MOVES))
        for s in range(n * n):
            r, c = divmod(s, n)
            for a, (dr, dc) in enumerate(MOVES):
                if mask[s, a]:
                    y0 = r - (0.08 if show_values else 0.0)
                    ax.annotate(
                        "",
                        xy=(c + 0.3 * dc, y0 + 0.3 * dr),
                        xytext=(c, y0),
                        arrowprops={
                            "arrowstyle": "->",
                            "lw": 0.9,
                            "color": "black",
                            "shrinkA": 0,
                            "shrinkB": 0,
                        },
                    )
    if title:
        ax.set_title(title)
    if colorbar:
        plt.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
    return ax


def plot_trajectory(
    ax: Axes, cells: Sequence[Sequence[int]], *, color: str = "tab:blue", label: str | None = None
) -> Axes:
    """Overlay a trajectory ``[[r, c], ...]`` on a grid drawn by :func:`plot_value_grid`.

    Jumps (A -> A', B -> B') are drawn dashed; ordinary moves solid.
    """
    pts = np.asarray(cells, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"cells must be a list of [row, col] pairs, got shape {pts.shape}")
    ax.plot(pts[0, 1], pts[0, 0], "o", color=color, markersize=6, label=label)
    for (r0, c0), (r1, c1) in zip(pts[:-1], pts[1:], strict=True):
        jump = abs(r1 - r0) + abs(c1 - c0) > 1
        ax.annotate(
            "",
            xy=(c1, r1),
            xytext=(c0, r0),
            arrowprops={
                "arrowstyle": "->",
                "lw": 1.4,
                "color": color,
                "linestyle": "--" if jump else "-",
                "shrinkA": 2,
                "shrinkB": 2,
                "connectionstyle": "arc3,rad=0.15" if jump else "arc3",
            },
        )
    return ax
