"""The gridworld of Figure 2 (bellman.envs.gridworld): moves, tables, the model, Q3's values."""

from __future__ import annotations

import re

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.mdp import policy_from_probabilities, uniform_policy
from bellman.planning import policy_evaluation

G = Gridworld()
CELLS = [(r, c) for r in range(5) for c in range(5)]


@pytest.mark.parametrize("reading", ["in", "enter"])
def test_q3_every_move_of_figure_2_by_hand(reading, figure2):
    world = Gridworld(interpretation=reading)
    nxt, rew = world.tables()
    for s, cell in enumerate(CELLS):
        assert world.state(cell) == s and world.cell(s) == cell
        for a, name in enumerate(ACTIONS):
            want = figure2(cell, name, reading)
            assert world.step(cell, name) == want == world.step(cell, a)
            assert (nxt[s, a], rew[s, a]) == (world.state(want[0]), want[1])
    assert nxt.dtype == np.int64 and rew.dtype == float


@st.composite
def worlds(draw):
    n = draw(st.integers(2, 7))
    cells = st.tuples(st.integers(0, n - 1), st.integers(0, n - 1))
    a, b = draw(st.lists(cells, min_size=2, max_size=2, unique=True))
    return Gridworld(size=n, a=a, a_prime=draw(cells), b=b, b_prime=draw(cells),
                     reward_a=draw(st.integers(-9, 9)), off_board=-2.0,
                     interpretation=draw(st.sampled_from(["in", "enter"])))  # fmt: skip


@given(world=worlds(), sparse=st.booleans())
def test_the_tables_and_the_model_are_the_moves(world, sparse):
    nxt, rew = world.tables()
    mdp = world.to_mdp(0.8, sparse=sparse)
    P = mdp.P.toarray().reshape(world.n_states, 4, -1) if sparse else mdp.P
    for s in range(world.n_states):
        for a, name in enumerate(ACTIONS):
            cell, reward = world.step(world.cell(s), name)
            assert (nxt[s, a], rew[s, a]) == (world.state(cell), reward)
            assert P[s, a, world.state(cell)] == 1.0 and mdp.expected_reward[s, a] == reward
    assert mdp.is_sparse is sparse and mdp.gamma == 0.8 and mdp.action_names == ACTIONS
    assert mdp.state_names == tuple(
        f"({r},{c})" for r in range(world.size) for c in range(world.size)
    )
    assert_array_equal(P.sum(axis=2), 1.0)


def test_the_model_is_sparse_beyond_2000_cells():
    assert Gridworld(size=45).to_mdp().is_sparse  # 2025 cells
    assert not G.to_mdp().is_sparse and not G.to_mdp(sparse=False).is_sparse
    assert sp.issparse(G.to_mdp(sparse=np.bool_(True)).P)


def test_cells_may_be_tuples_lists_or_integer_arrays_and_are_stored_as_ints():
    for cell in ((2, 3), [2, 3], np.array([2, 3], dtype=np.uint8), (np.int32(2), np.int64(3))):
        assert G.state(cell) == 13 and type(G.state(cell)) is int
        assert G.check_cell(cell) == (2, 3) and all(type(x) is int for x in G.check_cell(cell))
    world = Gridworld(a=np.array([4, 4]), a_prime=[0, 0], b=(np.int64(1), 1),
                      reward_a=np.int64(7), off_board=np.float32(-2))  # fmt: skip
    assert (world.a, world.a_prime, world.b) == ((4, 4), (0, 0), (1, 1))
    assert type(world.a[0]) is int and type(world.reward_a) is float and world.off_board == -2
    assert world.step([4, 4], "north") == ((0, 0), 7.0)
    assert type(G.step((2, 2), 0)[1]) is float and type(G.cell(np.int64(13))[0]) is int
    enter = Gridworld(interpretation=np.str_("enter"))
    assert type(enter.interpretation) is str and enter == Gridworld(interpretation="enter")


def test_grid_reshapes_state_values_row_major():
    assert_array_equal(G.grid(np.arange(25))[4], [20, 21, 22, 23, 24])
    assert G.grid(list(range(25)))[0, 4] == 4
    assert G.grid(np.zeros((25, 4))).shape == (5, 5, 4)


@pytest.mark.parametrize("reading", ["in", "enter"])
@pytest.mark.parametrize("policy", ["uniform", "up"])
def test_q3_values_satisfy_the_recursion_at_every_cell(reading, policy, figure2):
    """v(s) = sum_a pi(a|s) [r + 0.9 v(s')], with the moves of Figure 2 worked by hand."""
    mdp = Gridworld(interpretation=reading).to_mdp(0.9)
    up = {"north": 0.7, "south": 0.1, "east": 0.1, "west": 0.1}
    pi = uniform_policy(mdp) if policy == "uniform" else policy_from_probabilities(mdp, up)
    v = policy_evaluation(mdp, pi)
    for s, cell in enumerate(CELLS):
        moves = [figure2(cell, name, reading) for name in ACTIONS]
        rhs = sum(
            p * (r + 0.9 * v[5 * c[0] + c[1]]) for p, (c, r) in zip(pi[s], moves, strict=True)
        )
        assert rhs == pytest.approx(v[s], rel=1e-12, abs=1e-12)


