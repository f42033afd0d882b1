"""Q3: the gridworld's vectorized tables against its one-cell step, and small grids by hand.

``Gridworld.tables`` (every state at once) and ``Gridworld.step`` (one cell) are two
implementations of the same dynamics; they must agree on every cell and action, for both
interpretations and for grids other than the homework's (mutation testing found lines that
only the 5x5 defaults exercised).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.envs.gridworld import ACTIONS, Gridworld

WORLDS = [
    Gridworld(),
    Gridworld(interpretation="enter"),
    Gridworld(
        size=4, a=(3, 3), a_prime=(0, 0), b=(1, 0), b_prime=(1, 2), reward_a=7.0,
        reward_b=-3.0, off_board=-0.5,
    ),
    Gridworld(
        size=4, a=(3, 3), a_prime=(0, 0), b=(1, 0), b_prime=(1, 2), reward_a=7.0,
        reward_b=-3.0, off_board=-0.5, interpretation="enter",
    ),
    Gridworld(size=2, a=(0, 0), a_prime=(1, 1), b=(1, 1), b_prime=(0, 0)),
]  # fmt: skip


@pytest.mark.parametrize("world", WORLDS, ids=range(len(WORLDS)))
def test_q3_tables_equal_step_on_every_cell_and_action(world):
    nxt, rew = world.tables()
    assert nxt.shape == rew.shape == (world.n_states, 4)
    for s in range(world.n_states):
        for a, name in enumerate(ACTIONS):
            cell, r = world.step(world.cell(s), name)
            assert nxt[s, a] == world.state(cell), (s, name)
            assert rew[s, a] == r, (s, name)
            assert world.step(world.cell(s), a) == (cell, r)  # by index too


@pytest.mark.parametrize("world", WORLDS, ids=range(len(WORLDS)))
@pytest.mark.parametrize("sparse", [False, True])
def test_q3_model_is_the_tables(world, sparse):
    nxt, rew = world.tables()
    mdp = world.to_mdp(0.8, sparse=sparse)
    assert mdp.is_sparse == sparse and mdp.gamma == 0.8
    P = mdp.transition_matrix().toarray().reshape(world.n_states, 4, world.n_states)
    expected = np.zeros_like(P)
    for s in range(world.n_states):
        for a in range(4):
            expected[s, a, nxt[s, a]] = 1.0
    assert_array_equal(P, expected)
    assert_array_equal(mdp.expected_reward, rew)
    assert mdp.action_names == ACTIONS
    assert (
        mdp.state_names[0] == "(0,0)"
        and mdp.state_names[-1] == f"({world.size - 1},{world.size - 1})"
    )
    assert mdp.state_names[1] == "(0,1)"


def test_q3_three_by_three_by_hand():
    """A 3x3 grid, A = (0, 0) -> A' = (2, 2) (+10), B = (0, 2) -> B' = (2, 0) (+5).

    "in": from A or B any action jumps; elsewhere walls give -1. "enter": from (1, 0) north
    moves into A and lands in A' with +10; from A itself north is a wall (-1).
    """
    g = Gridworld(size=3, a=(0, 0), a_prime=(2, 2), b=(0, 2), b_prime=(2, 0))
    assert g.step((0, 0), "west") == ((2, 2), 10.0)
    assert g.step((0, 2), "north") == ((2, 0), 5.0)
    assert g.step((1, 0), "north") == ((0, 0), 0.0)
    assert g.step((1, 1), "south") == ((2, 1), 0.0)
    assert g.step((1, 1), "east") == ((1, 2), 0.0)
    assert g.step((1, 1), "west") == ((1, 0), 0.0)
    assert g.step((2, 1), "south") == ((2, 1), -1.0)
    assert g.step((1, 2), "east") == ((1, 2), -1.0)
    assert g.step((1, 0), "west") == ((1, 0), -1.0)
    e = Gridworld(
        size=3, a=(0, 0), a_prime=(2, 2), b=(0, 2), b_prime=(2, 0), interpretation="enter"
    )
    assert e.step((1, 0), "north") == ((2, 2), 10.0)
    assert e.step((0, 1), "east") == ((2, 0), 5.0)
    assert e.step((0, 0), "north") == ((0, 0), -1.0)
    assert e.step((0, 0), "south") == ((1, 0), 0.0)
    assert g.n_states == 9 and g.state((2, 1)) == 7 and g.cell(5) == (1, 2)
    assert_array_equal(g.grid(np.arange(9)), [[0, 1, 2], [3, 4, 5], [6, 7, 8]])
    assert g.grid(np.zeros((9, 4))).shape == (3, 3, 4)


def test_q3_gridworld_refuses_bad_input():
    g = Gridworld()
    for bad in ((5, 0), (0, -1), (0,), [0, 0]):
        with pytest.raises(ValueError, match="cell"):
            g.step(bad, "north") if not isinstance(bad, list) else g._check_cell(bad)
    for bad in ("up", 4, -1, 1.0):
        with pytest.raises(ValueError, match="unknown action"):
            g.action_index(bad)
    with pytest.raises(ValueError, match="state must lie"):
        g.cell(25)
    with pytest.raises(ValueError, match="state must lie"):
        g.cell(-1)
    with pytest.raises(ValueError, match="expected 25 values"):
        g.grid(np.zeros(24))
    for kwargs in ({"size": 1}, {"size": True}, {"size": 5.0}):
        with pytest.raises(ValueError, match="size"):
            Gridworld(**kwargs)
    with pytest.raises(ValueError, match="interpretation"):
        Gridworld(interpretation="into")
    with pytest.raises(ValueError, match="different cells"):
        Gridworld(b=(0, 1))
    with pytest.raises(ValueError, match="a_prime"):
        Gridworld(a_prime=(5, 1))
    assert Gridworld().to_mdp().is_sparse is False  # 25 cells: dense by default
