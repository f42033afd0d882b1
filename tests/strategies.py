"""Hypothesis strategies shared by the tests: random finite MDPs and value vectors.

``finite_mdps`` builds valid :class:`bellman.mdp.FiniteMDP` objects with a dense random ``P``
(every row ``P[s, a, :]`` on the probability simplex, some entries exactly zero) and a
random ``R[s, a, s']``. The arrays are drawn as integers and scaled, so every example is
finite, well conditioned and shrinks to a readable counterexample.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from bellman.mdp import FiniteMDP

#: Bound on the magnitude of the random rewards.
REWARD_BOUND = 10.0


@st.composite
def finite_mdps(
    draw: st.DrawFn,
    max_states: int = 6,
    max_actions: int = 3,
    gamma: float | st.SearchStrategy[float] | None = None,
    min_states: int = 1,
    min_actions: int = 1,
) -> FiniteMDP:
    """A random dense finite MDP with ``S <= max_states`` states and ``A <= max_actions`` actions.

    Parameters
    ----------
    draw
        Supplied by hypothesis.
    max_states, max_actions, min_states, min_actions
        Size bounds (inclusive).
    gamma
        A fixed discount, a strategy for it, or ``None`` for a value drawn from ``[0, 0.95]``.

    Returns
    -------
    FiniteMDP
        ``P`` of shape ``(S, A, S)`` with rows on the simplex; ``R`` of shape ``(S, A, S)``
        with entries in ``[-REWARD_BOUND, REWARD_BOUND]``.
    """
    n_s = draw(st.integers(min_states, max_states))
    n_a = draw(st.integers(min_actions, max_actions))
    if gamma is None:
        g = draw(st.integers(0, 19)) / 20.0
    elif isinstance(gamma, st.SearchStrategy):
        g = draw(gamma)
    else:
        g = float(gamma)
    weights = np.array(
        draw(st.lists(st.integers(0, 9), min_size=n_s * n_a * n_s, max_size=n_s * n_a * n_s)),
        dtype=float,
    ).reshape(n_s, n_a, n_s)
    # A row of zeros gets one certain successor, so every row is a distribution.
    successor = np.array(
        draw(st.lists(st.integers(0, n_s - 1), min_size=n_s * n_a, max_size=n_s * n_a))
    ).reshape(n_s, n_a)
    empty = weights.sum(axis=2) == 0
    s_idx, a_idx = np.nonzero(empty)
    weights[s_idx, a_idx, successor[s_idx, a_idx]] = 1.0
    P = weights / weights.sum(axis=2, keepdims=True)
    rewards = draw(
        st.lists(
            st.integers(-100, 100),
            min_size=n_s * n_a * n_s,
            max_size=n_s * n_a * n_s,
        )
    )
    R = np.array(rewards, dtype=float).reshape(n_s, n_a, n_s) * (REWARD_BOUND / 100.0)
    names = tuple(f"a{i}" for i in range(n_a))
    return FiniteMDP(P, R, g, names)


def value_vectors(n_states: int, bound: float = 100.0) -> st.SearchStrategy[np.ndarray]:
    """Finite ``(n_states,)`` value vectors with entries in ``[-bound, bound]``."""
    return st.lists(
        st.floats(-bound, bound, allow_nan=False, allow_infinity=False),
        min_size=n_states,
        max_size=n_states,
    ).map(lambda xs: np.array(xs, dtype=float))
