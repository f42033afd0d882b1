"""Slow, obvious oracles the tests compare the package against (no code shared with it)."""

from __future__ import annotations

import itertools

import numpy as np

from bellman.mdp import FiniteMDP


def brute_force_values(mdp: FiniteMDP) -> np.ndarray:
    """``(A^S, S)`` exact values of every deterministic policy, by explicit linear solves."""
    P, R, g = np.asarray(mdp.P), np.asarray(mdp.R), mdp.gamma
    n_s, n_a = P.shape[:2]
    r = (P * R).sum(axis=2) if R.ndim == 3 else R
    out = []
    for actions in itertools.product(range(n_a), repeat=n_s):
        Ppi = P[np.arange(n_s), list(actions)]
        rpi = r[np.arange(n_s), list(actions)]
        out.append(np.linalg.solve(np.eye(n_s) - g * Ppi, rpi))
    return np.array(out)


def q_by_loops(mdp: FiniteMDP, v: np.ndarray) -> np.ndarray:
    """Equation 4.6 written with explicit loops over s, a, s' (the slow, obvious way)."""
    P, R = np.asarray(mdp.P), np.asarray(mdp.R)
    n_s, n_a = P.shape[:2]
    q = np.zeros((n_s, n_a))
    for s in range(n_s):
        for a in range(n_a):
            for t in range(n_s):
                q[s, a] += P[s, a, t] * (R[s, a, t] + mdp.gamma * v[t])
    return q
