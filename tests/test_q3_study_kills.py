"""Q3 study (bellman.experiments.policy_evaluation) checked cell by cell with the step function.

Written against the mutants of ``bellman.experiments.policy_evaluation`` that the Q3 tests let
survive. Every grid the study returns is checked against the Bellman equation written with
:meth:`Gridworld.step` (not the MDP's tables) at the configured discount and action
probabilities, on a configuration whose every setting differs from the default (so a study that
used a default instead of the setting fails); the hand-designed policy, its first jumps, one
recursion written out term by term and the refusals are worked out by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.experiments.policy_evaluation import (
    PolicyEvaluationConfig,
    first_jump,
    long_run_average,
    recursion_terms,
    run,
    stationary_distribution,
    toward_a_policy,
)
from bellman.mdp import FiniteMDP, deterministic_policy, uniform_policy
from helpers import raises_exactly as _raises

UNIFORM = {"north": 0.25, "south": 0.25, "east": 0.25, "west": 0.25}
PROBS = {"north": 0.4, "south": 0.2, "east": 0.3, "west": 0.1}


def _expectation(world: Gridworld, probs: dict, gamma: float, grid) -> np.ndarray:
    """``sum_a pi(a) [r(s, a) + gamma v(next(s, a))]`` on the grid, from ``world.step``."""
    v = np.asarray(grid, dtype=float)
    out = np.zeros_like(v)
    for r in range(world.size):
        for c in range(world.size):
            for name, p in probs.items():
                (r2, c2), reward = world.step((r, c), name)
                out[r, c] += p * (reward + gamma * v[r2, c2])
    return out


def _solves(world: Gridworld, probs: dict, gamma: float, grid) -> None:
    assert np.asarray(grid).shape == (world.size, world.size)
    assert_allclose(_expectation(world, probs, gamma, grid), grid, rtol=0, atol=1e-9)


def _chain(world: Gridworld, probs: dict) -> np.ndarray:
    P = np.zeros((world.n_states, world.n_states))
    for s in range(world.n_states):
        for name, p in probs.items():
            nxt, _ = world.step(world.cell(s), name)
            P[s, world.state(nxt)] += p
    return P


def _mean_reward(world: Gridworld, probs: dict) -> np.ndarray:
    return np.array(
        [sum(p * world.step(world.cell(s), a)[1] for a, p in probs.items())
         for s in range(world.n_states)]
    )  # fmt: skip


# --- the configuration -----------------------------------------------------------------------


def test_q3_study_config_stores_checked_values():
    cfg = PolicyEvaluationConfig(gamma=np.float64(0.5), up_probabilities={"north": 1, "west": 0},
                                 check_cell=(np.int64(4), 0), gammas=[0.0, 0.5],
                                 long_run_gammas=np.array([0.9]))  # fmt: skip
    assert cfg.gamma == 0.5 and type(cfg.gamma) is float
    assert cfg.up_probabilities == {"north": 1.0, "west": 0.0}
    assert all(type(p) is float for p in cfg.up_probabilities.values())
    assert cfg.check_cell == (4, 0) and cfg.gammas == (0.0, 0.5) and cfg.long_run_gammas == (0.9,)
    assert type(cfg.check_cell[0]) is int and type(cfg.long_run_gammas) is tuple
    assert PolicyEvaluationConfig(up_probabilities={"north": 0.3, "south": 0.7 + 5e-10})


def test_q3_study_config_refusals_name_the_setting():
    _raises("up_probabilities must be a dict from action name to probability, got [0.25] (list)",
            PolicyEvaluationConfig, up_probabilities=[0.25])  # fmt: skip
    _raises("up_probabilities key must be one of 'north', 'south', 'east', 'west', got 'up' (str)",
            PolicyEvaluationConfig, up_probabilities={"up": 1.0})  # fmt: skip
    _raises("up_probabilities['east'] must be a finite number in [0, 1], got 1.5 (float)",
            PolicyEvaluationConfig, up_probabilities={"north": 0.5, "east": 1.5})  # fmt: skip
    _raises("up_probabilities must sum to 1, got 0.9",
            PolicyEvaluationConfig, up_probabilities={"north": 0.5, "south": 0.4})  # fmt: skip
    _raises("up_probabilities must sum to 1, got 1.1",
            PolicyEvaluationConfig, up_probabilities={"north": 0.7, "south": 0.4})  # fmt: skip
    with pytest.raises(ValueError, match="^up_probabilities must sum to 1"):
        PolicyEvaluationConfig(up_probabilities={"north": 0.3, "south": 0.7 + 2e-9})
    with pytest.raises(ValueError, match="^gamma"):
        PolicyEvaluationConfig(gamma=1.0)
    with pytest.raises(ValueError, match="^check_cell must"):
        PolicyEvaluationConfig(check_cell=(5, 0))
    with pytest.raises(ValueError, match=r"^gammas(\[\d\])? must"):
        PolicyEvaluationConfig(gammas=(0.5, 1.0))
    with pytest.raises(ValueError, match="^gammas must"):
        PolicyEvaluationConfig(gammas=(0.5, 0.5))
    with pytest.raises(ValueError, match=r"^gammas\[1\] must"):
        PolicyEvaluationConfig(gammas=(0.5, -0.1))
    with pytest.raises(ValueError, match=r"^long_run_gammas\[0\] must"):
        PolicyEvaluationConfig(long_run_gammas=(-0.5,))
    with pytest.raises(ValueError, match=r"^long_run_gammas(\[\d\])? must"):
        PolicyEvaluationConfig(long_run_gammas=(0.9, 1.0))
    with pytest.raises(ValueError, match="^long_run_gammas must"):
        PolicyEvaluationConfig(long_run_gammas=(0.9, 0.9))
    _raises("config must be a PolicyEvaluationConfig, got 2 (int)", run, 2)
    _raises("world must be a Gridworld, got 'w' (str)", toward_a_policy, "w", None)
    mdp = Gridworld().to_mdp(0.9)
    _raises("world must be a Gridworld, got 'w' (str)", recursion_terms, "w", mdp,
            uniform_policy(mdp), np.zeros(25), (0, 0))  # fmt: skip


# --- the hand-designed policy and where it jumps -------------------------------------------------


def test_q3_toward_a_policy_and_its_first_jumps_by_hand():
    world = Gridworld()  # A = (0, 1), B = (0, 3)
    mdp = world.to_mdp(0.9)
    pi = toward_a_policy(world, mdp)
    names = np.array(ACTIONS)[np.argmax(pi, axis=1)].reshape(5, 5)
    top = ["east", "north", "west", "west", "west"]
    assert names[0].tolist() == top
    assert (names[1:] == "north").all()
    assert_array_equal(pi.max(axis=1), 1.0)
    # columns 0-2 reach A first; B's column walks north into B, column 4 walks west into B
    assert first_jump(world, pi) == [["A", "A", "A", "B", "B"]] * 5
    # always north: only A's and B's columns reach a special cell; the rest bump the wall
    north = deterministic_policy(mdp, np.zeros(25, dtype=int))
    assert first_jump(world, north) == [["none", "A", "none", "B", "none"]] * 5
    # always west: row 0 east of A walks into B or A; no other row reaches one
    west = deterministic_policy(mdp, np.full(25, ACTIONS.index("west")))
    assert first_jump(world, west) == [["none", "A", "A", "B", "B"]] + [["none"] * 5] * 4
    assert first_jump(world, uniform_policy(mdp)) is None
    # a policy that is nearly deterministic is not
    almost = np.array(north)
    almost[3] = [0.9, 0.1, 0.0, 0.0]
    assert first_jump(world, almost) is None


def test_q3_toward_a_policy_on_another_board():
    world = Gridworld(size=4, a=(1, 2), a_prime=(3, 2), b=(3, 0), b_prime=(0, 0))
    pi = toward_a_policy(world, world.to_mdp(0.9))
    names = np.array(ACTIONS)[np.argmax(pi, axis=1)].reshape(4, 4)
    # rows below A's row go north; A's row and above go along toward A's column, then north
    assert names.tolist() == [
        ["east", "east", "north", "west"],
        ["east", "east", "north", "west"],
        ["north"] * 4,
        ["north"] * 4,
    ]


# --- the recursion written out, the stationary distribution -------------------------------------


def test_q3_recursion_terms_by_hand():
    world = Gridworld()
    mdp = world.to_mdp(0.9)
    v = np.arange(25.0)  # not a solution: the difference is visible
    out = recursion_terms(world, mdp, uniform_policy(mdp), v, (2, 2))
    assert out["cell"] == [2, 2] and out["v"] == 12.0
    assert [t["action"] for t in out["terms"]] == list(ACTIONS)
    assert [t["next"] for t in out["terms"]] == [[1, 2], [3, 2], [2, 3], [2, 1]]
    assert [t["v_next"] for t in out["terms"]] == [7.0, 17.0, 13.0, 11.0]
    assert [t["reward"] for t in out["terms"]] == [0.0, 0.0, 0.0, 0.0]
    assert [t["pi"] for t in out["terms"]] == [0.25] * 4
    assert_allclose([t["term"] for t in out["terms"]], [1.575, 3.825, 2.925, 2.475], rtol=1e-12)
    assert_allclose(out["sum"], 10.8, rtol=1e-12)
    assert_allclose(out["difference"], -1.2, rtol=1e-12)
    # in A every action jumps to A' = (4, 1) with +10; an off-board move costs -1
    up = np.tile([0.7, 0.1, 0.1, 0.1], (25, 1))
    out = recursion_terms(world, mdp, up, v, (0, 1))
    assert [t["next"] for t in out["terms"]] == [[4, 1]] * 4
    assert_allclose([t["term"] for t in out["terms"]], [0.7 * 28.9, 2.89, 2.89, 2.89])
    assert_allclose(out["difference"], 28.9 - 1.0, rtol=1e-12)
    out = recursion_terms(world, mdp, up, v, (4, 4))
    assert [t["reward"] for t in out["terms"]] == [0.0, -1.0, -1.0, 0.0]
    assert_allclose(out["sum"], 0.7 * 0.9 * 19 + 0.1 * (-1 + 21.6) * 2 + 0.1 * 0.9 * 23)
    with pytest.raises(ValueError, match="^v must"):
        recursion_terms(world, mdp, up, np.zeros(24), (0, 0))


def _two_state(P, R) -> FiniteMDP:
    return FiniteMDP(np.asarray(P, dtype=float), np.asarray(R, dtype=float), 0.9, ("go",))


def test_q3_stationary_distribution_and_average_reward_by_hand():
    # 0 -> 1 always; 1 -> 0 w.p. 1/3, stays w.p. 2/3: d = (1/4, 3/4); r = (4, -2)
    mdp = _two_state([[[0.0, 1.0]], [[1 / 3, 2 / 3]]], [[4.0], [-2.0]])
    d, rho = long_run_average(mdp, np.ones((2, 1)))
    assert_allclose(d, [0.25, 0.75], rtol=1e-12)
    assert_allclose(rho, 0.25 * 4 - 0.75 * 2, rtol=1e-12)
    assert type(rho) is float
    # three states, a cycle 0 -> 1 -> 2 -> 0: uniform
    cyc = FiniteMDP(np.roll(np.eye(3), 1, axis=1)[:, None, :], np.zeros((3, 1)), 0.5, ("go",))
    assert_allclose(stationary_distribution(cyc, np.ones((3, 1))), [1 / 3] * 3, rtol=1e-12)
    # the uniform gridworld chain: d P = d, from the step function
    world = Gridworld()
    d = stationary_distribution(world.to_mdp(0.9), uniform_policy(world.to_mdp(0.9)))
    assert_allclose(d @ _chain(world, UNIFORM), d, rtol=0, atol=1e-12)
    assert_allclose(d.sum(), 1.0, rtol=0, atol=1e-12) and d.min() >= 0.0


def test_q3_stationary_distribution_refuses_two_recurrent_classes():
    # two absorbing states: singular, refused by name (it was numpy's bare "Singular matrix")
    stay = _two_state([[[1.0, 0.0]], [[0.0, 1.0]]], [[0.0], [0.0]])
    _raises(
        "pi induces no unique stationary distribution (the system is singular: the chain has "
        "more than one recurrent class)",
        stationary_distribution,
        stay,
        np.ones((2, 1)),
    )
    three = FiniteMDP(np.array([[[1.0, 0, 0]], [[0, 1.0, 0]], [[0.5, 0.5, 0]]]), np.zeros((3, 1)),
                      0.9, ("go",))  # fmt: skip
    with pytest.raises(ValueError, match="^pi induces no unique stationary distribution"):
        long_run_average(three, np.ones((3, 1)))
    # one absorbing state reached from a transient one: unique, d = (0, 1)
    absorb = _two_state([[[0.5, 0.5]], [[0.0, 1.0]]], [[1.0], [3.0]])
    d, rho = long_run_average(absorb, np.ones((2, 1)))
    assert_allclose(d, [0.0, 1.0], atol=1e-12) and rho == pytest.approx(3.0, abs=1e-12)


# --- the study, on a configuration unlike the default --------------------------------------------

CFG = PolicyEvaluationConfig(gamma=0.8, up_probabilities=PROBS, check_cell=(1, 3),
                             gammas=(0.3, 0.95), long_run_gammas=(0.5, 0.97))  # fmt: skip


@pytest.fixture
def study():
    # Not module-scoped: mutmut credits a function to the tests that call it, and a shared
    # fixture calls run() in its first test only, so the others would not be run on run's mutants.
    return run(CFG)


def test_q3_study_values_solve_their_equations(study):
    main, enter = Gridworld(), Gridworld(interpretation="enter")
    assert study["gamma"] == 0.8 and study["up_probabilities"] == PROBS
    _solves(main, UNIFORM, 0.8, study["v_uniform"])
    _solves(main, PROBS, 0.8, study["v_up"])
    _solves(enter, UNIFORM, 0.8, study["v_uniform_enter"])
    _solves(enter, PROBS, 0.8, study["v_up_enter"])
    assert list(study["gamma_sweep"]) == ["0.3", "0.95"]
    for key, g in (("0.3", 0.3), ("0.95", 0.95)):
        entry = study["gamma_sweep"][key]
        assert entry["gamma"] == g
        _solves(main, UNIFORM, g, entry["v_uniform"])
        _solves(main, PROBS, g, entry["v_up"])


def test_q3_study_recursion_and_iterative_checks(study):
    chk = study["recursion_check"]
    assert chk["uniform"]["cell"] == [1, 3] and chk["up"]["cell"] == [1, 3]
    assert chk["uniform_at_a"]["cell"] == [0, 1]
    v_uniform, v_up = np.asarray(study["v_uniform"]), np.asarray(study["v_up"])
    assert chk["uniform"]["v"] == v_uniform[1, 3] and chk["up"]["v"] == v_up[1, 3]
    assert [t["pi"] for t in chk["up"]["terms"]] == [0.4, 0.2, 0.3, 0.1]
    assert [t["pi"] for t in chk["uniform"]["terms"]] == [0.25] * 4
    assert chk["uniform_at_a"]["v"] == v_uniform[0, 1]
    for entry in (chk["uniform"], chk["up"], chk["uniform_at_a"]):
        assert abs(entry["difference"]) < 1e-9
    assert 0.0 <= chk["max_residual_uniform"] < 1e-9 and 0.0 <= chk["max_residual_up"] < 1e-9
    it = study["iterative_check"]
    assert it["tol"] == 1e-10 and 0.0 <= it["max_difference"] <= 1e-10
    # sweeps of iterative evaluation to 1e-10 at gamma 0.8: about log(1e-10) / log(0.8) ~ 100
    assert 60 <= it["sweeps"] <= 200


def test_q3_study_policy_comparison(study):
    comp = study["policy_comparison"]
    assert list(comp) == ["uniform", "up", "north", "toward_a", "greedy_uniform"]
    assert comp["uniform"]["label"] == "uniform random, 1/4 each"
    assert comp["up"]["label"] == "up-biased: north 0.7, others 0.1"
    assert comp["north"]["label"] == "always north"
    assert comp["toward_a"]["label"] == "hand-designed: north, then along row 0 toward A"
    assert comp["greedy_uniform"]["label"] == "greedy on the uniform values"
    main = Gridworld()
    v_uniform = np.asarray(study["v_uniform"])
    assert_allclose(comp["uniform"]["values"], v_uniform, rtol=0, atol=0)
    _solves(main, PROBS, 0.8, comp["up"]["values"])
    _solves(main, {"north": 1.0}, 0.8, comp["north"]["values"])
    assert comp["north"]["first_jump"] == [["none", "A", "none", "B", "none"]] * 5
    assert comp["toward_a"]["first_jump"] == [["A", "A", "A", "B", "B"]] * 5
    assert comp["uniform"]["first_jump"] is None and comp["up"]["first_jump"] is None
    for entry in comp.values():
        v = np.asarray(entry["values"])
        assert entry["mean"] == pytest.approx(v.mean(), abs=1e-12)
        assert entry["min"] == v.min() and entry["max"] == v.max()
        assert entry["states_above_uniform"] == int(np.sum(v > v_uniform + 1e-9))
        assert 0.0 <= entry["recursion_residual"] < 1e-9
    assert comp["uniform"]["states_above_uniform"] == 0
    # greedy on v_uniform improves every state it changes (policy improvement theorem)
    assert comp["greedy_uniform"]["states_above_uniform"] > 0
    assert np.all(np.asarray(comp["greedy_uniform"]["values"]) >= v_uniform - 1e-9)


def test_q3_study_long_run_average(study):
    main = Gridworld()
    assert list(study["long_run"]) == ["uniform", "up"]
    for key, probs in (("uniform", UNIFORM), ("up", PROBS)):
        entry = study["long_run"][key]
        d = np.asarray(entry["stationary"]).ravel()
        assert_allclose(d @ _chain(main, probs), d, rtol=0, atol=1e-12)
        assert_allclose(d.sum(), 1.0, atol=1e-12)
        rho = entry["average_reward"]
        assert_allclose(rho, d @ _mean_reward(main, probs), rtol=1e-12, atol=1e-14)
        assert list(entry["mean_value_by_gamma"]) == ["0.5", "0.97"]
        for gk, g in (("0.5", 0.5), ("0.97", 0.97)):
            m = entry["mean_value_by_gamma"][gk]
            assert m["gamma"] == g
            # the values at g solve their equation: their mean, extremes and scaled mean follow
            v = _solve_by_iteration(main, probs, g)
            assert_allclose(m["mean"], v.mean(), rtol=1e-9)
            assert_allclose([m["min"], m["max"]], [v.min(), v.max()], rtol=1e-9, atol=1e-9)
            assert_allclose(m["scaled_mean"], (1 - g) * m["mean"], rtol=1e-12)
            assert_allclose(m["rho_over_one_minus_gamma"], rho / (1 - g), rtol=1e-12)


def _solve_by_iteration(world: Gridworld, probs: dict, gamma: float) -> np.ndarray:
    """Value iteration of the fixed policy on the step function, to 1e-12."""
    v = np.zeros((world.size, world.size))
    for _ in range(5000):
        new = _expectation(world, probs, gamma, v)
        if np.max(np.abs(new - v)) < 1e-12 * (1 - gamma):
            return new
        v = new
    raise AssertionError("no convergence")
