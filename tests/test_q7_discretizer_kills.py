"""Q7: the CartPole discretizer's mirror map and its three code paths (mutation testing).

The mirror of a state must be the state of the mirrored observation, ``mirror(d(obs)) =
d(-obs)``, for every observation off an edge; the scalar path (bisection), the batch path
(edge comparisons) and :meth:`bin_indices` must agree everywhere, edges included; and a small
grid is worked out by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.envs.cartpole import CartPoleDiscretizer

GRIDS = [
    # the assignment-like grid: theta and theta_dot binned
    CartPoleDiscretizer(bins=(1, 1, 6, 12), low=(0, 0, -0.21, -0.87), high=(0, 0, 0.21, 0.87)),
    # every variable binned, odd and even counts mixed
    CartPoleDiscretizer(bins=(3, 4, 5, 2), low=(-2.4, -3, -0.21, -2), high=(2.4, 3, 0.21, 2)),
    # unbinned variables between binned ones (bounds of unbinned ones are ignored)
    CartPoleDiscretizer(bins=(2, 1, 7, 1), low=(-1, 5, -0.3, -9), high=(1, 6, 0.3, 9)),
]


def _observations(d, n, seed):
    """Observations spread beyond the bounds (end bins reach to infinity), off every edge."""
    rng = np.random.default_rng(seed)
    span = np.array([max(abs(lo), abs(hi), 1.0) for lo, hi in zip(d.low, d.high, strict=True)])
    obs = rng.uniform(-1.5, 1.5, (n, 4)) * span
    for i, edges in enumerate(d.edges):
        if edges.size:
            gap = np.min(np.abs(obs[:, i, None] - edges[None, :]), axis=1)
            obs[gap < 1e-9, i] += 1e-6  # probability zero, but keep the invariant exact
    return obs


@pytest.mark.parametrize("d", GRIDS, ids=["theta-omega", "all-four", "gaps"])
def test_q7_mirror_of_the_state_is_the_state_of_the_mirrored_observation(d):
    obs = _observations(d, 400, seed=7)
    states = d(obs)
    assert_array_equal(d.mirror(states), d(-obs))
    assert_array_equal(d.mirror_table()[states], d(-obs))
    for o in obs[:40]:  # the scalar path and the scalar mirror
        assert d.mirror(d(o)) == d(-o)
        assert isinstance(d.mirror(d(o)), int)


@pytest.mark.parametrize("d", GRIDS, ids=["theta-omega", "all-four", "gaps"])
def test_q7_mirror_is_an_involution_and_a_permutation(d):
    table = d.mirror_table()
    assert_array_equal(np.sort(table), np.arange(d.n_states))
    assert_array_equal(table[table], np.arange(d.n_states))


@pytest.mark.parametrize("d", GRIDS, ids=["theta-omega", "all-four", "gaps"])
def test_q7_scalar_batch_and_bin_index_paths_agree_edges_included(d):
    obs = _observations(d, 300, seed=8)
    # put some values exactly on edges and on the bounds: the bin above owns an edge
    for k, (i, edges) in enumerate((i, e) for i, e in enumerate(d.edges) if e.size):
        obs[k::5, i] = edges[k % edges.size]
    batch = d(obs)
    strides = np.array([int(np.prod(d.bins[i + 1 :])) for i in range(4)])
    assert_array_equal(batch, d.bin_indices(obs) @ strides)
    assert_array_equal(batch, [d(o) for o in obs])
    assert_array_equal(d(obs.reshape(10, 30, 4)), batch.reshape(10, 30))  # any leading shape
    assert batch.min() >= 0 and batch.max() < d.n_states


def test_q7_discretizer_by_hand():
    """Bins (3, 1, 2, 1) on x in [-3, 3] (edges -1, 1) and theta in [-1, 1] (edge 0).

    State = 2 * (bin of x) + (bin of theta): (-2, ., 0.5, .) -> 0 * 2 + 1 = 1;
    x = 1 exactly is in the bin above the edge: (1, ., 0, .) -> 2 * 2 + 1 = 5;
    (0.3, ., -0.1, .) -> 1 * 2 + 0 = 2; x = -7 is in the first bin: (-7, ., -5, .) -> 0.
    The mirror sends (i, j) to (2 - i, 1 - j): the table is 5, 4, 3, 2, 1, 0.
    """
    d = CartPoleDiscretizer(bins=(3, 1, 2, 1), low=(-3, 0, -1, 0), high=(3, 0, 1, 0))
    assert d.n_states == 6
    assert d.binned == ("cart_position", "pole_angle")
    obs = np.array(
        [[-2.0, 9.0, 0.5, -9.0], [1.0, 0.0, 0.0, 0.0], [0.3, -4.0, -0.1, 4.0], [-7, 0, -5, 0]]
    )
    assert [d(o) for o in obs] == [1, 5, 2, 0]
    assert_array_equal(d(obs), [1, 5, 2, 0])
    assert_array_equal(d.bin_indices(obs), [[0, 0, 1, 0], [2, 0, 1, 0], [1, 0, 0, 0], [0, 0, 0, 0]])
    assert_array_equal(d.mirror_table(), [5, 4, 3, 2, 1, 0])
    assert d.mirror(1) == 4
    assert_array_equal(d.edges[0], [-1.0, 1.0])
    assert_array_equal(d.edges[2], [0.0])
    assert d.edges[1].size == 0 and d.edges[3].size == 0
    assert d.to_dict()["n_states"] == 6 and d.to_dict()["bins"] == [3, 1, 2, 1]


def test_q7_an_off_centre_grid_has_no_mirror():
    d = CartPoleDiscretizer(bins=(1, 1, 4, 1), low=(0, 0, -0.2, 0), high=(0, 0, 0.3, 0))
    assert not d.is_symmetric
    with pytest.raises(ValueError, match="symmetric"):
        d.mirror(0)
    # bounds of an unbinned variable do not matter for symmetry
    assert CartPoleDiscretizer(
        bins=(1, 1, 4, 1), low=(5, 0, -0.2, 1), high=(6, 0, 0.2, 2)
    ).is_symmetric
