"""Q7: the Q-learning update on an empty batch of agents, and its ``out`` refusal in full.

Written against the mutants of ``bellman.learning.q_learning`` that the first measured run let
survive: the table check must test only the last two axes (S and A) for emptiness, so a batch
of no agents is a valid (empty) update, and the refusal of an ``out`` of the wrong dtype must
quote the array it got.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.learning.q_learning import q_learning_update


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
