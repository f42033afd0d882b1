"""Q7(ii): the CartPole evaluator refuses a Q-table that is not a float table of its shape.

Written against a third random sample of mutants of ``bellman.experiments.cartpole`` that the
earlier Q7 tests let survive: ``evaluate`` takes "finite float Q-tables (S, 2)" only, so an
integer table of the right shape and a float table with one axis too many are each refused in
full (every condition of the check is needed on its own).
"""

from __future__ import annotations

import numpy as np

import bellman.experiments.cartpole as cp
from helpers import raises_exactly as _raises

#: One-bin cart variables, 2 x 2 pole bins: 4 states.
SMALL = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=2, seeds=(4,), eval_episodes=0)


def test_an_integer_table_of_the_right_shape_is_refused_showing_it():
    # (4, 2) is the shape asked for, but the dtype is int64: not a float table.
    disc = SMALL.discretizer()
    q = np.zeros((4, 2), dtype=np.int64)
    shown = "[[0 0]\n [0 0]\n [0 0]\n [0 0]] (array of shape (4, 2), dtype int64)"
    _raises(f"q must be a float array of shape (4, 2), got {shown}", cp.evaluate, q, disc, [1])


def test_a_float_table_with_an_axis_too_many_is_refused_showing_it():
    # Its last two axes are (4, 2), but a single table has two axes, not three.
    disc = SMALL.discretizer()
    q = np.zeros((1, 4, 2))
    shown = "[[[0. 0.]\n  [0. 0.]\n  [0. 0.]\n  [0. 0.]]] (array of shape (1, 4, 2), dtype float64)"
    _raises(f"q must be a float array of shape (4, 2), got {shown}", cp.evaluate, q, disc, [1])
