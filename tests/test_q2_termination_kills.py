"""Q2/Q5 at gamma = 1: which states terminate surely, and how many steps it takes, by hand.

Written against the mutants of ``bellman.mdp`` that the earlier tests let survive: the
backward search of :func:`improper_states` (with a policy) and its removal loop (without
one) are run on models where the answer needs more than one round, the expected numbers of
steps are the hand-solved absorbing-chain values, and the refusals of
:func:`require_termination` are matched in full (caller, state name, count).

The models (terminal states marked T):

- ``episodic()`` (kills_fixtures): 0 -> 1 -> 2T under ``step``, ``wait`` stays. Under the
  uniform policy ``m(1) = 1 + m(1)/2 = 2`` and ``m(0) = 1 + (m(0) + m(1))/2 = 4``.
- ``proper()``: 0 --a--> 1, 0 --b--> 2T; 1 --a--> 2T, 1 --b--> {1: 1/2, 2T: 1/2}. Every
  policy terminates; the longest expected walk is ``xi(1) = 1 + xi(1)/2 = 2`` (b) and
  ``xi(0) = 1 + xi(1) = 3`` (a), so ``xi = (3, 2, 0)``; starting from ``a`` everywhere
  (``(2, 1, 0)``) one improvement step (``b`` in state 1) is needed.
- ``ladder(loop)``: 2 -> 3T under both actions, 1 -> 2 under both, 0 --a--> 1 and
  0 --b--> 0 with probability ``loop`` (else 3T). Without a policy the removal loop drops 2,
  then 1, then (when ``loop < 1``) 0: three rounds.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import (
    P_pi,
    deterministic_policy,
    expected_steps,
    improper_states,
    max_expected_steps,
    require_termination,
    uniform_policy,
)
from helpers import raises_exactly as _raises
from kills_fixtures import episodic, two_state
from kills_fixtures_episodic import ladder, one_step, proper


@pytest.mark.parametrize("sparse", [False, True])
def test_q2_improper_states_of_a_policy_by_backward_search(sparse):
    mdp = episodic(sparse=sparse)
    step, wait = 0, 1
    for actions, expected in (
        ([step, step, step], []),  # 0 reaches 2 in two steps: two rounds of the search
        ([wait, step, step], [0]),
        ([step, wait, step], [0, 1]),  # 0 leads only into the loop of 1
        ([wait, wait, wait], [0, 1]),
    ):
        got = improper_states(mdp, deterministic_policy(mdp, actions))
        assert got.tolist() == expected, actions
    # a positive probability of stepping on is enough, however small
    pi = np.array([[0.0, 1.0], [1e-6, 1.0 - 1e-6], [1.0, 0.0]])
    assert improper_states(mdp, pi).tolist() == [0]
    pi[0] = (1e-6, 1.0 - 1e-6)
    assert improper_states(mdp, pi).tolist() == []
    # the ladder under "a": 0 -> 1 -> 2 -> 3T, three rounds back from the terminal state
    lad = ladder(1.0, sparse=sparse)
    assert improper_states(lad, deterministic_policy(lad, [0, 0, 0, 0])).tolist() == []
    assert improper_states(lad, deterministic_policy(lad, [1, 0, 0, 0])).tolist() == [0]


def test_q2_improper_states_without_terminal_states_are_all_states():
    """No terminal state: nothing is reached, under any policy, and some policy never ends."""
    mdp = two_state(gamma=1.0)
    assert improper_states(mdp, uniform_policy(mdp)).tolist() == [0, 1]
    assert improper_states(mdp).tolist() == [0, 1]


@pytest.mark.parametrize("sparse", [False, True])
def test_q2_improper_states_for_every_policy_remove_states_round_by_round(sparse):
    # loop = 1: "b" keeps state 0 forever, so 0 is improper; 1 and 2 must leave
    assert improper_states(ladder(1.0, sparse=sparse)).tolist() == [0]
    # loop < 1: every action of 0 may leave, after 2 and then 1 were removed
    assert improper_states(ladder(0.5, sparse=sparse)).tolist() == []
    assert improper_states(proper(sparse=sparse)).tolist() == []
    # a path to the terminal state under some action does not help: "wait" stays
    assert improper_states(episodic(sparse=sparse)).tolist() == [0, 1]


def test_q2_require_termination_messages_name_the_caller_and_the_state():
    lad = ladder(1.0, names=("s0", "s1", "s2", "end"))
    _raises(
        "gamma = 1 needs every policy to reach a terminal state with probability 1, but from "
        "state 0 (s0) some policy never does (1 such states); use gamma < 1",
        require_termination, lad,
    )  # fmt: skip
    _raises(
        "solver: gamma = 1 needs the policy pi to reach a terminal state with probability 1, "
        "but from state 0 it never does (2 such states), so I - P_pi is singular; use gamma < 1",
        require_termination, episodic(), deterministic_policy(episodic(), [0, 1, 0]),
        caller="solver",
    )  # fmt: skip
    _raises(
        "gamma = 1 needs the policy pi to reach a terminal state with probability 1, but from "
        "state 0 (s0) it never does (1 such states), so I - P_pi is singular; use gamma < 1",
        require_termination, lad, deterministic_policy(lad, [1, 0, 0, 0]),
    )  # fmt: skip
    _raises(
        "x: gamma = 1 needs every policy to reach a terminal state with probability 1, but from "
        "state 0 some policy never does (2 such states); use gamma < 1",
        require_termination, episodic(), caller="x",
    )  # fmt: skip
    # a proper policy, or every policy proper, or gamma < 1: nothing to refuse
    assert require_termination(episodic(), deterministic_policy(episodic(), [0, 0, 0])) is None
    assert require_termination(proper()) is None
    assert require_termination(episodic(gamma=0.99)) is None
    assert require_termination(two_state(gamma=0.5), uniform_policy(two_state())) is None


@pytest.mark.parametrize("sparse", [False, True])
def test_q2_expected_steps_are_the_fundamental_matrix_row_sums(sparse):
    mdp = episodic(sparse=sparse)
    assert_allclose(expected_steps(mdp, uniform_policy(mdp)), [4.0, 2.0, 0.0], rtol=0, atol=1e-12)
    step = deterministic_policy(mdp, [0, 0, 0])
    assert_allclose(expected_steps(mdp, step), [2.0, 1.0, 0.0], rtol=0, atol=1e-12)
    # the discount of the model plays no part: steps are counted undiscounted
    assert_allclose(
        expected_steps(episodic(gamma=0.5, sparse=sparse), uniform_policy(mdp)),
        [4.0, 2.0, 0.0],
        rtol=0,
        atol=1e-12,
    )
    pro = proper(sparse=sparse)
    b_in_1 = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    assert_allclose(expected_steps(pro, b_in_1), [3.0, 2.0, 0.0], rtol=0, atol=1e-12)
    # uniform: m(1) = 1 + m(1)/4 = 4/3, m(0) = 1 + m(1)/2 = 5/3 (Q = [[0, 1/2], [0, 1/4]])
    assert_allclose(expected_steps(pro, uniform_policy(pro)), [5 / 3, 4 / 3, 0.0],
                    rtol=0, atol=1e-12)  # fmt: skip


@pytest.mark.parametrize("sparse", [False, True])
def test_q2_max_expected_steps_by_hand(sparse):
    pro = proper(sparse=sparse)
    assert_allclose(max_expected_steps(pro), [3.0, 2.0, 0.0], rtol=0, atol=1e-12)
    # one evaluation is not enough: starting from "a" everywhere needs one improvement
    with pytest.raises(RuntimeError) as info:
        max_expected_steps(pro, max_iter=1)
    assert str(info.value) == "max_expected_steps: policy iteration did not stop"
    _raises("max_iter must be an integer >= 1, got 0 (int)", max_expected_steps, pro, max_iter=0)
    assert_allclose(max_expected_steps(pro, max_iter=2), [3.0, 2.0, 0.0], rtol=0, atol=1e-12)
    # the ladder with loop 1/2: 0 "b" gives 1 + xi(0)/2, i.e. 2; "a" gives 1 + xi(1) = 3
    assert_allclose(max_expected_steps(ladder(0.5, sparse=sparse)), [3.0, 2.0, 1.0, 0.0],
                    rtol=0, atol=1e-12)  # fmt: skip
    # loop 0.8: "b" gives 1 / (1 - 0.8) = 5 > 3, so the maximizer switches in state 0
    assert_allclose(max_expected_steps(ladder(0.8, sparse=sparse)), [5.0, 2.0, 1.0, 0.0],
                    rtol=0, atol=1e-9)  # fmt: skip
    _raises(
        "max_expected_steps: gamma = 1 needs every policy to reach a terminal state with "
        "probability 1, but from state 0 some policy never does (2 such states); use gamma < 1",
        max_expected_steps, episodic(),
    )  # fmt: skip


def test_q2_expected_steps_refuse_an_improper_policy_with_the_caller():
    _raises(
        "expected_steps: gamma = 1 needs the policy pi to reach a terminal state with "
        "probability 1, but from state 0 it never does (2 such states), so I - P_pi is "
        "singular; use gamma < 1",
        expected_steps, episodic(gamma=0.5), deterministic_policy(episodic(), [1, 1, 0]),
    )  # fmt: skip


def test_q2_sparse_P_pi_is_a_sparse_matrix_of_the_right_shape():
    mdp = proper(sparse=True)
    got = P_pi(mdp, uniform_policy(mdp))
    assert sp.issparse(got) and got.shape == (3, 3)
    expected = [[0.0, 0.5, 0.5], [0.0, 0.25, 0.75], [0.0, 0.0, 1.0]]
    assert_allclose(got.toarray(), expected, rtol=0, atol=1e-15)
    dense = P_pi(proper(), uniform_policy(mdp))
    assert isinstance(dense, np.ndarray)
    assert_array_equal(dense, got.toarray())


def test_q2_max_expected_steps_takes_every_gain_above_its_relative_tolerance():
    """Policy iteration on xi switches when a gain exceeds 1e-9 * max(1, best), strictly.

    From "a" everywhere ``xi = 1`` in ``_one_step``; "b" is worth ``1 + p``. In ``ladder(p)``
    ``xi = (3, 2, 1)`` under "a", and "b" in state 0 is worth ``1 + 3 p``.
    """
    # a gain of 1.5e-9 against a tolerance of 1e-9 (1 + p): taken, xi(0) = 1 / (1 - p)
    p = 1.5e-9
    got = max_expected_steps(one_step(p))
    assert got[0] > 1.0 + 1e-9
    assert_allclose(got[0], 1.0 / (1.0 - p), rtol=0, atol=1e-15)
    # a gain equal to the tolerance (1 + 1e-9 is 1 + 1e-9 (1 + 1e-9) in floats): not taken
    assert float(1.0 + 1e-9) == float(1.0 + 1e-9 * (1.0 + 1e-9))
    assert max_expected_steps(one_step(1e-9))[0] == 1.0
    # relative to best = 3: a gain of 1e-9 is below 3e-9 and not taken, 6e-9 is taken
    assert_allclose(max_expected_steps(ladder((2 + 1e-9) / 3))[0], 3.0, rtol=0, atol=1e-13)
    p = (2 + 6e-9) / 3
    got = max_expected_steps(ladder(p))[0]
    assert_allclose(got, 1.0 / (1.0 - p), rtol=0, atol=1e-12)
    assert got > 3.0 + 1e-8


def test_q2_expected_steps_of_a_sparse_model_use_the_sparse_solver(monkeypatch):
    """A sparse model is solved sparse (a dense solve of a million states would not fit)."""
    import bellman.mdp as mdp_module

    calls = []
    real = mdp_module.spla.spsolve

    def spy(*args, **kwargs):
        calls.append(args[0].shape)
        return real(*args, **kwargs)

    monkeypatch.setattr(mdp_module.spla, "spsolve", spy)
    got = expected_steps(episodic(sparse=True), uniform_policy(episodic()))
    assert calls == [(2, 2)]  # the two non-terminal states
    assert_allclose(got, [4.0, 2.0, 0.0], rtol=0, atol=1e-12)
    calls.clear()
    expected_steps(episodic(), uniform_policy(episodic()))
    assert calls == []
