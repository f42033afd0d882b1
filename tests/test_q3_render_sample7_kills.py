"""Q3's renderer: survivors of a seventh random mutation sample, covered class by class.

Two survivors: the claim "the worst cell is a corner" built its set of corners with (0, n-2) for
the top-right corner (0, n-1), unseen because the study's worst cell is (4,4); and a word choice
dropped the number it was judged on from the claims log, unseen because the log's tests
(``test_q3_render_sample3_kills.py``) check the ``require``-d claims only. So:

1. every cell of the board made the uniform policy's only worst cell: the claim holds, recording
   that cell, exactly at the four corners of the 5 x 5 board, and refuses every other cell (A
   and B excepted: there other claims about them are decided first);
2. every word choice of the section (``kind == "choose"``; none missing or extra) records its
   statement, verdict and the numbers it was judged on, recomputed from the fixture, both ways.

Each test renders in its own body; the study's output is computed once per module by the
fixture of ``test_q3_render_sample_kills.py``.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

import test_q3_render_sample_kills as _base
from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import q3

results = _base.results  # the fixture (a study run once per module)

# Figure 2 of the assignment: a 5 x 5 board, A = (0,1), B = (0,3).
N = 5
A, B = (0, 1), (0, 3)
CORNERS = [(0, 0), (0, N - 1), (N - 1, 0), (N - 1, N - 1)]
ATOL = 1e-9  # q3.SAME_VALUES_ATOL: "above the uniform policy" means by more than round-off
WORST = -3.0  # below every value of the uniform grid (its least is about -2)


def _record(out: dict[str, str]) -> dict[str, dict]:
    return {d["name"]: d for d in json.loads(out["claims_q3.json"])["claims"]}


def _made_worst(results: dict, cell: tuple[int, int]) -> dict:
    """The fixture with v_uniform at ``cell`` set to WORST, so that cell alone is the least.

    At a corner every other claim stays true: the best cell is still A, v(A) and v(B) are
    untouched, the top corners are no edge cell "below the top row", the bottom ones are such
    edge cells and only get further below their inward neighbours (3,1) and (3,3), no corner
    is any edge cell's inward neighbour (those lie in rows 1-3, columns 1-3), and the
    up-biased policy only gains where v_uniform is lowered.
    """
    r = copy.deepcopy(results)
    r["gridworld"]["v_uniform"][cell[0]][cell[1]] = WORST
    return r


def test_q3_board_has_the_four_corners_of_a_five_by_five_grid():
    assert (q3._WORLD.size, q3._WORLD.a, q3._WORLD.b) == (N, A, B)


@pytest.mark.parametrize("cell", CORNERS, ids=[f"{r}-{c}" for r, c in CORNERS])
def test_q3_worst_cell_at_each_corner_holds(results, cell):
    rec = _record(q3.render(_made_worst(results, cell)))
    d = rec["uniform_worst_is_corner"]
    assert d["holds"] is True
    assert d["numbers"] == {"argmin": list(cell)}


NOT_CORNERS = [
    (r, c) for r in range(N) for c in range(N) if (r, c) not in CORNERS and (r, c) not in (A, B)
]


@pytest.mark.parametrize("cell", NOT_CORNERS, ids=[f"{r}-{c}" for r, c in NOT_CORNERS])
def test_q3_worst_cell_anywhere_else_is_refused(results, cell):
    # Decided before any claim that the lowered value could break (the edge cells'), after the
    # four about A, A' and B, which a cell other than A and B at WORST keeps true.
    with pytest.raises(ClaimError) as info:
        q3.render(_made_worst(results, cell))
    assert str(info.value) == (
        "claim q3:uniform_worst_is_corner is contradicted by the data: the report says "
        f"'the worst cell is a corner', but argmin = [{cell[0]}, {cell[1]}]"
    )


# ---------------------------------------------------------------------------------------------
# 2. The word choices and their numbers.


def _expected_words(g: dict) -> dict[str, dict]:
    """Each word choice of the section: its statement, verdict and numbers, from results.json."""
    comp = g["policy_comparison"]
    first = comp["toward_a"]["first_jump"]
    # Columns from which the hand-designed walk reaches B first, from every row.
    to_b = [c for c in range(N) if all(row[c] == "B" for row in first)]
    plural = len(to_b) > 1
    words = "columns" if plural else "column"
    # Cells where the hand-designed policy beats the uniform one by more than round-off,
    # counted from the two value grids (not read from states_above_uniform).
    hand = np.asarray(comp["toward_a"]["values"], dtype=float)
    uniform = np.asarray(g["v_uniform"], dtype=float)
    above = int(np.sum(hand > uniform + ATOL))
    every = above == N * N
    said = "every one" if every else str(above)
    return {
        "QThreeHandBColumnsWord": {
            "statement": f"columns | column -> {words}",
            "holds": plural,
            "numbers": {"to_b": to_b},
        },
        "QThreeHandAboveWords": {
            "statement": f"every one | {above} -> {said}",
            "holds": every,
            "numbers": {"above": above},
        },
    }


def _words(out: dict[str, str]) -> dict[str, dict]:
    return {
        name: {k: d[k] for k in ("statement", "holds", "numbers")}
        for name, d in _record(out).items()
        if d["kind"] == "choose"
    }


def test_q3_every_word_choice_records_its_numbers(results):
    g = results["gridworld"]
    # The study's hand-designed policy: B first from columns 3 and 4 (two: "columns").
    expected = _expected_words(g)
    assert expected["QThreeHandBColumnsWord"]["numbers"] == {"to_b": [3, 4]}
    assert (
        g["policy_comparison"]["toward_a"]["states_above_uniform"]
        == (expected["QThreeHandAboveWords"]["numbers"]["above"])
    )
    assert _words(q3.render(copy.deepcopy(results))) == expected


def test_q3_every_word_choice_records_its_numbers_when_flipped(results):
    r = copy.deepcopy(results)
    comp = r["gridworld"]["policy_comparison"]
    # Column 4 made to reach A first (in the walk's record of first jumps): B is then
    # reached from column 3 only ("column"), and every column still reaches A or B first.
    for row in comp["toward_a"]["first_jump"]:
        row[4] = "A"
    # The hand-designed policy's count of cells above the uniform policy (the number the words
    # are read from; no claim reads it) made 25, the whole board: "every one".
    comp["toward_a"]["states_above_uniform"] = N * N
    got = _words(q3.render(r))
    assert got == {
        "QThreeHandBColumnsWord": {
            "statement": "columns | column -> column",
            "holds": False,
            "numbers": {"to_b": [3]},
        },
        "QThreeHandAboveWords": {
            "statement": "every one | 25 -> every one",
            "holds": True,
            "numbers": {"above": 25},
        },
    }
