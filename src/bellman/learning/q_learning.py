"""Tabular Q-learning: the update of the homework's equation (3) and epsilon-greedy actions.

Both functions work on one agent or on a batch of independent agents. ``q`` has shape
``(..., S, A)``; every per-agent argument (state, action, reward, ...) has the batch shape
``...`` (scalars for one agent). The batched trainer calls the same functions as the
single-agent driver, so there is one implementation of each equation.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def _check_table(q: Any) -> np.ndarray:
    if not isinstance(q, np.ndarray) or q.ndim < 2 or not np.issubdtype(q.dtype, np.floating):
        shape = getattr(q, "shape", None)
        raise ValueError(
            f"q must be a float array of shape (..., S, A), got {type(q).__name__} "
            f"with shape {shape}"
        )
    return q


def _scalar_index(x: Any, size: int, what: str) -> int:
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
        raise ValueError(f"{what} must be an integer, got {x!r}")
    if not 0 <= x < size:
        raise ValueError(f"{what} must lie in [0, {size}), got {x}")
    return int(x)


def _check_index(x: Any, size: int, what: str, batch: tuple[int, ...]) -> np.ndarray:
    x = np.asarray(x)
    if x.dtype.kind not in "iu":
        raise ValueError(f"{what} must be integers, got dtype {x.dtype}")
    if x.shape != batch:
        raise ValueError(f"{what} must have the batch shape {batch}, got {x.shape}")
    if x.size and (x.min() < 0 or x.max() >= size):
        raise ValueError(f"{what} must lie in [0, {size}), got {x}")
    return x


def _check_unit(x: Any, what: str) -> np.ndarray:
    """``x`` as a float array, refused unless every entry lies in [0, 1] (NaN refused)."""
    arr = np.asarray(x, dtype=float)
    if arr.size and not (arr.min() >= 0.0 and arr.max() <= 1.0):  # NaN fails both
        raise ValueError(f"{what} must lie in [0, 1], got {x}")
    return arr


def _batch(x: Any, dtype: Any, batch: tuple[int, ...]) -> np.ndarray:
    """``x`` as a flat array of the batch's size (broadcast if it has another shape)."""
    arr = np.asarray(x, dtype=dtype)
    if arr.shape != batch:
        arr = np.broadcast_to(arr, batch)
    return arr.ravel()


def _max_last(x: np.ndarray) -> np.ndarray:
    """``x.max(axis=-1)``; two actions (CartPole) as one elementwise maximum, much faster."""
    if x.shape[-1] == 2:
        return np.maximum(x[..., 0], x[..., 1])
    return x.max(axis=-1)


def _argmax_last(x: np.ndarray) -> np.ndarray:
    """``np.argmax(x, axis=-1)`` (the first index of the maximum); two columns compared."""
    if x.shape[-1] == 2:
        return (x[..., 1] > x[..., 0]).astype(np.int64)
    return np.argmax(x, axis=-1)


def q_learning_update(
    q: np.ndarray,
    state: Any,
    action: Any,
    reward: Any,
    next_state: Any,
    terminated: Any,
    alpha: Any,
    gamma: float,
    *,
    out: np.ndarray | None = None,
    validate: bool = True,
) -> np.ndarray:
    r"""One Q-learning step, the homework's equation (3) (Watkins 1989; Sutton & Barto 2018, §6.5).

    .. math::

        Q(S, A) \leftarrow Q(S, A) + \alpha \bigl[R + \gamma (1 - \mathrm{term})
        \max_{a} Q(S', a) - Q(S, A)\bigr]

    The target bootstraps from ``S'`` unless the transition *terminated* the episode (the
    value after a terminal state is 0). A time-limit *truncation* is not a termination: pass
    ``terminated=False`` there and the target bootstraps through the cut.

    Parameters
    ----------
    q
        ``(..., S, A)`` float array of action values (one table per agent of the batch ``...``).
    state, action, next_state
        Integer indices of batch shape ``...``.
    reward
        Rewards ``R``, batch shape ``...`` (or broadcastable to it).
    terminated
        Booleans, batch shape ``...``: whether ``S'`` ended the episode (no bootstrap).
    alpha
        Step sizes in ``[0, 1]``, broadcastable to the batch shape.
    gamma
        Discount factor in ``[0, 1]``.
    out
        Where to write the result; ``out=q`` updates in place (what a training loop does).
        By default a new array is returned and ``q`` is left untouched.
    validate
        ``False`` skips the checks of the indices and step sizes of a batch (not of the
        table's shape), for a caller that guarantees them, e.g. the batched trainer, whose
        states come from the discretizer and actions from :func:`epsilon_greedy`. An index
        out of range then raises IndexError or updates the wrong entry.

    Returns
    -------
    numpy.ndarray
        The updated table, shape of ``q``; only the entries ``(state, action)`` change.

    Raises
    ------
    ValueError
        On a bad shape, an index out of range, or ``alpha`` or ``gamma`` outside ``[0, 1]``.
    """
    q = _check_table(q)
    batch, (n_s, n_a) = q.shape[:-2], q.shape[-2:]
    gamma = float(gamma)
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma must lie in [0, 1], got {gamma}")
    if not batch and out is q:
        # One agent updated in place: plain scalar arithmetic (the single-agent driver's hot
        # path, the same equation as below without the array overhead).
        s, a, s2 = (
            _scalar_index(state, n_s, "state"),
            _scalar_index(action, n_a, "action"),
            _scalar_index(next_state, n_s, "next_state"),
        )
        al = float(alpha)
        if not 0.0 <= al <= 1.0:
            raise ValueError(f"alpha must lie in [0, 1], got {alpha}")
        row = q[s2]
        bootstrap = 0.0 if terminated else gamma * float(row.max())
        q_sa = float(q[s, a])
        q[s, a] = q_sa + al * (float(reward) + bootstrap - q_sa)
        return q
    alpha_arr = _check_unit(alpha, "alpha") if validate else np.asarray(alpha, dtype=float)
    if out is None:
        out = q.copy()
    elif out.shape != q.shape or not out.flags.c_contiguous:
        raise ValueError(
            f"out must be a C-contiguous array of the shape of q {q.shape}, got {out.shape}"
        )
    elif out is not q:
        out[...] = q
    if validate:
        state = _check_index(state, n_s, "state", batch)
        action = _check_index(action, n_a, "action", batch)
        next_state = _check_index(next_state, n_s, "next_state", batch)
    s, a, s2 = (_batch(x, np.int64, batch) for x in (state, action, next_state))
    r = _batch(reward, float, batch)
    term = _batch(terminated, bool, batch)
    al = _batch(alpha_arr, float, batch)
    # Flat (linear) indices into the tables: agent i's entry (s, a) is (i * S + s) * A + a.
    flat_q = q.reshape(-1)  # a view when q is C-contiguous (else a copy; q is only read)
    flat_out = out.reshape(-1)  # a view: out is C-contiguous
    rows = np.arange(0, s.size * n_s, n_s)
    sa = (rows + s) * n_a + a
    next_row = (rows + s2) * n_a
    best = flat_q[next_row]  # max_a Q(S', a), one action column at a time
    for k in range(1, n_a):
        np.maximum(best, flat_q[next_row + k], out=best)
    q_sa = flat_q[sa]
    target = r + np.where(term, 0.0, gamma * best)
    flat_out[sa] = q_sa + al * (target - q_sa)
    return out


