"""Q7: the CartPole discretizer's records, float32 edges, state limit and refusals, by hand.

Written against the mutants of ``bellman.envs.cartpole`` that the earlier Q7 tests let
survive: ``to_dict()`` and ``binned`` on a small grid, the float32 edges checked against their
definition (the smallest float32 at or above each edge), the state limit at exactly
``MAX_STATES``, the symmetry test's tolerance, the return types of one state and of many, and
every refusal matched in full.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.envs.cartpole import (
    MAX_STATES,
    THETA_THRESHOLD,
    VARIABLES,
    X_THRESHOLD,
    CartPoleDiscretizer,
    _float32_at_or_above,
)
from helpers import raises_exactly as _raises

D = CartPoleDiscretizer(bins=(1, 2, 3, 1), low=(0, -1, -0.3, 0), high=(0, 1, 0.3, 0))


def test_q7_discretizer_constants_and_record():
    assert VARIABLES == ("cart_position", "cart_velocity", "pole_angle", "pole_angular_velocity")
    assert X_THRESHOLD == 2.4 and THETA_THRESHOLD == pytest.approx(math.radians(12), rel=1e-15)
    assert MAX_STATES == 16_777_216
    assert D.n_states == 6 and type(D.n_states) is int
    assert D.binned == ("cart_velocity", "pole_angle")
    assert D.to_dict() == {
        "variables": list(VARIABLES),
        "bins": [1, 2, 3, 1],
        "low": [0.0, -1.0, -0.3, 0.0],
        "high": [0.0, 1.0, 0.3, 0.0],
        "binned": ["cart_velocity", "pole_angle"],
        "n_states": 6,
    }
    assert D.bins == (1, 2, 3, 1) and type(D.low[1]) is float
    edges = D.edges
    assert [e.size for e in edges] == [0, 1, 2, 0]
    assert edges[1].tolist() == [0.0] and edges[2] == pytest.approx([-0.1, 0.1], abs=1e-15)


def test_q7_states_of_one_observation_and_of_many_by_hand():
    # velocity bin (0 below 0, 1 at or above) has stride 3, angle bin (edges -0.1, 0.1) stride 1
    cases = [([0, -0.5, -0.2, 0], 0), ([0, 0.0, -0.05, 0], 4), ([9, 0.5, 0.2, -9], 5),
             ([0, -0.5, 0.05, 0], 1), ([0, 2.0, 0.1, 0], 5)]  # fmt: skip
    for obs, state in cases:
        assert D(obs) == state and type(D(obs)) is int
        assert D(np.array(obs, dtype=float)) == state and type(D(np.array(obs, float))) is int
        assert D(np.array(obs, dtype=np.float32)) == state
    batch = np.array([c[0] for c in cases], dtype=float)
    want = [c[1] for c in cases]
    out = D(batch)
    assert out.dtype == np.int64 and out.shape == (5,)
    assert_array_equal(out, want)
    assert_array_equal(D(batch.astype(np.float32)), want)
    assert_array_equal(D(batch[None]), [want])
    assert_array_equal(D.bin_indices(batch)[:, 1:3], [[0, 0], [1, 1], [1, 2], [0, 1], [1, 2]])
    # a grid with nothing binned has one state: every observation is state 0
    one = CartPoleDiscretizer(bins=(1, 1, 1, 1), low=(0, 0, 0, 0), high=(0, 0, 0, 0))
    assert one.n_states == 1 and one([1.0, 2.0, 3.0, 4.0]) == 0 and one.binned == ()
    assert_array_equal(one(np.ones((3, 4))), [0, 0, 0])
    assert one.mirror(0) == 0


def test_q7_float32_edges_are_the_smallest_float32_at_or_above():
    rng = np.random.default_rng(21)
    edges = np.concatenate([rng.normal(size=200), [0.0, 0.1, -0.1, 1 / 3, 2.4, -0.2095]])
    out = _float32_at_or_above(edges)
    assert out.dtype == np.float32
    for e, c in zip(edges.tolist(), out.tolist(), strict=True):
        below = float(np.nextafter(np.float32(c), np.float32(-np.inf)))
        assert c >= e > below, (e, c, below)
    # an edge that is a float32 is its own float32 edge
    assert _float32_at_or_above(np.array([0.5, -0.25])).tolist() == [0.5, -0.25]


def test_q7_state_limit_is_inclusive():
    at = CartPoleDiscretizer(bins=(16, 16, 256, 256), low=(-1,) * 4, high=(1,) * 4)
    assert at.n_states == MAX_STATES
    _raises(f"bins must give at most {MAX_STATES} states (the product of the bin counts), got "
            f"16 x 16 x 256 x 257 = {16 * 16 * 256 * 257}", CartPoleDiscretizer,
            bins=(16, 16, 256, 257), low=(-1,) * 4, high=(1,) * 4)  # fmt: skip


def test_q7_symmetry_and_mirror_types():
    assert D.is_symmetric
    near = CartPoleDiscretizer(bins=(1, 2, 1, 1), low=(5, -1, 0, 0), high=(0, 1 + 1e-13, 0, 0))
    assert near.is_symmetric  # centred within 1e-12; unbinned bounds ignored
    off = CartPoleDiscretizer(bins=(1, 2, 1, 1), low=(0, -1, 0, 0), high=(0, 1 + 1e-11, 0, 0))
    assert not off.is_symmetric
    _raises("the grid is not symmetric about 0 (low=(0.0, -1.0, 0.0, 0.0), high=(0.0, "
            "1.00000000001, 0.0, 0.0)), so states have no mirror image", off.mirror, 0)  # fmt: skip
    # bins (2, 3): (v, a) -> (1 - v, 2 - a); state 3 v + a
    assert D.mirror(0) == 5 and D.mirror(4) == 1 and type(D.mirror(1)) is int
    assert_array_equal(D.mirror(np.array([0, 1, 2, 3])), [5, 4, 3, 2])
    table = D.mirror_table()
    assert table.dtype == np.int64
    assert_array_equal(table, [5, 4, 3, 2, 1, 0])


def test_q7_discretizer_refusals_in_full():
    args = dict(bins=(1, 1, 2, 2), low=(0, 0, -1, -1), high=(0, 0, 1, 1))
    _raises("bins must be a sequence of 4 integers, got (1, 1, 2) (tuple)",
            CartPoleDiscretizer, **(args | {"bins": (1, 1, 2)}))  # fmt: skip
    _raises("bins[3] must be an integer >= 1, got 0 (int)",
            CartPoleDiscretizer, **(args | {"bins": (1, 1, 2, 0)}))  # fmt: skip
    names = "('cart_position', 'cart_velocity', 'pole_angle', 'pole_angular_velocity')"
    _raises(f"low must be a sequence of 4 numbers (one per variable {names}), got (0.0, 0.0, "
            "-1.0) (tuple)", CartPoleDiscretizer, **(args | {"low": (0, 0, -1)}))  # fmt: skip
    _raises(f"high must be a sequence of 4 numbers (one per variable {names}), got (0.0, 0.0, "
            "1.0, 1.0, 1.0) (tuple)",
            CartPoleDiscretizer, **(args | {"high": (0, 0, 1, 1, 1)}))  # fmt: skip
    _raises("pole_angular_velocity has 2 bins, so its bounds must have low < high, got "
            "low=1.0, high=1.0", CartPoleDiscretizer,
            **(args | {"low": (0, 0, -1, 1)}))  # fmt: skip
    # an unbinned variable may have any bounds, equal or reversed
    assert CartPoleDiscretizer(**(args | {"low": (3, 0, -1, -1)})).n_states == 4
    _raises("obs must have shape (..., 4), got shape (3,)", D, [0.0, 0.0, 0.0])
    _raises("obs must have shape (..., 4), got shape (2, 5)", D, np.zeros((2, 5)))
    _raises("obs must have shape (..., 4), got shape ()", D.bin_indices, 0.0)
    _raises("obs must not contain NaN", D, [[0.0, np.nan, 0.0, 0.0]])
    _raises("obs must not contain NaN", D.bin_indices, [0.0, np.nan, 0.0, 0.0])
    with pytest.raises(ValueError) as info:
        D(np.array([0.0, np.nan, 0.0, 0.0]))
    assert str(info.value) == "obs must not contain NaN, got [0.0, nan, 0.0, 0.0]"
    _raises("state must hold integer indices in [0, 6), got 6", D.mirror, 6)


def test_q7_batch_path_types_and_scaled_states():
    # nothing binned: the batch path's early return is int64 zeros too
    one = CartPoleDiscretizer(bins=(1, 1, 1, 1), low=(0, 0, 0, 0), high=(0, 0, 0, 0))
    zeros = one(np.ones((3, 4)))
    assert zeros.dtype == np.int64 and zeros.shape == (3,)
    # the trainers' scaled path: scale times the state (the row of a flat table), cached
    obs = np.array([[0, -0.5, -0.2, 0], [0, 0.0, -0.05, 0], [9, 0.5, 0.2, -9]])
    for scale in (1, 3, 2, 3):
        out = D._batch_states(obs, scale)
        assert out.dtype == np.int64
        want = [0, 4 * scale, 5 * scale]
        assert_array_equal(out, want)
        assert_array_equal(D._batch_states(obs.astype(np.float32), scale), want)
