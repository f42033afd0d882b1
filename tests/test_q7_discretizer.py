"""Q7: the CartPole discretizer (edges, clipping of values outside the bounds, NaN refused)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.cartpole import CartPoleDiscretizer

D = CartPoleDiscretizer(bins=(1, 3, 4, 2), low=(-2.4, -1.0, -0.2, -1.0), high=(2.4, 1.0, 0.2, 1.0))


def test_edges_and_state_count():
    e = D.edges
    assert e[0].size == 0
    assert_allclose(e[1], [-1 / 3, 1 / 3], atol=1e-15)
    assert_allclose(e[2], [-0.1, 0.0, 0.1], atol=1e-15)
    assert_allclose(e[3], [0.0], atol=1e-15)
    assert D.n_states == 1 * 3 * 4 * 2
    assert D.binned == ("cart_velocity", "pole_angle", "pole_angular_velocity")


def test_state_index_by_hand():
    # x ignored; x_dot 0.5 -> bin 2; theta -0.15 -> bin 0; theta_dot -0.3 -> bin 0
    # row-major index over (1, 3, 4, 2): 2 * 8 + 0 * 2 + 0 = 16
    assert D([9.0, 0.5, -0.15, -0.3]) == 16
    assert D([0.0, 0.0, 0.05, 0.3]) == 1 * 8 + 2 * 2 + 1


def test_values_outside_the_bounds_fall_in_the_end_bins():
    assert_array_equal(D.bin_indices([0.0, 50.0, 1.0, 1e9]), [0, 2, 3, 1])
    assert_array_equal(D.bin_indices([0.0, -50.0, -1.0, -1e9]), [0, 0, 0, 0])
    assert_array_equal(D.bin_indices([0.0, math.inf, -math.inf, math.inf]), [0, 2, 0, 1])
    assert D([0.0, math.inf, math.inf, math.inf]) == D.n_states - 1


def test_values_on_an_edge_go_to_the_bin_above():
    e = D.edges
    assert_array_equal(D.bin_indices([0.0, e[1][1], e[2][2], e[3][0]]), [0, 2, 3, 1])
    edges = e[2]
    below = np.nextafter(edges[2], -np.inf)
    assert D.bin_indices([0.0, 0.0, below, 0.0])[2] == 2
    assert D.bin_indices([0.0, 0.0, edges[2], 0.0])[2] == 3


def test_nan_is_refused():
    with pytest.raises(ValueError, match="NaN"):
        D([0.0, np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="NaN"):
        D(np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, np.nan]]))
    with pytest.raises(ValueError, match="NaN"):  # NaN in an unbinned variable too
        D([np.nan, 0.0, 0.0, 0.0])


def test_batch_matches_one_at_a_time():
    rng = np.random.default_rng(7)
    obs = rng.normal(scale=[2.0, 1.5, 0.2, 1.5], size=(5, 7, 4)).astype(np.float32)
    batch = D(obs)
    assert batch.shape == (5, 7)
    one = np.array([[D(o) for o in row] for row in obs])
    assert_array_equal(batch, one)
    # the index decodes back to the per-variable bins
    assert_array_equal(np.stack(np.unravel_index(batch, D.bins), axis=-1), D.bin_indices(obs))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(bins=(1, 1, 0, 6)), r"bins\[2\] must be an integer >= 1"),
        (dict(bins=(1, 1, 6)), "bins must be a sequence of 4 integers"),
        (dict(bins=(1, 1, 2.5, 6)), r"bins\[2\] must be an integer"),
        (dict(low=(0, 0, 0.2, -1)), "pole_angle has 6 bins.*low < high"),
        (dict(high=(0, 0, 0.2, math.inf)), r"high\[3\] must be a finite number"),
    ],
)
def test_bad_configuration_is_refused(kwargs, match):
    args = dict(bins=(1, 1, 6, 6), low=(0, 0, -0.2, -1), high=(0, 0, 0.2, 1))
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        CartPoleDiscretizer(**args)


def test_wrong_observation_shape():
    with pytest.raises(ValueError, match=r"\(\.\.\., 4\)"):
        D([0.0, 0.0, 0.0])


def test_two_dimensional_batch_matches_one_at_a_time_on_edges_and_infinities():
    # The (n, 4) batch path counts edges by comparison; on values exactly on an edge, just
    # below one and at +-inf it must agree with the scalar bisection and the generic path.
    rng = np.random.default_rng(8)
    grids = [
        D,
        CartPoleDiscretizer((5, 3, 6, 12), (-2, -1, -0.2, -1), (2, 1, 0.2, 1)),
        CartPoleDiscretizer((1, 1, 1, 1), (0, 0, 0, 0), (0, 0, 0, 0)),
    ]
    for d in grids:
        obs = rng.normal(scale=[2.0, 1.5, 0.2, 1.5], size=(500, 4)).astype(np.float32)
        obs = obs.astype(float)
        for i, e in enumerate(d.edges):
            obs[: e.size, i] = e
            obs[50 : 50 + e.size, i] = np.nextafter(e, -np.inf)
        obs[100] = [math.inf, -math.inf, math.inf, -math.inf]
        batch = d(obs)
        assert_array_equal(batch, [d(o) for o in obs])
        assert_array_equal(batch, d(obs[None])[0])  # the generic (..., 4) path


def test_float32_observations_are_binned_as_their_exact_values():
    # CartPole-v1 observes float32. The batched path compares float32 values with float32
    # stand-ins of the float64 edges; it must agree with bisection on the exact float64 value
    # of the observation, also for float32 values on either side of every edge.
    rng = np.random.default_rng(9)
    for d in (
        D,
        CartPoleDiscretizer((1, 3, 6, 12), (-2.4, -1.0, -0.21, -0.87), (2.4, 1.0, 0.21, 0.87)),
    ):
        obs = rng.normal(scale=[2.0, 1.5, 0.2, 1.5], size=(600, 4)).astype(np.float32)
        for i, e in enumerate(d.edges):
            at = e.astype(np.float32)  # nearest float32, above or below the edge
            obs[: e.size, i] = at
            obs[100 : 100 + e.size, i] = np.nextafter(at, np.float32(-np.inf))
            obs[200 : 200 + e.size, i] = np.nextafter(at, np.float32(np.inf))
        want = [d([float(v) for v in row]) for row in obs]  # exact values, scalar bisection
        assert_array_equal(d._batch_states(obs), want)
        assert_array_equal(d._batch_states(obs, 2), 2 * np.asarray(want))
        assert_array_equal(d(obs), want)  # the public batch path (converted to float64)
