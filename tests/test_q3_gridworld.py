"""Q3: the gridworld's rules, and its values under the uniform and up-biased policies.

The rules are checked cell by cell against spec.md; the solved values against the recursion at
every cell (plain loops over Gridworld.step, not the package's operator) and against Monte Carlo
rollouts; the experiment's grids are checked for orientation ([row][col]) and determinism.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.experiments.policy_evaluation import PolicyEvaluationConfig, run
from bellman.mdp import policy_from_probabilities, uniform_policy
from bellman.planning import policy_evaluation
from bellman.reporting.io import dumps_json
from helpers import monte_carlo_returns, recursion_rhs_loops

UP = {"north": 0.7, "south": 0.1, "east": 0.1, "west": 0.1}


@pytest.mark.parametrize("interpretation", ["in", "enter"])
def test_q3_off_board_moves_stay_put_with_minus_one(interpretation):
    world = Gridworld(interpretation=interpretation)
    for r in range(5):
        assert world.step((r, 0), "west") == ((r, 0), -1.0)
        assert world.step((r, 4), "east") == ((r, 4), -1.0)
    for c in (0, 2, 4):  # not A or B, whose actions jump in the main interpretation
        assert world.step((0, c), "north") == ((0, c), -1.0)
    for c in range(5):
        assert world.step((4, c), "south") == ((4, c), -1.0)


def test_q3_main_interpretation_any_action_in_a_or_b_jumps():
    world = Gridworld(interpretation="in")
    for action in ACTIONS:
        assert world.step((0, 1), action) == ((4, 1), 10.0)
        assert world.step((0, 3), action) == ((2, 3), 5.0)
    # Moving into A is an ordinary move in the main interpretation.
    assert world.step((1, 1), "north") == ((0, 1), 0.0)
    assert world.step((2, 2), "east") == ((2, 3), 0.0)


def test_q3_alternate_interpretation_moving_into_a_or_b_jumps():
    world = Gridworld(interpretation="enter")
    assert world.step((0, 0), "east") == ((4, 1), 10.0)
    assert world.step((0, 2), "west") == ((4, 1), 10.0)
    assert world.step((1, 1), "north") == ((4, 1), 10.0)
    assert world.step((0, 2), "east") == ((2, 3), 5.0)
    assert world.step((0, 4), "west") == ((2, 3), 5.0)
    assert world.step((1, 3), "north") == ((2, 3), 5.0)
    # Actions taken in A are ordinary moves: south from A goes to (1, 1) with 0.
    assert world.step((0, 1), "south") == ((1, 1), 0.0)
    assert world.step((0, 1), "north") == ((0, 1), -1.0)


@pytest.mark.parametrize("interpretation", ["in", "enter"])
def test_q3_vectorized_tables_match_the_step_function(interpretation):
    world = Gridworld(interpretation=interpretation)
    nxt, rew = world.tables()
    for s in range(world.n_states):
        for a, name in enumerate(ACTIONS):
            cell, reward = world.step(world.cell(s), name)
            assert nxt[s, a] == world.state(cell)
            assert rew[s, a] == reward


@pytest.mark.parametrize("interpretation", ["in", "enter"])
@pytest.mark.parametrize("policy", ["uniform", "up"])
def test_q3_recursion_holds_at_every_cell(interpretation, policy):
    world = Gridworld(interpretation=interpretation)
    mdp = world.to_mdp(0.9)
    pi = uniform_policy(mdp) if policy == "uniform" else policy_from_probabilities(mdp, UP)
    v = policy_evaluation(mdp, pi)
    # Loop form written with Gridworld.step, independent of the arrays of to_mdp.
    rhs = np.zeros(world.n_states)
    for s in range(world.n_states):
        for a, name in enumerate(ACTIONS):
            cell, reward = world.step(world.cell(s), name)
            rhs[s] += pi[s, a] * (reward + 0.9 * v[world.state(cell)])
    assert_allclose(rhs, v, rtol=1e-12, atol=1e-12)
    assert_allclose(recursion_rhs_loops(mdp, pi, v), v, rtol=1e-12, atol=1e-12)


def test_q3_uniform_values_agree_with_monte_carlo_at_a_and_the_corner(rng):
    world = Gridworld()
    mdp = world.to_mdp(0.9)
    pi = uniform_policy(mdp)
    v = policy_evaluation(mdp, pi)
    horizon = int(np.ceil(np.log(1e-3 * (1 - 0.9) / 10.0) / np.log(0.9)))
    for cell in [(0, 1), (4, 4)]:
        s = world.state(cell)
        g = monte_carlo_returns(mdp, pi, s, 20_000, horizon, rng)
        bound = 4.0 * g.std(ddof=1) / np.sqrt(g.size) + 1e-3
        assert abs(g.mean() - v[s]) <= bound, (cell, g.mean(), v[s])


def test_q3_experiment_grids_are_row_major_and_satisfy_the_recursion():
    result = run(PolicyEvaluationConfig())
    world = Gridworld()
    grid = np.asarray(result["v_uniform"])
    assert grid.shape == (5, 5)
    # grid[r][c] is the value of cell (r, c): check the recursion cell by cell on the grid.
    for r in range(5):
        for c in range(5):
            total = 0.0
            for name in ACTIONS:
                (r2, c2), reward = world.step((r, c), name)
                total += 0.25 * (reward + 0.9 * grid[r2, c2])
            assert_allclose(total, grid[r, c], rtol=1e-12, atol=1e-12)
    chk = result["recursion_check"]["uniform"]
    assert_allclose(sum(t["term"] for t in chk["terms"]), chk["v"], atol=1e-12)
    assert result["iterative_check"]["max_difference"] <= result["iterative_check"]["tol"]
    # The greedy-improved policy is at least as good as the uniform one everywhere.
    improved = np.asarray(result["policy_comparison"]["greedy_uniform"]["values"])
    assert np.all(improved >= grid - 1e-9)


def test_q3_gamma_sweep_and_interpretations_are_distinct_answers():
    result = run(PolicyEvaluationConfig())
    assert set(result["gamma_sweep"]) == {"0.5", "0.9", "0.99"}
    assert_allclose(result["gamma_sweep"]["0.9"]["v_uniform"], result["v_uniform"], atol=0)
    assert not np.allclose(result["v_uniform_enter"], result["v_uniform"])


def test_q3_experiment_is_deterministic():
    assert dumps_json(run()) == dumps_json(run())
