"""Q3: the gridworld's refusals name what is wrong, and its cells and moves by hand.

Written against the mutants of ``bellman.envs.gridworld`` that the earlier Q3 tests let
survive: the messages are matched in full, the edge cells of a 3 x 3 grid are moved by hand, and
the sparse and dense models of one grid must be the same model.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.envs.gridworld import ACTIONS, Gridworld
from helpers import raises_exactly as _raises


def test_q3_construction_messages():
    for size in (1, True, 2.0, "5"):
        _raises(
            f"size must be an integer >= 2, got {size!r} ({type(size).__name__})",
            Gridworld,
            size=size,
        )
    _raises("interpretation must be one of 'in', 'enter', got 'on' (str)",
            Gridworld, interpretation="on")  # fmt: skip
    _raises("a_prime must be a (row, col) cell of two integers inside the 5x5 grid, "
            "got (5, 1) (tuple)",
            Gridworld, a_prime=(5, 1))  # fmt: skip
    _raises(
        "b must be a (row, col) cell of two integers inside the 5x5 grid, got (0, -1) (tuple)",
        Gridworld,
        b=(0, -1),
    )
    _raises("a must be a (row, col) cell of two integers inside the 5x5 grid, "
            "got (0, 1, 2) (tuple)",
            Gridworld, a=(0, 1, 2))  # fmt: skip
    _raises(
        "a must be a (row, col) cell of two integers inside the 5x5 grid, got (0.0, 1) (tuple)",
        Gridworld,
        a=(0.0, 1),
    )
    _raises("A and B must be different cells, both are (0, 1)", Gridworld, b=(0, 1))
    # the smallest grid and cells on its far edges are accepted
    g = Gridworld(size=2, a=(1, 1), a_prime=(0, 0), b=(1, 0), b_prime=(0, 1))
    assert g.n_states == 4 and g.state((1, 1)) == 3
    assert Gridworld(a=(np.int64(4), np.int64(4))).a == (4, 4)


def test_q3_state_cell_and_action_messages():
    g = Gridworld()
    _raises(
        "cell must be a (row, col) cell of two integers inside the 5x5 grid, got (5, 0) (tuple)",
        g.state,
        (5, 0),
    )
    _raises(
        "cell must be a (row, col) cell of two integers inside the 5x5 grid, got (0, 5) (tuple)",
        g.step,
        (0, 5),
        0,
    )
    _raises("state must lie in [0, 25), got 25", g.cell, 25)
    _raises("state must lie in [0, 25), got -1", g.cell, -1)
    assert g.cell(24) == (4, 4) and g.cell(0) == (0, 0) and g.cell(7) == (1, 2)
    known = "known actions are ['north', 'south', 'east', 'west']"
    _raises(f"unknown action 'up'; {known}", g.action_index, "up")
    _raises(f"unknown action 4; {known}", g.action_index, 4)
    _raises(f"unknown action -1; {known}", g.action_index, -1)
    _raises(f"unknown action 1.0; {known}", g.action_index, 1.0)
    assert [g.action_index(a) for a in ACTIONS] == [0, 1, 2, 3]
    assert g.action_index(np.int64(3)) == 3 and isinstance(g.action_index(np.int64(3)), int)
    _raises("expected 25 values, got shape (24,)", g.grid, np.zeros(24))
    assert g.grid(np.arange(50).reshape(25, 2)).shape == (5, 5, 2)


@pytest.mark.parametrize("interpretation", ["in", "enter"])
def test_q3_three_by_three_edges_by_hand(interpretation):
    """A 3 x 3 grid, A = (0, 0) -> A' = (2, 2) (+7), B = (1, 2) -> B' = (2, 0) (+3), off -2.

    From the centre (1, 1): north reaches (0, 1), south (2, 1), east B, west (1, 0). Under
    "enter" east lands in B' with +3; under "in" it is an ordinary move into B.
    """
    g = Gridworld(3, (0, 0), (2, 2), (1, 2), (2, 0), 7.0, 3.0, -2.0, interpretation)
    assert g.step((1, 1), "north") == ((0, 1), 0.0)
    assert g.step((1, 1), "south") == ((2, 1), 0.0)
    assert g.step((1, 1), "west") == ((1, 0), 0.0)
    assert g.step((2, 2), "south") == ((2, 2), -2.0)
    assert g.step((2, 2), "east") == ((2, 2), -2.0)
    assert g.step((2, 0), "west") == ((2, 0), -2.0)
    assert g.step((0, 2), "north") == ((0, 2), -2.0)
    if interpretation == "in":
        assert g.step((1, 1), "east") == ((1, 2), 0.0)
        assert g.step((0, 0), "north") == ((2, 2), 7.0)
        assert g.step((1, 2), "east") == ((2, 0), 3.0)
        assert g.step((0, 1), "west") == ((0, 0), 0.0)
    else:
        assert g.step((1, 1), "east") == ((2, 0), 3.0)
        assert g.step((0, 1), "west") == ((2, 2), 7.0)
        assert g.step((0, 0), "north") == ((0, 0), -2.0)  # off the board from A: no jump
        assert g.step((1, 2), "east") == ((1, 2), -2.0)
    nxt, rew = g.tables()
    for s in range(9):
        for a in range(4):
            cell, r = g.step(g.cell(s), a)
            assert (nxt[s, a], rew[s, a]) == (g.state(cell), r)
    assert nxt.dtype == np.int64 and rew.dtype == float


def test_q3_sparse_and_dense_models_are_one_model():
    g = Gridworld(interpretation="enter")
    dense, sparse = g.to_mdp(0.5), g.to_mdp(0.5, sparse=True)
    assert not dense.is_sparse and sparse.is_sparse and not g.to_mdp(0.5, sparse=False).is_sparse
    assert_array_equal(sparse.P.toarray(), dense.P.reshape(100, 25))
    assert_array_equal(sparse.expected_reward, dense.expected_reward)
    assert dense.gamma == 0.5 and dense.action_names == ACTIONS
    assert dense.state_names[:6] == ("(0,0)", "(0,1)", "(0,2)", "(0,3)", "(0,4)", "(1,0)")
    assert sparse.state_names == dense.state_names
    assert g.to_mdp().gamma == 0.9
