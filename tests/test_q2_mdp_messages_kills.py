"""Q2: every refusal of the model and policy helpers names the parameter and what arrived.

Written against the mutants of ``bellman.mdp`` (and the model checks of the planners) that
the earlier tests let survive: a check that only looks for the parameter's name somewhere in
the message lets ``None must be a FiniteMDP, got 'mdp' (str)`` pass, so every message here is
matched in full, on an argument whose description differs from the parameter's name.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from bellman.mdp import (
    FiniteMDP,
    P_pi,
    check_distribution_rows,
    check_gamma,
    check_policy,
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
    greedy_policy,
    iterative_policy_evaluation,
    linear_system,
    policy_evaluation,
    policy_iteration,
    q_from_v,
    value_iteration,
)
from bellman.planning_fast import deterministic_tables, policy_evaluation_sparse
from helpers import raises_exactly as _raises
from kills_fixtures import two_state

PI = np.full((2, 2), 0.5)
NOT_AN_MDP = [
    ("check_policy", lambda x: check_policy(x, PI)),
    ("uniform_policy", uniform_policy),
    ("policy_from_probabilities", lambda x: policy_from_probabilities(x, {"stay": 1.0})),
    ("deterministic_policy", lambda x: deterministic_policy(x, [0, 0])),
    ("P_pi", lambda x: P_pi(x, PI)),
    ("r_pi", lambda x: r_pi(x, PI)),
    ("improper_states", improper_states),
    ("improper_states_pi", lambda x: improper_states(x, PI)),
    ("require_termination", require_termination),
    ("expected_steps", lambda x: expected_steps(x, PI)),
    ("max_expected_steps", max_expected_steps),
    ("q_from_v", lambda x: q_from_v(x, [0.0, 0.0])),
    ("bellman_expectation", lambda x: bellman_expectation(x, PI, [0.0, 0.0])),
    ("bellman_optimality", lambda x: bellman_optimality(x, [0.0, 0.0])),
    ("greedy_policy", lambda x: greedy_policy(x, [0.0, 0.0])),
    ("linear_system", lambda x: linear_system(x, PI)),
    ("policy_evaluation", lambda x: policy_evaluation(x, PI)),
    ("iterative_policy_evaluation", lambda x: iterative_policy_evaluation(x, PI)),
    ("value_iteration", value_iteration),
    ("policy_iteration", policy_iteration),
    ("deterministic_tables", deterministic_tables),
    ("policy_evaluation_sparse", lambda x: policy_evaluation_sparse(x, PI)),
]


@pytest.mark.parametrize(("where", "call"), NOT_AN_MDP, ids=[w for w, _ in NOT_AN_MDP])
def test_q2_every_entry_point_refuses_what_is_not_a_model(where, call):
    _raises("mdp must be a FiniteMDP, got 7 (int)", call, 7)
    _raises("mdp must be a FiniteMDP, got [1] (list)", call, [1])


def test_q2_gamma_refusal_names_the_parameter_it_was_given():
    _raises("lam must be a number in [0, 1], got 2.0 (float)", check_gamma, 2.0, name="lam")
    _raises("lam must be a number in [0, 1), got 1.0 (float)", check_gamma, 1.0,
            allow_one=False, name="lam")  # fmt: skip
    assert check_gamma(1, name="lam") == 1.0


def test_q2_infinite_entries_are_named_as_such():
    _raises("M contains NaN or infinite entries", check_distribution_rows,
            np.array([[np.inf, 0.0]]), "M")  # fmt: skip
    _raises("P[s, a, :] contains NaN or infinite entries", FiniteMDP,
            np.array([[[np.inf, 0.0]], [[0.0, 1.0]]]), np.zeros((2, 1)), 0.5, ("a",))  # fmt: skip
    _raises("pi[s, :] contains NaN or infinite entries", check_policy, two_state(),
            [[np.inf, 0.0], [0.5, 0.5]])  # fmt: skip


def test_q2_model_argument_messages():
    m = two_state()
    _raises("action_names must be a sequence of 2 distinct strings, got 'ab' (str)",
            FiniteMDP, m.P, m.R, 0.5, "ab")  # fmt: skip
    _raises("action_names must be a sequence of 2 distinct strings, got 3 (int)",
            FiniteMDP, m.P, m.R, 0.5, 3)  # fmt: skip
    _raises("action_names[1] must be a string, got 3 (int)", FiniteMDP, m.P, m.R, 0.5, ("a", 3))
    _raises("state_names[0] must be a string, got 1 (int)",
            FiniteMDP, m.P, m.R, 0.5, ("a", "b"), (1, 2))  # fmt: skip
    _raises("state_names must be a sequence of 2 distinct strings, got 'xy' (str)",
            FiniteMDP, m.P, m.R, 0.5, ("a", "b"), "xy")  # fmt: skip
    _raises("terminal must be a boolean mask of shape (2,), got 'x' (str)",
            FiniteMDP, m.P, m.R, 0.5, ("a", "b"), terminal="x")  # fmt: skip
    flat = sp.coo_array(np.array([1.0, 0.0]))
    _raises("a sparse P must be 2-D (S*A, S), got ndim 1",
            FiniteMDP, flat, np.zeros((1, 2)), 0.5, ("a", "b"))  # fmt: skip
    with pytest.raises(ValueError) as info:
        FiniteMDP(sp.csr_array(np.eye(2, dtype=bool)), np.zeros((2, 1)), 0.5, ("a",))
    text = str(info.value)
    assert text.startswith("P must be a sparse matrix of numbers, got <"), text
    assert text.endswith("(csr_array)"), text
    # integer sparse matrices are numbers: accepted, and stored as floats
    ok = FiniteMDP(sp.csr_array(np.eye(2, dtype=np.int64)), np.zeros((2, 1)), 0.5, ("a",))
    assert ok.P.dtype == np.float64
    # numpy strings are strings, and the stored names are plain str
    names = FiniteMDP(m.P, m.R, 0.5, np.array(["u", "v"]), np.array(["p", "q"]))
    assert names.action_names == ("u", "v") and type(names.action_names[0]) is str
    assert names.state_names == ("p", "q") and type(names.state_names[0]) is str


def test_q2_policy_argument_messages():
    m = two_state()
    _raises("probs must be a dict from action name to probability, got [1] (list)",
            policy_from_probabilities, m, [1])  # fmt: skip
    _raises("probs key must be an action name (str), got 1 (int)",
            policy_from_probabilities, m, {1: 1.0})  # fmt: skip
    _raises("probs['stay'] must be a finite number in [0, 1], got 1.5 (float)",
            policy_from_probabilities, m, {"stay": 1.5})  # fmt: skip
    _raises("probs['go'] must be a finite number in [0, 1], got -0.5 (float)",
            policy_from_probabilities, m, {"stay": 1.0, "go": -0.5})  # fmt: skip
    _raises("probs['go'] must be a finite number in [0, 1], got -0.5 (float)",
            policy_from_probabilities, m, {"go": -0.5})  # fmt: skip
    assert policy_from_probabilities(m, {"stay": 1, "go": 0}).tolist() == [[1.0, 0.0]] * 2
    _raises("actions must be 2 integers, got '01' (str)", deterministic_policy, m, "01")
    _raises("actions must be 2 integers, got b'01' (bytes)", deterministic_policy, m, b"01")
