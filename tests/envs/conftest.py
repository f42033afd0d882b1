"""Shared fixtures of the environment tests: Figure 2's gridworld worked out by hand."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def figure2():
    """``figure2(cell, action, reading)``: the homework's 5 x 5 gridworld, move by move.

    A = (0, 1) -> A' = (4, 1) paying +10, B = (0, 3) -> B' = (2, 3) paying +5: under the main
    reading ("in") any action taken in A or B jumps; under "enter" a move into A or B jumps
    instead of landing there. A move off the board stays put and pays -1; any other pays 0.
    """
    jumps = {(0, 1): ((4, 1), 10.0), (0, 3): ((2, 3), 5.0)}
    moves = {"north": (-1, 0), "south": (1, 0), "east": (0, 1), "west": (0, -1)}

    def step(cell, action, reading="in"):
        if reading == "in" and cell in jumps:
            return jumps[cell]
        r, c = cell[0] + moves[action][0], cell[1] + moves[action][1]
        if not (0 <= r < 5 and 0 <= c < 5):
            return cell, -1.0
        if reading == "enter" and (r, c) in jumps:
            return jumps[(r, c)]
        return (r, c), 0.0

    return step