def epsilon_greedy(q_values: Any, epsilon: Any, rng: np.random.Generator) -> Any:
    r"""Pick actions epsilon-greedily from action values (Sutton & Barto 2018, §2.2 and §6.5).

    With probability :math:`1 - \varepsilon` the greedy action :math:`\arg\max_a Q(s, a)`
    (ties broken uniformly at random), otherwise an action drawn uniformly from all actions.
    The chance of each action is thus :math:`\varepsilon / |A|` plus
    :math:`(1 - \varepsilon) / k` if it is one of the :math:`k` greedy actions.

    Every call draws ``A + 2`` uniforms per agent whatever the outcome (the coin, the random
    action, one tie-break key per action), so a run depends only on the seed, and one call
    for a batch of ``N`` agents gives the same actions as ``N`` calls in a row.

    Parameters
    ----------
    q_values
        ``(..., A)`` action values of the current state(s), e.g. ``Q[s]``.
    epsilon
        Exploration rate in ``[0, 1]``, broadcastable to the batch shape ``...``.
    rng
        The explicit source of randomness.

    Returns
    -------
    int or numpy.ndarray
        A Python ``int`` for a single ``(A,)`` row, else an integer array of batch shape.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    q_values = np.asarray(q_values, dtype=float)
    if q_values.ndim < 1 or q_values.shape[-1] < 1:
        raise ValueError(f"q_values must have shape (..., A) with A >= 1, got {q_values.shape}")
    batch, n_a = q_values.shape[:-1], q_values.shape[-1]
    # Per agent: u[0] the exploration coin, u[1] the random action, u[2:] the tie-break keys.
    u = rng.random(batch + (n_a + 2,))
    if not batch:
        # One agent: the same rule in scalar arithmetic (the single-agent driver's hot path).
        eps = float(epsilon)
        if not 0.0 <= eps <= 1.0:
            raise ValueError(f"epsilon must lie in [0, 1], got {epsilon}")
        if u[0] < eps:
            return min(int(u[1] * n_a), n_a - 1)
        row = q_values.tolist()
        best = max(row)
        if best != best:
            raise ValueError("q_values contains NaN")
        ties = [i for i, v in enumerate(row) if v == best]
        if len(ties) == 1:
            return ties[0]
        keys = u[2:]
        return max(ties, key=lambda i: keys[i])
    eps = _check_unit(epsilon, "epsilon")
    best = _max_last(q_values)
    if np.isnan(best).any():  # a NaN anywhere in a row makes its maximum NaN
        raise ValueError("q_values contains NaN")
    explore = u[..., 0] < eps
    random_action = np.minimum((u[..., 1] * n_a).astype(np.int64), n_a - 1)
    is_max = q_values == best[..., None]
    greedy = _argmax_last(np.where(is_max, u[..., 2:], -1.0))
    return np.where(explore, random_action, greedy)


def greedy_actions(q_values: Any) -> Any:
    """The greedy action ``argmax_a Q(s, a)``, ties to the lowest index (evaluation, epsilon = 0).

    Deterministic, so an evaluation needs no random numbers. ``(..., A) -> (...)``.
    """
    q_values = np.asarray(q_values, dtype=float)
    action = _argmax_last(q_values)
    return int(action) if action.ndim == 0 else action
