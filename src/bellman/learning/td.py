"""Tabular prediction from episodes: n-step TD, the offline lambda-return algorithm, TD(lambda).

Sutton & Barto (2018), §6.1 (TD(0)), §7.1 (n-step TD), §12.1 (the offline lambda-return
algorithm), §12.2 (TD(lambda) with accumulating traces). Monte Carlo and TD(0) are the special
cases they are: :func:`td0_episode` is n-step TD with ``n = 1`` and
:func:`monte_carlo_episode` is n-step TD with ``n >= T`` (no bootstrapping left, every update
made at the end of the episode with the full return, the homework's rule (4)).

Every learner takes a value table ``V`` with one entry per state, including the terminal
state, whose entry must be 0 and is never changed, and one episode as arrays: ``states``
``(T + 1,)`` (``S_0 .. S_T``, ``S_T`` terminal) and ``rewards`` ``(T,)`` (``R_1 .. R_T``).
They return the new table and leave their argument alone.

The functions ending in ``_batch`` are the same algorithms vectorized over a batch of
independent runs (one episode each) and a grid of step sizes, for the studies; a test checks
them against the plain ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bellman.learning.returns import check_lambda, check_n, lambda_return
from bellman.mdp import check_gamma
from bellman.validation import as_array, as_bool, as_float, fail


def _check_alpha(alpha: Any) -> float:
    """A step size in ``[0, 1]`` (above 1, ``V + alpha (G - V)`` overshoots its target ``G``)."""
    return as_float(alpha, "alpha", low=0.0, high=1.0)


def _check_episode(values: Any, states: Any, rewards: Any) -> tuple[np.ndarray, ...]:
    V = as_array(values, "values")
    if isinstance(states, str | bytes) or states is None:
        raise fail("states", "a 1-d array of integer states", states)
    s = np.asarray(states)
    r = as_array(rewards, "rewards")
    if V.ndim != 1:
        raise ValueError(f"values must be a 1-D table, got shape {V.shape}")
    if s.ndim != 1 or r.ndim != 1 or s.shape[0] != r.shape[0] + 1:
        raise ValueError(
            f"an episode needs T + 1 states and T rewards, got {s.shape} and {r.shape}"
        )
    if (
        s.dtype == bool
        or not np.issubdtype(s.dtype, np.integer)
        or np.any((s < 0) | (s >= V.shape[0]))
    ):
        raise ValueError(f"states must be integers in [0, {V.shape[0]}), got {s}")
    if np.any(s[:-1] == s[-1]):
        raise ValueError(f"the last state S_T = {s[-1]} (terminal) is visited before time T")
    if V[s[-1]] != 0.0:
        raise ValueError(f"the terminal state's value must be 0, got V[{s[-1]}] = {V[s[-1]]}")
    return V, s, r


def n_step_td_episode(
    values: Any, states: Any, rewards: Any, n: int, alpha: float, gamma: float = 1.0
) -> np.ndarray:
    r"""Online n-step TD over one episode (Sutton & Barto 2018, §7.1, eq. 7.2).

    As in the textbook's box "n-step TD for estimating V": at time ``t`` the state visited at
    :math:`\tau = t - n + 1` is updated,

    .. math::

        V(S_\tau) \leftarrow V(S_\tau) + \alpha \left[G_{\tau:\tau+n} - V(S_\tau)\right],

    with :math:`G_{\tau:\tau+n}` (eq. 7.1) bootstrapped on the current table; the last
    ``n - 1`` updates are made after the episode has ended.

    Parameters
    ----------
    values
        ``(S,)`` value table, terminal entry 0.
    states, rewards
        The episode, ``(T + 1,)`` and ``(T,)``.
    n
        Number of steps, ``n >= 1``.
    alpha
        Step size in ``[0, 1]``.
    gamma
        Discount factor in ``[0, 1]``.

    Returns
    -------
    numpy.ndarray
        ``(S,)`` the table after the episode.
    """
    V, s, r = _check_episode(values, states, rewards)
    n, alpha, gamma = check_n(n), _check_alpha(alpha), check_gamma(gamma)
    T = r.shape[0]
    for t in range(T + n - 1):
        tau = t - n + 1
        if tau < 0:
            continue
        h = min(tau + n, T)
        G = float(gamma ** np.arange(h - tau) @ r[tau:h])
        if tau + n < T:
            G += gamma**n * V[s[tau + n]]
        V[s[tau]] += alpha * (G - V[s[tau]])
    return V


def td0_episode(
    values: Any, states: Any, rewards: Any, alpha: float, gamma: float = 1.0
) -> np.ndarray:
    r"""TD(0) over one episode (§6.1, eq. 6.2): n-step TD with ``n = 1``.

    :math:`V(S_t) \leftarrow V(S_t) + \alpha [R_{t+1} + \gamma V(S_{t+1}) - V(S_t)]`.
    """
    return n_step_td_episode(values, states, rewards, 1, alpha, gamma)


def monte_carlo_episode(
    values: Any, states: Any, rewards: Any, alpha: float, gamma: float = 1.0
) -> np.ndarray:
    r"""Constant-alpha every-visit Monte Carlo (§6.1, eq. 6.1; the homework's rule (4)).

    :math:`V(S_t) \leftarrow V(S_t) + \alpha [G_t - V(S_t)]` for ``t = 0 .. T-1``, after the
    episode: n-step TD with ``n = T`` (every return reaches the end, none bootstraps).
    """
    r = as_array(rewards, "rewards", ndim=1)
    T = r.shape[0]
    return n_step_td_episode(values, states, rewards, max(T, 1), alpha, gamma)


def offline_lambda_return_episode(
    values: Any,
    states: Any,
    rewards: Any,
    lam: float,
    alpha: float,
    gamma: float = 1.0,
    sequential: bool = True,
) -> np.ndarray:
    r"""The offline lambda-return algorithm over one episode (§12.1, eq. 12.4, tabular).

    Nothing changes during the episode; the targets :math:`G^\lambda_t` (eq. 12.3,
    :func:`~bellman.learning.returns.lambda_return`) are all computed from the table ``V_0``
    as it was when the episode began. At its end the updates are made, for
    ``t = 0 .. T-1``:

    - ``sequential=True`` (eq. 12.4 read literally, the textbook's Figure 12.3):
      :math:`V(S_t) \leftarrow V(S_t) + \alpha [G^\lambda_t - V(S_t)]` one after the other,
      so a state visited twice moves from where its first update left it;
    - ``sequential=False``: the increments are all computed from ``V_0`` and summed,
      :math:`V = V_0 + \alpha \sum_t [G^\lambda_t - V_0(S_t)] \mathbf{e}_{S_t}` -- the form
      whose total equals offline TD(lambda) (:func:`td_lambda_episode` with
      ``online=False``). The two agree when no state is visited twice and differ by
      :math:`O(\alpha^2)` otherwise.
    """
    V, s, r = _check_episode(values, states, rewards)
    alpha = _check_alpha(alpha)
    sequential = as_bool(sequential, "sequential")
    G = lambda_return(r, V[s], lam, gamma)
    if not sequential:
        increment = np.zeros_like(V)
        np.add.at(increment, s[:-1], alpha * (G - V[s[:-1]]))
        return V + increment
    for t in range(r.shape[0]):
        V[s[t]] += alpha * (G[t] - V[s[t]])
    return V


def td_lambda_episode(
    values: Any,
    states: Any,
    rewards: Any,
    lam: float,
    alpha: float,
    gamma: float = 1.0,
    online: bool = True,
) -> np.ndarray:
    r"""Tabular TD(lambda) with accumulating eligibility traces (§12.2, eqs. 12.5-12.7).

    At every step ``t = 0 .. T-1``, with :math:`z_{-1} = 0`,

    .. math::

        z_t = \gamma\lambda z_{t-1} + \mathbf{e}_{S_t}, \qquad
        \delta_t = R_{t+1} + \gamma V(S_{t+1}) - V(S_t), \qquad
        V \leftarrow V + \alpha \delta_t z_t.

    ``online=True`` applies each increment at once (the textbook's TD(lambda)); with
    ``online=False`` the TD errors use the table as it was when the episode began and the
    increments are summed and applied at the end (offline TD(lambda)), which equals
    :func:`offline_lambda_return_episode` with ``sequential=False`` (proved in the report,
    tested).
    """
    V, s, r = _check_episode(values, states, rewards)
    lam, alpha, gamma = check_lambda(lam), _check_alpha(alpha), check_gamma(gamma)
    online = as_bool(online, "online")
    frozen = V.copy()
    increment = np.zeros_like(V)
    z = np.zeros_like(V)
    for t in range(r.shape[0]):
        table = V if online else frozen
        delta = r[t] + gamma * table[s[t + 1]] - table[s[t]]
        z *= gamma * lam
        z[s[t]] += 1.0
        if online:
            V += alpha * delta * z
        else:
            increment += alpha * delta * z
    return V if online else frozen + increment


# --------------------------------------------------------------------------------------------
# Batched forms for the studies: B independent runs, each with its own episode, and A step
# sizes, all updated at once. ``V`` has shape (B, A, S); run b learns from episode b.
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class EpisodeBatch:
    """Episodes of different lengths padded into rectangles.

    After its end, an episode stays in its terminal state with reward 0: every return and
    TD error computed over the padding is then 0, so no mask is needed for those.

    Attributes
    ----------
    states
        ``(B, L + 1)`` integers, row ``b`` is ``S_0 .. S_T`` of episode ``b`` then ``S_T``
        repeated; ``L`` is the longest length.
    rewards
        ``(B, L)`` floats, ``R_1 .. R_T`` then zeros.
    lengths
        ``(B,)`` the lengths ``T``.
    """

    states: np.ndarray
    rewards: np.ndarray
    lengths: np.ndarray

    @property
    def max_length(self) -> int:
        """The longest length ``L``."""
        return int(self.rewards.shape[1])

    def padded(self, extra: int) -> tuple[np.ndarray, np.ndarray]:
        """States ``(B, L + 1 + extra)`` and rewards ``(B, L + extra)`` padded further."""
        states = np.concatenate([self.states, np.repeat(self.states[:, -1:], extra, axis=1)], 1)
        rewards = np.concatenate([self.rewards, np.zeros((self.rewards.shape[0], extra))], 1)
        return states, rewards


def pad_episodes(episodes: Sequence[Any]) -> EpisodeBatch:
    """Stack episodes (objects with ``states`` ``(T + 1,)`` and ``rewards`` ``(T,)``)."""
    if isinstance(episodes, str | bytes) or not isinstance(episodes, Sequence):
        raise fail("episodes", "a sequence of episodes", episodes)
    if len(episodes) == 0:
        raise ValueError("pad_episodes needs at least one episode")
    for i, ep in enumerate(episodes):
        if not (hasattr(ep, "states") and hasattr(ep, "rewards")):
            raise fail(f"episodes[{i}]", "an episode with states and rewards", ep)
        st, rw = np.asarray(ep.states), np.asarray(ep.rewards)
        if (
            st.ndim != 1
            or rw.ndim != 1
            or st.shape[0] != rw.shape[0] + 1
            or st.dtype == bool
            or not np.issubdtype(st.dtype, np.integer)
            or rw.dtype.kind not in "iuf"
            or not np.all(np.isfinite(rw))
        ):
            raise ValueError(
                f"episodes[{i}] needs T + 1 integer states and T finite rewards, got "
                f"{st.dtype} {st.shape} states and {rw.dtype} {rw.shape} rewards"
            )
    lengths = np.array([np.asarray(ep.rewards).shape[0] for ep in episodes], dtype=np.int64)
    L = int(lengths.max())
    states = np.empty((len(episodes), L + 1), dtype=np.int64)
    rewards = np.zeros((len(episodes), L))
    for b, ep in enumerate(episodes):
        T = lengths[b]
        states[b, : T + 1] = ep.states
        states[b, T + 1 :] = ep.states[-1]
        rewards[b, :T] = ep.rewards
    return EpisodeBatch(states=states, rewards=rewards, lengths=lengths)


def _check_batch(V: Any, batch: EpisodeBatch, alphas: Any) -> tuple[np.ndarray, np.ndarray]:
    if not isinstance(batch, EpisodeBatch):
        raise fail("batch", "an EpisodeBatch (from pad_episodes)", batch)
    V = as_array(V, "V")
    alphas = as_array(alphas, "alphas", ndim=1, finite=False)
    B = batch.states.shape[0]
    if V.ndim != 3 or V.shape[0] != B or alphas.shape != (V.shape[1],):
        raise ValueError(
            f"expected V of shape (B, A, S) with B = {B} runs and alphas of shape (A,), got "
            f"{V.shape} and {alphas.shape}"
        )
    if np.any(~np.isfinite(alphas) | (alphas < 0) | (alphas > 1)):
        raise ValueError(f"alphas must be step sizes in [0, 1], got {alphas}")
    if batch.states.size and (batch.states.min() < 0 or batch.states.max() >= V.shape[2]):
        raise ValueError(
            f"batch.states must be integers in [0, {V.shape[2]}) (the states of V), got "
            f"{int(batch.states.min())} .. {int(batch.states.max())}"
        )
    terminal_values = V[np.arange(B), :, batch.states[:, -1]]
    if np.any(terminal_values != 0.0):
        raise ValueError("the terminal state's value must be 0 in every run")
    return V, alphas


def n_step_td_batch(
    V: Any, batch: EpisodeBatch, n: int, alphas: Any, gamma: float = 1.0
) -> np.ndarray:
    """:func:`n_step_td_episode` for ``B`` runs and ``A`` step sizes at once.

    The updates of one episode are made in the order ``tau = 0, 1, ..., T - 1`` of the
    textbook's algorithm, each bootstrapping on the table left by the previous ones; the
    reward part of :math:`G_{\\tau:\\tau+n}` does not depend on the table and is summed up
    front. ``V`` is ``(B, A, S)``, ``alphas`` ``(A,)``; returns the new ``(B, A, S)``.
    """
    V, alphas = _check_batch(V, batch, alphas)
    n, gamma = check_n(n), check_gamma(gamma)
    B, A, S = V.shape
    L = batch.max_length
    states, rewards = batch.padded(n)
    reward_part = np.zeros((B, L))
    for i in range(n):
        reward_part += gamma**i * rewards[:, i : i + L]
    flat = V.reshape(B * A, S)
    cols = np.arange(A)
    for tau in range(L):
        act = np.flatnonzero(batch.lengths > tau)
        rows = act[:, None] * A + cols[None, :]
        here = states[act, tau][:, None]
        target = (
            reward_part[act, tau][:, None] + gamma**n * flat[rows, states[act, tau + n][:, None]]
        )
        flat[rows, here] += alphas * (target - flat[rows, here])
    return V


def offline_lambda_return_batch(
    V: Any, batch: EpisodeBatch, lam: float, alphas: Any, gamma: float = 1.0
) -> np.ndarray:
    r""":func:`offline_lambda_return_episode` (sequential) for ``B`` runs and ``A`` step sizes.

    The lambda-returns come from the recursive form (a second route to eq. 12.3, with ``V``
    fixed)

    .. math::

        G^\lambda_t = R_{t+1} + \gamma\left[(1-\lambda) V(S_{t+1})
                      + \lambda G^\lambda_{t+1}\right], \qquad G^\lambda_T = 0,

    run backwards over the padded episodes (zero beyond each end); then the updates of
    eq. 12.4 are made in the order ``t = 0 .. T-1``. ``V`` is ``(B, A, S)``, ``alphas``
    ``(A,)``; returns the new ``(B, A, S)``.
    """
    V, alphas = _check_batch(V, batch, alphas)
    lam, gamma = check_lambda(lam), check_gamma(gamma)
    B, A, S = V.shape
    L = batch.max_length
    flat = V.reshape(B * A, S)
    all_rows = np.arange(B)[:, None] * A + np.arange(A)[None, :]  # (B, A)
    G = np.zeros((L + 1, B, A))
    for t in range(L - 1, -1, -1):
        v_next = flat[all_rows, batch.states[:, t + 1][:, None]]
        G[t] = batch.rewards[:, t][:, None] + gamma * ((1.0 - lam) * v_next + lam * G[t + 1])
    for t in range(L):
        act = np.flatnonzero(batch.lengths > t)
        rows = all_rows[act]
        here = batch.states[act, t][:, None]
        flat[rows, here] += alphas * (G[t, act] - flat[rows, here])
    return V
