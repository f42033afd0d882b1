"""Q6's renderer reads every table of numbers through the checked lookup.

Before, the renderer turned each table into a float array with ``np.asarray(..., dtype=float)``,
which reads a string ``"1.5"`` as 1.5, ``true`` as 1.0 and ``null`` as NaN: a malformed
``results.json`` was typeset (or failed later, on a NaN, without naming its key). Now each
table is read with :func:`bellman.reporting.results.lookup` and its expected shape (a 5 x 5
board: Figure 2 of the assignment; q* has 25 cells x 4 actions), so such a file is refused with
the file and the key named. The expected messages are written from ``lookup``'s documented
format, not copied from a run.
"""

from __future__ import annotations

import copy

import pytest

import test_q6_render_sample3_kills as _base
from bellman.reporting.results import view
from bellman.reporting.sections import q6
from helpers import refuses_read, spoil

fragment = _base.fragment  # the study's fragment, computed once, as plain JSON

GRID = "an array of shape (5, 5) of finite numbers"
SERIES = "an array of dimension 1 of finite numbers"
# Every table Q6 reads: its path under "gridworld", the entry spoiled, what it must be.
TABLES = [
    (("v_star",), (2, 3), GRID),
    (("v_star_enter",), (4, 0), GRID),
    (("q_star",), (7, 1), "an array of shape (25, 4) of finite numbers"),
    (("closed_forms", "in", "v_star"), (0, 4), GRID),
    (("closed_forms", "enter", "v_star"), (1, 2), GRID),
    (("closed_forms", "in", "value_via", "A"), (0, 4), GRID),
    (("closed_forms", "in", "value_via", "B"), (3, 3), GRID),
    (("closed_forms", "enter", "value_via", "A"), (2, 2), GRID),
    (("closed_forms", "enter", "value_via", "B"), (4, 4), GRID),
    (("closed_forms", "in", "steps_to", "A"), (1, 1), GRID),
    (("vi_errors_by_gamma", "0.9"), (1,), SERIES),
    (("vi_residuals_by_gamma", "0.5"), (0,), SERIES),
]
BAD = [None, True, "1.5"]  # JSON's null, true, and a number written as a string


def _node(g: dict, path: tuple[str, ...]):
    for part in path:
        g = g[part]
    return g


def _key(path: tuple[str, ...]) -> str:
    return ".".join(("gridworld", *path))


def test_q6_fragment_has_every_table_listed(fragment):
    # The keys above are those of today's study (so the cases below spoil real tables).
    for path, at, _ in TABLES:
        node = _node(fragment, path)
        for i in at:
            node = node[i]
        assert isinstance(node, int | float) and not isinstance(node, bool)


@pytest.mark.parametrize("bad", BAD, ids=["null", "true", "string"])
@pytest.mark.parametrize("path, at, expected", TABLES, ids=[".".join(t[0]) for t in TABLES])
def test_q6_refuses_a_table_entry_that_is_no_number(fragment, path, at, expected, bad):
    g = copy.deepcopy(fragment)
    spoil(g, path, at, bad)
    refuses_read(q6.render, {"gridworld": g}, _key(path), expected)


@pytest.mark.parametrize("path, at, expected", TABLES, ids=[".".join(t[0]) for t in TABLES])
def test_q6_refuses_a_table_of_the_wrong_shape(fragment, path, at, expected):
    # One row fewer: a 4 x 5 board, 24 rows of q*, or a series one shorter... A series of any
    # length is accepted, so for it a second dimension is the wrong shape.
    g = copy.deepcopy(fragment)
    parent = _node(g, path[:-1])
    table = parent[path[-1]]
    if expected == SERIES:
        parent[path[-1]] = [[x] for x in table]
        got = f"shape ({len(table)}, 1)"
    else:
        parent[path[-1]] = table[:-1]
        got = f"shape ({len(table) - 1}, {len(table[0])})"
    refuses_read(q6.render, {"gridworld": g}, _key(path), expected, got)


def test_q6_renders_the_untouched_fragment(fragment):
    # The control: the same reads accept the study's own tables.
    out = q6.render(view({"gridworld": copy.deepcopy(fragment)}, "results.json"))
    assert "q6_macros.tex" in out and "q6_closed_forms_table.tex" in out
