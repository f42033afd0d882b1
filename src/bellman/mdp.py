"""The finite Markov decision process and the Markov chain a policy induces on it.

A finite MDP (Sutton & Barto 2018, §3.1) is stored as arrays:

- ``P[s, a, s']`` -- transition probabilities :math:`p(s' \\mid s, a)`, each ``P[s, a]`` a
  distribution over next states; dense ``(S, A, S)``, or a ``scipy.sparse`` matrix of shape
  ``(S*A, S)`` whose row ``s*A + a`` is ``P[s, a]`` (for large, sparse state spaces);
- ``R[s, a, s']`` -- the deterministic reward :math:`R_a(s, s')` of the homework, or
  ``R[s, a]`` when the reward does not depend on ``s'`` (required with a sparse ``P``);
- ``gamma`` -- the discount factor, in :math:`[0, 1]`;
- ``terminal`` -- optional mask of absorbing states whose value is fixed at 0 (episodic tasks).

The arrays are validated once, copied and made read-only on construction (a sparse ``P`` too:
its data, indices and index pointers); everything derived from them (:func:`expected_reward`,
:func:`P_pi`, :func:`r_pi`) is a function.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from bellman.validation import as_array, as_float, as_int, fail

#: Tolerance on the sum of each transition distribution (and of each policy row).
PROB_ATOL = 1e-9


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


def check_gamma(gamma: Any, *, allow_one: bool = True, name: str = "gamma") -> float:
    """Return ``gamma`` as a float after checking it lies in ``[0, 1]`` (or ``[0, 1)``).

    A thin alias of :func:`bellman.validation.as_float` (bool and str refused).
    """
    try:
        return as_float(gamma, name, low=0.0, high=1.0, high_open=not allow_one)
    except ValueError:
        raise fail(
            name, "a number in [0, 1]" if allow_one else "a number in [0, 1)", gamma
        ) from None


def check_distribution_rows(M: np.ndarray, what: str) -> None:
    """Raise ``ValueError`` unless every row along the last axis of ``M`` is a distribution."""
    M = as_array(M, what, finite=False)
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
            if P.dtype.kind not in "iuf":
                raise fail("P", "a sparse matrix of numbers", P)
            # A copy: the caller's matrix stays the caller's (and writable), and editing it
            # later (data, indices or indptr in place) cannot change this model.
            P = sp.csr_array(P, dtype=float, copy=True)
            if P.ndim != 2:
                raise ValueError(f"a sparse P must be 2-D (S*A, S), got ndim {P.ndim}")
            P.sum_duplicates()  # canonical (sorted, no duplicates): nothing sorts it later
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
            for part in (P.data, P.indices, P.indptr):
                part.setflags(write=False)
        else:
            P = as_array(P, "P", finite=False)
            if P.ndim != 3 or P.shape[0] != P.shape[2] or P.shape[0] == 0 or P.shape[1] == 0:
                raise ValueError(f"P must have shape (S, A, S) with S, A >= 1, got {P.shape}")
            n_s, n_a = P.shape[0], P.shape[1]
            check_distribution_rows(P, "P[s, a, :]")
            P = _readonly(P)
        R = as_array(self.R, "R", finite=False)
        if R.shape not in ((n_s, n_a), (n_s, n_a, n_s)):
            raise ValueError(
                f"R must have shape (S, A) = {(n_s, n_a)} or (S, A, S) = {(n_s, n_a, n_s)}, "
                f"got {R.shape}"
            )
        if sp.issparse(P) and R.ndim == 3:
            raise ValueError("with a sparse P, R must be the (S, A) expected reward")
        if not np.all(np.isfinite(R)):
            raise ValueError("R contains NaN or infinite entries")
        names = _names(self.action_names, "action_names", n_a)
        if len(names) != n_a or len(set(names)) != n_a:
            raise ValueError(
                f"action_names must be {n_a} distinct names, got {self.action_names!r}"
            )
        snames = None
        if self.state_names is not None:
            snames = _names(self.state_names, "state_names", n_s)
            if len(snames) != n_s or len(set(snames)) != n_s:
                raise ValueError(f"state_names must be {n_s} distinct names")
        term = None
        if self.terminal is not None:
            term = self.terminal
            if isinstance(term, str | bytes):
                raise fail("terminal", f"a boolean mask of shape ({n_s},)", term)
            term = np.asarray(term)
            if term.shape != (n_s,) or term.dtype != bool:
                raise ValueError(
                    f"terminal must be a boolean mask of shape ({n_s},), got "
                    f"{term.dtype} {term.shape}"
                )
            for s in np.flatnonzero(term):
                row = P[[s * n_a + a for a in range(n_a)]].toarray() if sp.issparse(P) else P[s]
                # rtol=0: the default relative tolerance (1e-5) would let a terminal state
                # leak probability 1e-5, ten thousand times PROB_ATOL
                if not np.allclose(row[:, s], 1.0, rtol=0.0, atol=PROB_ATOL):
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


def _names(value: Any, name: str, n: int) -> tuple[str, ...]:
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        raise fail(name, f"a sequence of {n} distinct strings", value)
    out = tuple(value)
    for i, item in enumerate(out):
        if not isinstance(item, str | np.str_):
            raise fail(f"{name}[{i}]", "a string", item)
    return tuple(str(item) for item in out)


def _expected_reward(P: Any, R: np.ndarray, n_s: int, n_a: int) -> np.ndarray:
    if R.ndim == 2:
        return R.copy()
    return np.einsum("sat,sat->sa", P, R)


def check_policy(mdp: FiniteMDP, pi: Any, name: str = "pi") -> np.ndarray:
    """Validate a stochastic policy ``pi[s, a] = pi(a | s)`` of shape ``(S, A)``."""
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    pi = as_array(pi, name, finite=False)
    if pi.shape != (mdp.n_states, mdp.n_actions):
        raise ValueError(
            f"policy must have shape (S, A) = {(mdp.n_states, mdp.n_actions)}, got {pi.shape}"
        )
    check_distribution_rows(pi, f"{name}[s, :]")
    return pi


def uniform_policy(mdp: FiniteMDP) -> np.ndarray:
    """The uniform random policy ``pi(a | s) = 1 / |A|``."""
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    return np.full((mdp.n_states, mdp.n_actions), 1.0 / mdp.n_actions)


def policy_from_probabilities(mdp: FiniteMDP, probs: dict[str, float]) -> np.ndarray:
    """The same action distribution in every state, given by action name.

    ``{"north": 0.7, "south": 0.1, "east": 0.1, "west": 0.1}`` is the homework's up-biased
    policy. Unknown names and distributions that do not sum to 1 are refused.
    """
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    if not isinstance(probs, dict):
        raise fail("probs", "a dict from action name to probability", probs)
    row = np.zeros(mdp.n_actions)
    for name, p in probs.items():
        if not isinstance(name, str):
            raise fail("probs key", "an action name (str)", name)
        row[mdp.action_index(name)] = as_float(p, f"probs[{name!r}]", low=0.0, high=1.0)
    check_distribution_rows(row[None, :], "the action probabilities")
    return np.tile(row, (mdp.n_states, 1))


def deterministic_policy(mdp: FiniteMDP, actions: Sequence[int] | np.ndarray) -> np.ndarray:
    """The one-hot policy taking ``actions[s]`` in state ``s``."""
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    if isinstance(actions, str | bytes):
        raise fail("actions", f"{mdp.n_states} integers", actions)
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


# ---- termination: when gamma = 1 is allowed ------------------------------------------------


def _support(mdp: FiniteMDP) -> sp.csr_array:
    """``(S*A, S)`` 0/1 matrix of the transitions that have positive probability."""
    P = mdp.transition_matrix()
    out = sp.csr_array(P, copy=True)
    out.data = (out.data > 0).astype(float)
    out.eliminate_zeros()
    return out


def improper_states(mdp: FiniteMDP, pi: Any = None) -> np.ndarray:
    """States from which a terminal state is *not* reached with probability 1.

    With a policy ``pi`` (evaluation): the states of the chain ``P_pi`` that have no path to a
    terminal state. In a finite chain whose terminal states are absorbing, a state reaches
    them with probability 1 exactly when it has a path to one (otherwise it belongs to, or
    leads to, a closed class of non-terminal states), so a backward search from the terminal
    states decides it.

    Without a policy (control, *every* policy): the states from which *some* policy avoids
    termination forever. They are the largest set ``W`` of non-terminal states such that every
    ``s`` in ``W`` has an action whose successors all lie in ``W`` (a policy choosing those
    actions stays in ``W``); ``W`` is found by removing, until nothing changes, the states
    every action of which may leave it. A path to a terminal state under *some* action is not
    enough: a single action that keeps the agent away from it makes a policy improper. When
    every deterministic policy is proper so is every stochastic one (an improper stochastic
    policy has a closed non-terminal class, and any action of its support, chosen in each
    state of that class, stays in it).

    Returns
    -------
    numpy.ndarray
        Sorted indices of the improper states (empty when termination is certain).
    """
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    n_s, n_a = mdp.n_states, mdp.n_actions
    term = mdp.terminal if mdp.terminal is not None else np.zeros(n_s, dtype=bool)
    if pi is not None:
        Ppi = P_pi(mdp, pi)
        Ppi = sp.csr_array(Ppi) if not sp.issparse(Ppi) else Ppi
        back = sp.csr_array((Ppi > 0).T.astype(float))  # s' -> s when P_pi[s, s'] > 0
        reached = term.copy()
        frontier = np.flatnonzero(term)
        while frontier.size:
            hit = np.asarray(back[frontier].sum(axis=0)).ravel() > 0
            new = hit & ~reached
            reached |= new
            frontier = np.flatnonzero(new)
        return np.flatnonzero(~reached)
    support = _support(mdp)
    inside = ~term
    while True:
        # leaves[s*A + a]: action a in s may move outside the current set (or to a terminal).
        leaves = support @ (~inside).astype(float) > 0
        stays = ~leaves.reshape(n_s, n_a)
        new = inside & stays.any(axis=1)
        if np.array_equal(new, inside):
            return np.flatnonzero(inside)
        inside = new


def require_termination(mdp: FiniteMDP, pi: Any = None, *, caller: str = "") -> None:
    """Refuse ``gamma = 1`` unless ``pi`` (or, without ``pi``, every policy) terminates surely.

    Raises
    ------
    ValueError
        Naming ``gamma`` and the first state from which termination is not certain.
    """
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    if mdp.gamma < 1.0:
        return
    bad = improper_states(mdp, pi)
    if bad.size == 0:
        return
    s = int(bad[0])
    label = f"{s} ({mdp.state_names[s]})" if mdp.state_names else str(s)
    who = f"{caller}: " if caller else ""
    if pi is None:
        raise ValueError(
            f"{who}gamma = 1 needs every policy to reach a terminal state with probability 1, "
            f"but from state {label} some policy never does ({bad.size} such states); "
            "use gamma < 1"
        )
    raise ValueError(
        f"{who}gamma = 1 needs the policy pi to reach a terminal state with probability 1, but "
        f"from state {label} it never does ({bad.size} such states), so I - P_pi is singular; "
        "use gamma < 1"
    )


def _solve_nonterminal(mdp: FiniteMDP, Q: Any, b: np.ndarray) -> np.ndarray:
    """Solve ``(I - Q) x = b`` for a substochastic ``Q`` over the non-terminal states."""
    n = Q.shape[0]
    if sp.issparse(Q):
        return np.asarray(spla.spsolve(sp.csc_array(sp.identity(n) - Q), b), dtype=float)
    return np.linalg.solve(np.eye(n) - Q, b)


def expected_steps(mdp: FiniteMDP, pi: Any) -> np.ndarray:
    """Expected number of steps to termination under a proper ``pi``, per state (0 if terminal).

    The row sums of the fundamental matrix ``N = (I - Q)^{-1}`` of the absorbing chain, where
    ``Q`` is ``P_pi`` restricted to the non-terminal states: ``m = N 1``.
    """
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    require_termination(mdp.with_gamma(1.0), pi, caller="expected_steps")
    keep = mdp.nonterminal
    Ppi = P_pi(mdp, pi)
    Q = Ppi[keep][:, keep] if not sp.issparse(Ppi) else sp.csr_array(Ppi[keep][:, keep])
    out = np.zeros(mdp.n_states)
    out[keep] = _solve_nonterminal(mdp, Q, np.ones(int(keep.sum())))
    return out


def max_expected_steps(mdp: FiniteMDP, max_iter: int = 10_000) -> np.ndarray:
    """``xi(s) = max over policies of the expected number of steps to termination from s``.

    Requires every policy to be proper. ``xi`` solves ``xi(s) = 1 + max_a sum_{s'} P[s, a, s']
    xi(s')`` on the non-terminal states and is found exactly by policy iteration on that
    maximization (each step a linear solve; the policy only improves, so it stops).
    """
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    max_iter = as_int(max_iter, "max_iter", minimum=1)
    require_termination(mdp.with_gamma(1.0), None, caller="max_expected_steps")
    n_s, n_a = mdp.n_states, mdp.n_actions
    P = mdp.transition_matrix()
    actions = np.zeros(n_s, dtype=int)
    for _ in range(max_iter):
        pi = np.zeros((n_s, n_a))
        pi[np.arange(n_s), actions] = 1.0
        xi = expected_steps(mdp, pi)
        q = (1.0 + np.asarray(P @ xi).reshape(n_s, n_a)) * mdp.nonterminal[:, None]
        best = q.max(axis=1)
        current = q[np.arange(n_s), actions]
        better = q.argmax(axis=1)
        improve = best > current + 1e-9 * np.maximum(1.0, best)
        if not improve.any():
            return xi
        actions = np.where(improve, better, actions)
    raise RuntimeError("max_expected_steps: policy iteration did not stop")  # pragma: no cover
