"""A two-state MDP small enough to solve by hand, shared by the ``*_kills.py`` tests.

States 0 and 1; actions ``stay`` (reward 1 in state 0, 2 in state 1, no move) and ``go``
(reward 0, move to the other state); gamma = 1/2.

- ``v*(1) = 2 / (1 - 1/2) = 4`` (stay); in state 0 staying gives ``1 / (1 - 1/2) = 2`` and
  going gives ``0 + 4/2 = 2``: a tie, which every planner must keep.
- ``q*(0) = (2, 2)``, ``q*(1) = (4, 1)``.
- Value iteration from 0: ``V_t = (2 - 2 / 2^t, 4 - 4 / 2^t)`` (staying is greedy at every
  sweep, ``go`` from 0 gives ``V_{t-1}(1) / 2 = 2 - 2 / 2^(t-1)``), residual ``4 / 2^t``.
- The uniform policy: ``r_pi = (1/2, 1)``, ``P_pi = [[1/2, 1/2], [1/2, 1/2]]``,
  ``I - P_pi / 2 = [[3/4, -1/4], [-1/4, 3/4]]`` with inverse ``[[3/2, 1/2], [1/2, 3/2]]``,
  so ``v_pi = (5/4, 7/4)``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from bellman.mdp import FiniteMDP

STAY, GO = 0, 1


def two_state(gamma: float = 0.5, order: tuple[str, str] = ("stay", "go"), sparse: bool = False):
    """The two-state MDP; ``order`` permutes the action axis, ``sparse`` stores P as CSR."""
    P = np.zeros((2, 2, 2))
    R = np.zeros((2, 2))
    for s in (0, 1):
        P[s, STAY, s] = 1.0
        P[s, GO, 1 - s] = 1.0
        R[s, STAY] = 1.0 + s
    idx = [("stay", "go").index(name) for name in order]
    P, R = P[:, idx], R[:, idx]
    if sparse:
        P = sp.csr_array(P.reshape(4, 2))
    return FiniteMDP(P, R, gamma, order)


def episodic(gamma: float = 1.0, sparse: bool = False):
    """Three states in a row, 2 terminal: ``step`` moves right (reward -1), ``wait`` stays (-2).

    ``v*`` = (-2, -1, 0): walking is better than waiting; under the uniform policy
    ``v(1) = -1.5 + v(1)/2`` gives ``v(1) = -3`` and ``v(0) = -1.5 + (v(0) + v(1))/2`` gives
    ``v(0) = -6`` (gamma = 1).
    """
    P = np.zeros((3, 2, 3))
    R = np.zeros((3, 2))
    for s in (0, 1):
        P[s, 0, s + 1] = 1.0
        P[s, 1, s] = 1.0
        R[s] = (-1.0, -2.0)
    P[2, :, 2] = 1.0
    terminal = np.array([False, False, True])
    if sparse:
        P = sp.csr_array(P.reshape(6, 3))
    return FiniteMDP(P, R, gamma, ("step", "wait"), terminal=terminal)
