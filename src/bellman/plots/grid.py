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
                offset = 0.3 if policy is not None else 0.0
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
        # Filled heads sized in points (legible once the figure is scaled into the report);
        # length in cell units, from the cell's centre (raised above the value when shown).
        head = max(4.0, 9.0 * 5.0 / n)
        length = 0.3 if show_values else 0.4
        for s in range(n * n):
            r, c = divmod(s, n)
            for a, (dr, dc) in enumerate(MOVES):
                if mask[s, a]:
                    y0 = r - (0.12 if show_values else 0.0)
                    ax.annotate(
                        "",
                        xy=(c + length * dc, y0 + length * dr),
                        xytext=(c, y0),
                        arrowprops={
                            "arrowstyle": "-|>",
                            "mutation_scale": head,
                            "lw": 1.1,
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
    ax: Axes,
    cells: Sequence[Sequence[int]],
    *,
    color: str = "tab:blue",
    label: str | None = None,
    jumps: Sequence[bool] | None = None,
) -> Axes:
    """Overlay a trajectory ``[[r, c], ...]`` on a grid drawn by :func:`plot_value_grid`.

    Jumps (A -> A', B -> B') are drawn dashed; ordinary moves solid. Without ``jumps`` a step
    counts as a jump when it is not between neighbouring cells; pass ``jumps`` (one flag per
    step, e.g. ``reward > 0``) where a jump can land next door (the alternate reading: moving
    from (1, 3) into B lands in B' = (2, 3)).
    """
    pts = np.asarray(cells, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"cells must be a list of [row, col] pairs, got shape {pts.shape}")
    if jumps is not None and len(jumps) != len(pts) - 1:
        raise ValueError(f"jumps must have one flag per step ({len(pts) - 1}), got {len(jumps)}")
    ax.plot(pts[0, 1], pts[0, 0], "o", color=color, markersize=6, label=label)
    for k, ((r0, c0), (r1, c1)) in enumerate(zip(pts[:-1], pts[1:], strict=True)):
        jump = bool(jumps[k]) if jumps is not None else abs(r1 - r0) + abs(c1 - c0) > 1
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


def trajectory_waypoints(
    world: Gridworld, cells: Sequence[Sequence[int]], rewards: Sequence[float]
) -> tuple[list[tuple[int, int]], list[bool]]:
    """Points and jump flags that draw a trajectory faithfully for either reading.

    Main reading: the step out of A (B) is the jump to A' (B'). Alternate reading: the move
    INTO A lands in A'; it is drawn as the move to A (solid) followed by the jump A -> A'
    (dashed), so the rewarded cell is visible. Feed the result to :func:`plot_trajectory`.
    """
    if len(rewards) != len(cells) - 1:
        raise ValueError(f"need one reward per step ({len(cells) - 1}), got {len(rewards)}")
    special = {
        (tuple(world.a_prime), float(world.reward_a)): tuple(world.a),
        (tuple(world.b_prime), float(world.reward_b)): tuple(world.b),
    }
    points = [tuple(int(x) for x in cells[0])]
    jumps: list[bool] = []
    for nxt, reward in zip(cells[1:], rewards, strict=True):
        nxt = tuple(int(x) for x in nxt)
        via = special.get((nxt, float(reward)))
        if via is None:
            points.append(nxt)
            jumps.append(False)
        elif world.interpretation == "enter":
            points += [via, nxt]
            jumps += [False, True]
        else:
            points.append(nxt)
            jumps.append(True)
    return points, jumps