@pytest.mark.slow
def test_q3_uniform_values_agree_with_monte_carlo_at_a_and_the_corner(rng, figure2):
    """Walks of Figure 2's moves from A and from (4, 4), within 4 standard errors."""
    v = policy_evaluation(G.to_mdp(0.9), uniform_policy(G.to_mdp(0.9)))
    horizon = int(np.ceil(np.log(1e-4) / np.log(0.9)))
    for start in [(0, 1), (4, 4)]:
        returns = np.zeros(4000)
        for i in range(returns.size):
            cell, discount = start, 1.0
            for name in rng.choice(ACTIONS, size=horizon):
                cell, reward = figure2(cell, name)
                returns[i] += discount * reward
                discount *= 0.9
        bound = 4 * returns.std(ddof=1) / np.sqrt(returns.size) + 1e-4 * 10 / (1 - 0.9)
        assert abs(returns.mean() - v[G.state(start)]) <= bound


GRID = re.escape("cell must be a (row, col) cell of two integers inside the 5x5 grid, got")
REFUSED = [
    (lambda: G.state([[0, 1]]), rf"^{GRID} \[\[0, 1\]\] \(list\)"),  # a list of cells
    (lambda: G.state([0, 1, 2]), rf"^{GRID} \[0, 1, 2\] \(list\)"),
    (
        lambda: G.state(np.array([2.0, 3.0])),
        rf"^{GRID} .* \(array of shape \(2,\), dtype float64\)",
    ),
    (lambda: G.state(np.array([[2, 3]])), rf"^{GRID} .* \(array of shape \(1, 2\)"),
    (lambda: G.state((5, 0)), rf"^{GRID} \(5, 0\) \(tuple\)"),
    (lambda: G.state((-1, 0)), rf"^{GRID} \(-1, 0\)"),
    (lambda: G.state((True, 0)), rf"^{GRID} \(True, 0\)"),
    (lambda: G.state((np.bool_(True), 0)), rf"^{GRID} \(.*, 0\) \(tuple\)"),
    (lambda: G.state("ab"), rf"^{GRID} 'ab' \(str\)"),
    (lambda: G.step(13, "north"), rf"^{GRID} 13 \(int\)"),
    (lambda: G.check_cell([0, 9], "start"), "^start must be a .* 5x5 grid, got"),
    (lambda: G.cell(1.0), r"^state must be an integer, got 1.0 \(float\)"),
    (lambda: G.cell(25), r"^state must lie in \[0, 25\), got 25"),
    (lambda: G.cell(-1), r"^state must lie in \[0, 25\), got -1"),
    (lambda: G.step((0, 0), "North"), r"^unknown action 'North'; known actions are \['north',"),
    (lambda: G.action_index(True), "^unknown action True; known actions are"),
    (lambda: G.action_index(np.bool_(False)), "^unknown action .*; known actions"),
    (lambda: G.action_index(4), "^unknown action 4; known actions"),
    (lambda: G.action_index(None), "^unknown action None; known actions"),
    (lambda: G.grid("abc"), "^values must be an array of 25 values, got 'abc'"),
    (lambda: G.grid(None), "^values must be an array of 25 values, got None"),
    (lambda: G.grid(3.0), r"^expected 25 values, got shape \(\)"),
    (lambda: G.grid(np.zeros(26)), r"^expected 25 values, got shape \(26,\)"),
    (lambda: G.to_mdp(0.9, sparse=1), r"^sparse must be True or False, got 1 \(int\)"),
    (lambda: G.to_mdp(1.5), r"^gamma must be a number in \[0, 1\]"),
    (lambda: Gridworld(size=1), "^size must be an integer >= 2, got 1"),
    (lambda: Gridworld(size=5.0), "^size must be an integer >= 2, got 5.0"),
    (lambda: Gridworld(interpretation="into"), "^interpretation must be one of 'in', 'enter'"),
    (lambda: Gridworld(reward_a=float("nan")), "^reward_a must be a finite number, got nan"),
    (lambda: Gridworld(reward_b="5"), "^reward_b must be a finite number, got '5'"),
    (lambda: Gridworld(off_board=np.inf), "^off_board must be a finite number, got inf"),
    (lambda: Gridworld(a=(0, 5)), r"^a must be a \(row, col\) cell .* got \(0, 5\)"),
    (lambda: Gridworld(a_prime=[1]), r"^a_prime must be a \(row, col\) cell .* got \[1\] \(list\)"),
    (lambda: Gridworld(b=(0.0, 3)), r"^b must be a \(row, col\) cell"),
    (lambda: Gridworld(b_prime="23"), r"^b_prime must be a \(row, col\) cell"),
    (lambda: Gridworld(b=(0, 1)), r"^A and B must be different cells, both are \(0, 1\)"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_q3_bad_cells_actions_and_settings_are_refused_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()
