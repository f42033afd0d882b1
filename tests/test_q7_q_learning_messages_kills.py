"""Q7: the Q-learning functions' refusals name what is wrong; one-action and three-action tables.

Written against the mutants of ``bellman.learning.q_learning`` that the earlier Q7 tests let
survive: every refusal is matched in full (the parameter, what it must be, what it got), the
``out`` forms are worked by hand, and tables of one and of three actions exercise the loops
over action columns that two-action tables leave half-run.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.learning.q_learning import epsilon_greedy, greedy_actions, q_learning_update
from helpers import raises_exactly as _raises

Q = np.array([[1.0, 2.0], [4.0, 3.0]])


def upd(q, s=0, a=0, r=1.0, s2=1, term=False, alpha=0.5, gamma=0.9, **kw):
    return q_learning_update(q, s, a, r, s2, term, alpha=alpha, gamma=gamma, **kw)


def test_q7_update_refuses_bad_tables():
    table = "q must be a float array of shape (..., S, A) with S, A >= 1, got "
    _raises(table + "[[1.0, 2.0]] (list)", upd, [[1.0, 2.0]])
    _raises(table + "[1. 2.] (array of shape (2,), dtype float64)", upd, np.array([1.0, 2.0]))
    _raises(table + "[[1 2]\n [3 4]] (array of shape (2, 2), dtype int64)", upd,
            np.array([[1, 2], [3, 4]]))  # fmt: skip
    _raises(table + "[] (array of shape (0, 2), dtype float64)", upd, np.zeros((0, 2)))
    _raises(table + "[] (array of shape (2, 0), dtype float64)", upd, np.zeros((2, 0)))
    _raises("q must contain only finite numbers, got NaN or infinity", upd,
            np.array([[0.0, np.nan], [0.0, 0.0]]))  # fmt: skip
    _raises("q must contain only finite numbers, got NaN or infinity", upd,
            np.array([[0.0, 0.0], [-np.inf, 0.0]]))  # fmt: skip


def test_q7_update_refuses_bad_indices_rewards_flags_and_rates():
    _raises("state must hold integer indices in [0, 2), got 2", upd, Q, s=2)
    _raises("action must hold integer indices in [0, 2), got -1", upd, Q, a=-1)
    _raises("next_state must hold integer indices in [0, 2), got 5", upd, Q, s2=5)
    tables = np.zeros((3, 2, 2))
    three = dict(s=np.zeros(3, int), a=np.zeros(3, int), s2=np.zeros(3, int))
    _raises("state must have the batch shape (3,), got shape ()", upd, tables,
            **(three | {"s": 0}))  # fmt: skip
    _raises("action must have the batch shape (3,), got shape (2,)", upd, tables,
            **(three | {"a": np.zeros(2, int)}))  # fmt: skip
    _raises("next_state must have the batch shape (3,), got shape (1,)", upd, tables,
            **(three | {"s2": np.zeros(1, int)}))  # fmt: skip
    _raises("reward must be broadcastable to the batch shape (3,), got shape (2,)", upd,
            tables, r=np.zeros(2), **three)  # fmt: skip
    _raises("reward must contain only finite numbers, got NaN or infinity", upd, Q, r=np.nan)
    _raises("terminated must be booleans (True/False) of the batch shape (), got 0 (int)",
            upd, Q, term=0)  # fmt: skip
    _raises("terminated must be booleans (True/False) of the batch shape (), got 'True' (str)",
            upd, Q, term="True")  # fmt: skip
    _raises("terminated must be broadcastable to the batch shape (3,), got shape (2,)", upd,
            tables, term=np.zeros(2, bool), **three)  # fmt: skip
    _raises("alpha must be <= 1 everywhere, got a maximum of 1.5", upd, Q, alpha=1.5)
    _raises("alpha must be >= 0 everywhere, got a minimum of -0.1", upd, Q, alpha=-0.1)
    _raises("alpha must be broadcastable to the batch shape (3,), got shape (2,)", upd,
            tables, alpha=np.full(2, 0.5), **three)  # fmt: skip
    _raises("gamma must be a finite number in [0, 1], got 1.2 (float)", upd, Q, gamma=1.2)
    # broadcastable per-agent arguments are accepted: one reward, flag and rate for all
    out = upd(tables, r=1.0, term=np.array(True), alpha=0.5, **three)
    assert_array_equal(out[:, 0, 0], [0.5, 0.5, 0.5])


def test_q7_update_out_forms():
    bad = "out must be a C-contiguous array of the shape of q (2, 2), got "
    with pytest.raises(ValueError) as info:
        upd(Q, out=np.zeros((2, 3)))
    assert str(info.value).startswith(bad) and "shape (2, 3)" in str(info.value)
    with pytest.raises(ValueError) as info:
        upd(Q, out=np.zeros((2, 2)).T.copy(order="F"))
    assert str(info.value).startswith(bad)
    with pytest.raises(ValueError) as info:
        upd(Q, out=[[0.0, 0.0], [0.0, 0.0]])
    assert str(info.value) == bad + "[[0.0, 0.0], [0.0, 0.0]] (list)"
    with pytest.raises(ValueError) as info:
        upd(Q, out=np.zeros((2, 2), dtype=np.float32))
    assert str(info.value).startswith("out must be an array of q's dtype float64, got ")
    # out distinct from q: q's values copied into it, then Q(0, 0) += 1/2 [1 + 0.9*3 - 1]
    out = np.full((2, 2), 99.0)
    ret = upd(Q, out=out)
    assert ret is out
    assert_array_equal(out, [[1.0 + 0.5 * (1.0 + 0.9 * 4.0 - 1.0), 2.0], [4.0, 3.0]])
    assert_array_equal(Q, [[1.0, 2.0], [4.0, 3.0]])


def test_q7_update_on_one_and_three_action_tables():
    # one action: max_a Q(S', a) is the only entry; Q(0,0) += 1/2 [2 + 0.5 * 6 - 1] = 3
    one = np.array([[1.0], [6.0]])
    assert_array_equal(upd(one, 0, 0, 2.0, 1, False, 0.5, 0.5), [[3.0], [6.0]])
    # three actions, the largest in the last column: target 0 + 1 * 9 -> Q(0, 1) = 9 (alpha 1)
    three = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 9.0]])
    assert_array_equal(upd(three, 0, 1, 0.0, 1, False, 1.0, 1.0)[0], [0.0, 9.0, 0.0])
    # and in the middle column
    three = np.array([[0.0, 0.0, 0.0], [1.0, 9.0, 2.0]])
    assert_array_equal(upd(three, 0, 2, 0.0, 1, False, 1.0, 1.0)[0], [0.0, 0.0, 9.0])


def test_q7_action_selection_refusals_and_one_action():
    rng = np.random.default_rng(0)
    _raises("rng must be a numpy.random.Generator, got 0 (int)", epsilon_greedy, [1.0], 0.1, 0)
    shape = "q_values must be an array of shape (..., A) with A >= 1, got "
    zero_d = shape + "1. (array of shape (), dtype float64)"
    empty = shape + "[] (array of shape (0,), dtype float64)"
    _raises(zero_d, epsilon_greedy, 1.0, 0.1, rng)
    _raises(empty, epsilon_greedy, [], 0.1, rng)
    _raises(zero_d, greedy_actions, 1.0)
    _raises(empty, greedy_actions, [])
    _raises("epsilon must be <= 1 everywhere, got a maximum of 1.5", epsilon_greedy,
            [1.0, 2.0], 1.5, rng)  # fmt: skip
    _raises("epsilon must be broadcastable to the batch shape (2,), got shape (3,)",
            epsilon_greedy, np.zeros((2, 2)), np.zeros(3), rng)  # fmt: skip
    # one action: always action 0, greedy or exploring
    for eps in (0.0, 1.0):
        assert epsilon_greedy([5.0], eps, rng) == 0
        acts = epsilon_greedy(np.zeros((4, 1)), eps, rng)
        assert acts.shape == (4,) and acts.dtype == np.int64 and not acts.any()
    assert greedy_actions([5.0]) == 0
    assert_array_equal(greedy_actions(np.zeros((3, 1))), [0, 0, 0])
    # greedy over four actions, a batch of two dimensions
    q = np.array([[[0.0, 1.0, 3.0, 3.0], [4.0, 1.0, 4.0, 0.0]]])
    assert_array_equal(greedy_actions(q), [[2, 0]])
    assert greedy_actions(q).shape == (1, 2)
    # epsilon = 0 never explores: four actions, a unique best at index 3
    acts = epsilon_greedy(np.tile([0.0, 1.0, 2.0, 3.0], (50, 1)), 0.0, rng)
    assert_array_equal(acts, np.full(50, 3))


def test_q7_actions_of_a_batch_are_int64_indices():
    """Actions index tables downstream: integers for every number of actions, greedy or not."""
    rng = np.random.default_rng(3)
    for n_a in (2, 3, 5):
        q = rng.normal(size=(40, n_a))
        for eps in (0.0, 0.5, 1.0):
            acts = epsilon_greedy(q, eps, rng)
            assert acts.dtype == np.int64 and acts.shape == (40,)
            assert acts.min() >= 0 and acts.max() < n_a
        greedy = greedy_actions(q)
        assert greedy.dtype == np.int64
        assert_array_equal(greedy, np.argmax(q, axis=1))
        assert type(greedy_actions(q[0])) is int and type(epsilon_greedy(q[0], 0.5, rng)) is int
