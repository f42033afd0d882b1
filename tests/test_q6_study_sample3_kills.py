"""Q6: the closed form's step counts from a special cell on the board's edge, by hand.

Written against a third random sample of mutants of ``bellman.experiments.optimal_gridworld``
that the earlier Q6 tests let survive. In the alternate reading the agent in a special cell
first steps to a neighbour and then moves into the target; on the boards tried so far every
special cell had a neighbour on each side along its row, so a look-up of the wrong side went
unseen. Here A sits in the left column with B right below it, so A's only way out is east.
"""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from bellman.envs.gridworld import Gridworld
from bellman.experiments import optimal_gridworld as og
from bellman.planning import value_iteration

#: 3 x 3, A = (0, 0) in the corner, B = (1, 0) below it, A' and B' on the bottom row.
EDGE = Gridworld(size=3, a=(0, 0), a_prime=(2, 2), b=(1, 0), b_prime=(2, 1),
                 reward_a=10.0, reward_b=5.0, interpretation="enter")  # fmt: skip


def test_step_counts_from_a_special_cell_in_the_left_column_by_hand():
    cf = og.closed_form_values(EDGE, 0.9)
    # From A to A's reward: B blocks the way south, off the board west and north, so one step
    # east to (0, 1) and one back west into A: 2.
    assert cf.steps_to["A"][0, 0] == 2
    # From B: the move north into A earns it: 1. From B to B's reward: A is blocked, so one
    # step to (2, 0) or (1, 1) and one back: 2. From A: the move south into B: 1.
    assert cf.steps_to["A"][1, 0] == 1
    assert cf.steps_to["B"][1, 0] == 2 and cf.steps_to["B"][0, 0] == 1
    # Ordinary cells: moves into the target, around the other special cell.
    # (2, 0) -> A: (2, 0) (2, 1) (1, 1) (0, 1) (0, 0), B being in the way: 4 moves.
    assert cf.steps_to["A"][2, 0] == 4 and cf.steps_to["A"][0, 2] == 2
    assert cf.steps_to["B"][2, 2] == 3 and cf.steps_to["B"][0, 1] == 2


@pytest.mark.parametrize("gamma", [0.5, 0.9])
def test_the_edge_board_s_closed_form_equals_value_iteration(gamma):
    # Two routes to v*: shortest paths and a 2-unknown solve, against value iteration.
    cf = og.closed_form_values(EDGE, gamma)
    vi = value_iteration(EDGE.to_mdp(gamma), tol=1e-12)
    assert_allclose(cf.values, EDGE.grid(vi.values), rtol=0, atol=1e-9)
