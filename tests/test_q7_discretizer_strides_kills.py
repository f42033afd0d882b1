"""Q7(ii): the discretizer's state index of adjacent binned variables, worked by hand.

Written against the mutants of ``bellman.envs.cartpole`` that the first measured run let
survive: the row-major strides (``prod(bins[i+1:])``) must weight every binned variable, which
a discretizer with only one binned variable, or with the binned ones not adjacent, cannot
show; and the precomputed tables must be read-only, since the frozen discretizer shares them
with every caller.
"""

from __future__ import annotations

import numpy as np

from bellman.envs.cartpole import CartPoleDiscretizer


def test_q7_state_of_two_binned_angle_variables():
    # theta: 6 bins on [-0.21, 0.21], edges -0.14 .. 0.14 step 0.07; 0 is an edge, so bin 3.
    # theta_dot: 12 bins on [-0.87, 0.87], 11 edges, the 6th (index 5) is 0: bin 6.
    # state = 3 * 12 + 6 = 42 (row-major, theta_dot varying fastest)
    d = CartPoleDiscretizer(bins=(1, 1, 6, 12), low=(0, 0, -0.21, -0.87), high=(0, 0, 0.21, 0.87))
    obs = [0.0, 0.0, 0.0, 0.0]
    assert d(obs) == 42
    assert d(np.array(obs)) == 42
    assert d(np.array([obs, obs])).tolist() == [42, 42]
    assert d(np.array([[obs]])).tolist() == [[42]]


def test_q7_state_of_four_binned_variables():
    # bins (2, 3, 4, 5) on [-1, 1] each: strides 3*4*5 = 60, 4*5 = 20, 5, 1; 120 states.
    # obs 0.5 everywhere: x (edge 0) bin 1; x_dot (edges -1/3, 1/3) bin 2; theta (edges
    # -0.5, 0, 0.5; 0.5 on an edge) bin 3; theta_dot (edges -0.6, -0.2, 0.2, 0.6) bin 3.
    # state = 60 + 2 * 20 + 3 * 5 + 3 = 118
    d = CartPoleDiscretizer(bins=(2, 3, 4, 5), low=(-1, -1, -1, -1), high=(1, 1, 1, 1))
    assert d.n_states == 120
    obs = [0.5, 0.5, 0.5, 0.5]
    assert d(obs) == 118
    assert d(np.array([obs, [-1.0, -1.0, -1.0, -1.0]])).tolist() == [118, 0]
    assert d(np.array([[obs], [[1.0, 1.0, 1.0, 1.0]]])).tolist() == [[118], [119]]


def test_q7_discretizer_tables_are_read_only():
    d = CartPoleDiscretizer(bins=(1, 2, 3, 4), low=(0, -1, -1, -1), high=(0, 1, 1, 1))
    assert not d._edge_table.flags.writeable
    assert not d._strides.flags.writeable


def test_q7_discretizer_names_a_bad_low_bound():
    import pytest

    for low, message in (
        ([0, "a", 0, 0], "low[1] must be a finite number, got 'a' (str)"),
        ("abcd", "low must be a sequence of numbers, got 'abcd' (str)"),
        ([0, 0, float("nan"), 0], "low[2] must be a finite number, got nan (float)"),
    ):
        with pytest.raises(ValueError) as info:
            CartPoleDiscretizer(bins=(1, 1, 2, 2), low=low, high=(1, 1, 1, 1))
        assert str(info.value) == message


def test_q7_discretizer_stores_bins_as_a_tuple_of_ints():
    d = CartPoleDiscretizer(bins=[1, np.int64(2), 3, 4], low=(0, -1, -1, -1), high=(0, 1, 1, 1))
    assert d.bins == (1, 2, 3, 4) and type(d.bins) is tuple
    assert all(type(b) is int for b in d.bins)
    assert d.to_dict()["bins"] == [1, 2, 3, 4]
