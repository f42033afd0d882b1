"""The gridworld drawings: values and arrows where the data put them, trajectories' jumps."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from bellman.envs.gridworld import Gridworld
from bellman.plots.grid import plot_trajectory, plot_value_grid, trajectory_waypoints


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def test_value_grid_writes_every_value_at_its_cell_and_one_arrow_per_optimal_action(ax):
    world, values = Gridworld(), np.arange(25.0).reshape(5, 5) / 3
    policy = np.zeros((25, 4), dtype=bool)
    policy[:, 0], policy[7, 2] = True, True  # north everywhere, east as well at (1, 2)
    plot_value_grid(ax, values, world, policy=policy, digits=2, colorbar=False)
    texts = {t.get_text(): t.get_position() for t in ax.texts}
    for (r, c), v in np.ndenumerate(values):
        x, y = texts[f"{v:.2f}"]
        assert (round(x), round(y)) == (c, r)
    assert {k for k in texts if k and not k[0].isdigit()} == {"A", "A'", "B", "B'"}
    arrows = [t for t in ax.texts if t.get_text() == ""]
    assert len(arrows) == 26
    assert np.allclose(ax.images[0].get_array(), values)


def test_trajectory_drawing_shows_the_rewarded_cell_and_dashes_jumps(ax):
    # Alternate reading: north from (1, 3) enters B and lands in B' = (2, 3); the drawing goes
    # through B. Main reading: the step out of A is the jump itself.
    points, jumps = trajectory_waypoints(
        Gridworld(interpretation="enter"), [[1, 3], [2, 3], [1, 3]], [5.0, 0.0]
    )
    assert (points, jumps) == ([(1, 3), (0, 3), (2, 3), (1, 3)], [False, True, False])
    points, jumps = trajectory_waypoints(Gridworld(), [[0, 1], [4, 1], [3, 1]], [10.0, 0.0])
    assert (points, jumps) == ([(0, 1), (4, 1), (3, 1)], [True, False])
    plot_trajectory(ax, points, jumps=jumps)
    styles = [a.arrow_patch.get_linestyle() for a in ax.texts]
    assert len(styles) == 2 and styles[0] != styles[1]
    with pytest.raises(ValueError, match="jumps.*one flag per step"):
        plot_trajectory(ax, points, jumps=[True])
    with pytest.raises(ValueError, match="cells.*pairs"):
        plot_trajectory(ax, [1, 2, 3])
