r"""CartPole-v1: its dynamics transcribed into compiled code, and the discretizer of its states.

**The transcription.** :func:`step` is gymnasium's ``CartPoleEnv.step``
(``gymnasium/envs/classic_control/cartpole.py``, Barto, Sutton & Anderson 1983) operation for
operation in float64: the same constants, the same Euler integrator and the same thresholds,
on the same state layout ``(x, x_dot, theta, theta_dot)``. With :math:`F = \pm 10` N,
:math:`m_p = 0.1`, :math:`M = m_p + 1`, :math:`l = 0.5` (half the pole) and
:math:`\tau = 0.02` s,

.. math::

    T = \frac{F + m_p l \dot\theta^2 \sin\theta}{M},\quad
    \ddot\theta = \frac{g\sin\theta - \cos\theta\,T}{l\,(4/3 - m_p\cos^2\theta / M)},\quad
    \ddot x = T - \frac{m_p l \ddot\theta \cos\theta}{M},

then :math:`x \mathrel{+}= \tau\dot x`, :math:`\dot x \mathrel{+}= \tau\ddot x`,
:math:`\theta \mathrel{+}= \tau\dot\theta`, :math:`\dot\theta \mathrel{+}= \tau\ddot\theta`
(each update from the values before the step). The episode terminates when
:math:`|x| > 2.4` or :math:`|\theta| > 12°`; the reward is 1 on every step, the terminating
one included; the agent observes the state cast to float32; ``gymnasium.make`` adds a
``TimeLimit`` that truncates the episode at its 500th step (:data:`MAX_EPISODE_STEPS`).
``reset`` draws each variable uniformly from ``[-0.05, 0.05)`` with the environment's own
generator, seeded once by ``reset(seed=k)`` and continued by later resets:
:func:`reset_states` draws the starts of ``n`` successive episodes from that very generator
(``gymnasium.utils.seeding.np_random(k)``). :func:`rollout` plays an action sequence through
episodes the way ``gymnasium.make("CartPole-v1")`` does; the test suite checks it against
gymnasium bit for bit over a million steps.

**The discretizer.** CartPole-v1 observes four real numbers:

=====  ======================  ================================  ==========================
index  variable                observation space                 episode ends (termination)
=====  ======================  ================================  ==========================
0      cart position x         [-4.8, 4.8]                       abs(x) > 2.4
1      cart velocity x_dot     unbounded                         --
2      pole angle theta (rad)  [-0.418, 0.418] (24 degrees)      abs(theta) > 0.2095 (12 deg)
3      pole angular velocity   unbounded                         --
=====  ======================  ================================  ==========================

A :class:`CartPoleDiscretizer` cuts each variable ``i`` into ``bins[i]`` equal intervals
between ``low[i]`` and ``high[i]``; a variable with ``bins[i] = 1`` is not binned. Values
beyond the bounds fall into the end bins (the end bins reach to minus and plus infinity). The
state is the row-major index of the tuple of bin indices, ``prod(bins)`` states; a value
exactly on an interior edge belongs to the bin above it, so the bin index of a value is the
number of interior edges at or below it, and the state is
``sum_j stride(var_j) [obs[var_j] >= edge_j]`` over all interior edges ``j``
(:func:`state_index`, compiled, which the trainer and the evaluation share).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from bellman.compiled import njit
from bellman.validation import as_array, as_float_sequence, as_int, as_int_sequence, fail

#: The four observation variables of CartPole-v1, in the order of the observation vector.
VARIABLES = ("cart_position", "cart_velocity", "pole_angle", "pole_angular_velocity")
#: gymnasium's CartPoleEnv constants (SI units).
GRAVITY = 9.8
MASSCART = 1.0
MASSPOLE = 0.1
TOTAL_MASS = MASSPOLE + MASSCART
LENGTH = 0.5  # half the pole's length
POLEMASS_LENGTH = MASSPOLE * LENGTH
FORCE_MAG = 10.0
TAU = 0.02  # seconds between state updates
#: Where CartPole-v1 terminates an episode: abs(x) > 2.4 or abs(theta) > 12 degrees.
X_THRESHOLD = 2.4
THETA_THRESHOLD = 12 * 2 * math.pi / 360
#: CartPole-v1's time limit (gymnasium's registration): the 500th step is truncated.
MAX_EPISODE_STEPS = 500
#: ``reset`` draws every state variable uniformly from [START_LOW, START_HIGH).
START_LOW, START_HIGH = -0.05, 0.05
#: Most states a discretizer may have (a Q-table of 2**24 states and 2 actions is 256 MB).
MAX_STATES = 2**24


@njit
def step(state: np.ndarray, action: int) -> bool:
    """One step of CartPoleEnv on the float64 ``state`` (updated in place); True if terminated."""
    x, x_dot, theta, theta_dot = state[0], state[1], state[2], state[3]
    force = FORCE_MAG if action == 1 else -FORCE_MAG
    costheta = math.cos(theta)
    sintheta = math.sin(theta)
    temp = (force + POLEMASS_LENGTH * (theta_dot * theta_dot) * sintheta) / TOTAL_MASS
    thetaacc = (GRAVITY * sintheta - costheta * temp) / (
        LENGTH * (4.0 / 3.0 - MASSPOLE * (costheta * costheta) / TOTAL_MASS)
    )
    xacc = temp - POLEMASS_LENGTH * thetaacc * costheta / TOTAL_MASS
    x = x + TAU * x_dot
    x_dot = x_dot + TAU * xacc
    theta = theta + TAU * theta_dot
    theta_dot = theta_dot + TAU * thetaacc
    state[0], state[1], state[2], state[3] = x, x_dot, theta, theta_dot
    return (
        x < -X_THRESHOLD or x > X_THRESHOLD or theta < -THETA_THRESHOLD or theta > THETA_THRESHOLD
    )


@njit
def state_index(
    state: np.ndarray, offsets: np.ndarray, edges: np.ndarray, strides: np.ndarray
) -> int:
    """The discrete state of the float32 observation of ``state`` (see the module docstring).

    The interior edges of variable ``i`` are ``edges[offsets[i]:offsets[i + 1]]`` and its
    stride ``strides[i]`` (:attr:`CartPoleDiscretizer.plan`); the observation is compared
    exactly (a float32 widened to float64 against the float64 edge).
    """
    s = 0
    for i in range(4):
        value = np.float64(np.float32(state[i]))
        count = 0
        for j in range(offsets[i], offsets[i + 1]):
            count += value >= edges[j]
        s += count * strides[i]
    return s


@njit
def _state_indices(obs: np.ndarray, offsets, edges, strides) -> np.ndarray:
    out = np.empty(obs.shape[0], dtype=np.int64)
    for i in range(obs.shape[0]):
        out[i] = state_index(obs[i], offsets, edges, strides)
    return out


@njit
def rollout(
    starts: np.ndarray,
    actions: np.ndarray,
    obs: np.ndarray,
    terminated: np.ndarray,
    truncated: np.ndarray,
) -> int:
    """Play ``actions`` through episodes as ``gymnasium.make("CartPole-v1")`` does.

    Episode ``k`` starts from ``starts[k]`` (:func:`reset_states`); after a step that
    terminates or truncates, the next step is the first of the next episode. ``obs[t]``
    receives the float32 observation after step ``t``, ``terminated[t]`` and
    ``truncated[t]`` its flags (the reward is 1 on every step). Returns the episodes begun.
    """
    state = starts[0].copy()
    episode, frames = 0, 0
    for t in range(actions.shape[0]):
        done = step(state, actions[t])
        frames += 1
        for i in range(4):
            obs[t, i] = np.float32(state[i])
        terminated[t] = done
        truncated[t] = frames >= MAX_EPISODE_STEPS
        if done or frames >= MAX_EPISODE_STEPS:
            episode += 1
            if episode == starts.shape[0]:
                return episode
            state[:] = starts[episode]
            frames = 0
    return episode + 1


def reset_states(seed: int, n_episodes: int) -> np.ndarray:
    """The starting states of ``n_episodes`` resets of CartPole-v1 after ``reset(seed=seed)``.

    ``(n_episodes, 4)`` float64: row ``k`` is the state the ``k``-th reset draws when the
    environment is seeded once by its first ``reset(seed=seed)`` and later resets continue its
    generator (``uniform(-0.05, 0.05)`` per variable from ``seeding.np_random(seed)``).

    Raises
    ------
    ValueError
        If ``seed`` is not an integer in ``[0, 2**32 - 1]`` or ``n_episodes`` not a positive
        integer.
    """
    seed = as_int(seed, "seed", minimum=0, maximum=2**32 - 1)
    n_episodes = as_int(n_episodes, "n_episodes", minimum=1)
    np_random, _ = seeding.np_random(seed)
    return np_random.uniform(low=START_LOW, high=START_HIGH, size=(n_episodes, 4))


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
        numbers) for a variable with one bin; ``low < high`` otherwise.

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

    @cached_property
    def edges(self) -> tuple[np.ndarray, ...]:
        """Interior bin edges per variable (``bins[i] - 1`` of them; none for unbinned ones)."""
        return tuple(
            np.linspace(lo, hi, b + 1)[1:-1] if b > 1 else np.empty(0)
            for b, lo, hi in zip(self.bins, self.low, self.high, strict=True)
        )

    @property
    def strides(self) -> tuple[int, ...]:
        """Row-major strides: the state is ``sum_i strides[i] * bin_i``."""
        return tuple(math.prod(self.bins[i + 1 :]) for i in range(len(self.bins)))

    @cached_property
    def plan(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(offsets, edges, strides)``, the arrays :func:`state_index` reads.

        ``edges`` lists every variable's interior edges in turn, those of variable ``i``
        being ``edges[offsets[i]:offsets[i + 1]]``; ``strides`` are :attr:`strides`.
        """
        counts = [e.size for e in self.edges]
        return (
            np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
            np.concatenate(self.edges).astype(np.float64),
            np.array(self.strides, dtype=np.int64),
        )

    @property
    def n_states(self) -> int:
        """Number of discrete states, ``prod(bins)``."""
        return math.prod(self.bins)

    @property
    def binned(self) -> tuple[str, ...]:
        """Names of the variables that enter the state (``bins > 1``)."""
        return tuple(v for v, b in zip(VARIABLES, self.bins, strict=True) if b > 1)

    def __call__(self, obs: Any) -> Any:
        """State index (``int`` for one observation ``(4,)``, an array for a batch ``(..., 4)``).

        The observation is taken as float32, what CartPole-v1 returns (a float64 value is
        first rounded to float32).

        Raises
        ------
        ValueError
            If ``obs`` is not numbers of shape ``(..., 4)`` or contains NaN (infinities fall
            in the end bins).
        """
        arr = as_array(obs, "obs", finite=False)
        if arr.ndim < 1 or arr.shape[-1] != len(VARIABLES):
            raise ValueError(f"obs must have shape (..., {len(VARIABLES)}), got shape {arr.shape}")
        flat = arr.reshape(-1, len(VARIABLES))
        out = _state_indices(flat, *self.plan).reshape(arr.shape[:-1])
        return int(out) if out.ndim == 0 else out

    @property
    def is_symmetric(self) -> bool:
        """Whether every binned interval is centred on 0, so the grid is its own mirror image."""
        return all(
            b == 1 or math.isclose(lo, -hi, rel_tol=0.0, abs_tol=1e-12)
            for b, lo, hi in zip(self.bins, self.low, self.high, strict=True)
        )

    def mirror_table(self) -> np.ndarray:
        """``mirror_table()[s]``: the state of the mirrored observation ``-obs``, for every ``s``.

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
        idx = np.unravel_index(np.arange(self.n_states), self.bins)
        flipped = tuple(n - 1 - j for n, j in zip(self.bins, idx, strict=True))
        return np.ravel_multi_index(flipped, self.bins).astype(np.int64)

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
