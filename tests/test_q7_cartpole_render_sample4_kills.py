"""Q7 CartPole renderer: survivors of a fourth random mutation sample.

The label of the hyperparameter table's bins row and the text of the "ours is not the fastest
cell" word. Each test calls the renderer itself, on the hand-worked fixtures of
``test_q7_render.py`` and ``test_q7_cartpole_render_sample_kills.py``.
"""

from __future__ import annotations

from bellman.reporting.sections import q7_cartpole
from helpers import parse_macros
from test_q7_cartpole_render_sample_kills import _results, _row
from test_q7_render import _fixture


def test_hyper_table_first_row_is_the_bins_row():
    # The table's first row names the four discretized coordinates, in the order of the
    # observation (x, x-dot, theta, theta-dot); one cell per column follows it.
    table = q7_cartpole.render(_results())["q7_hyper_table.tex"]
    label = r"bins ($x\times\dot x\times\theta\times\dot\theta$)"
    row = _row(table, label)
    n_cols = _row(table, "mirrored updates").count(" & ")
    assert row.count(" & ") == n_cols
    assert all(cell.startswith("$") for cell in row.removesuffix(r" \\").split(" & ")[1:])


def test_sensitivity_ours_not_fastest_word_is_lower_case_text():
    # In the fixture of test_q7_render, the fastest cell of the mirrored grid (median 105.0)
    # is not our bins' row, so the sentence reads "is not the fastest cell of the grid".
    m = parse_macros(q7_cartpole.render(_fixture())["q7_cartpole_macros.tex"])
    assert m["QSevenSensMirrorOursBest"] == "is not the fastest cell of the grid"
