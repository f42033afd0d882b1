"""Q7: the Q-learning update on an empty batch, its ``out`` refusal, the exploration coin.

Written against the mutants of ``bellman.learning.q_learning`` that the first measured run let
survive: the table check must test only the last two axes (S and A) for emptiness, so a batch
of no agents is a valid (empty) update, and the refusal of an ``out`` of the wrong dtype must
quote the array it got, and epsilon-greedy must explore exactly when its coin is below
epsilon (a coin equal to epsilon, drawn from a generator set up to give it, must not).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.learning.q_learning import epsilon_greedy, q_learning_update


def test_q7_update_of_an_empty_batch_of_agents_is_empty():
    none = np.zeros(0, dtype=np.int64)
    q = np.zeros((0, 3, 2))
    out = q_learning_update(q, none, none, np.zeros(0), none, np.zeros(0, bool), alpha=0.5,
                            gamma=0.9)  # fmt: skip
    assert out.shape == (0, 3, 2)
    # a batch of two agents next to it still updates: Q(1, 0) += 1/2 [2 - 0]
    two = q_learning_update(np.zeros((2, 3, 2)), [1, 1], [0, 0], 2.0, [2, 2], True, alpha=0.5,
                            gamma=0.9)  # fmt: skip
    assert_array_equal(two[:, 1, 0], [1.0, 1.0])


def test_q7_update_refuses_an_out_of_another_dtype_quoting_it():
    q = np.array([[1.0, 2.0], [4.0, 3.0]])
    with pytest.raises(ValueError) as info:
        q_learning_update(q, 0, 0, 1.0, 1, False, alpha=0.5, gamma=0.9,
                          out=np.zeros((2, 2), dtype=np.float32))  # fmt: skip
    assert str(info.value) == (
        "out must be an array of q's dtype float64, got [[0. 0.]\n [0. 0.]] "
        "(array of shape (2, 2), dtype float32)"
    )


def _generator_whose_first_uniform_is(x: float) -> np.random.Generator:
    """A PCG64 generator whose next ``random()`` is ``x`` (``x`` a multiple of 2**-53 in [0, 1)).

    PCG64 (XSL-RR) outputs ``rotr64(hi ^ lo, hi >> 58)`` of its state after one step
    ``s' = s M + inc (mod 2**128)``; ``random()`` is ``(output >> 11) 2**-53``. The state
    ``s' = x 2**64`` (``hi = 0``, no rotation) outputs ``x 2**64``, and the state before it is
    ``(s' - inc) M**-1``.
    """
    mult = 0x2360ED051FC65DA44385DF649FCCF645
    bit_gen = np.random.PCG64(0)
    state = bit_gen.state
    after = int(x * 2**53) << 11
    state["state"]["state"] = ((after - state["state"]["inc"]) * pow(mult, -1, 2**128)) % 2**128
    state["has_uint32"], state["uinteger"] = 0, 0
    bit_gen.state = state
    return np.random.Generator(bit_gen)


def test_q7_epsilon_greedy_explores_only_when_the_coin_is_below_epsilon():
    # P(explore) = P(u < epsilon) = epsilon for u uniform on the doubles k 2**-53 of [0, 1):
    # a coin equal to epsilon must not explore (epsilon = 0 never explores at all).
    for eps in (0.0, 0.5):
        probe = _generator_whose_first_uniform_is(eps).random(4)
        assert probe[0] == eps
        explore_action = int(2 * probe[1])  # the action exploring would take
        q = np.array([0.0, 0.0])
        q[1 - explore_action] = 1.0  # the greedy action is the other one
        rng = _generator_whose_first_uniform_is(eps)
        assert epsilon_greedy(q, eps, rng) == 1 - explore_action
        # just above the coin it explores
        rng = _generator_whose_first_uniform_is(eps)
        assert epsilon_greedy(q, np.nextafter(eps, 1.0), rng) == explore_action
