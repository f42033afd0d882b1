"""Valid variants are accepted and give the same answer: numpy scalars, lists, tuples, arrays.

Each case computes a result twice, from the canonical Python input and from a variant, and
requires equal results (exactly: the variants denote the same numbers).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.envs.chain import ChainEnv, chain_mdp
from bellman.envs.gridworld import Gridworld
from bellman.envs.random_walk import RandomWalk, five_state_walk
from bellman.experiments.chain import ChainConfig
from bellman.experiments.optimal_gridworld import OptimalGridworldConfig, draw_starts
from bellman.experiments.policy_evaluation import PolicyEvaluationConfig
from bellman.experiments.random_walk import BiasVarianceConfig, RandomWalkConfig
from bellman.experiments.scale import ScaleConfig
from bellman.learning.returns import lambda_return, lambda_weights, n_step_return
from bellman.learning.td import n_step_td_episode, td_lambda_episode
from bellman.mdp import FiniteMDP, deterministic_policy, policy_from_probabilities, uniform_policy
from bellman.planning import (
    greedy_action,
    iterative_policy_evaluation,
    policy_evaluation,
    q_from_v,
    value_iteration,
)
from bellman.planning_fast import value_iteration_deterministic
from bellman.reporting.results import lookup
from bellman.reporting.tex import fmt, fmt_int, fmt_sci

G = Gridworld()
MDP = G.to_mdp(0.9)
PI = uniform_policy(MDP)
NXT, REW = G.tables()
R = [0.0, 0.0, 1.0]
VALS = [0.1, 0.2, 0.3, 0.0]
V6 = np.zeros(6)
S = [2, 3, 4, 5]
UP = {"north": 0.7, "south": 0.1, "east": 0.1, "west": 0.1}


def _same(a, b):
    if hasattr(a, "values") and hasattr(a, "iterations"):
        assert_array_equal(a.values, b.values)
        assert a.iterations == b.iterations
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert_array_equal(a, b)
    else:
        assert a == b


VARIANTS = [
    (
        "mdp-gamma-np-float64",
        lambda: policy_evaluation(MDP, PI),
        lambda: policy_evaluation(G.to_mdp(np.float64(0.9)), PI),
    ),
    (
        "mdp-gamma-np-float16-exact",
        lambda: G.to_mdp(0.5).gamma,
        lambda: G.to_mdp(np.float16(0.5)).gamma,
    ),
    ("mdp-gamma-int-zero", lambda: G.to_mdp(0.0).gamma, lambda: G.to_mdp(0).gamma),
    (
        "mdp-P-list",
        lambda: FiniteMDP(MDP.P, MDP.R, 0.9, MDP.action_names).P,
        lambda: FiniteMDP(MDP.P.tolist(), MDP.R, 0.9, MDP.action_names).P,
    ),
    (
        "mdp-R-int-array",
        lambda: FiniteMDP(MDP.P, np.zeros((25, 4)), 0.9, MDP.action_names).R,
        lambda: FiniteMDP(MDP.P, np.zeros((25, 4), int), 0.9, MDP.action_names).R,
    ),
    (
        "mdp-action-names-list",
        lambda: FiniteMDP(MDP.P, MDP.R, 0.9, MDP.action_names).action_names,
        lambda: FiniteMDP(MDP.P, MDP.R, 0.9, list(MDP.action_names)).action_names,
    ),
    (
        "mdp-action-names-np-str",
        lambda: FiniteMDP(MDP.P, MDP.R, 0.9, MDP.action_names).action_names,
        lambda: FiniteMDP(MDP.P, MDP.R, 0.9, np.array(MDP.action_names)).action_names,
    ),
    ("pe-pi-list", lambda: policy_evaluation(MDP, PI), lambda: policy_evaluation(MDP, PI.tolist())),
    (
        "pe-pi-tuple",
        lambda: policy_evaluation(MDP, PI),
        lambda: policy_evaluation(MDP, tuple(map(tuple, PI))),
    ),
    (
        "pe-pi-float32-exact",
        lambda: policy_evaluation(MDP, PI),
        lambda: policy_evaluation(MDP, PI.astype(np.float32)),
    ),
    (
        "pe-method-np-str",
        lambda: policy_evaluation(MDP, PI),
        lambda: policy_evaluation(MDP, PI, method=np.str_("auto")),
    ),
    (
        "ipe-tol-np",
        lambda: iterative_policy_evaluation(MDP, PI, tol=1e-6),
        lambda: iterative_policy_evaluation(MDP, PI, tol=np.float64(1e-6)),
    ),
    (
        "ipe-max-iter-np",
        lambda: iterative_policy_evaluation(MDP, PI, max_iter=1000),
        lambda: iterative_policy_evaluation(MDP, PI, max_iter=np.int64(1000)),
    ),
    (
        "vi-tol-np",
        lambda: value_iteration(MDP, tol=1e-8),
        lambda: value_iteration(MDP, tol=np.float32(1e-8).item()),
    ),
    (
        "vi-max-iter-np-int32",
        lambda: value_iteration(MDP, max_iter=5000),
        lambda: value_iteration(MDP, max_iter=np.int32(5000)),
    ),
    (
        "vi-v0-list",
        lambda: value_iteration(MDP, v0=np.ones(25)),
        lambda: value_iteration(MDP, v0=[1] * 25),
    ),
    (
        "vi-history-np-bool",
        lambda: value_iteration(MDP, record_history=True).history,
        lambda: value_iteration(MDP, record_history=np.bool_(True)).history,
    ),
    ("q-from-v-tuple", lambda: q_from_v(MDP, np.zeros(25)), lambda: q_from_v(MDP, (0,) * 25)),
    (
        "probs-np-values",
        lambda: policy_from_probabilities(MDP, UP),
        lambda: policy_from_probabilities(MDP, {k: np.float64(v) for k, v in UP.items()}),
    ),
    (
        "det-actions-list",
        lambda: deterministic_policy(MDP, np.zeros(25, int)),
        lambda: deterministic_policy(MDP, [0] * 25),
    ),
    (
        "greedy-action-list",
        lambda: greedy_action(np.eye(4, dtype=bool)),
        lambda: greedy_action(np.eye(4, dtype=bool).tolist()),
    ),
    (
        "fast-vi-lists",
        lambda: value_iteration_deterministic(NXT, REW, 0.9),
        lambda: value_iteration_deterministic(NXT.tolist(), REW.tolist(), 0.9),
    ),
    (
        "fast-vi-int32-next",
        lambda: value_iteration_deterministic(NXT, REW, 0.9),
        lambda: value_iteration_deterministic(
            NXT.astype(np.int32), REW, np.float64(0.9), block=np.int64(7)
        ),
    ),
    (
        "grid-size-np",
        lambda: Gridworld(size=5).tables()[0],
        lambda: Gridworld(size=np.int64(5)).tables()[0],
    ),
    ("grid-cell-list", lambda: G.step((0, 1), "south"), lambda: G.step([0, 1], "south")),
    ("grid-cell-array", lambda: G.step((0, 1), "south"), lambda: G.step(np.array([0, 1]), "south")),
    (
        "grid-cell-np-ints",
        lambda: G.step((2, 2), "east"),
        lambda: G.step((np.int64(2), np.int8(2)), "east"),
    ),
    ("grid-action-np-int", lambda: G.step((2, 2), 2), lambda: G.step((2, 2), np.int64(2))),
    ("grid-action-np-str", lambda: G.step((2, 2), "east"), lambda: G.step((2, 2), np.str_("east"))),
    ("grid-a-list", lambda: Gridworld(a=(0, 1)).a, lambda: Gridworld(a=[0, 1]).a),
    (
        "grid-reward-np",
        lambda: Gridworld(reward_a=10.0).tables()[1],
        lambda: Gridworld(reward_a=np.int64(10)).tables()[1],
    ),
    (
        "grid-interp-np-str",
        lambda: Gridworld(interpretation="enter").tables()[0],
        lambda: Gridworld(interpretation=np.str_("enter")).tables()[0],
    ),
    ("grid-cell-of-np-int", lambda: G.cell(7), lambda: G.cell(np.uint8(7))),
    (
        "chain-env-np",
        lambda: ChainEnv(n_states=5).n_states,
        lambda: ChainEnv(n_states=np.int64(5)).n_states,
    ),
    (
        "chain-mdp-np",
        lambda: chain_mdp(5, 1.0, 10.0, 0.9).R,
        lambda: chain_mdp(np.int16(5), np.float64(1), 10, np.float64(0.9)).R,
    ),
    (
        "walk-n-np",
        lambda: RandomWalk(5).true_values(),
        lambda: RandomWalk(np.int64(5)).true_values(),
    ),
    (
        "walk-start-np",
        lambda: five_state_walk().episode(np.random.default_rng(1), 1).states,
        lambda: five_state_walk().episode(np.random.default_rng(1), np.int64(1)).states,
    ),
    (
        "walk-count-np",
        lambda: len(five_state_walk().episodes(np.random.default_rng(1), 3)),
        lambda: len(five_state_walk().episodes(np.random.default_rng(1), np.int32(3))),
    ),
    (
        "nstep-tuple",
        lambda: n_step_return(R, VALS, 2),
        lambda: n_step_return(tuple(R), tuple(VALS), 2),
    ),
    (
        "nstep-int-rewards",
        lambda: n_step_return(R, VALS, 2),
        lambda: n_step_return(np.array([0, 0, 1]), VALS, np.int64(2)),
    ),
    (
        "nstep-gamma-np",
        lambda: n_step_return(R, VALS, 2, 0.5),
        lambda: n_step_return(R, VALS, 2, np.float64(0.5)),
    ),
    ("lreturn-lambda-int", lambda: lambda_return(R, VALS, 1.0), lambda: lambda_return(R, VALS, 1)),
    (
        "weights-np",
        lambda: lambda_weights(0.5, 4),
        lambda: lambda_weights(np.float64(0.5), np.int64(4)),
    ),
    (
        "td-lists",
        lambda: n_step_td_episode(V6, np.array(S), np.array(R), 1, 0.1),
        lambda: n_step_td_episode(V6.tolist(), S, R, 1, np.float64(0.1)),
    ),
    (
        "tdl-online-np-bool",
        lambda: td_lambda_episode(V6, S, R, 0.5, 0.1, online=False),
        lambda: td_lambda_episode(V6, S, R, np.float64(0.5), 0.1, online=np.bool_(False)),
    ),
    (
        "cfg-chain-np",
        lambda: ChainConfig().to_dict(),
        lambda: ChainConfig(n_episodes=np.int64(2000), gamma=np.float64(0.9)).to_dict(),
    ),
    (
        "cfg-og-list",
        lambda: OptimalGridworldConfig(),
        lambda: OptimalGridworldConfig(
            bound_gammas=[0.5, 0.9, 0.99], interpretations=["in", "enter"]
        ),
    ),
    (
        "cfg-og-np",
        lambda: OptimalGridworldConfig(),
        lambda: OptimalGridworldConfig(n_starts=np.int64(4), horizon=np.int32(12)),
    ),
    (
        "cfg-pe-array-cell",
        lambda: PolicyEvaluationConfig().check_cell,
        lambda: PolicyEvaluationConfig(check_cell=np.array([2, 2])).check_cell,
    ),
    (
        "cfg-pe-list-gammas",
        lambda: PolicyEvaluationConfig().gammas,
        lambda: PolicyEvaluationConfig(gammas=[0.5, 0.9, 0.99]).gammas,
    ),
    (
        "cfg-rw-array-ns",
        lambda: RandomWalkConfig(),
        lambda: RandomWalkConfig(ns=np.array([1, 2, 4, 8, 16, 32, 64, 128, 256, 512])),
    ),
    (
        "cfg-rw-list-lambdas",
        lambda: RandomWalkConfig(),
        lambda: RandomWalkConfig(lambdas=[0.0, 0.4, 0.8, 0.9, 0.95, 0.975, 0.99, 1]),
    ),
    (
        "cfg-bv-np",
        lambda: BiasVarianceConfig(),
        lambda: BiasVarianceConfig(n_samples=np.int64(2000), noise_scale=np.float64(0.5)),
    ),
    (
        "cfg-scale-array",
        lambda: ScaleConfig(),
        lambda: ScaleConfig(sizes=np.array([5, 10, 20, 40, 100, 200, 400, 1000])),
    ),
    (
        "draw-starts-np",
        lambda: draw_starts(25, 5, 4, 3),
        lambda: draw_starts(np.int64(25), 5, np.int64(4), np.uint32(3)),
    ),
    ("lookup-int-as-number", lambda: 3.0, lambda: lookup({"a": 3}, "a", "number")),
    (
        "lookup-array-of-ints",
        lambda: np.array([[1.0, 2.0]]),
        lambda: lookup({"a": [[1, 2]]}, "a", shape=(1, 2)),
    ),
    ("fmt-np-float", lambda: fmt(0.25, 2), lambda: fmt(np.float64(0.25), 2)),
    ("fmt-np-int", lambda: fmt_int(65000), lambda: fmt_int(np.int64(65000))),
    ("fmt-sci-np", lambda: fmt_sci(1.5e-3), lambda: fmt_sci(np.float32(1.5e-3).item())),
]


@pytest.mark.parametrize(
    ("canonical", "variant"), [pytest.param(c, v, id=n) for n, c, v in VARIANTS]
)
def test_validation_valid_variants_give_the_same_answer(canonical, variant):
    _same(canonical(), variant())


def _outcome(call):
    """``("ok", array)`` or ``("error", message)``: what a checked conversion gives."""
    try:
        return "ok", call()
    except ValueError as err:
        return "error", str(err)


@pytest.mark.parametrize("value", [0.0, 0.25, 1.0, -0.5, 1.5, float("nan"), float("inf"), -1e300])
@pytest.mark.parametrize(
    ("finite", "low", "high"),
    [(True, None, None), (True, 0.0, 1.0), (False, None, None), (False, 0.0, None)],
)
def test_validation_valid_a_python_float_is_checked_as_the_same_numpy_float(
    value, finite, low, high
):
    """as_array's shortcut for one Python float agrees with its general path.

    A training loop passes one every step; it must give the array, or the error message, that
    the general path gives for the same numpy float.
    """
    from bellman.validation import as_array

    got = _outcome(lambda: as_array(value, "alpha", finite=finite, low=low, high=high))
    want = _outcome(lambda: as_array(np.float64(value), "alpha", finite=finite, low=low, high=high))
    assert got[0] == want[0]
    if got[0] == "ok":
        assert got[1].dtype == np.float64 and got[1].shape == ()
        assert_array_equal(got[1], want[1])
    else:
        assert got[1] == want[1]


@pytest.mark.parametrize("value", [0, 3, 4, 5, 6, -1])
def test_validation_valid_a_python_index_is_checked_as_the_same_numpy_index(value):
    """as_index_array's shortcut for one valid Python int agrees with the general path.

    The same index, or the same message naming the bad one.
    """
    from bellman.validation import as_index_array

    got = _outcome(lambda: as_index_array(value, "state", 5))
    want = _outcome(lambda: as_index_array(np.int64(value), "state", 5))
    assert got[0] == want[0]
    if got[0] == "ok":
        assert got[1].dtype == np.int64 and got[1].shape == () and int(got[1]) == value
    else:
        assert got[1] == want[1]
