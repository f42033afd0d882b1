"""Q5-Q6's study (bellman.experiments.optimal_gridworld) and the in-place value iteration.

Checked by routes of their own: closed forms derived by hand, the Bellman optimality equation
written with :meth:`Gridworld.step`, policy iteration's exact ``v*``, other boards, and random
MDPs for the in-place sweep (hypothesis).

Hand derivations (gamma = 0.9, main reading: any action IN A jumps to A' with +10): from
A' = (4, 1) the agent walks 4 moves north back to A and acts once more, so the cycle has 5
steps and one reward: ``v*(A) = 10 / (1 - gamma^5)``; B' = (2, 3) is also 4 moves from A, so
``v*(B) = 5 + gamma^5 v*(A)``. Alternate reading (moving INTO A jumps): the fourth move north
from A' enters A, ``W_A = 10 / (1 - gamma^4)``; B' is two moves from entering B again,
``W_B = 5 / (1 - gamma^2)``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman import schema
from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.experiments.optimal_gridworld import (
    RATIO_FLOOR,
    OptimalGridworldConfig,
    SolvedGridworld,
    bound_record,
    closed_form_values,
    draw_starts,
    heads_for,
    optimal_trajectory,
    run,
    vi_errors,
)
from bellman.mdp import FiniteMDP
from bellman.planning import policy_iteration, value_iteration, value_iteration_in_place
from bellman.reporting.io import dumps_json

G = 0.9
V_A = 10.0 / (1.0 - G**5)


# Not module-scoped: mutation testing credits a function to the tests that call it. The bound
# is studied at 0.5 (and the main 0.9) only: 0.99 takes long and adds no other case here.
@pytest.fixture
def result():
    return run(OptimalGridworldConfig(bound_gammas=(0.5,)))


@pytest.fixture
def fragment(result):
    return json.loads(dumps_json(result.fragment()))  # as the report and a grader read it


@pytest.mark.parametrize(
    ("settings", "match"),
    [
        ({"gamma": 1.0}, "gamma"),
        ({"gamma": "0.9"}, "gamma"),
        ({"bound_gammas": (1.0,)}, "bound_gammas"),
        ({"bound_gammas": (0.5, 0.5)}, "bound_gammas"),
        ({"bound_gammas": "0.5"}, "bound_gammas"),
        ({"tol": 0.0}, "tol"),
        ({"max_iter": 0}, "max_iter"),
        ({"interpretations": "in"}, "interpretations"),
        ({"interpretations": ("in", "in")}, "interpretations.*repeat"),
        ({"interpretations": ("in", "side")}, r"interpretations\[1\]"),
        ({"interpretations": ("enter",)}, "interpretations.*main one"),
        ({"n_starts": 26}, "n_starts"),
        ({"n_starts": 2.5}, "n_starts"),
        ({"horizon": 0}, "horizon"),
        ({"horizon": True}, "horizon"),
        ({"seed": -1}, "seed"),
    ],
)
def test_q6_config_refuses_bad_settings_by_name(settings, match):
    with pytest.raises(ValueError, match="^" + match):
        OptimalGridworldConfig(**settings)


def test_q6_helpers_refuse_what_is_not_theirs():
    vi = value_iteration(Gridworld().to_mdp(G))
    for call, match in (
        (lambda: run({"gamma": 0.9}), "config"),
        (lambda: closed_form_values(Gridworld(), 1.0), "gamma"),
        (lambda: closed_form_values("world", G), "world"),
        (lambda: closed_form_values(Gridworld(a_prime=(0, 3)), G), "the closed form needs A'"),
        (lambda: draw_starts(25, 5, 26, 0), "n_starts"),
        (lambda: draw_starts(25, 5, 2, 0.5), "seed"),
        (lambda: vi_errors(3, 0.5, 1e-9, 10), "world must be a Gridworld"),
        (lambda: optimal_trajectory("w", vi.policy, vi.values, G, (0, 0), 2), "world must be a"),
        (lambda: draw_starts(0, 5, 0, 0), "n_cells"),
        (lambda: draw_starts(25, 0, 1, 0), "size"),
        (lambda: draw_starts(25, 5, -1, 0), "n_starts"),
        (lambda: optimal_trajectory(Gridworld(), vi.policy, vi.values[:24], G, (0, 0), 2), "v_"),
        (lambda: optimal_trajectory(Gridworld(), vi.policy, vi.values, G, (0, 0), -1), "horizon"),
        (lambda: optimal_trajectory(Gridworld(), vi.policy, vi.values, G, (5, 0), 1), "start"),
    ):
        with pytest.raises(ValueError, match="^" + match):
            call()


def test_q6_v_star_of_both_readings_matches_the_hand_closed_forms(fragment):
    v, v_b = np.asarray(fragment["v_star"]), 5.0 + G**5 * V_A
    for cell, value in {(0, 1): V_A, (4, 1): G**4 * V_A, (0, 3): v_b, (2, 3): G**4 * V_A,
                        (0, 4): G * v_b, (4, 4): G**7 * V_A}.items():  # fmt: skip
        assert_allclose(v[cell], value, rtol=1e-9, err_msg=str(cell))
    w_a, w_b = 10.0 / (1.0 - G**4), 5.0 / (1.0 - G**2)
    v = np.asarray(fragment["v_star_enter"])
    for cell, value in {(4, 1): G**3 * w_a, (1, 1): w_a, (0, 1): G * w_a, (2, 3): G * w_b,
                        (0, 4): w_b}.items():  # fmt: skip
        assert_allclose(v[cell], value, rtol=1e-9, err_msg=str(cell))


def _board(interpretation):
    return Gridworld(size=4, a=(1, 2), a_prime=(3, 2), b=(3, 0), b_prime=(0, 0),
                     reward_a=6.0, reward_b=4.0, interpretation=interpretation)  # fmt: skip


@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.9, 0.99])
@pytest.mark.parametrize("world", [Gridworld(), Gridworld(interpretation="enter"),
                                   _board("in"), _board("enter")])  # fmt: skip
def test_q6_closed_form_equals_policy_iteration_on_every_board(gamma, world):
    cf = closed_form_values(world, gamma)
    assert_allclose(cf.values, world.grid(policy_iteration(world.to_mdp(gamma)).values),
                    rtol=1e-10, atol=1e-10)  # fmt: skip
    prime = {"A": world.a_prime, "B": world.b_prime}
    reward = {"A": world.reward_a, "B": world.reward_b}
    for t in "AB":
        assert_allclose(cf.worth[t], reward[t] + gamma * cf.values[prime[t]], rtol=1e-12)
    grid = heads_for(cf)
    va, vb = cf.value_via["A"], cf.value_via["B"]
    for (r, c), x in np.ndenumerate(va):
        assert grid[r][c] == ("A" if x > vb[r, c] else "B" if vb[r, c] > x else "both")


def test_q6_a_closed_form_is_returned_only_as_a_fixed_point():
    # Two penalties and gamma near 1: worths near -2e6, whose rounding (~1e-10) exceeds the
    # 1e-12 margin by which the candidate solutions are compared; the best one may be passed over.
    world = Gridworld(size=4, a=(2, 2), a_prime=(0, 0), b=(3, 1), b_prime=(1, 3),
                      reward_a=-10.0, reward_b=-10.0)  # fmt: skip
    gamma = 0.999999
    try:
        cf = closed_form_values(world, gamma)
    except RuntimeError as err:  # refused: "not self-consistent"
        assert "self-consistent" in str(err)
        return
    for t, prime, reward in (("A", world.a_prime, -10.0), ("B", world.b_prime, -10.0)):
        want = reward + gamma * cf.values[prime]
        assert cf.worth[t] == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_q6_closed_form_step_counts_by_hand():
    main = closed_form_values(Gridworld(), G)
    assert (main.steps_to["A"][4, 4], main.steps_to["A"][0, 4], main.steps_to["A"][0, 3]) == (
        8, 6, -1,
    )  # fmt: skip
    assert main.steps_to["B"][0, 4] == 2 and main.target == {"A": "A", "B": "A"}
    assert closed_form_values(Gridworld(), 0.5).target == {"A": "A", "B": "B"}
    alt = closed_form_values(Gridworld(interpretation="enter"), G)
    assert alt.steps_to["A"][4, 1] == 4 and alt.steps_to["A"][0, 1] == 2
    other = closed_form_values(_board("in"), 0.8)
    assert other.steps == {"A'->A": 3, "A'->B": 3, "B'->A": 4, "B'->B": 4}


@pytest.mark.parametrize(("interp", "suffix"), [("in", ""), ("enter", "_enter")])
def test_q6_optimal_actions_satisfy_the_optimality_equation_of_the_step_function(
    fragment, interp, suffix
):
    world, v = Gridworld(interpretation=interp), np.asarray(fragment[f"v_star{suffix}"])
    policy, q = fragment[f"policy_star{suffix}"], np.asarray(fragment[f"q_star{suffix}"])
    for (r, c), value in np.ndenumerate(v):
        for a, name in enumerate(ACTIONS):
            (r2, c2), reward = world.step((r, c), name)
            assert_allclose(q[5 * r + c, a], reward + G * v[r2, c2], atol=1e-10)
            if name in policy[r][c]:
                assert_allclose(reward + G * v[r2, c2], value, atol=1e-10)
            else:
                assert reward + G * v[r2, c2] < value - 1e-6
    opt = fragment["optimality"][interp]
    assert opt["same_actions_as_pi"] and opt["bellman_gap"] <= fragment["vi_tol"]
    assert opt["off_board_actions"] == 0
    assert fragment["policy_star"][0][1] == list(ACTIONS)  # in A every action jumps
    assert fragment["policy_star"][4][0] == ["north", "east"]  # two shortest paths


@pytest.mark.parametrize(
    ("key", "interp"), [("trajectories", "in"), ("trajectories_enter", "enter")]
)
def test_q6_trajectories_follow_the_greedy_policy_from_the_documented_starts(fragment, key, interp):
    world, suffix = Gridworld(interpretation=interp), "" if interp == "in" else "_enter"
    v, policy = np.asarray(fragment[f"v_star{suffix}"]), fragment[f"policy_star{suffix}"]
    trajs, horizon = fragment[key], fragment["trajectory_horizon"]
    starts = np.random.default_rng(fragment["trajectory_seed"]).choice(25, len(trajs), False)
    assert [t["start"] for t in trajs] == [list(divmod(int(s), 5)) for s in starts]
    for t in trajs:
        assert len(t["cells"]) == horizon + 1 and t["cells"][0] == t["start"]
        for k in range(horizon):
            r, c = t["cells"][k]
            action = next(a for a in ACTIONS if a in policy[r][c])  # the documented tie-break
            nxt, reward = world.step((r, c), action)
            assert (t["actions"][k], list(nxt), t["rewards"][k]) == (action, t["cells"][k + 1],
                                                                   reward)  # fmt: skip
        ret = sum(G**k * x for k, x in enumerate(t["rewards"]))
        assert_allclose(t["discounted_return"], ret, rtol=1e-12, atol=1e-12)
        assert_allclose(ret + G**horizon * v[tuple(t["cells"][-1])], v[tuple(t["start"])],
                        atol=1e-10)  # fmt: skip
        paid = [k for k, x in enumerate(t["rewards"], start=1) if x > 0]
        assert t["first_reward_step"] == (paid[0] if paid else None)


def test_q6_draw_starts_are_the_documented_draw():
    cells = np.random.default_rng(5).choice(36, size=7, replace=False)
    assert draw_starts(36, 6, 7, 5) == [(int(s) // 6, int(s) % 6) for s in cells]
    assert draw_starts(25, 5, 0, 1) == []


def test_q6_error_curves_respect_the_bound_up_to_rounding(fragment):
    for key, e in fragment["vi_errors_by_gamma"].items():
        e, g = np.asarray(e), float(key)
        v = policy_iteration(Gridworld().to_mdp(g)).values
        assert_allclose(e[0], np.max(np.abs(v)), rtol=1e-12)
        assert np.all(e <= g ** np.arange(e.size) * e[0] + 1e-12), key
        assert (
            e[-1] <= fragment["vi_tol"]
            and e.size == len(fragment["vi_residuals_by_gamma"][key]) + 1
        )
        assert fragment["vi_bound_by_gamma"][key]["initial_error_cells"] == [[0, 1]]


def test_q6_bound_record_by_hand():
    # e = (8, 4, 2.5, 1e-7), gamma 1/2: bound (8, 4, 2, 1): the error is above it at t = 2.
    e, res = np.array([8.0, 4.0, 2.5, 1e-7]), np.array([4.0, 1.5, 2.0])
    out = bound_record(e, res, 0.5, np.array([-8.0, 1.0, 8.0, 0.0]))
    assert (out["max_excess"], out["above_bound"], out["iterates"]) == (0.5, 1, 4)
    assert out["ratio_floor"] == RATIO_FLOOR and out["ratio_gap"] == 0.25  # 1e-7 is below it
    assert out["estimate_margin"] == min(4.0 - 4.0, 1.5 - 2.5, 2.0 - 1e-7)
    assert (out["estimate_last"], out["estimate_before_last"]) == (2.0, 1.5)
    assert out["sweeps_times_log"] == pytest.approx(3 * np.log(2.0))
    assert out["initial_error_cells"] == [[0, 0], [1, 0]]  # |v*| = 8 at states 0 and 2 (n = 2)


def test_q6_fragment_records_what_the_report_reads(result, fragment, undeclared):
    assert undeclared(fragment, "gridworld") == []
    for key in fragment:  # each value as results.json declares it
        schema.read({"gridworld": fragment}, f"gridworld.{key}")
    assert fragment["vi_errors"] == fragment["vi_errors_by_gamma"][repr(result.config.gamma)]
    for g, errors in result.vi_errors_by_gamma.items():
        key, residuals = repr(g), result.vi_residuals_by_gamma[g]
        v = policy_iteration(Gridworld().to_mdp(g)).values
        assert fragment["vi_bound_by_gamma"][key] == json.loads(
            dumps_json(bound_record(errors, residuals, g, v))
        )
        assert fragment["vi_iterations_by_gamma"][key] == residuals.size
    for interp in ("in", "enter"):
        cf = fragment["closed_forms"][interp]
        assert cf["heads_for"] == heads_for(result.solved[interp].closed_form)
    assert fragment["closed_forms"]["in"]["heads_for"][0] == ["A", "A", "A", "B", "B"]


# --- the in-place (Gauss-Seidel) sweep --------------------------------------------------------


@pytest.mark.parametrize(("gamma", "interp"), [(0.5, "in"), (0.9, "in"), (0.9, "enter")])
def test_q6_in_place_and_synchronous_sweeps_reach_the_same_v_star(gamma, interp):
    mdp = Gridworld(interpretation=interp).to_mdp(gamma)
    exact = policy_iteration(mdp)
    sync, inplace = value_iteration(mdp, tol=1e-10), value_iteration_in_place(mdp, tol=1e-10)
    for res in (sync, inplace):
        assert np.max(np.abs(res.values - exact.values)) <= 1e-10
        assert np.array_equal(res.policy, exact.policy)
    assert inplace.iterations < sync.iterations


def _gauss_seidel(mdp, v):
    v = v.copy()
    P = mdp.P.reshape(mdp.n_states * mdp.n_actions, mdp.n_states)
    for s in range(mdp.n_states):
        v[s] = max(mdp.expected_reward[s, a] + mdp.gamma * P[s * mdp.n_actions + a] @ v
                   for a in range(mdp.n_actions))  # fmt: skip
    return v


@given(
    st.integers(2, 6), st.integers(1, 3), st.floats(0.05, 0.97), st.integers(0, 2**32 - 1),
    st.floats(1e-9, 1e-2),
)  # fmt: skip
def test_q6_in_place_stopping_rule_is_sound_on_random_mdps(n_s, n_a, gamma, seed, tol):
    rng = np.random.default_rng(seed)
    P = rng.dirichlet(np.ones(n_s) * 0.5, size=(n_s, n_a))
    mdp = FiniteMDP(P, rng.normal(size=(n_s, n_a, n_s)), gamma, tuple(f"a{i}" for i in range(n_a)))
    res = value_iteration_in_place(mdp, tol=tol)
    v_star = policy_iteration(mdp).values
    assert np.max(np.abs(res.values - v_star)) <= tol * (1 + 1e-9) + 1e-12
    # The sweep is the Gauss-Seidel map, written out, and it contracts by gamma toward v*.
    v, errs = np.zeros(n_s), [np.max(np.abs(v_star))]
    for _ in range(res.iterations):
        v = _gauss_seidel(mdp, v)
        errs.append(np.max(np.abs(v - v_star)))
    assert_allclose(v, res.values, rtol=0, atol=1e-12)
    assert np.all(np.asarray(errs[1:]) <= gamma * np.asarray(errs[:-1]) + 1e-12)


def test_q6_in_place_refuses_gamma_one_and_bad_tolerances():
    episodic = FiniteMDP(np.eye(2)[:, None, :], np.zeros((2, 1)), 1.0, ("go",),
                         terminal=np.array([True, True]))  # fmt: skip
    with pytest.raises(ValueError, match="gamma < 1"):
        value_iteration_in_place(episodic)
    mdp = Gridworld().to_mdp(G)
    for kwargs, match in (({"tol": 0.0}, "tol"), ({"max_iter": 0}, "max_iter"),
                          ({"v0": np.zeros(3)}, "v0")):  # fmt: skip
        with pytest.raises(ValueError, match="^" + match):
            value_iteration_in_place(mdp, **kwargs)
    sparse = Gridworld().to_mdp(G, sparse=True)
    assert_allclose(value_iteration_in_place(sparse).values, value_iteration_in_place(mdp).values,
                    rtol=0, atol=1e-12)  # fmt: skip


def test_q6_study_records_the_in_place_sweeps(fragment):
    for interp in ("in", "enter"):
        rec = fragment["optimality"][interp]["in_place"]
        mdp = Gridworld(interpretation=interp).to_mdp(G)
        res = value_iteration_in_place(mdp, tol=fragment["vi_tol"])
        assert rec["iterations"] == res.iterations and rec["same_actions_as_pi"]
        assert rec["pi_max_diff"] == np.max(np.abs(res.values - policy_iteration(mdp).values))
    for key, n in fragment["vi_in_place_iterations_by_gamma"].items():
        mdp = Gridworld().to_mdp(float(key))
        assert n == value_iteration_in_place(mdp, tol=fragment["vi_tol"]).iterations


def test_q6_config_keeps_what_it_was_given():
    cfg = OptimalGridworldConfig(
        gamma=np.float64(0.5), max_iter=7, seed=np.int64(0), n_starts=np.int64(2)
    )
    assert (cfg.gamma, cfg.max_iter, cfg.seed, cfg.n_starts) == (0.5, 7, 0, 2)
    assert type(cfg.gamma) is float and type(cfg.n_starts) is int and type(cfg.seed) is int


def test_q6_optimality_record_counts_optimal_moves_off_the_board():
    # With a bump worth +5 (50 forever, more than any cycle), bumping is optimal at the edges.
    world = Gridworld(off_board=5.0)
    mdp = world.to_mdp(G)
    vi, pi, inplace = value_iteration(mdp), policy_iteration(mdp), value_iteration_in_place(mdp)
    record = SolvedGridworld(world, vi, pi, inplace, [], None, {}, {}).optimality_record()
    off = sum(
        world.step(world.cell(int(s)), int(a)) == (world.cell(int(s)), 5.0)
        for s, a in np.argwhere(vi.policy)
    )
    assert record["off_board_actions"] == off > 0
    assert record["in_place"]["iterations"] == inplace.iterations


def test_q6_fragment_records_the_evaluations_and_closed_forms_at_its_tolerance():
    # A loose tolerance, so that every recorded distance is the study's, at its tolerance.
    out = run(OptimalGridworldConfig(bound_gammas=(0.5,), tol=1e-3)).fragment()
    world = Gridworld()
    assert out["pi_iterations"] == policy_iteration(world.to_mdp(G)).iterations
    cf = out["closed_forms"]["in"]
    vi = world.grid(value_iteration(world.to_mdp(G), tol=1e-3).values)
    assert cf["max_abs_diff"] == np.max(np.abs(closed_form_values(world, G).values - vi))
    assert cf["max_abs_diff_by_gamma"]["0.9"] == cf["max_abs_diff"] > 1e-9
    assert cf["target_by_gamma"] == {
        "0.5": closed_form_values(world, 0.5).target,
        "0.9": closed_form_values(world, G).target,
    }


@pytest.mark.parametrize("interpretation", ["in", "enter"])
def test_q6_closed_form_holds_with_special_cells_on_the_last_column(interpretation):
    world = Gridworld(size=4, a=(1, 3), a_prime=(3, 1), b=(2, 0), b_prime=(0, 0),
                      reward_a=6.0, reward_b=4.0, interpretation=interpretation)  # fmt: skip
    for gamma in (0.5, 0.9):
        cf = closed_form_values(world, gamma)
        want = world.grid(policy_iteration(world.to_mdp(gamma)).values)
        assert_allclose(cf.values, want, rtol=1e-10, atol=1e-10)
