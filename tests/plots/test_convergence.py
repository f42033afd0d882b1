"""The Q5 bound figure: the error, the bound gamma^t e_0, the estimate and the tolerance."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from bellman.plots.convergence import plot_error_bound


def test_error_bound_draws_each_curve_from_its_data_on_a_log_axis():
    fig, ax = plt.subplots()
    try:
        e = np.array([8.0, 4.0, 2.0, 1e-20])  # the last value is below the floor: not drawn
        plot_error_bound(ax, e, 0.5, residuals=[4.0, 2.0, 1.0], tol=0.3, label="error")
        bound, error, estimate, tol = ax.get_lines()
        assert ax.get_yscale() == "log"
        assert np.allclose(bound.get_ydata(), [8.0, 4.0, 2.0, 1.0])
        assert np.allclose(error.get_xdata(), [0, 1, 2]) and np.allclose(error.get_ydata(), e[:3])
        assert np.allclose(estimate.get_ydata(), [4.0, 2.0, 1.0])  # gamma / (1 - gamma) = 1
        assert np.allclose(tol.get_ydata(), 0.3)
        assert len(ax.get_legend_handles_labels()[1]) == 4
        for bad, match in (([], "errors"), ([1.0, -1.0], "errors"), ([np.nan], "errors")):
            with pytest.raises(ValueError, match=match):
                plot_error_bound(ax, bad, 0.5)
        with pytest.raises(ValueError, match="residuals.*shape"):
            plot_error_bound(ax, e, 0.5, residuals=[1.0])
    finally:
        plt.close(fig)
