"""The finite Markov decision process and the Markov chain a policy induces on it.

A finite MDP (Sutton & Barto 2018, §3.1) is stored as arrays:

- ``P[s, a, s']`` -- transition probabilities :math:`p(s' \\mid s, a)`, each ``P[s, a]`` a
  distribution over next states; dense ``(S, A, S)``, or a ``scipy.sparse`` matrix of shape
  ``(S*A, S)`` whose row ``s*A + a`` is ``P[s, a]`` (for large, sparse state spaces);
- ``R[s, a, s']`` -- the deterministic reward :math:`R_a(s, s')` of the homework, or
  ``R[s, a]`` when the reward does not depend on ``s'`` (required with a sparse ``P``);
- ``gamma`` -- the discount factor, in :math:`[0, 1]`;
- ``terminal`` -- optional mask of absorbing states whose value is fixed at 0 (episodic tasks).

The arrays are validated once, copied and made read-only on construction; everything derived
from them (:func:`expected_reward`, :func:`P_pi`, :func:`r_pi`) is a function.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

#: Tolerance on the sum of each transition distribution (and of each policy row).
PROB_ATOL = 1e-9


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


def check_gamma(gamma: Any, *, allow_one: bool = True) -> float:
    """Return ``gamma`` as a float after checking it lies in ``[0, 1]`` (or ``[0, 1)``)."""
    try:
        g = float(gamma)
    except (TypeError, ValueError):
        raise ValueError(f"gamma must be a number, got {gamma!r}") from None
    upper_ok = g <= 1.0 if allow_one else g < 1.0
    if not (np.isfinite(g) and g >= 0.0 and upper_ok):
        interval = "[0, 1]" if allow_one else "[0, 1)"
        raise ValueError(f"gamma must lie in {interval}, got {gamma!r}")
    return g


def check_distribution_rows(M: np.ndarray, what: str) -> None:
    """Raise ``ValueError`` unless every row along the last axis of ``M`` is a distribution."""
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{what} contains NaN or infinite entries")
    if np.any(M < 0):
        idx = tuple(int(i) for i in np.argwhere(M < 0)[0])
        raise ValueError(f"{what} must be non-negative, got {M[idx]!r} at index {idx}")
    sums = M.sum(axis=-1)
    bad = np.abs(sums - 1.0) > PROB_ATOL
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"{what} rows must sum to 1, but the row at index {idx} sums to {sums[idx]!r}"
        )


@dataclass(frozen=True, eq=False)
class FiniteMDP:
    """A finite MDP ``(S, A, P, R, gamma)`` with optional absorbing terminal states.

    Parameters
    ----------
    P
        ``(S, A, S)`` array with ``P[s, a, s'] = p(s' | s, a)``, or a sparse ``(S*A, S)`` matrix.
    R
        ``(S, A, S)`` array with ``R[s, a, s'] = R_a(s, s')``, or ``(S, A)`` expected rewards.
    gamma
        Discount factor in ``[0, 1]``.
    action_names
        Names of the ``A`` actions, in the order of the action axis.
    state_names
        Optional names of the ``S`` states.
    terminal
        Optional boolean mask ``(S,)`` of absorbing states whose value is 0 by definition.
        A terminal state must transition to itself with probability 1 under every action.

    Raises
    ------
    ValueError
        If a shape disagrees, a probability is negative, a row does not sum to 1, gamma lies
        outside ``[0, 1]``, or names are missing or repeated.
    """

    P: Any
    R: np.ndarray
    gamma: float
    action_names: tuple[str, ...]
    state_names: tuple[str, ...] | None = None
    terminal: np.ndarray | None = field(default=None)

    def __post_init__(self) -> None:
        gamma = check_gamma(self.gamma)
        P = self.P
        if sp.issparse(P):
            P = sp.csr_array(P, dtype=float)
            if P.ndim != 2:
                raise ValueError(f"a sparse P must be 2-D (S*A, S), got ndim {P.ndim}")
            n_s = P.shape[1]
            if n_s == 0 or P.shape[0] % n_s:
                raise ValueError(f"a sparse P must have shape (S*A, S), got {P.shape}")
            n_a = P.shape[0] // n_s
            data = P.data
            if not np.all(np.isfinite(data)) or np.any(data < 0):
                raise ValueError("P contains negative, NaN or infinite entries")
            sums = np.asarray(P.sum(axis=1)).ravel()
            bad = np.flatnonzero(np.abs(sums - 1.0) > PROB_ATOL)
            if bad.size:
                s, a = divmod(int(bad[0]), n_a)
                raise ValueError(
                    f"P[s, a, :] must sum to 1, but P[{s}, {a}, :] sums to {sums[bad[0]]!r}"
                )
            P.data.setflags(write=False)
        else:
            P = np.asarray(P, dtype=float)
            if P.ndim != 3 or P.shape[0] != P.shape[2] or P.shape[0] == 0 or P.shape[1] == 0:
                raise ValueError(f"P must have shape (S, A, S) with S, A >= 1, got {P.shape}")
            n_s, n_a = P.shape[0], P.shape[1]
            check_distribution_rows(P, "P[s, a, :]")
            P = _readonly(P)
        R = np.asarray(self.R, dtype=float)
        if R.shape not in ((n_s, n_a), (n_s, n_a, n_s)):
            raise ValueError(
                f"R must have shape (S, A) = {(n_s, n_a)} or (S, A, S) = {(n_s, n_a, n_s)}, "
                f"got {R.shape}"
            )
        if sp.issparse(P) and R.ndim == 3:
            raise ValueError("with a sparse P, R must be the (S, A) expected reward")
        if not np.all(np.isfinite(R)):
            raise ValueError("R contains NaN or infinite entries")
        names = tuple(str(a) for a in self.action_names)
        if len(names) != n_a or len(set(names)) != n_a:
            raise ValueError(
                f"action_names must be {n_a} distinct names, got {self.action_names!r}"
            )
        snames = None
        if self.state_names is not None:
            snames = tuple(str(s) for s in self.state_names)
            if len(snames) != n_s or len(set(snames)) != n_s:
                raise ValueError(f"state_names must be {n_s} distinct names")
        term = None
        if self.terminal is not None:
            term = np.asarray(self.terminal)
            if term.shape != (n_s,) or term.dtype != bool:
                raise ValueError(
                    f"terminal must be a boolean mask of shape ({n_s},), got "
                    f"{term.dtype} {term.shape}"
                )
            for s in np.flatnonzero(term):
                row = P[[s * n_a + a for a in range(n_a)]].toarray() if sp.issparse(P) else P[s]
                if not np.allclose(row[:, s], 1.0, atol=PROB_ATOL):
                    raise ValueError(f"terminal state {s} must be absorbing under every action")
            term = term.copy()
            term.setflags(write=False)
        object.__setattr__(self, "P", P)
        object.__setattr__(self, "R", _readonly(R))
        object.__setattr__(self, "gamma", gamma)
        object.__setattr__(self, "action_names", names)
        object.__setattr__(self, "state_names", snames)
        object.__setattr__(self, "terminal", term)
        object.__setattr__(self, "_r_sa", _readonly(_expected_reward(P, R, n_s, n_a)))

    @property
    def n_states(self) -> int:
        """Number of states ``S``."""
        return int(self.P.shape[-1])

    @property
    def n_actions(self) -> int:
        """Number of actions ``A``."""
        return len(self.action_names)

    @property
    def is_sparse(self) -> bool:
        """Whether ``P`` is stored as a sparse ``(S*A, S)`` matrix."""
        return sp.issparse(self.P)

    @property
    def expected_reward(self) -> np.ndarray:
        """``r(s, a) = sum_{s'} P[s, a, s'] R[s, a, s']``, shape ``(S, A)``."""
        return self._r_sa  # type: ignore[attr-defined]

    @property
    def nonterminal(self) -> np.ndarray:
        """Boolean mask of the states whose value is not fixed at 0."""
        if self.terminal is None:
            return np.ones(self.n_states, dtype=bool)
        return ~self.terminal

    def action_index(self, name: str) -> int:
        """Index of the action called ``name``; ``ValueError`` listing the known names."""
        try:
            return self.action_names.index(name)
        except ValueError:
            raise ValueError(
                f"unknown action {name!r}; known actions are {list(self.action_names)}"
            ) from None

    def with_gamma(self, gamma: float) -> FiniteMDP:
        """The same MDP with another discount factor."""
        return FiniteMDP(self.P, self.R, gamma, self.action_names, self.state_names, self.terminal)

    def transition_matrix(self) -> sp.csr_array:
        """``P`` as a sparse ``(S*A, S)`` matrix (row ``s*A + a`` is ``P[s, a, :]``)."""
        if self.is_sparse:
            return self.P
        return sp.csr_array(self.P.reshape(self.n_states * self.n_actions, self.n_states))


def _expected_reward(P: Any, R: np.ndarray, n_s: int, n_a: int) -> np.ndarray:
    if R.ndim == 2:
        return R.copy()
    return np.einsum("sat,sat->sa", P, R)


def check_policy(mdp: FiniteMDP, pi: Any) -> np.ndarray:
    """Validate a stochastic policy ``pi[s, a] = pi(a | s)`` of shape ``(S, A)``."""
    pi = np.asarray(pi, dtype=float)
    if pi.shape != (mdp.n_states, mdp.n_actions):
        raise ValueError(
            f"policy must have shape (S, A) = {(mdp.n_states, mdp.n_actions)}, got {pi.shape}"
        )
    check_distribution_rows(pi, "pi[s, :]")
    return pi


def uniform_policy(mdp: FiniteMDP) -> np.ndarray:
    """The uniform random policy ``pi(a | s) = 1 / |A|``."""
    return np.full((mdp.n_states, mdp.n_actions), 1.0 / mdp.n_actions)


def policy_from_probabilities(mdp: FiniteMDP, probs: dict[str, float]) -> np.ndarray:
    """The same action distribution in every state, given by action name.

    ``{"north": 0.7, "south": 0.1, "east": 0.1, "west": 0.1}`` is the homework's up-biased
    policy. Unknown names and distributions that do not sum to 1 are refused.
    """
    row = np.zeros(mdp.n_actions)
    for name, p in probs.items():
        row[mdp.action_index(name)] = p
    check_distribution_rows(row[None, :], "the action probabilities")
    return np.tile(row, (mdp.n_states, 1))


def deterministic_policy(mdp: FiniteMDP, actions: Sequence[int] | np.ndarray) -> np.ndarray:
    """The one-hot policy taking ``actions[s]`` in state ``s``."""
    actions = np.asarray(actions)
    if actions.shape != (mdp.n_states,) or not np.issubdtype(actions.dtype, np.integer):
        raise ValueError(
            f"actions must be {mdp.n_states} integers, got {actions.dtype} {actions.shape}"
        )
    if np.any((actions < 0) | (actions >= mdp.n_actions)):
        raise ValueError(f"actions must lie in [0, {mdp.n_actions}), got {actions}")
    pi = np.zeros((mdp.n_states, mdp.n_actions))
    pi[np.arange(mdp.n_states), actions] = 1.0
    return pi


def P_pi(mdp: FiniteMDP, pi: Any) -> Any:  # noqa: N802 (textbook name)
    """The state-to-state matrix under ``pi``: ``P_pi[s, s'] = sum_a pi(a|s) P[s, a, s']``.

    Dense ``(S, S)`` for a dense MDP, sparse CSR for a sparse one.
    """
    pi = check_policy(mdp, pi)
    if mdp.is_sparse:
        n_s, n_a = mdp.n_states, mdp.n_actions
        rows = np.repeat(np.arange(n_s), n_a)
        cols = np.arange(n_s * n_a)
        mix = sp.csr_array((pi.ravel(), (rows, cols)), shape=(n_s, n_s * n_a))
        return sp.csr_array(mix @ mdp.P)
    return np.einsum("sa,sat->st", pi, mdp.P)


def r_pi(mdp: FiniteMDP, pi: Any) -> np.ndarray:
    """The expected one-step reward under ``pi``: ``r_pi[s] = sum_a pi(a|s) r(s, a)``."""
    pi = check_policy(mdp, pi)
    return np.einsum("sa,sa->s", pi, mdp.expected_reward)
