r"""Tabular Q-learning: the update of the homework's equation (3) and epsilon-greedy actions.

Each rule has one implementation, a compiled function on one agent's table
(:func:`td_update`, :func:`epsilon_greedy_action`, :func:`greedy_action`; numba, see
:mod:`bellman.compiled`). Compiled training loops (the CartPole trainer) call them directly.
The checked public functions :func:`q_learning_update`, :func:`epsilon_greedy` and
:func:`greedy_actions` (what the chain's Q-learning uses) validate their arguments, work on
one agent or on a batch of independent agents (``q`` of shape ``(..., S, A)``, every
per-agent argument of the batch shape ``...``) and call the same compiled functions, agent by
agent.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.compiled import njit
from bellman.validation import as_array, as_index_array, as_probability, fail

__all__ = [
    "epsilon_greedy",
    "epsilon_greedy_action",
    "greedy_action",
    "greedy_actions",
    "q_learning_update",
    "td_update",
]


# --- the compiled rules (no checks: callers guarantee shapes, ranges and finiteness) ---------


@njit
def td_update(
    q: np.ndarray, s: int, a: int, reward: float, s2: int, discount: float, alpha: float
) -> None:
    r"""Equation (3) on one table, in place: ``Q[s, a] += alpha (target - Q[s, a])``.

    The target is ``R + discount * max_b Q[s2, b]``, ``discount`` being ``gamma`` after a
    transition that did not terminate the episode and 0 after one that did; the new value is
    ``Q[s, a] + alpha * (target - Q[s, a])``, in this order of operations.
    """
    best = q[s2, 0]
    for k in range(1, q.shape[1]):
        if q[s2, k] > best:
            best = q[s2, k]
    q_sa = q[s, a]
    target = reward + discount * best
    q[s, a] = q_sa + alpha * (target - q_sa)


@njit
def epsilon_greedy_action(q: np.ndarray, s: int, epsilon: float, u: np.ndarray) -> int:
    """The epsilon-greedy action in state ``s`` of table ``q`` from ``A + 2`` uniforms ``u``.

    ``u[0]`` is the exploration coin (explore if ``u[0] < epsilon``), ``u[1]`` the random
    action ``floor(A u[1])``, ``u[2 + k]`` the tie-break key of action ``k``: the greedy action
    is, among the actions of maximal value ``Q[s, k]``, the one of largest key (the first such
    on equal keys, which has probability 0), i.e. the lexicographic maximum of
    ``(Q[s, k], u[2 + k])``.

    ``floor(A u)`` is at most ``A - 1`` for every double ``u < 1``: the largest,
    ``1 - 2**-53``, gives ``A - A 2**-53``, which rounds to a double below ``A``.
    """
    n_actions = q.shape[1]
    if u[0] < epsilon:
        return int(u[1] * n_actions)
    greedy, best, best_key = 0, q[s, 0], u[2]
    for k in range(1, n_actions):
        v, key = q[s, k], u[2 + k]
        if v > best or (v == best and key > best_key):
            greedy, best, best_key = k, v, key
    return greedy


@njit
def greedy_action(q: np.ndarray, s: int) -> int:
    """``argmax_k Q[s, k]``, ties to the lowest index (the greedy policy, epsilon = 0)."""
    greedy, best = 0, q[s, 0]
    for k in range(1, q.shape[1]):
        if q[s, k] > best:
            greedy, best = k, q[s, k]
    return greedy


@njit
def _update_agents(q, s, a, r, s2, discount, alpha):
    for i in range(q.shape[0]):
        td_update(q[i], s[i], a[i], r[i], s2[i], discount[i], alpha[i])


@njit
def _choose_agents(values, epsilon, u):
    out = np.empty(values.shape[0], dtype=np.int64)
    for i in range(values.shape[0]):
        out[i] = epsilon_greedy_action(values, i, epsilon[i], u[i])
    return out


@njit
def _greedy_agents(values):
    out = np.empty(values.shape[0], dtype=np.int64)
    for i in range(values.shape[0]):
        out[i] = greedy_action(values, i)
    return out


# --- the checked public functions --------------------------------------------------------------


def _check_table(q: Any, name: str = "q") -> np.ndarray:
    """A float array of shape ``(..., S, A)`` with finite entries (returned as given)."""
    if not isinstance(q, np.ndarray) or q.ndim < 2 or q.dtype.kind != "f" or 0 in q.shape[-2:]:
        raise fail(name, "a float array of shape (..., S, A) with S, A >= 1", q)
    if not np.isfinite(q).all():
        raise ValueError(f"{name} must contain only finite numbers, got NaN or infinity")
    return q


def _per_agent(value: Any, name: str, batch: tuple[int, ...], **bounds: Any) -> np.ndarray:
    """A finite float array broadcastable to the batch shape, as a flat float64 array."""
    arr = as_array(value, name, **bounds)
    try:
        return np.broadcast_to(arr, batch).astype(np.float64).ravel()
    except ValueError:
        raise ValueError(
            f"{name} must be broadcastable to the batch shape {batch}, got shape {arr.shape}"
        ) from None


def _indices(value: Any, name: str, size: int, batch: tuple[int, ...]) -> np.ndarray:
    arr = as_index_array(value, name, size)
    if arr.shape != batch:
        raise ValueError(f"{name} must have the batch shape {batch}, got shape {arr.shape}")
    return arr.ravel()


def _flags(value: Any, name: str, batch: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(value) if not isinstance(value, str | bytes) else None
    if arr is None or arr.dtype != np.bool_:
        raise fail(name, f"booleans (True/False) of the batch shape {batch}", value)
    try:
        return np.broadcast_to(arr, batch).ravel()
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
    ``terminated=False`` there and the target bootstraps through the cut. Computed by
    :func:`td_update` for each agent.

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
    tables = out.reshape((-1, n_s, n_a))  # a view: out is C-contiguous
    if tables.dtype != np.float64:  # the compiled rule works in float64, as numpy's would
        work = tables.astype(np.float64)
        _update_agents(
            work, state, action, reward, next_state, np.where(terminated, 0.0, gamma), alpha
        )
        tables[...] = work
        return out
    _update_agents(
        tables, state, action, reward, next_state, np.where(terminated, 0.0, gamma), alpha
    )
    return out


def _action_values(q_values: Any) -> np.ndarray:
    q_values = as_array(q_values, "q_values")
    if q_values.ndim < 1 or q_values.shape[-1] < 1:
        raise fail("q_values", "an array of shape (..., A) with A >= 1", q_values)
    return q_values


def epsilon_greedy(q_values: Any, epsilon: Any, rng: np.random.Generator) -> Any:
    r"""Pick actions epsilon-greedily from action values (Sutton & Barto 2018, §2.2 and §6.5).

    With probability :math:`1 - \varepsilon` the greedy action :math:`\arg\max_a Q(s, a)`
    (ties broken uniformly at random), otherwise an action drawn uniformly from all actions.
    The chance of each action is thus :math:`\varepsilon / |A|` plus
    :math:`(1 - \varepsilon) / k` if it is one of the :math:`k` greedy actions. Computed by
    :func:`epsilon_greedy_action` for each agent.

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
    q_values = _action_values(q_values)
    batch, n_a = q_values.shape[:-1], q_values.shape[-1]
    epsilon = _per_agent(epsilon, "epsilon", batch, low=0.0, high=1.0)
    u = rng.random(batch + (n_a + 2,)).reshape(-1, n_a + 2)
    values = np.ascontiguousarray(q_values, dtype=np.float64).reshape(-1, n_a)
    action = _choose_agents(values, epsilon, u).reshape(batch)
    return int(action) if action.ndim == 0 else action


def greedy_actions(q_values: Any) -> Any:
    """The greedy action ``argmax_a Q(s, a)``, ties to the lowest index (evaluation, epsilon = 0).

    Deterministic, so an evaluation needs no random numbers. ``(..., A) -> (...)``; computed
    by :func:`greedy_action` for each row.

    Raises
    ------
    ValueError
        If ``q_values`` is not a non-empty array of finite numbers (an argmax over NaN would
        be meaningless).
    """
    q_values = _action_values(q_values)
    batch, n_a = q_values.shape[:-1], q_values.shape[-1]
    values = np.ascontiguousarray(q_values, dtype=np.float64).reshape(-1, n_a)
    action = _greedy_agents(values).reshape(batch)
    return int(action) if action.ndim == 0 else action
