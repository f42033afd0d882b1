"""The n-step return and the lambda-return of one episode (Sutton & Barto 2018, §7.1, §12.1).

An episode ``S_0, R_1, S_1, ..., R_T, S_T`` is given as two arrays:

- ``rewards``, shape ``(T,)``, with ``rewards[k] = R_{k+1}``;
- ``values``, shape ``(T + 1,)``, with ``values[k] = V(S_k)``, the value estimate of the
  state visited at time ``k``. For an episode that ends in a terminal state ``values[T]`` is
  0 (the textbook's convention), which makes every return that reaches ``T`` the Monte Carlo
  return; any other ``values[T]`` is bootstrapped on (an episode cut short).

These are the reference implementations: plain, one equation each, checked in the tests by
second formulas; :mod:`bellman.learning.td` vectorizes them for the studies.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.mdp import check_gamma
from bellman.validation import as_array, as_int, as_probability


def check_episode_arrays(rewards: Any, values: Any) -> tuple[np.ndarray, np.ndarray]:
    """Return ``rewards`` ``(T,)`` and ``values`` ``(T + 1,)`` as float arrays, validated."""
    r = as_array(rewards, "rewards")
    v = as_array(values, "values")
    if r.ndim != 1 or v.ndim != 1 or v.shape[0] != r.shape[0] + 1:
        raise ValueError(
            "expected rewards of shape (T,) and values of shape (T + 1,), got "
            f"{r.shape} and {v.shape}"
        )
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(v))):
        raise ValueError("rewards and values must be finite")
    return r, v


def check_n(n: Any, name: str = "n") -> int:
    """Return the number of steps ``n`` after checking it is an integer ``>= 1``."""
    return as_int(n, name, minimum=1)


def check_lambda(lam: Any, name: str = "lambda") -> float:
    """Return ``lam`` as a float after checking it lies in ``[0, 1]``."""
    return as_probability(lam, name)


def n_step_return(rewards: Any, values: Any, n: int, gamma: float = 1.0) -> np.ndarray:
    r"""The n-step returns :math:`G_{t:t+n}` of every time step ``t = 0 .. T-1``.

    Sutton & Barto (2018), eq. (7.1):

    .. math::

        G_{t:t+n} = R_{t+1} + \gamma R_{t+2} + \dots + \gamma^{h-t-1} R_h
                    + \gamma^{h-t} V(S_h), \qquad h = \min(t + n, T),

    which is the Monte Carlo return :math:`G_t` when ``t + n >= T`` and ``V(S_T) = 0``.

    Parameters
    ----------
    rewards
        ``(T,)``, ``rewards[k] = R_{k+1}``.
    values
        ``(T + 1,)``, ``values[k] = V(S_k)``; ``values[T] = 0`` for a terminal ``S_T``.
    n
        Number of rewards summed before bootstrapping, ``n >= 1``.
    gamma
        Discount factor in ``[0, 1]``.

    Returns
    -------
    numpy.ndarray
        ``(T,)``, entry ``t`` is :math:`G_{t:t+n}`.
    """
    r, v = check_episode_arrays(rewards, values)
    n = check_n(n)
    gamma = check_gamma(gamma)
    T = r.shape[0]
    out = np.empty(T)
    for t in range(T):
        h = min(t + n, T)
        discounts = gamma ** np.arange(h - t)
        out[t] = discounts @ r[t:h] + gamma ** (h - t) * v[h]
    return out


def monte_carlo_return(rewards: Any, gamma: float = 1.0) -> np.ndarray:
    r"""The Monte Carlo returns :math:`G_t = \sum_{k=t+1}^{T} \gamma^{k-t-1} R_k`, shape ``(T,)``.

    Sutton & Barto (2018), eq. (3.8); the homework's :math:`G_t` in its update rule (4).
    """
    r, v = check_episode_arrays(rewards, np.zeros(np.size(rewards) + 1))
    return n_step_return(r, v, max(r.size, 1), gamma)


def lambda_weights(lam: float, horizon: int) -> np.ndarray:
    r"""The weights :math:`a_1 .. a_H` of the n-step returns in the episodic lambda-return.

    Sutton & Barto (2018), eq. (12.3): with ``H = T - t`` steps left,

    .. math::

        a_n = (1 - \lambda) \lambda^{n-1} \quad (1 \le n < H), \qquad a_H = \lambda^{H-1},

    the last weight collecting the tail :math:`\sum_{n \ge H} (1-\lambda)\lambda^{n-1}` that
    falls on the full return. They sum to 1 (proved in the report). ``0 ** 0`` is 1, so
    ``lam = 0`` puts all weight on ``n = 1``.

    Returns
    -------
    numpy.ndarray
        ``(horizon,)``, entry ``n - 1`` is :math:`a_n`.
    """
    lam = check_lambda(lam)
    H = check_n(horizon, "horizon")
    powers = lam ** np.arange(H, dtype=float)
    weights = (1.0 - lam) * powers
    weights[-1] = powers[-1]
    return weights


def lambda_return(rewards: Any, values: Any, lam: float, gamma: float = 1.0) -> np.ndarray:
    r"""The lambda-returns :math:`G^\lambda_t` of every time step ``t = 0 .. T-1``.

    Sutton & Barto (2018), eqs. (12.2)-(12.3), the homework's :math:`G^{(\lambda)}_t`:

    .. math::

        G^\lambda_t = (1-\lambda) \sum_{n=1}^{T-t-1} \lambda^{n-1} G_{t:t+n}
                      + \lambda^{T-t-1} G_t,

    computed literally as the weighted sum :func:`lambda_weights` of :func:`n_step_return`.

    Parameters
    ----------
    rewards, values
        As in :func:`n_step_return`.
    lam
        The trace-decay parameter :math:`\lambda \in [0, 1]`.
    gamma
        Discount factor in ``[0, 1]``.

    Returns
    -------
    numpy.ndarray
        ``(T,)``, entry ``t`` is :math:`G^\lambda_t`.
    """
    r, v = check_episode_arrays(rewards, values)
    lam = check_lambda(lam)
    T = r.shape[0]
    if T == 0:
        return np.empty(0)
    G = np.stack([n_step_return(r, v, n, gamma) for n in range(1, T + 1)])  # G[n-1, t]
    out = np.empty(T)
    for t in range(T):
        out[t] = lambda_weights(lam, T - t) @ G[: T - t, t]
    return out
