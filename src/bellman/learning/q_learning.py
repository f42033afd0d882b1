r"""Tabular Q-learning: the update of the homework's equation (3) and epsilon-greedy actions.

Both functions work on one agent or on a batch of independent agents. ``q`` has shape
``(..., S, A)``; every per-agent argument (state, action, reward, ...) has the batch shape
``...`` (scalars for one agent). Each equation has one implementation, a private kernel on
flat arrays (:func:`_q_update_kernel`, :func:`_epsilon_greedy_kernel`); the public functions
check their arguments and call it, and the batched CartPole trainer, which builds its
arguments itself (states from the discretizer, actions from the kernel, step sizes from
validated schedules), calls the kernels directly, skipping the checks but not the arithmetic.

The kernels loop over the ``A`` action columns (a handful) rather than reducing along an
axis, which costs numpy a fixed overhead per call that dominates at CartPole's two actions;
the same loop serves every ``A``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from bellman.validation import as_array, as_index_array, as_probability, fail

__all__ = ["epsilon_greedy", "greedy_actions", "q_learning_update"]


# --- the kernels (no checks: callers guarantee shapes, ranges and finiteness) ----------------


def _q_update_kernel(
    flat_q: np.ndarray,
    sa: np.ndarray,
    next_row: np.ndarray,
    n_actions: int,
    reward: Any,
    *,
    discount: Any,
    alpha: Any,
) -> None:
    r"""Equation (3) in place on flat tables.

    ``Q[sa] += alpha (R + discount max_a Q[S', a] - Q[sa])``: ``flat_q`` is a 1-D view of
    the stacked tables, ``sa`` the flat index of each agent's ``(S, A)`` entry, ``next_row``
    the flat index of ``Q(S', 0)``, so ``next_row + k`` is ``Q(S', k)``; ``discount`` is
    ``gamma (1 - terminated)``. Every agent's ``sa`` must lie in its own table (distinct
    entries), as it does for independent agents.
    """
    best = flat_q[next_row]
    for k in range(1, n_actions):
        np.maximum(best, flat_q[k:][next_row], out=best)  # Q(S', k) without index arithmetic
    q_sa = flat_q[sa]
    target = reward + discount * best
    flat_q[sa] = q_sa + alpha * (target - q_sa)


def _epsilon_greedy_kernel(values: Sequence[np.ndarray], epsilon: Any, u: Any) -> np.ndarray:
    """Epsilon-greedy actions from the action columns ``values[k] = Q(s, k)`` and uniforms ``u``.

    ``u[0]`` is the exploration coin (explore if ``u[0] < epsilon``), ``u[1]`` the random
    action ``floor(A u[1])``, ``u[2 + k]`` the tie-break key of action ``k``: the greedy action
    is, among the actions of maximal value, the one of largest key (the first such on equal
    keys, which has probability 0), i.e. the lexicographic maximum of ``(Q(s, k), u[2 + k])``,
    found by one pass over the actions.

    ``floor(A u)`` is at most ``A - 1`` for every double ``u < 1``: the largest,
    ``1 - 2**-53``, gives ``A - A 2**-53``, which rounds to a double below ``A`` (exactly
    representable if ``A`` is a power of 2, else more than half a spacing below ``A``).
    """
    n_actions = len(values)
    best, best_key = values[0], u[2]
    greedy: Any = 0
    for k in range(1, n_actions):
        v, key = values[k], u[2 + k]
        better = (v > best) | ((v == best) & (key > best_key))
        if k == 1:
            greedy = better.astype(np.int64)
        else:
            greedy = np.where(better, k, greedy)
        if k + 1 < n_actions:
            best, best_key = np.where(better, v, best), np.where(better, key, best_key)
    if n_actions == 1:
        greedy = np.zeros(np.shape(best), dtype=np.int64)
    random_action = (u[1] * n_actions).astype(np.int64)
    return np.where(u[0] < epsilon, random_action, greedy)


# --- the public functions ----------------------------------------------------------------------


def _check_table(q: Any, name: str = "q") -> np.ndarray:
    """A float array of shape ``(..., S, A)`` with finite entries (returned as given)."""
    if not isinstance(q, np.ndarray) or q.ndim < 2 or q.dtype.kind != "f" or 0 in q.shape[-2:]:
        raise fail(name, "a float array of shape (..., S, A) with S, A >= 1", q)
    if not np.isfinite(q).all():
        raise ValueError(f"{name} must contain only finite numbers, got NaN or infinity")
    return q


def _per_agent(value: Any, name: str, batch: tuple[int, ...], **bounds: Any) -> np.ndarray:
    """A finite float array broadcastable to the batch shape, as an array of that shape."""
    arr = as_array(value, name, **bounds)
    if arr.shape == batch:
        return arr
    try:
        return np.broadcast_to(arr, batch)
    except ValueError:
        raise ValueError(
            f"{name} must be broadcastable to the batch shape {batch}, got shape {arr.shape}"
        ) from None


def _indices(value: Any, name: str, size: int, batch: tuple[int, ...]) -> np.ndarray:
    arr = as_index_array(value, name, size)
    if arr.shape != batch:
        raise ValueError(f"{name} must have the batch shape {batch}, got shape {arr.shape}")
    return arr


def _flags(value: Any, name: str, batch: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(value) if not isinstance(value, str | bytes) else None
    if arr is None or arr.dtype != np.bool_:
        raise fail(name, f"booleans (True/False) of the batch shape {batch}", value)
    if arr.shape == batch:
        return arr
    try:
        return np.broadcast_to(arr, batch)
    except ValueError:
        raise ValueError(
            f"{name} must be broadcastable to the batch shape {batch}, got shape {arr.shape}"
        ) from None


def q_learning_update(
    q: np.ndarray,
    state: Any,
    action: Any,
    reward: Any,
    next_state: Any,
    terminated: Any,
    *,
    alpha: Any,
    gamma: float,
    out: np.ndarray | None = None,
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
        ``(..., S, A)`` float array of finite action values (one table per agent of the
        batch ``...``).
    state, action, next_state
        Integer indices of batch shape ``...`` (Python or numpy ints for one agent).
    reward
        Finite rewards ``R``, batch shape ``...`` (or broadcastable to it).
    terminated
        Booleans, broadcastable to the batch shape: whether ``S'`` ended the episode.
    alpha
        Keyword-only. Step sizes in ``[0, 1]``, broadcastable to the batch shape.
    gamma
        Keyword-only. Discount factor in ``[0, 1]``.
    out
        Where to write the result; ``out=q`` updates in place (what a training loop does).
        By default a new array is returned and ``q`` is left untouched.

    Returns
    -------
    numpy.ndarray
        The updated table, shape of ``q``; only the entries ``(state, action)`` change.

    Raises
    ------
    ValueError
        On a bad shape or type, an index out of range, NaN or infinity in ``q`` or
        ``reward``, non-boolean ``terminated``, or ``alpha`` or ``gamma`` outside ``[0, 1]``,
        naming the parameter.
    """
    q = _check_table(q)
    batch, (n_s, n_a) = q.shape[:-2], q.shape[-2:]
    gamma = as_probability(gamma, "gamma")
    state = _indices(state, "state", n_s, batch)
    action = _indices(action, "action", n_a, batch)
    next_state = _indices(next_state, "next_state", n_s, batch)
    reward = _per_agent(reward, "reward", batch)
    terminated = _flags(terminated, "terminated", batch)
    alpha = _per_agent(alpha, "alpha", batch, low=0.0, high=1.0)
    if out is None:
        out = q.copy()
    elif not isinstance(out, np.ndarray) or out.shape != q.shape or not out.flags.c_contiguous:
        raise fail("out", f"a C-contiguous array of the shape of q {q.shape}", out)
    elif out.dtype != q.dtype:
        raise fail("out", f"an array of q's dtype {q.dtype}", out)
    elif out is not q:
        out[...] = q
    # Flat (linear) indices into the tables: agent i's entry (s, a) is (i * S + s) * A + a.
    rows = np.arange(0, state.size * n_s, n_s).reshape(batch)
    _q_update_kernel(
        out.reshape(-1),  # a view: out is C-contiguous
        ((rows + state) * n_a + action).ravel(),
        ((rows + next_state) * n_a).ravel(),
        n_a,
        reward.ravel(),
        discount=np.where(terminated, 0.0, gamma).ravel(),
        alpha=alpha.ravel(),
    )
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
        ``(..., A)`` finite action values of the current state(s), e.g. ``Q[s]``.
    epsilon
        Exploration rate in ``[0, 1]``, broadcastable to the batch shape ``...``.
    rng
        The explicit source of randomness.

    Returns
    -------
    int or numpy.ndarray
        A Python ``int`` for a single ``(A,)`` row, else an integer array of batch shape.

    Raises
    ------
    ValueError
        If ``rng`` is not a Generator, ``q_values`` is empty or holds NaN or infinity, or
        ``epsilon`` is not a number in ``[0, 1]``.
    """
    if not isinstance(rng, np.random.Generator):
        raise fail("rng", "a numpy.random.Generator", rng)
    q_values = as_array(q_values, "q_values")
    if q_values.ndim < 1 or q_values.shape[-1] < 1:
        raise fail("q_values", "an array of shape (..., A) with A >= 1", q_values)
    batch, n_a = q_values.shape[:-1], q_values.shape[-1]
    epsilon = _per_agent(epsilon, "epsilon", batch, low=0.0, high=1.0)
    u = rng.random(batch + (n_a + 2,))
    values = [q_values[..., k] for k in range(n_a)]
    action = _epsilon_greedy_kernel(values, epsilon, np.moveaxis(u, -1, 0))
    return int(action) if action.ndim == 0 else action


def greedy_actions(q_values: Any) -> Any:
    """The greedy action ``argmax_a Q(s, a)``, ties to the lowest index (evaluation, epsilon = 0).

    Deterministic, so an evaluation needs no random numbers. ``(..., A) -> (...)``.

    Raises
    ------
    ValueError
        If ``q_values`` is not a non-empty array of finite numbers (an argmax over NaN would
        be meaningless).
    """
    q_values = as_array(q_values, "q_values")
    if q_values.ndim < 1 or q_values.shape[-1] < 1:
        raise fail("q_values", "an array of shape (..., A) with A >= 1", q_values)
    action = _greedy_kernel(q_values)
    return int(action) if action.ndim == 0 else action


def _greedy_kernel(q_values: np.ndarray) -> np.ndarray:
    """``argmax`` over the last axis, ties to the lowest index (no checks; one column at a time)."""
    best = q_values[..., 0].copy()
    greedy = np.zeros(best.shape, dtype=np.int64)
    for k in range(1, q_values.shape[-1]):
        better = q_values[..., k] > best
        greedy[better] = k
        np.maximum(best, q_values[..., k], out=best)
    return greedy
