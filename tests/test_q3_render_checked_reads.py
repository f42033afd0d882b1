"""Q3's renderer reads every value table through the checked lookup (a 5 x 5 board).

``np.asarray(..., dtype=float)`` read a string ``"1.5"`` as 1.5, ``true`` as 1.0 and ``null`` as
NaN; the renderer now refuses such a ``results.json`` with the key named, in
:func:`bellman.reporting.results.lookup`'s documented words (the expected messages are
written from that format, not copied from a run).
"""

from __future__ import annotations

import copy

import pytest

import test_q3_render_sample_kills as _base
from bellman.reporting.sections import q3
from helpers import refuses_read, spoil

results = _base.results  # the study's output, computed once, as plain JSON

GRID = "an array of shape (5, 5) of finite numbers"
# Every value table Q3 reads (under "gridworld") and the entry spoiled.
TABLES = [
    (("v_uniform",), (0, 0)),
    (("v_up",), (4, 4)),
    (("v_star",), (2, 2)),
    (("v_uniform_enter",), (1, 3)),
    (("policy_comparison", "toward_a", "values"), (0, 1)),
    (("policy_comparison", "north", "values"), (0, 2)),
    (("policy_comparison", "greedy_uniform", "values"), (3, 0)),
    (("gamma_sweep", "0.5", "v_uniform"), (2, 4)),  # the smallest gamma's
    (("long_run", "uniform", "stationary"), (4, 1)),
]
IDS = [".".join(path) for path, _ in TABLES]


@pytest.mark.parametrize("bad", [None, True, "1.5"], ids=["null", "true", "string"])
@pytest.mark.parametrize("path, at", TABLES, ids=IDS)
def test_q3_refuses_a_value_table_entry_that_is_no_number(results, path, at, bad):
    spoilt = copy.deepcopy(results)
    spoil(spoilt["gridworld"], path, at, bad)
    refuses_read(q3.render, spoilt, ".".join(("gridworld", *path)), GRID)


@pytest.mark.parametrize("path, at", TABLES, ids=IDS)
def test_q3_refuses_a_value_table_of_the_wrong_shape(results, path, at):
    # One row fewer: a 4 x 5 board.
    spoilt = copy.deepcopy(results)
    parent = spoilt["gridworld"]
    for part in path[:-1]:
        parent = parent[part]
    parent[path[-1]] = parent[path[-1]][:-1]
    refuses_read(q3.render, spoilt, ".".join(("gridworld", *path)), GRID, "shape (4, 5)")
