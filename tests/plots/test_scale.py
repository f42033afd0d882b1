"""The appendix's cost figure: log-log, one legend entry per method, extrapolations dashed."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from bellman.plots.scale import plot_scale_costs


def test_scale_costs_are_log_log_with_the_fitted_growth_in_the_legend():
    rows = [
        {"states": s, "dense_run": s <= 100, "dense_work": s**3, "splu_work": 8 * s**1.5,
         "vi_work": 900 * s, "dense_storage": s**2, "splu_factor_nnz": 7 * s,
         "vi_storage": 10 * s, **({"gmres_work": 300 * s} if s <= 400 else {})}
        for s in (25, 100, 400, 1600)
    ]  # fmt: skip
    fig, (work, storage) = plt.subplots(1, 2)
    try:
        plot_scale_costs(work, storage, rows, {"vi_work": 1.0, "splu_work": 1.5})
        for ax in (work, storage):
            assert (ax.get_xscale(), ax.get_yscale()) == ("log", "log") and ax.get_ylabel()
        labels = [t.get_text() for t in work.get_legend().get_texts()]
        assert len(labels) == 4 and any("value iteration" in x and "S^{1.00}" in x for x in labels)
        dense = [ln for ln in work.get_lines() if ln.get_color() == work.get_lines()[0].get_color()]
        assert [ln.get_linestyle() for ln in dense] == ["-", "--"]  # run, then from the formula
        assert np.allclose(dense[0].get_xdata(), [25, 100])
        assert len(storage.get_legend().get_texts()) == 3
    finally:
        plt.close(fig)
