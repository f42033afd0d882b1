"""Q7's learning curves and sensitivity heatmap: drawn from the data they are given."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.experiments.cartpole_stats import curves
from bellman.plots.learning import plot_curves, plot_eval_strip
from bellman.plots.sensitivity import plot_sensitivity


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def test_q7_curves_draw_the_median_and_every_seed(ax):
    frames = [list(range(10, 160)), [500] * 120]  # the second seed stopped after 120 episodes
    data = curves(frames, budget=150, window=10)
    plot_curves(ax, data, frames=frames, label="run")
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert_array_equal(lines["run frames, median"].get_ydata(), data["frames_median"])
    assert_array_equal(lines["run frames, median"].get_xdata(), np.arange(1, 151))
    assert sum(len(line.get_xdata()) in (150, 120) for line in ax.get_lines()) >= 3
    with pytest.raises(ValueError, match="kind"):
        plot_curves(ax, data, kind="mean")


def test_q7_eval_strip_puts_each_seed_at_its_shortest_episode(ax):
    plot_eval_strip(ax, [[300, 120, 500]], ["a"], bar=200)
    assert_array_equal(ax.get_lines()[0].get_xdata(), [300, 120, 500])
    with pytest.raises(ValueError, match="label"):
        plot_eval_strip(ax, [[1], [2]], ["a"])


def test_q7_sensitivity_cells_show_their_median_or_unsolved(ax):
    plot_sensitivity(ax, [[12.5, None]], [[4, 1]], 4, ["row"], ["a", "b"], colorbar=False)
    assert sorted(t.get_text() for t in ax.texts) == ["12.5\n4/4", "unsolved\n1/4"]
    with pytest.raises(ValueError, match="one shape"):
        plot_sensitivity(ax, [[1.0, 2.0]], [[1]], 4, ["row"], ["a", "b"])
    with pytest.raises(ValueError, match="labels"):
        plot_sensitivity(ax, [[1.0]], [[1]], 4, ["r1", "r2"], ["a"])
