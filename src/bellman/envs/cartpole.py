"""Discretizing CartPole-v1's observations into the states of a Q-table.

CartPole-v1 (gymnasium's ``envs/classic_control/cartpole.py``) observes four real numbers:

=====  ======================  ================================  ==========================
index  variable                observation space                 episode ends (termination)
=====  ======================  ================================  ==========================
0      cart position x         [-4.8, 4.8]                       abs(x) > 2.4
1      cart velocity x_dot     unbounded                         --
2      pole angle theta (rad)  [-0.418, 0.418] (24 degrees)      abs(theta) > 0.2095 (12 deg)
3      pole angular velocity   unbounded                         --
=====  ======================  ================================  ==========================

A :class:`CartPoleDiscretizer` cuts each variable ``i`` into ``bins[i]`` equal intervals
between ``low[i]`` and ``high[i]``; a variable with ``bins[i] = 1`` is not binned (it does not
enter the state). Values beyond the bounds fall into the end bins, which is how the two
unbounded velocities are clipped: the first and last bins of a variable reach to minus and
plus infinity. The state is the row-major (C order) index of the tuple of bin indices, so
there are ``prod(bins)`` states.

A value exactly on an interior edge belongs to the bin above it (bin ``j`` of variable ``i``
is ``edges[i][j-1] <= x < edges[i][j]``).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bellman.validation import as_array, as_float_sequence, as_index_array, as_int_sequence, fail

#: The four observation variables of CartPole-v1, in the order of the observation vector.
VARIABLES = ("cart_position", "cart_velocity", "pole_angle", "pole_angular_velocity")
#: Where CartPole-v1 terminates an episode: abs(x) > 2.4 or abs(theta) > 12 degrees.
X_THRESHOLD = 2.4
THETA_THRESHOLD = 12 * 2 * math.pi / 360
#: Most states a discretizer may have: a Q-table of 2**24 states and 2 actions is 256 MB, and
#: state indices stay exact in the float64 sums of the batched path (exact below 2**53).
MAX_STATES = 2**24


def _float32_at_or_above(edges: np.ndarray) -> np.ndarray:
    """Per edge the smallest float32 ``c`` with ``float64(c) >= edge``.

    For a float32 ``x``, ``x >= c`` then holds exactly when ``float64(x) >= edge``: if
    ``x >= c`` then ``x >= c >= edge``; if ``x >= edge`` then ``x`` is a float32 at or above
    the edge, so at or above the smallest one.
    """
    out = edges.astype(np.float32)
    for j, e in enumerate(edges.tolist()):
        c = out[j]
        while float(c) < e:
            c = np.nextafter(c, np.float32(np.inf))
        while float(np.nextafter(c, np.float32(-np.inf))) >= e:
            c = np.nextafter(c, np.float32(-np.inf))
        out[j] = c
    return out


def _observations(obs: Any) -> np.ndarray:
    """Observations as a float array of shape ``(..., 4)``; infinities allowed, NaN refused."""
    arr = as_array(obs, "obs", finite=False)
    if arr.ndim < 1 or arr.shape[-1] != len(VARIABLES):
        raise ValueError(f"obs must have shape (..., {len(VARIABLES)}), got shape {arr.shape}")
    return arr


@dataclass(frozen=True)
class CartPoleDiscretizer:
    """Uniform bins on chosen CartPole variables; ``discretizer(obs)`` gives state indices.

    Parameters
    ----------
    bins
        Four positive integers, the number of bins of (x, x_dot, theta, theta_dot); 1 leaves
        a variable out of the state.
    low, high
        Four numbers each: the interval cut into equal bins. Ignored (but still required to be
        numbers) for a variable with one bin; ``low < high`` and finite otherwise.

    Raises
    ------
    ValueError
        On a bad configuration (wrong length, a non-positive or non-integer bin count, more
        than ``MAX_STATES`` states, bounds that are not finite or not increasing), naming the
        parameter or the variable.

    Examples
    --------
    >>> d = CartPoleDiscretizer(bins=(1, 1, 6, 12), low=(0, 0, -0.21, -0.87),
    ...                         high=(0, 0, 0.21, 0.87))
    >>> d.n_states
    72
    >>> d([0.0, 0.0, 0.0, 0.0])  # theta in bin 3 of 6, theta_dot in bin 6 of 12
    42
    """

    bins: tuple[int, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]

    def __post_init__(self) -> None:
        n = len(VARIABLES)
        bins = list(as_int_sequence(self.bins, "bins", minimum=1, length=n))
        low = as_float_sequence(self.low, "low")
        high = as_float_sequence(self.high, "high")
        for name, value in (("low", low), ("high", high)):
            if len(value) != n:
                raise fail(name, f"a sequence of {n} numbers (one per variable {VARIABLES})", value)
        for var, b, lo, hi in zip(VARIABLES, bins, low, high, strict=True):
            if b > 1 and not lo < hi:
                raise ValueError(
                    f"{var} has {b} bins, so its bounds must have low < high, got low={lo!r}, "
                    f"high={hi!r}"
                )
        n_states = math.prod(bins)
        if n_states > MAX_STATES:
            raise ValueError(
                f"bins must give at most {MAX_STATES} states (the product of the bin counts), "
                f"got {' x '.join(map(str, bins))} = {n_states}"
            )
        object.__setattr__(self, "bins", tuple(bins))
        object.__setattr__(self, "low", tuple(low))
        object.__setattr__(self, "high", tuple(high))
        width = max(bins) - 1
        table = np.full((n, max(width, 1)), np.nan)  # x >= NaN is False: padding never counts
        for i, b in enumerate(bins):
            table[i, : b - 1] = self.edges[i]
        table.setflags(write=False)
        strides = np.array([int(np.prod(bins[i + 1 :])) for i in range(n)], dtype=np.int64)
        strides.setflags(write=False)
        object.__setattr__(self, "_edge_table", table)
        object.__setattr__(self, "_strides", strides)
        # For one observation: (variable, its interior edges, its stride) of binned variables.
        scalar_plan = tuple(
            (i, self.edges[i].tolist(), int(strides[i])) for i in range(n) if bins[i] > 1
        )
        object.__setattr__(self, "_scalar_plan", scalar_plan)
        cols = [i for i, e, _ in scalar_plan for _ in e]
        edges64 = np.array([x for _, e, _ in scalar_plan for x in e], dtype=np.float64)
        weights = np.array([float(st) for _, e, st in scalar_plan for _ in e], dtype=np.float64)
        compare_plan = (
            np.array(cols, dtype=np.intp),
            edges64,
            _float32_at_or_above(edges64),
            weights,
        )
        object.__setattr__(self, "_compare_plan", compare_plan)
        object.__setattr__(self, "_scaled_weights", {})

    @property
    def edges(self) -> tuple[np.ndarray, ...]:
        """Interior bin edges per variable (``bins[i] - 1`` of them; none for unbinned ones)."""
        return tuple(
            np.linspace(lo, hi, b + 1)[1:-1] if b > 1 else np.empty(0)
            for b, lo, hi in zip(self.bins, self.low, self.high, strict=True)
        )

    @property
    def n_states(self) -> int:
        """Number of discrete states, ``prod(bins)``."""
        return int(np.prod(self.bins))

    @property
    def binned(self) -> tuple[str, ...]:
        """Names of the variables that enter the state (``bins > 1``)."""
        return tuple(v for v, b in zip(VARIABLES, self.bins, strict=True) if b > 1)

    def bin_indices(self, obs: Any) -> np.ndarray:
        """Per-variable bin indices, shape ``(..., 4)``, of observations of shape ``(..., 4)``.

        Raises
        ------
        ValueError
            If the last axis is not of length 4 or an observation contains NaN.
        """
        obs = _observations(obs)
        return np.count_nonzero(obs[..., :, None] >= self._edge_table, axis=-1)  # type: ignore[attr-defined]

    def __call__(self, obs: Any) -> Any:
        """State index (``int`` for one observation, an array for a batch ``(..., 4)``).

        Raises
        ------
        ValueError
            If ``obs`` is not numbers of shape ``(..., 4)`` or contains NaN (infinities fall
            in the end bins).
        """
        if isinstance(obs, np.ndarray) and obs.shape == (len(VARIABLES),) and obs.dtype.kind == "f":
            values = obs.tolist()  # one gymnasium observation (the single-agent driver's path)
        else:
            arr = _observations(obs)
            if arr.ndim == 2:
                return self._batch_states(arr)
            if arr.ndim > 2:
                return self.bin_indices(arr) @ self._strides  # type: ignore[attr-defined]
            values = arr.tolist()
        if any(v != v for v in values):
            raise ValueError(f"obs must not contain NaN, got {values}")
        return self._state(values)

    def _state(self, values: Sequence[float]) -> int:
        """The state of one observation given as four floats, no checks.

        The count of edges at or below each value, by bisection in plain Python (the count
        the batch path takes by comparisons).
        """
        state = 0
        for i, edges, stride in self._scalar_plan:  # type: ignore[attr-defined]
            state += bisect.bisect_right(edges, values[i]) * stride
        return state

    def _batch_states(self, obs: np.ndarray, scale: int = 1) -> np.ndarray:
        """``scale`` times the states of a batch ``(n, 4)`` of observations, no checks.

        The batched trainers' path: every interior edge of every binned variable compared at
        once, ``obs[:, var] >= edge``, and the comparisons summed with the variable's stride as
        weight, which counts the edges ``<=`` each value as the scalar path's ``bisect_right``
        does. A float32 observation (what CartPole-v1 returns) is compared with the float32
        version of each edge, the smallest float32 at or above it, which gives the same
        answer as comparing the observation's exact float64 value with the edge. NaN compares
        as below every edge.
        """
        cols, edges64, edges32, weights = self._compare_plan  # type: ignore[attr-defined]
        if not cols.size:
            return np.zeros(obs.shape[0], dtype=np.int64)
        edges = edges32 if obs.dtype == np.float32 else edges64
        hits = obs[:, cols] >= edges
        w = self._scaled_weights.get(scale)  # type: ignore[attr-defined]
        if w is None:
            w = self._scaled_weights[scale] = weights * float(scale)  # type: ignore[attr-defined]
        return np.dot(hits, w).astype(np.int64)

    @property
    def is_symmetric(self) -> bool:
        """Whether every binned interval is centred on 0, so the grid is its own mirror image."""
        return all(
            b == 1 or math.isclose(lo, -hi, rel_tol=0.0, abs_tol=1e-12)
            for b, lo, hi in zip(self.bins, self.low, self.high, strict=True)
        )

    def mirror(self, state: Any) -> Any:
        """The state of the mirrored observation ``-obs`` (CartPole's left-right reflection).

        CartPole's dynamics are odd: reflecting ``(x, x_dot, theta, theta_dot)`` to its negative
        and swapping the actions gives another valid transition with the same reward. On a
        symmetric grid bin ``j`` of a variable with ``n`` bins reflects to bin ``n - 1 - j``
        (exactly, up to observations lying on an edge, which have probability 0).

        Raises
        ------
        ValueError
            If the grid is not symmetric (some binned interval is not centred on 0).
        """
        if not self.is_symmetric:
            raise ValueError(
                f"the grid is not symmetric about 0 (low={self.low}, "
                f"high={self.high}), so states have no mirror image"
            )
        idx = np.unravel_index(as_index_array(state, "state", self.n_states), self.bins)
        flipped = tuple(n - 1 - j for n, j in zip(self.bins, idx, strict=True))
        out = np.ravel_multi_index(flipped, self.bins)
        return int(out) if np.ndim(out) == 0 else out

    def mirror_table(self) -> np.ndarray:
        """``mirror_table()[s]`` = :meth:`mirror` of state ``s``, for all states at once."""
        return np.asarray(self.mirror(np.arange(self.n_states)), dtype=np.int64)

    def to_dict(self) -> dict[str, Any]:
        """The configuration, for results.json."""
        return {
            "variables": list(VARIABLES),
            "bins": list(self.bins),
            "low": list(self.low),
            "high": list(self.high),
            "binned": list(self.binned),
            "n_states": self.n_states,
        }
