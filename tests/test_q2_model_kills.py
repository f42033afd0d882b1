"""Q2: what the model stores, and which models it accepts, on hand-made edge cases.

Written against the mutants of ``bellman.mdp.FiniteMDP`` and ``improper_states`` that the
earlier tests let survive: explicit zeros stored in a sparse ``P`` (a zero-probability
transition is not a transition), one-state sparse models, the terminal check on every
action of a sparse model, a terminal state that leaks a little probability (refused: this
test found the check accepting a leak of up to ``1e-5``, numpy's default relative
tolerance), and the stored dense ``P`` (a read-only float copy of what was given).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from numpy.testing import assert_array_equal

from bellman.mdp import FiniteMDP, improper_states, max_expected_steps, uniform_policy
from helpers import raises_exactly as _raises
from kills_fixtures import two_state


def _ladder_with_stored_zero():
    """``ladder(1.0)`` of kills_fixtures_episodic, sparse, with P[0, b, 3] = 0 stored.

    States 0..2, 3 terminal; 0 --a--> 1 --> 2 --> 3; 0 --b--> 0 (probability 1; the entry
    to 3 is an explicit zero). Some policy (b in 0) never terminates: state 0 is improper.
    """
    rows = np.array([0, 1, 1, 2, 3, 4, 5, 6, 7])  # row s*A + a
    cols = np.array([1, 0, 3, 2, 2, 3, 3, 3, 3])
    data = np.array([1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    P = sp.csr_array((data, (rows, cols)), shape=(8, 4))
    assert P.nnz == 9  # the zero is stored
    term = np.array([False, False, False, True])
    return FiniteMDP(P, np.zeros((4, 2)), 1.0, ("a", "b"), terminal=term)


def test_q2_a_stored_zero_is_no_transition_and_is_left_alone():
    mdp = _ladder_with_stored_zero()
    assert mdp.P.nnz == 9
    before = (mdp.P.indptr.copy(), mdp.P.indices.copy(), mdp.P.data.copy())
    # b in 0 stays forever although the stored pattern has an entry to the terminal state
    assert improper_states(mdp).tolist() == [0]
    assert improper_states(mdp).tolist() == [0]
    # the support is computed on a copy: the model's arrays are unchanged
    assert_array_equal(mdp.P.indptr, before[0])
    assert_array_equal(mdp.P.indices, before[1])
    assert_array_equal(mdp.P.data, before[2])
    assert_array_equal(mdp.P.toarray()[1], [1.0, 0.0, 0.0, 0.0])


def test_q2_one_state_sparse_models_are_models():
    one = FiniteMDP(sp.csr_array(np.ones((2, 1))), np.array([[1.0, 2.0]]), 0.5, ("a", "b"))
    assert (one.n_states, one.n_actions) == (1, 2)
    assert_array_equal(one.expected_reward, [[1.0, 2.0]])
    term = FiniteMDP(sp.csr_array(np.ones((1, 1))), np.zeros((1, 1)), 1.0, ("a",),
                     terminal=np.array([True]))  # fmt: skip
    assert improper_states(term).size == 0 and improper_states(term, [[1.0]]).size == 0
    assert_array_equal(max_expected_steps(term), [0.0])


def test_q2_every_action_of_a_sparse_terminal_state_is_checked():
    """State 1 is absorbing under a but goes to 0 under b; state 0's b goes to 1."""
    P = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 1.0], [1.0, 0.0]])  # rows (0,a) (0,b) (1,a) (1,b)
    for storage in (sp.csr_array(P), P.reshape(2, 2, 2)):
        _raises("terminal state 1 must be absorbing under every action",
                FiniteMDP, storage, np.zeros((2, 2)), 0.5, ("a", "b"),
                terminal=np.array([False, True]))  # fmt: skip


@pytest.mark.parametrize("leak", [1e-6, 5e-6, 1e-8, 5e-9])
@pytest.mark.parametrize("sparse", [False, True])
def test_q2_a_terminal_state_that_leaks_is_refused(leak, sparse):
    P = np.zeros((2, 1, 2))
    P[0, 0, 0] = 1.0
    P[1, 0] = [leak, 1.0 - leak]
    storage = sp.csr_array(P.reshape(2, 2)) if sparse else P
    _raises("terminal state 1 must be absorbing under every action",
            FiniteMDP, storage, np.zeros((2, 1)), 0.5, ("a",),
            terminal=np.array([False, True]))  # fmt: skip
    # within PROB_ATOL = 1e-9 it is absorbing
    P[1, 0] = [5e-10, 1.0 - 5e-10]
    storage = sp.csr_array(P.reshape(2, 2)) if sparse else P
    FiniteMDP(storage, np.zeros((2, 1)), 0.5, ("a",), terminal=np.array([False, True]))


def test_q2_the_dense_model_is_stored_as_a_read_only_float_copy():
    P = [[[1, 0], [0, 1]], [[0, 1], [1, 0]]]  # nested integer lists
    R = [[1, 0], [2, 0]]
    mdp = FiniteMDP(P, R, 0.5, ("stay", "go"))
    assert isinstance(mdp.P, np.ndarray) and mdp.P.dtype == np.float64
    assert isinstance(mdp.R, np.ndarray) and mdp.R.dtype == np.float64
    with pytest.raises(ValueError):
        mdp.P[0, 0, 0] = 0.5
    arr = np.array(P, dtype=float)
    m2 = FiniteMDP(arr, np.array(R, dtype=float), 0.5, ("stay", "go"))
    arr[0, 0] = [0.0, 1.0]
    assert_array_equal(m2.P[0, 0], [1.0, 0.0])
    assert_array_equal(m2.P, two_state().P)
    assert m2.gamma == 0.5 and type(m2.gamma) is float
    assert FiniteMDP(arr, R, 1, ("stay", "go")).gamma == 1.0


def test_q2_nan_in_the_model_is_named():
    P = np.full((2, 1, 2), 0.5)
    P[1, 0, 0] = np.nan
    _raises("P must not contain NaN", FiniteMDP, P, np.zeros((2, 1)), 0.5, ("a",))
    _raises("R must not contain NaN", FiniteMDP, np.full((2, 1, 2), 0.5),
            np.array([[np.nan], [0.0]]), 0.5, ("a",))  # fmt: skip
    _raises("P must not contain NaN", FiniteMDP, P, np.zeros((2, 1)), 0.5, ("a",))


def test_q2_the_uniform_policy_of_a_stored_zero_model():
    mdp = _ladder_with_stored_zero()
    assert improper_states(mdp, uniform_policy(mdp)).tolist() == []
