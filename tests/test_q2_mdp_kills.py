"""Q2: the finite MDP's checks say exactly what is wrong, and its derived arrays by hand.

Written against the mutants of ``bellman.mdp`` that the earlier Q2 tests let survive: every
refusal is matched in full (the parameter, what was expected, what arrived), the sparse and
dense constructors are checked on the same hand-made models, and what is stored is frozen.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import scipy.sparse as sp
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import (
    FiniteMDP,
    P_pi,
    check_distribution_rows,
    check_gamma,
    check_policy,
    deterministic_policy,
    policy_from_probabilities,
    r_pi,
    uniform_policy,
)
from helpers import raises_exactly as _raises
from kills_fixtures import episodic, two_state


def _f(x):
    """How the messages quote a numpy scalar (``repr``: ``np.float64(x)`` on numpy 2)."""
    return repr(np.float64(x))


def test_q2_gamma_messages_and_bounds():
    _raises("gamma must be a number in [0, 1], got 'x' (str)", check_gamma, "x")
    _raises("gamma must be a number in [0, 1], got None (NoneType)", check_gamma, None)
    _raises("gamma must be a number in [0, 1], got 1.5 (float)", check_gamma, 1.5)
    _raises("gamma must be a number in [0, 1], got -0.5 (float)", check_gamma, -0.5)
    _raises("gamma must be a number in [0, 1), got 1.0 (float)", check_gamma, 1.0, allow_one=False)
    _raises("gamma must be a number in [0, 1], got inf (float)", check_gamma, float("inf"))
    assert check_gamma(0.0) == 0.0 and check_gamma(0) == 0.0
    assert check_gamma(0.0, allow_one=False) == 0.0
    assert check_gamma(0.999, allow_one=False) == 0.999
    assert check_gamma(1.0) == 1.0 and isinstance(check_gamma(1), float)


def test_q2_distribution_rows_messages():
    _raises("M must not contain NaN", check_distribution_rows,
            np.array([[np.nan, 1.0]]), "M")  # fmt: skip
    # the first negative entry is named, not the first zero nor the first entry below 1
    _raises(f"M must be non-negative, got {_f(-0.25)} at index (1, 0)", check_distribution_rows,
            np.array([[1.0, 0.0], [-0.25, 1.25]]), "M")  # fmt: skip
    _raises(f"M rows must sum to 1, but the row at index (1,) sums to {_f(0.75)}",
            check_distribution_rows, np.array([[0.5, 0.5], [0.25, 0.5]]), "M")  # fmt: skip
    # within the tolerance (1e-9) a row counts as a distribution; beyond it, it does not
    check_distribution_rows(np.array([[0.5, 0.5 + 5e-10]]), "M")
    with pytest.raises(ValueError, match="sum to 1"):
        check_distribution_rows(np.array([[0.5, 0.5 + 5e-9]]), "M")


def test_q2_dense_model_messages():
    P = np.full((2, 2, 2), 0.5)
    R = np.zeros((2, 2))
    for bad in (np.zeros((2, 2)), np.zeros((2, 2, 3)), np.zeros((0, 1, 0)), np.zeros((2, 0, 2))):
        _raises(f"P must have shape (S, A, S) with S, A >= 1, got {bad.shape}",
                FiniteMDP, bad, R, 0.5, ("a", "b"))  # fmt: skip
    _raises(f"P[s, a, :] rows must sum to 1, but the row at index (1, 0) sums to {_f(0.5)}",
            FiniteMDP, np.array([[[0.5, 0.5]] * 2, [[0.25, 0.25], [1.0, 0.0]]]), R, 0.5,
            ("a", "b"))  # fmt: skip
    _raises("R must have shape (S, A) = (2, 2) or (S, A, S) = (2, 2, 2), got (2, 3)",
            FiniteMDP, P, np.zeros((2, 3)), 0.5, ("a", "b"))  # fmt: skip
    _raises("R contains NaN or infinite entries",
            FiniteMDP, P, np.array([[0.0, np.inf], [0.0, 0.0]]), 0.5, ("a", "b"))  # fmt: skip
    _raises("action_names must be 2 distinct names, got ('a',)", FiniteMDP, P, R, 0.5, ("a",))
    _raises("action_names must be 2 distinct names, got ('a', 'a')",
            FiniteMDP, P, R, 0.5, ("a", "a"))  # fmt: skip
    _raises("state_names must be 2 distinct names", FiniteMDP, P, R, 0.5, ("a", "b"), ("x",))
    _raises("state_names must be 2 distinct names",
            FiniteMDP, P, R, 0.5, ("a", "b"), ("x", "x"))  # fmt: skip
    _raises("terminal must be a boolean mask of shape (2,), got int64 (2,)",
            FiniteMDP, P, R, 0.5, ("a", "b"), terminal=np.array([0, 1]))  # fmt: skip
    _raises("terminal must be a boolean mask of shape (2,), got bool (3,)",
            FiniteMDP, P, R, 0.5, ("a", "b"), terminal=np.array([False, True, True]))  # fmt: skip
    _raises("terminal state 1 must be absorbing under every action",
            FiniteMDP, P, R, 0.5, ("a", "b"), terminal=np.array([False, True]))  # fmt: skip
    _raises("gamma must be a number in [0, 1], got 2 (int)", FiniteMDP, P, R, 2, ("a", "b"))


def test_q2_sparse_model_messages():
    R = np.zeros((2, 2))
    _raises("a sparse P must have shape (S*A, S), got (3, 2)",
            FiniteMDP, sp.csr_array(np.full((3, 2), 0.5)), R, 0.5, ("a", "b"))  # fmt: skip
    _raises("a sparse P must have shape (S*A, S), got (2, 0)",
            FiniteMDP, sp.csr_array((2, 0)), R, 0.5, ("a", "b"))  # fmt: skip
    bad = np.full((4, 2), 0.5)
    bad[3] = (0.5, 0.25)  # row s*A + a = 3: s = 1, a = 1
    _raises(f"P[s, a, :] must sum to 1, but P[1, 1, :] sums to {_f(0.75)}",
            FiniteMDP, sp.csr_array(bad), R, 0.5, ("a", "b"))  # fmt: skip
    neg = np.full((4, 2), 0.5)
    neg[2] = (1.5, -0.5)
    _raises("P contains negative, NaN or infinite entries",
            FiniteMDP, sp.csr_array(neg), R, 0.5, ("a", "b"))  # fmt: skip
    nan = np.full((4, 2), 0.5)
    nan[0, 0] = np.nan
    _raises("P contains negative, NaN or infinite entries",
            FiniteMDP, sp.csr_array(nan), R, 0.5, ("a", "b"))  # fmt: skip
    _raises("with a sparse P, R must be the (S, A) expected reward",
            FiniteMDP, sp.csr_array(np.full((4, 2), 0.5)), np.zeros((2, 2, 2)), 0.5,
            ("a", "b"))  # fmt: skip
    # a sparse terminal state must be absorbing too: state 1 of the chain goes left under "a"
    P = np.zeros((4, 2))
    P[0, 0] = P[1, 1] = P[2, 0] = P[3, 1] = 1.0
    _raises("terminal state 1 must be absorbing under every action",
            FiniteMDP, sp.csr_array(P), R, 0.5, ("a", "b"),
            terminal=np.array([False, True]))  # fmt: skip
    P[2] = (0.0, 1.0)
    ok = FiniteMDP(sp.csr_array(P), R, 0.5, ("a", "b"), terminal=np.array([False, True]))
    assert ok.is_sparse and ok.n_states == 2 and ok.n_actions == 2


@pytest.mark.parametrize("sparse", [False, True])
def test_q2_the_stored_model_is_a_frozen_copy(sparse):
    mdp = episodic(sparse=sparse)
    assert mdp.is_sparse is sparse
    assert (mdp.n_states, mdp.n_actions) == (3, 2)
    if sparse:
        with pytest.raises(ValueError):
            mdp.P.data[0] = 0.5
        assert mdp.transition_matrix() is mdp.P
    else:
        assert_array_equal(mdp.transition_matrix().toarray(), mdp.P.reshape(6, 3))
    for arr in (mdp.R, mdp.terminal, mdp.expected_reward):
        with pytest.raises(ValueError):
            arr[0] = 1
    mask = np.array([False, False, True])
    R = np.array([[-1.0, -2.0], [-1.0, -2.0], [0.0, 0.0]])
    m = FiniteMDP(episodic().P, R, 1.0, ("step", "wait"), ("l", "m", "r"), terminal=mask)
    mask[0] = True
    R[0, 0] = 99.0
    assert_array_equal(m.terminal, [False, False, True])
    assert_array_equal(m.expected_reward[0], [-1.0, -2.0])
    assert m.state_names == ("l", "m", "r") and m.action_names == ("step", "wait")
    g = m.with_gamma(0.5)
    assert g.gamma == 0.5 and g.state_names == ("l", "m", "r")
    assert_array_equal(g.terminal, [False, False, True])
    assert_array_equal(g.expected_reward, m.expected_reward)
    n = FiniteMDP(np.ones((1, 2, 1)), np.zeros((1, 2)), 0.5, ["0", "1"], ["7"])
    assert n.action_names == ("0", "1") and n.state_names == ("7",)
    assert n.action_index("1") == 1
    assert FiniteMDP(np.ones((1, 1, 1)), np.zeros((1, 1)), 0.5, ("a",)).state_names is None


def test_q2_expected_reward_of_a_three_dimensional_R_by_hand():
    """r(s, a) = sum_s' P[s, a, s'] R[s, a, s'] over a 2-state, 2-action model."""
    P = np.array([[[0.5, 0.5], [0.25, 0.75]], [[1.0, 0.0], [0.0, 1.0]]])
    R = np.array([[[2.0, 4.0], [8.0, 0.0]], [[3.0, 5.0], [1.0, 6.0]]])
    mdp = FiniteMDP(P, R, 0.5, ("a", "b"))
    assert_allclose(mdp.expected_reward, [[3.0, 2.0], [3.0, 6.0]], rtol=0, atol=1e-15)
    assert_allclose(mdp.R, R, atol=0)


def test_q2_policy_messages():
    mdp = two_state()
    _raises("policy must have shape (S, A) = (2, 2), got (2, 3)", check_policy, mdp,
            np.full((2, 3), 1 / 3))  # fmt: skip
    _raises(f"pi[s, :] rows must sum to 1, but the row at index (0,) sums to {_f(0.5)}",
            P_pi, mdp, [[0.25, 0.25], [0.5, 0.5]])  # fmt: skip
    _raises("unknown action 'jump'; known actions are ['stay', 'go']",
            policy_from_probabilities, mdp, {"jump": 1.0})  # fmt: skip
    _raises("the action probabilities rows must sum to 1, but the row at index (0,) sums to "
            f"{_f(0.5)}",
            policy_from_probabilities, mdp, {"go": 0.5})  # fmt: skip
    _raises("actions must be 2 integers, got int64 (3,)", deterministic_policy, mdp, [0, 1, 0])
    _raises("actions must be 2 integers, got float64 (2,)", deterministic_policy, mdp, [0.0, 1.0])
    _raises("actions must lie in [0, 2), got [0 2]", deterministic_policy, mdp, [0, 2])
    _raises("actions must lie in [0, 2), got [-1  1]", deterministic_policy, mdp, [-1, 1])
    assert_array_equal(deterministic_policy(mdp, np.array([1, 1])), [[0, 1], [0, 1]])
    # the checked policy is returned as floats, whatever numbers it was given as
    checked = check_policy(mdp, [[1, 0], [0, 1]])
    assert checked.dtype == np.float64
    assert_array_equal(checked, [[1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match=re.escape("pi[s, :] must be non-negative")):
        r_pi(mdp, [[1.5, -0.5], [0.5, 0.5]])


def test_q2_uniform_policy_of_three_actions():
    P = np.zeros((2, 3, 2))
    P[:, :, 0] = 1.0
    mdp = FiniteMDP(P, np.arange(6.0).reshape(2, 3), 0.5, ("a", "b", "c"))
    assert_allclose(uniform_policy(mdp), np.full((2, 3), 1 / 3), rtol=0, atol=1e-16)
    assert_allclose(r_pi(mdp, uniform_policy(mdp)), [1.0, 4.0], rtol=0, atol=1e-14)
    pi = policy_from_probabilities(mdp, {"c": 0.5, "a": 0.5})
    assert_allclose(pi, [[0.5, 0.0, 0.5]] * 2, atol=0)


def test_q2_sparse_P_pi_mixes_each_state_own_actions():
    """P_pi on a three-state, two-action model with distinct rows, dense against sparse.

    State s under action 0 goes to (s + 1) mod 3, under action 1 to (s + 2) mod 3; the policy
    takes action 0 with probability (1/4, 1/2, 1) in states (0, 1, 2).
    """
    P = np.zeros((3, 2, 3))
    for s in range(3):
        P[s, 0, (s + 1) % 3] = 1.0
        P[s, 1, (s + 2) % 3] = 1.0
    pi = np.array([[0.25, 0.75], [0.5, 0.5], [1.0, 0.0]])
    expected = [[0.0, 0.25, 0.75], [0.5, 0.0, 0.5], [1.0, 0.0, 0.0]]
    R = np.zeros((3, 2))
    for storage in (P, sp.csr_array(P.reshape(6, 3))):
        got = P_pi(FiniteMDP(storage, R, 0.5, ("a", "b")), pi)
        got = got.toarray() if sp.issparse(got) else got
        assert_allclose(got, expected, rtol=0, atol=1e-15)
