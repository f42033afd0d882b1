"""EC: the TD learners' episode checks name the offending entry; batched updates stop at the end.

Written against the mutants of ``bellman.learning.td`` that the first measured run let
survive: a shape check that lets a 2-D array through when the other one is 1-D, messages that
quote ``S_1`` or ``V(S_1)`` instead of the terminal ``S_T`` and its value (checked on episodes
where the two differ), and batched n-step TD and offline lambda-return learners that keep
updating a run after its episode ended (visible only when its last state's value has moved,
here because the episode visited that state earlier: the batched forms accept such an
episode, the plain ones refuse it) or index a batch of empty episodes; the batched
learners' refusals of a bad table or step sizes, and of an episode without rewards, in full.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.envs.random_walk import Episode
from bellman.learning.td import (
    n_step_td_batch,
    n_step_td_episode,
    offline_lambda_return_batch,
    pad_episodes,
)
from helpers import raises_exactly as _raises


def _td0(values, states, rewards):
    return n_step_td_episode(values, states, rewards, 1, 0.5)


def test_ec_episode_of_2d_rewards_or_2d_states_is_refused():
    shape = "an episode needs T + 1 states and T rewards, got "
    # one array 1-D and the other 2-D, with T + 1 rows of states and T of rewards
    _raises(shape + "(3,) and (2, 1)", _td0, np.zeros(4), [0, 1, 2], [[0.0], [0.0]])
    _raises(shape + "(3, 1) and (2,)", _td0, np.zeros(4), [[0], [1], [2]], [0.0, 0.0])


def test_ec_messages_quote_the_terminal_state_and_its_value():
    # S_1 = 1 and S_T = 2: the message must name S_T
    _raises(
        "the last state S_T = 2 (terminal) is visited before time T",
        _td0,
        np.zeros(4),
        [2, 1, 2],
        [0.0, 0.0],
    )
    # V(S_1) = 0.5 and V(S_T) = V(3) = 2: the message must quote index 3 and value 2
    _raises(
        "the terminal state's value must be 0, got V[3] = 2.0",
        _td0,
        np.array([0.0, 0.5, 0.0, 2.0]),
        [0, 1, 3],
        [0.0, 0.0],
    )


def test_ec_batched_n_step_td_stops_each_run_at_its_end():
    # run 0: S = 0, 1, 0 (ends in 0, which it left at t = 0), rewards 1, 0; run 1 is longer
    # (T = 3), so the batch has a step tau = 2 beyond run 0's end.
    short = Episode(states=[0, 1, 0], rewards=[1.0, 0.0])
    long = Episode(states=[1, 2, 1, 0], rewards=[0.0, 0.0, 0.0])
    batch = pad_episodes([short, long])
    V = np.zeros((2, 1, 3))
    out = n_step_td_batch(V, batch, 1, [1.0], gamma=0.5)
    # run 0, alpha = 1, gamma = 1/2: tau = 0: V(0) = 1 + V(1)/2 = 1; tau = 1: V(1) = V(0)/2 = 0.5.
    # An update at tau = 2 (its end) would move V(0) to V(0)/2 = 0.5.
    assert_array_equal(out[0, 0], [1.0, 0.5, 0.0])
    # run 1, all rewards 0 and V = 0: nothing moves
    assert_array_equal(out[1, 0], [0.0, 0.0, 0.0])


def test_ec_batched_lambda_return_stops_each_run_at_its_end():
    # the batch of the previous test; lambda = 0, gamma = 1/2, alpha = 1. The targets come
    # from V_0 = 0: G_0 = 1 + V_0(1)/2 = 1, G_1 = 0 + V_0(0)/2 = 0, and 0 beyond the end.
    # t = 0: V(0) = 1; t = 1: V(1) = 0. An update at t = 2 would set V(0) to G_2 = 0.
    short = Episode(states=[0, 1, 0], rewards=[1.0, 0.0])
    long = Episode(states=[1, 2, 1, 0], rewards=[0.0, 0.0, 0.0])
    out = offline_lambda_return_batch(np.zeros((2, 1, 3)), pad_episodes([short, long]), 0.0,
                                      [1.0], gamma=0.5)  # fmt: skip
    assert_array_equal(out[0, 0], [1.0, 0.0, 0.0])
    assert_array_equal(out[1, 0], [0.0, 0.0, 0.0])


def test_ec_batched_learners_leave_a_batch_of_empty_episodes_alone():
    # every episode starts in its terminal state (T = 0): no update, nothing to index
    batch = pad_episodes([Episode(states=[2], rewards=[]), Episode(states=[0], rewards=[])])
    assert batch.max_length == 0
    V = np.array([[[1.0, 2.0, 0.0]], [[0.0, 3.0, 4.0]]])
    assert_array_equal(offline_lambda_return_batch(V.copy(), batch, 0.5, [0.5], 0.9), V)
    assert_array_equal(n_step_td_batch(V.copy(), batch, 2, [0.5], 0.9), V)


def test_ec_batched_learners_name_a_bad_table_or_step_sizes():
    batch = pad_episodes([Episode(states=[0, 1, 2], rewards=[0.0, 1.0])])
    V = np.zeros((1, 1, 3))
    for learn in (
        lambda v, a: n_step_td_batch(v, batch, 1, a),
        lambda v, a: offline_lambda_return_batch(v, batch, 0.5, a),
    ):
        _raises("V must contain only finite numbers, got NaN or infinity", learn,
                [[[0.0, np.nan, 0.0]]], [0.5])  # fmt: skip
        # step sizes must be one axis (A,): a column of them is refused as such
        _raises("alphas must be a 1-d array of numbers, got [[0.5]] (list)", learn, V, [[0.5]])
        _raises("alphas must be a 1-d array of numbers, got 'x' (str)", learn, V, "x")


def test_ec_pad_episodes_refuses_an_episode_without_rewards():
    from types import SimpleNamespace

    for ep in (SimpleNamespace(states=[0, 1]), SimpleNamespace(rewards=[1.0])):
        with pytest.raises(ValueError) as info:
            pad_episodes([Episode(states=[0, 1], rewards=[1.0]), ep])
        assert str(info.value) == (
            f"episodes[1] must be an episode with states and rewards, got {ep!r} (SimpleNamespace)"
        )
