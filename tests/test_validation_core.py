"""Bad input to the model and the planners (Q1-Q6 core: mdp, planning, planning_fast).

Every case must raise ValueError whose message names the parameter; nothing is accepted
silently. gamma = 1 is refused unless termination is certain (for the given policy, or for
every policy in control), which is decided on the model's graph.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from bellman.envs.chain import chain_mdp
from bellman.envs.gridworld import Gridworld
from bellman.mdp import (
    FiniteMDP,
    P_pi,
    deterministic_policy,
    expected_steps,
    improper_states,
    max_expected_steps,
    policy_from_probabilities,
    r_pi,
    require_termination,
    uniform_policy,
)
from bellman.planning import (
    bellman_expectation,
    bellman_optimality,
    greedy_action,
    greedy_mask,
    greedy_policy,
    iterative_policy_evaluation,
    linear_system,
    policy_evaluation,
    policy_from_mask,
    policy_iteration,
    q_from_v,
    value_iteration,
)
from bellman.planning_fast import (
    bellman_optimality_deterministic,
    deterministic_tables,
    lu_multiply_adds,
    policy_evaluation_sparse,
    value_iteration_deterministic,
)
from validation_cases import case, check_refused

P2 = np.array([[[0.0, 1.0]], [[1.0, 0.0]]])  # two states swapping, one action
R2 = np.zeros((2, 1))
MDP = FiniteMDP(P2, R2, 0.9, ("go",))
GRID = Gridworld().to_mdp(0.9)
PI = np.ones((2, 1))
NXT, REW = Gridworld().tables()


def mdp(**kw):
    args = dict(P=P2, R=R2, gamma=0.9, action_names=("go",))
    args.update(kw)
    return lambda: FiniteMDP(**args)


def _episodic(gamma=1.0):
    # 0 --stay--> 0 or --end--> 1 (terminal); from 0 "end" terminates, "stay" never does.
    P = np.zeros((2, 2, 2))
    P[0, 0, 0] = 1.0
    P[0, 1, 1] = 1.0
    P[1, :, 1] = 1.0
    return FiniteMDP(P, np.zeros((2, 2)), gamma, ("stay", "end"), terminal=np.array([False, True]))


EPI = _episodic()
STAY = np.array([[1.0, 0.0], [1.0, 0.0]])

CASES = [
    # FiniteMDP: gamma
    case("mdp-gamma-bool", mdp(gamma=True), "gamma"),
    case("mdp-gamma-str", mdp(gamma="0.9"), "gamma"),
    case("mdp-gamma-none", mdp(gamma=None), "gamma"),
    case("mdp-gamma-nan", mdp(gamma=float("nan")), "gamma"),
    case("mdp-gamma-inf", mdp(gamma=float("inf")), "gamma"),
    case("mdp-gamma-negative", mdp(gamma=-0.1), "gamma"),
    case("mdp-gamma-above-one", mdp(gamma=1.1), "gamma"),
    case("mdp-gamma-list", mdp(gamma=[0.9]), "gamma"),
    case("mdp-gamma-array", mdp(gamma=np.array([0.9])), "gamma"),
    case("mdp-gamma-complex", mdp(gamma=0.9 + 0j), "gamma"),
    case("mdp-gamma-np-bool", mdp(gamma=np.bool_(True)), "gamma"),
    # FiniteMDP: P
    case("mdp-P-str", mdp(P="abc"), "P"),
    case("mdp-P-none", mdp(P=None), "P"),
    case("mdp-P-bool", mdp(P=P2.astype(bool)), "P"),
    case("mdp-P-strings", mdp(P=P2.astype(str)), "P"),
    case("mdp-P-nan", mdp(P=np.where(P2 > 0, np.nan, 0.0)), "P"),
    case("mdp-P-2d", mdp(P=np.eye(2)), "P"),
    case("mdp-P-negative", mdp(P=np.array([[[-0.5, 1.5]], [[1.0, 0.0]]])), "P"),
    case("mdp-P-not-summing", mdp(P=np.array([[[0.5, 0.4]], [[1.0, 0.0]]])), "P"),
    case("mdp-P-ragged", mdp(P=[[[0.0, 1.0]], [[1.0]]]), "P"),
    case("mdp-P-empty", mdp(P=np.zeros((0, 1, 0)), R=np.zeros((0, 1))), "P"),
    case("mdp-P-sparse-not-summing", mdp(P=sp.csr_array(np.array([[0.0, 1.0], [0.3, 0.3]]))), "P"),
    case("mdp-P-sparse-bool", mdp(P=sp.csr_array(np.array([[False, True], [True, False]]))), "P"),
    # FiniteMDP: R
    case("mdp-R-str", mdp(R="x"), "R"),
    case("mdp-R-none", mdp(R=None), "R"),
    case("mdp-R-bool", mdp(R=np.zeros((2, 1), bool)), "R"),
    case("mdp-R-nan", mdp(R=np.full((2, 1), np.nan)), "R"),
    case("mdp-R-shape", mdp(R=np.zeros((3, 1))), "R"),
    case("mdp-R-strings", mdp(R=[["1"], ["2"]]), "R"),
    case("mdp-R-3d-with-sparse", mdp(P=sp.csr_array(np.eye(2)[::-1]), R=np.zeros((2, 1, 2))), "R"),
    # FiniteMDP: names and terminal
    case("mdp-action-names-str", mdp(action_names="go"), "action_names"),
    case("mdp-action-names-int", mdp(action_names=(1,)), "action_names"),
    case("mdp-action-names-too-many", mdp(action_names=("a", "b")), "action_names"),
    case("mdp-action-names-none", mdp(action_names=None), "action_names"),
    case("mdp-state-names-count", mdp(state_names=("x",)), "state_names"),
    case("mdp-state-names-ints", mdp(state_names=(1, 2)), "state_names"),
    case("mdp-state-names-repeated", mdp(state_names=("x", "x")), "state_names"),
    case("mdp-terminal-ints", mdp(terminal=[0, 1]), "terminal"),
    case("mdp-terminal-str", mdp(terminal="ab"), "terminal"),
    case("mdp-terminal-shape", mdp(terminal=np.array([True])), "terminal"),
    case("mdp-terminal-not-absorbing", mdp(terminal=np.array([False, True])), "terminal"),
    case("with-gamma-str", lambda: MDP.with_gamma("0.5"), "gamma"),
    # policies
    case("uniform-policy-not-mdp", lambda: uniform_policy("mdp"), "mdp"),
    case("P-pi-str", lambda: P_pi(MDP, "uniform"), "pi"),
    case("P-pi-none", lambda: P_pi(MDP, None), "pi"),
    case("r-pi-bool", lambda: r_pi(MDP, np.ones((2, 1), bool)), "pi"),
    case("r-pi-nan", lambda: r_pi(MDP, np.full((2, 1), np.nan)), "pi"),
    case("pe-pi-shape", lambda: policy_evaluation(MDP, np.ones((3, 1))), "policy|pi"),
    case("pe-pi-not-summing", lambda: policy_evaluation(MDP, np.full((2, 1), 0.5)), "pi"),
    case(
        "pe-pi-negative",
        lambda: policy_evaluation(GRID, np.full((25, 4), [-0.5, 0.5, 0.5, 0.5])),
        "pi",
    ),
    case("pe-pi-strings", lambda: policy_evaluation(MDP, [["1"], ["1"]]), "pi"),
    case("pe-method-unknown", lambda: policy_evaluation(MDP, PI, method="fast"), "method"),
    case("pe-method-int", lambda: policy_evaluation(MDP, PI, method=1), "method"),
    case("pe-method-none", lambda: policy_evaluation(MDP, PI, method=None), "method"),
    case("pe-mdp-str", lambda: policy_evaluation("mdp", PI), "mdp"),
    case("pe-mdp-none", lambda: policy_evaluation(None, PI), "mdp"),
    case("linear-system-pi-str", lambda: linear_system(MDP, "pi"), "pi"),
    case("ipe-pi-shape", lambda: iterative_policy_evaluation(MDP, np.ones((2, 2))), "policy|pi"),
    case("ipe-tol-str", lambda: iterative_policy_evaluation(MDP, PI, tol="x"), "tol"),
    case("ipe-max-iter-zero", lambda: iterative_policy_evaluation(MDP, PI, max_iter=0), "max_iter"),
    case("ipe-v0-nan", lambda: iterative_policy_evaluation(MDP, PI, v0=[np.nan, 0]), "v0"),
    case("probs-list", lambda: policy_from_probabilities(GRID, [0.25] * 4), "probs"),
    case("probs-unknown", lambda: policy_from_probabilities(GRID, {"up": 1.0}), "action"),
    case("probs-str-value", lambda: policy_from_probabilities(GRID, {"north": "1"}), "north"),
    case("probs-bool-value", lambda: policy_from_probabilities(GRID, {"north": True}), "north"),
    case("probs-nan", lambda: policy_from_probabilities(GRID, {"north": np.nan}), "north"),
    case(
        "probs-not-summing",
        lambda: policy_from_probabilities(GRID, {"north": 0.5}),
        "probabilities",
    ),
    case("probs-int-key", lambda: policy_from_probabilities(GRID, {0: 1.0}), "probs"),
    case("det-actions-floats", lambda: deterministic_policy(MDP, [0.0, 0.0]), "actions"),
    case("det-actions-length", lambda: deterministic_policy(MDP, [0]), "actions"),
    case("det-actions-range", lambda: deterministic_policy(MDP, [0, 1]), "actions"),
    case("det-actions-bool", lambda: deterministic_policy(MDP, [True, False]), "actions"),
    case("det-actions-str", lambda: deterministic_policy(MDP, "00"), "actions"),
    # operators
    case("q-from-v-str", lambda: q_from_v(MDP, "v"), "v"),
    case("q-from-v-bool", lambda: q_from_v(MDP, [True, False]), "v"),
    case("q-from-v-nan", lambda: q_from_v(MDP, [np.nan, 0.0]), "v"),
    case("q-from-v-shape", lambda: q_from_v(MDP, [0.0]), "v"),
    case("q-from-v-not-mdp", lambda: q_from_v("mdp", [0.0, 0.0]), "mdp"),
    case("expectation-v-inf", lambda: bellman_expectation(MDP, PI, [np.inf, 0]), "v"),
    case("optimality-v-shape", lambda: bellman_optimality(MDP, np.zeros((2, 1))), "v"),
    case("greedy-policy-atol-str", lambda: greedy_policy(MDP, [0, 0], atol="1e-9"), "atol"),
    case("greedy-mask-str", lambda: greedy_mask("q"), "q"),
    case("greedy-mask-nan", lambda: greedy_mask([[np.nan, 1.0]]), "q"),
    case("greedy-mask-slack-negative", lambda: greedy_mask([[0.0, 1.0]], slack=-1.0), "slack"),
    case("greedy-mask-scalar", lambda: greedy_mask(1.0), "q"),
    case("greedy-action-no-true", lambda: greedy_action([[False, False]]), "mask"),
    case("greedy-action-1d", lambda: greedy_action([True, False]), "mask"),
    case("greedy-action-ints", lambda: greedy_action([[0, 1]]), "mask"),
    case("greedy-action-str", lambda: greedy_action("mask"), "mask"),
    case("policy-from-mask-floats", lambda: policy_from_mask([[0.5, 0.5]]), "mask"),
    # value iteration and policy iteration
    case("vi-tol-zero", lambda: value_iteration(GRID, tol=0.0), "tol"),
    case("vi-tol-negative", lambda: value_iteration(GRID, tol=-1.0), "tol"),
    case("vi-tol-nan", lambda: value_iteration(GRID, tol=np.nan), "tol"),
    case("vi-tol-inf", lambda: value_iteration(GRID, tol=np.inf), "tol"),
    case("vi-tol-str", lambda: value_iteration(GRID, tol="small"), "tol"),
    case("vi-tol-bool", lambda: value_iteration(GRID, tol=True), "tol"),
    case("vi-max-iter-zero", lambda: value_iteration(GRID, max_iter=0), "max_iter"),
    case("vi-max-iter-float", lambda: value_iteration(GRID, max_iter=2.5), "max_iter"),
    case("vi-max-iter-bool", lambda: value_iteration(GRID, max_iter=True), "max_iter"),
    case("vi-max-iter-str", lambda: value_iteration(GRID, max_iter="10"), "max_iter"),
    case("vi-max-iter-np-float", lambda: value_iteration(GRID, max_iter=np.float64(5)), "max_iter"),
    case("vi-v0-shape", lambda: value_iteration(GRID, v0=np.zeros(3)), "v0"),
    case("vi-v0-nan", lambda: value_iteration(GRID, v0=np.full(25, np.nan)), "v0"),
    case(
        "vi-record-history-str",
        lambda: value_iteration(GRID, record_history="yes"),
        "record_history",
    ),
    case(
        "vi-record-history-int", lambda: value_iteration(GRID, record_history=1), "record_history"
    ),
    case("vi-not-mdp", lambda: value_iteration({"P": P2}), "mdp"),
    case("pi-max-iter-zero", lambda: policy_iteration(GRID, max_iter=0), "max_iter"),
    case("pi-max-iter-bool", lambda: policy_iteration(GRID, max_iter=True), "max_iter"),
    case("pi-method-unknown", lambda: policy_iteration(GRID, method="lu"), "method"),
    # gamma = 1: only when termination is certain
    case("gamma1-vi-continuing", lambda: value_iteration(GRID.with_gamma(1.0)), "gamma"),
    case("gamma1-pe-continuing", lambda: policy_evaluation(MDP.with_gamma(1.0), PI), "gamma"),
    case("gamma1-pe-improper-policy", lambda: policy_evaluation(EPI, STAY), "gamma"),
    case("gamma1-ipe-improper-policy", lambda: iterative_policy_evaluation(EPI, STAY), "gamma"),
    case(
        "gamma1-ipe-continuing",
        lambda: iterative_policy_evaluation(MDP.with_gamma(1.0), PI),
        "gamma",
    ),
    case("gamma1-vi-some-policy-improper", lambda: value_iteration(EPI), "gamma"),
    case("gamma1-pi-some-policy-improper", lambda: policy_iteration(EPI), "gamma"),
    case("gamma1-vi-chain-cycle", lambda: value_iteration(chain_mdp(gamma=1.0)), "gamma"),
    case("gamma1-pi-chain-cycle", lambda: policy_iteration(chain_mdp(gamma=1.0)), "gamma"),
    # planning_fast
    case(
        "tables-next-float",
        lambda: value_iteration_deterministic(NXT.astype(float), REW, 0.9),
        "next_state",
    ),
    case(
        "tables-next-bool", lambda: value_iteration_deterministic(NXT > 3, REW, 0.9), "next_state"
    ),
    case("tables-next-str", lambda: value_iteration_deterministic("nxt", REW, 0.9), "next_state"),
    case(
        "tables-next-range", lambda: value_iteration_deterministic(NXT + 1, REW, 0.9), "next_state"
    ),
    case(
        "tables-next-negative",
        lambda: value_iteration_deterministic(NXT - 1, REW, 0.9),
        "next_state",
    ),
    case(
        "tables-next-1d",
        lambda: value_iteration_deterministic(NXT[:, 0], REW[:, 0], 0.9),
        "next_state",
    ),
    case(
        "tables-reward-str",
        lambda: value_iteration_deterministic(NXT, REW.astype(str), 0.9),
        "reward",
    ),
    case(
        "tables-reward-nan", lambda: value_iteration_deterministic(NXT, REW * np.nan, 0.9), "reward"
    ),
    case("tables-reward-shape", lambda: value_iteration_deterministic(NXT, REW[:3], 0.9), "reward"),
    case("fast-vi-gamma-bool", lambda: value_iteration_deterministic(NXT, REW, True), "gamma"),
    case("fast-vi-gamma-str", lambda: value_iteration_deterministic(NXT, REW, "0.9"), "gamma"),
    case("fast-vi-gamma-one", lambda: value_iteration_deterministic(NXT, REW, 1.0), "gamma"),
    case(
        "fast-vi-block-zero", lambda: value_iteration_deterministic(NXT, REW, 0.9, block=0), "block"
    ),
    case(
        "fast-vi-block-bool",
        lambda: value_iteration_deterministic(NXT, REW, 0.9, block=True),
        "block",
    ),
    case(
        "fast-vi-block-float",
        lambda: value_iteration_deterministic(NXT, REW, 0.9, block=2.5),
        "block",
    ),
    case("fast-vi-tol-zero", lambda: value_iteration_deterministic(NXT, REW, 0.9, tol=0), "tol"),
    case(
        "fast-vi-history-str",
        lambda: value_iteration_deterministic(NXT, REW, 0.9, record_history="y"),
        "record_history",
    ),
    case(
        "fast-opt-v-shape",
        lambda: bellman_optimality_deterministic(NXT, REW, 0.9, np.zeros(3)),
        "v",
    ),
    case("fast-opt-v-str", lambda: bellman_optimality_deterministic(NXT, REW, 0.9, "v"), "v"),
    case("lu-str", lambda: lu_multiply_adds("L", "U"), "L"),
    case("lu-1d", lambda: lu_multiply_adds(np.ones(3), np.ones(3)), "L"),
    case("lu-shapes", lambda: lu_multiply_adds(sp.eye(2), sp.eye(3)), "L and U"),
    case(
        "sparse-method",
        lambda: policy_evaluation_sparse(GRID, uniform_policy(GRID), method="lu"),
        "method",
    ),
    case(
        "sparse-gamma-one",
        lambda: policy_evaluation_sparse(GRID.with_gamma(1.0), uniform_policy(GRID)),
        "gamma",
    ),
    case(
        "sparse-tol-zero",
        lambda: policy_evaluation_sparse(GRID, uniform_policy(GRID), tol=0.0),
        "tol",
    ),
    case(
        "sparse-restart-zero",
        lambda: policy_evaluation_sparse(GRID, uniform_policy(GRID), restart=0),
        "restart",
    ),
    case(
        "sparse-maxiter-bool",
        lambda: policy_evaluation_sparse(GRID, uniform_policy(GRID), maxiter=True),
        "maxiter",
    ),
    case(
        "sparse-permc",
        lambda: policy_evaluation_sparse(GRID, uniform_policy(GRID), permc_spec="X"),
        "permc_spec",
    ),
    case("sparse-mdp-str", lambda: policy_evaluation_sparse("mdp", None), "mdp"),
    case("sparse-pi-str", lambda: policy_evaluation_sparse(GRID, "pi"), "pi"),
    # found by a hostile sweep over every public function
    case("improper-states-not-mdp", lambda: improper_states("mdp"), "mdp"),
    case("improper-states-pi-str", lambda: improper_states(EPI, "pi"), "pi"),
    case("expected-steps-improper", lambda: expected_steps(EPI, STAY), "gamma"),
    case("expected-steps-not-mdp", lambda: expected_steps(None, STAY), "mdp"),
    case("max-expected-steps-improper", lambda: max_expected_steps(EPI), "gamma"),
    case("max-expected-steps-max-iter", lambda: max_expected_steps(EPI, max_iter=0), "max_iter"),
    case("require-termination-not-mdp", lambda: require_termination([P2]), "mdp"),
    case("deterministic-tables-not-mdp", lambda: deterministic_tables("mdp"), "mdp"),
]


@pytest.mark.parametrize(("call", "param", "exc"), CASES)
def test_validation_core_refuses(call, param, exc):
    check_refused(call, param, exc)


# ---- gamma = 1 where termination is certain: accepted, and the stopping rules hold ----------


def test_validation_core_improper_states_are_found_on_the_graph():
    # Evaluation: "stay" in state 0 never terminates; "end" does.
    assert improper_states(EPI, STAY).tolist() == [0]
    assert improper_states(EPI, np.array([[0.0, 1.0], [1.0, 0.0]])).tolist() == []
    # A stochastic policy that ends with any positive probability terminates surely.
    assert improper_states(EPI, np.array([[0.99, 0.01], [1.0, 0.0]])).tolist() == []
    # Control: a path to the terminal state exists from every state, yet "stay" avoids it.
    assert improper_states(EPI).tolist() == [0]
    # The chain: every state has a path out, but left/right between A and B cycles forever.
    assert improper_states(chain_mdp(gamma=1.0)).size == 5
    # The random walk's model: every policy leaves the row (moves only go outward or along).
    from bellman.envs.random_walk import five_state_walk

    walk = five_state_walk().to_mdp()
    assert improper_states(walk, uniform_policy(walk)).size == 0


def _always_terminating(gamma=1.0):
    # 0 -a-> 1 or -b-> terminal 2 with reward; 1 -> 2 either way: every policy terminates.
    P = np.zeros((3, 2, 3))
    P[0, 0, 1] = 1.0
    P[0, 1, 2] = 1.0
    P[1, 0, 2] = 1.0
    P[1, 1] = [0.0, 0.5, 0.5]  # may loop in 1 with probability 1/2 each step
    P[2, :, 2] = 1.0
    R = np.array([[1.0, 0.0], [2.0, 3.0], [0.0, 0.0]])
    term = np.array([False, False, True])
    return FiniteMDP(P, R, gamma, ("a", "b"), terminal=term)


def test_validation_core_gamma_one_with_certain_termination_is_accepted_and_bounded():
    m = _always_terminating()
    assert improper_states(m).size == 0
    # v*: in 1, b is worth 3 + v(1)/2 -> v(1) = 6 (b forever: expected 2 visits); a gives 2.
    # In 0: a gives 1 + 6 = 7, b gives 0: v*(0) = 7.
    exact = np.array([7.0, 6.0, 0.0])
    for tol in (1e-3, 1e-8):
        res = value_iteration(m, tol=tol)
        assert res.converged
        assert np.max(np.abs(res.values - exact)) <= tol
        pi = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
        v_pi = policy_evaluation(m, pi)
        ipe = iterative_policy_evaluation(m, pi, tol=tol)
        assert np.max(np.abs(ipe.values - v_pi)) <= tol
    np.testing.assert_allclose(policy_iteration(m).values, exact, rtol=0, atol=1e-12)
