"""EC: the TD learners' refusals in full, and the padded batch's layout by hand.

Written against the mutants of ``bellman.learning.td`` that the earlier EC tests let survive:
each refusal must say which argument is wrong and what it got (a message matched on a few
words still matches one with text added), and ``EpisodeBatch.padded`` and ``max_length`` are
checked on a batch small enough to write out.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.envs.random_walk import Episode
from bellman.learning.td import (
    EpisodeBatch,
    monte_carlo_episode,
    n_step_td_batch,
    n_step_td_episode,
    offline_lambda_return_batch,
    offline_lambda_return_episode,
    pad_episodes,
    td0_episode,
    td_lambda_episode,
)
from helpers import raises_exactly as _raises

V = np.zeros(4)  # states 0..2, terminal 3


def test_ec_plain_learners_refuse_bad_episodes_in_full():
    for learn in (
        lambda v, s, r: td0_episode(v, s, r, 0.5),
        lambda v, s, r: n_step_td_episode(v, s, r, 2, 0.5),
        lambda v, s, r: offline_lambda_return_episode(v, s, r, 0.5, 0.5),
        lambda v, s, r: td_lambda_episode(v, s, r, 0.5, 0.5),
    ):
        _raises("values must be a 1-D table, got shape (2, 2)", learn, np.zeros((2, 2)), [0, 1],
                [1.0])  # fmt: skip
        _raises("an episode needs T + 1 states and T rewards, got (2,) and (2,)", learn, V,
                [0, 3], [1.0, 2.0])  # fmt: skip
        _raises("an episode needs T + 1 states and T rewards, got (1, 2) and (1,)", learn, V,
                [[0, 3]], [1.0])  # fmt: skip
        _raises("states must be integers in [0, 4), got [0 4]", learn, V, [0, 4], [1.0])
        _raises("states must be integers in [0, 4), got [-1  3]", learn, V, [-1, 3], [1.0])
        _raises("states must be integers in [0, 4), got [ True False]", learn, V,
                np.array([True, False]), [1.0])  # fmt: skip
        _raises("states must be integers in [0, 4), got [0. 3.]", learn, V, [0.0, 3.0], [1.0])
        _raises("states must be a 1-d array of integer states, got '03' (str)", learn, V, "03",
                [1.0])  # fmt: skip
        _raises("states must be a 1-d array of integer states, got None (NoneType)", learn, V,
                None, [1.0])  # fmt: skip
        _raises("the last state S_T = 3 (terminal) is visited before time T", learn, V,
                [0, 3, 1, 3], [0.0, 0.0, 1.0])  # fmt: skip
        _raises("the terminal state's value must be 0, got V[3] = 0.5", learn,
                np.array([0.0, 0.0, 0.0, 0.5]), [0, 3], [1.0])  # fmt: skip
        _raises("values must contain only finite numbers, got NaN or infinity", learn,
                np.array([np.nan, 0, 0, 0]), [0, 3], [1.0])  # fmt: skip
        _raises("rewards must contain only finite numbers, got NaN or infinity", learn, V,
                [0, 3], [np.inf])  # fmt: skip


def test_ec_plain_learners_refuse_bad_parameters_in_full():
    ep = ([0, 1, 3], [0.0, 1.0])
    _raises("alpha must be a finite number in [0, inf), got -0.1 (float)", td0_episode, V, *ep,
            -0.1)  # fmt: skip
    _raises("n must be an integer >= 1, got 0 (int)", n_step_td_episode, V, *ep, 0, 0.5)
    _raises("gamma must be a number in [0, 1], got 1.5 (float)", td0_episode, V, *ep,
            0.5, 1.5)  # fmt: skip
    _raises("lambda must be a finite number in [0, 1], got 2 (int)", td_lambda_episode, V, *ep,
            2, 0.5)  # fmt: skip
    _raises("sequential must be True or False, got 1 (int)", offline_lambda_return_episode, V,
            *ep, 0.5, 0.5, sequential=1)  # fmt: skip
    _raises("online must be True or False, got 'yes' (str)", td_lambda_episode, V, *ep, 0.5,
            0.5, online="yes")  # fmt: skip
    with pytest.raises(ValueError) as info:
        monte_carlo_episode(V, [0, 3], [[1.0]], 0.5)
    assert str(info.value).startswith("rewards must be a 1-d array of finite numbers, got ")
    # alpha = 0 is allowed and changes nothing; large alphas are allowed too
    assert_array_equal(td0_episode(V, *ep, 0.0), V)
    assert td0_episode(V, [0, 3], [1.0], 2.0)[0] == 2.0  # 0 + 2 (1 - 0)


def test_ec_pad_episodes_refusals_in_full():
    _raises("episodes must be a sequence of episodes, got 'ab' (str)", pad_episodes, "ab")
    _raises("episodes must be a sequence of episodes, got 3 (int)", pad_episodes, 3)
    _raises("pad_episodes needs at least one episode", pad_episodes, [])
    good = Episode(states=[0, 3], rewards=[1.0])
    with pytest.raises(ValueError) as info:
        pad_episodes([good, (1, 2)])
    assert str(info.value) == (
        "episodes[1] must be an episode with states and rewards, got (1, 2) (tuple)"
    )

    class Raw:  # an object with the two attributes, unchecked
        def __init__(self, states, rewards):
            self.states, self.rewards = np.asarray(states), np.asarray(rewards)

    cases = [
        (Raw([0, 1], [1.0, 2.0]), "int64 (2,) states and float64 (2,) rewards"),
        (Raw([[0, 1]], [1.0]), "int64 (1, 2) states and float64 (1,) rewards"),
        (Raw([0.0, 1.0], [1.0]), "float64 (2,) states and float64 (1,) rewards"),
        (Raw([True, False], [1.0]), "bool (2,) states and float64 (1,) rewards"),
        (Raw([0, 1], ["a"]), "int64 (2,) states and <U1 (1,) rewards"),
        (Raw([0, 1], [np.nan]), "int64 (2,) states and float64 (1,) rewards"),
        (Raw([0, 1], [[1.0]]), "int64 (2,) states and float64 (1, 1) rewards"),
    ]
    for raw, got in cases:
        _raises(f"episodes[1] needs T + 1 integer states and T finite rewards, got {got}",
                pad_episodes, [good, raw])  # fmt: skip
    # integer rewards are fine (converted), as are tuples of episodes
    batch = pad_episodes((good, Raw([1, 2, 3], [0, 5])))
    assert_array_equal(batch.rewards, [[1.0, 0.0], [0.0, 5.0]])


def test_ec_padded_batch_by_hand():
    batch = pad_episodes([Episode(states=[2, 4], rewards=[1.0]),
                          Episode(states=[0, 1, 2, 4], rewards=[0.0, 2.0, 3.0])])  # fmt: skip
    assert batch.max_length == 3 and type(batch.max_length) is int
    assert_array_equal(batch.lengths, [1, 3])
    assert batch.lengths.dtype == np.int64 and batch.states.dtype == np.int64
    assert_array_equal(batch.states, [[2, 4, 4, 4], [0, 1, 2, 4]])
    states, rewards = batch.padded(2)
    assert_array_equal(states, [[2, 4, 4, 4, 4, 4], [0, 1, 2, 4, 4, 4]])
    assert_array_equal(rewards, [[1.0, 0.0, 0.0, 0.0, 0.0], [0.0, 2.0, 3.0, 0.0, 0.0]])
    states, rewards = batch.padded(0)
    assert_array_equal(states, batch.states)
    assert_array_equal(rewards, batch.rewards)


def test_ec_batched_learners_refuse_bad_input_in_full():
    batch = pad_episodes([Episode(states=[0, 1, 3], rewards=[0.0, 1.0])])
    Vb = np.zeros((1, 2, 4))
    alphas = [0.1, 0.5]
    for learn in (
        lambda v, b, a: n_step_td_batch(v, b, 2, a),
        lambda v, b, a: offline_lambda_return_batch(v, b, 0.5, a),
    ):
        _raises("batch must be an EpisodeBatch (from pad_episodes), got [1, 2] (list)", learn,
                Vb, [1, 2], alphas)  # fmt: skip
        _raises("expected V of shape (B, A, S) with B = 1 runs and alphas of shape (A,), got "
                "(2, 4) and (2,)", learn, np.zeros((2, 4)), batch, alphas)  # fmt: skip
        _raises("expected V of shape (B, A, S) with B = 1 runs and alphas of shape (A,), got "
                "(2, 2, 4) and (2,)", learn, np.zeros((2, 2, 4)), batch, alphas)  # fmt: skip
        _raises("expected V of shape (B, A, S) with B = 1 runs and alphas of shape (A,), got "
                "(1, 2, 4) and (3,)", learn, Vb, batch, [0.1, 0.2, 0.3])  # fmt: skip
        _raises("alphas must be finite and >= 0, got [-0.1  0.5]", learn, Vb, batch, [-0.1, 0.5])
        _raises("alphas must be finite and >= 0, got [0.1 inf]", learn, Vb, batch, [0.1, np.inf])
        _raises("batch.states must be integers in [0, 3) (the states of V), got 0 .. 3", learn,
                np.zeros((1, 2, 3)), batch, alphas)  # fmt: skip
        _raises("the terminal state's value must be 0 in every run", learn,
                np.array([[[0, 0, 0, 0.0], [0, 0, 0, 1.0]]]), batch, alphas)  # fmt: skip
        neg = EpisodeBatch(states=np.array([[-1, 3]]), rewards=np.zeros((1, 1)),
                           lengths=np.array([1]))  # fmt: skip
        _raises("batch.states must be integers in [0, 4) (the states of V), got -1 .. 3", learn,
                Vb, neg, alphas)  # fmt: skip
    _raises("n must be an integer >= 1, got 0 (int)", n_step_td_batch, Vb, batch, 0, alphas)
    _raises("lambda must be a finite number in [0, 1], got -1 (int)",
            offline_lambda_return_batch, Vb, batch, -1, alphas)  # fmt: skip
