"""Q3: cells given as arrays or lists, the dense/sparse threshold, and the remaining refusals.

Written against the mutants of ``bellman.envs.gridworld`` that the earlier Q3 tests let
survive: a cell may be a tuple, a list or a 1-d integer array (numpy integers are stored as
Python ints), a model is sparse by default exactly when the grid has more than 2000 cells
(44 x 44 = 1936 is dense, 45 x 45 = 2025 sparse), and every refusal is matched in full.
"""

from __future__ import annotations

import numpy as np

from bellman.envs.gridworld import Gridworld
from helpers import raises_exactly as _raises

G = Gridworld()
CELL = "cell must be a (row, col) cell of two integers inside the 5x5 grid, got "


def test_q3_cells_as_lists_and_integer_arrays():
    for cell in ((2, 3), [2, 3], np.array([2, 3]), np.array([2, 3], dtype=np.uint8),
                 (np.int32(2), np.int64(3))):  # fmt: skip
        assert G.state(cell) == 13 and type(G.state(cell)) is int
    assert G.step(np.array([0, 1]), "west") == ((4, 1), 10.0)  # A given as an array
    assert G.step([0, 3], 2) == ((2, 3), 5.0)  # B given as a list
    nxt, r = G.step(np.array([2, 2]), "east")
    assert nxt == (2, 3) and type(nxt[0]) is int and type(r) is float
    world = Gridworld(a=np.array([4, 4]), a_prime=[0, 0], b=np.array([1, 1]),
                      b_prime=(np.int64(3), np.int64(2)))  # fmt: skip
    assert (world.a, world.a_prime, world.b, world.b_prime) == ((4, 4), (0, 0), (1, 1), (3, 2))
    assert all(type(x) is int for c in (world.a, world.b_prime) for x in c)
    assert world.step((4, 4), "north") == ((0, 0), 10.0)
    assert G.cell(np.int64(13)) == (2, 3) and all(type(x) is int for x in G.cell(np.int64(13)))


def test_q3_bad_cells_are_shown_as_given():
    _raises(CELL + "(5, 0) (tuple)", G.state, np.array([5, 0]))  # an int array, as ints
    _raises(CELL + "(2, 3, 1) (tuple)", G.state, np.array([2, 3, 1]))
    _raises(CELL + "(np.float64(2.0), np.float64(3.0)) (tuple)", G.state, np.array([2.0, 3.0]))
    _raises(CELL + "[[2 3]] (array of shape (1, 2), dtype int64)", G.state, np.array([[2, 3]]))
    _raises(CELL + "(2, 5) (tuple)", G.state, [2, 5])
    _raises(CELL + "(True, 0) (tuple)", G.state, (True, 0))
    _raises(CELL + "(np.True_, 0) (tuple)", G.state, (np.bool_(True), 0))
    _raises(CELL + "(-1, 0) (tuple)", G.state, (-1, 0))
    _raises(CELL + "'ab' (str)", G.state, "ab")
    _raises(CELL + "13 (int)", G.step, 13, "north")
    _raises("state must be an integer, got 1.0 (float)", G.cell, 1.0)
    known = "known actions are ['north', 'south', 'east', 'west']"
    _raises(f"unknown action True; {known}", G.action_index, True)
    _raises(f"unknown action np.False_; {known}", G.action_index, np.bool_(False))
    _raises(f"unknown action None; {known}", G.action_index, None)
    _raises(f"unknown action 'North'; {known}", G.step, (0, 0), "North")


def test_q3_grid_refusals_and_shapes():
    _raises("values must be an array of 25 values, got 'abc' (str)", G.grid, "abc")
    _raises("values must be an array of 25 values, got None (NoneType)", G.grid, None)
    _raises("values must be an array of 25 values, got b'x' (bytes)", G.grid, b"x")
    _raises("expected 25 values, got shape ()", G.grid, 3.0)
    _raises("expected 25 values, got shape (26,)", G.grid, np.zeros(26))
    out = G.grid(list(range(25)))
    assert out.shape == (5, 5) and out[4, 0] == 20 and out[0, 4] == 4
    assert Gridworld(size=3, a=(0, 0), a_prime=(1, 1), b=(2, 2), b_prime=(0, 1)).grid(np.arange(9))[
        1
    ].tolist() == [3, 4, 5]


def test_q3_model_is_sparse_beyond_2000_cells():
    assert Gridworld(size=45).to_mdp().is_sparse  # 2025 cells
    assert not Gridworld(size=44).to_mdp().is_sparse  # 1936 cells
    assert Gridworld(size=45).to_mdp(sparse=False).is_sparse is False
    assert (
        Gridworld(size=3, a=(0, 0), a_prime=(1, 1), b=(2, 2), b_prime=(0, 1))
        .to_mdp(sparse=np.bool_(True))
        .is_sparse
    )
    _raises("sparse must be True or False, got 1 (int)", G.to_mdp, 0.9, sparse=1)
    _raises("sparse must be True or False, got 'yes' (str)", G.to_mdp, 0.9, "yes")


def test_q3_rewards_are_stored_as_floats_and_paid_as_floats():
    world = Gridworld(reward_a=np.int64(7), reward_b=3, off_board=np.float32(-2))
    assert (world.reward_a, world.reward_b, world.off_board) == (7.0, 3.0, -2.0)
    assert all(type(x) is float for x in (world.reward_a, world.reward_b, world.off_board))
    assert world.step((0, 1), 0) == ((4, 1), 7.0) and type(world.step((0, 1), 0)[1]) is float
    assert world.step((0, 3), 0) == ((2, 3), 3.0) and type(world.step((0, 3), 0)[1]) is float
    assert world.step((4, 4), 1) == ((4, 4), -2.0) and type(world.step((4, 4), 1)[1]) is float
    _raises("reward_a must be a finite number, got nan (float)", Gridworld,
            reward_a=float("nan"))  # fmt: skip
    _raises("off_board must be a finite number, got '1' (str)", Gridworld, off_board="1")
    _raises("size must be an integer >= 2, got 0 (int)", Gridworld, size=0)
    assert Gridworld(size=np.int64(3), a=(0, 0), a_prime=(1, 1), b=(2, 2),
                     b_prime=(0, 1)).size == 3  # fmt: skip
