"""Episodic models (gamma = 1) small enough to solve by hand, for the ``*_kills.py`` tests.

Terminal states are marked T.

- :func:`proper`: 0 --a--> 1 (reward 1), 0 --b--> 2T (0); 1 --a--> 2T (2),
  1 --b--> {1: 1/2, 2T: 1/2} (3). Every policy terminates. The longest expected walk is
  ``xi(1) = 1 + xi(1)/2 = 2`` (b) and ``xi(0) = 1 + xi(1) = 3`` (a), so ``xi = (3, 2, 0)``.
  ``v*(1) = 3 + v*(1)/2 = 6`` (b; a gives 2), ``v*(0) = 1 + 6 = 7`` (a; b gives 0).
  Under the policy (a, b) both value iteration and iterative evaluation from 0 give
  ``V_t(1) = 6 - 6 / 2^t`` and ``V_t(0) = 7 - 6 / 2^(t-1)`` (``V_1 = (1, 3)``), so the
  residual of sweep ``t >= 2`` is ``6 / 2^(t-1)``.
- :func:`ladder`: 2 -> 3T and 1 -> 2 under both actions, 0 --a--> 1 and 0 --b--> 0 with
  probability ``loop`` (else 3T); all rewards 0.
- :func:`one_step`: 0 --a--> 1T, 0 --b--> 0 with probability ``p`` (else 1T); rewards 0.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from bellman.mdp import FiniteMDP


def proper(gamma: float = 1.0, sparse: bool = False) -> FiniteMDP:
    P = np.zeros((3, 2, 3))
    P[0, 0, 1] = 1.0
    P[0, 1, 2] = 1.0
    P[1, 0, 2] = 1.0
    P[1, 1] = [0.0, 0.5, 0.5]
    P[2, :, 2] = 1.0
    R = np.array([[1.0, 0.0], [2.0, 3.0], [0.0, 0.0]])
    if sparse:
        P = sp.csr_array(P.reshape(6, 3))
    return FiniteMDP(P, R, gamma, ("a", "b"), terminal=np.array([False, False, True]))


def ladder(loop: float, sparse: bool = False, names: tuple[str, ...] | None = None) -> FiniteMDP:
    P = np.zeros((4, 2, 4))
    P[0, 0, 1] = 1.0
    P[0, 1, 0] = loop
    P[0, 1, 3] = 1.0 - loop
    P[1, :, 2] = 1.0
    P[2, :, 3] = 1.0
    P[3, :, 3] = 1.0
    if sparse:
        P = sp.csr_array(P.reshape(8, 4))
    term = np.array([False, False, False, True])
    return FiniteMDP(P, np.zeros((4, 2)), 1.0, ("a", "b"), names, terminal=term)


def one_step(p: float) -> FiniteMDP:
    P = np.zeros((2, 2, 2))
    P[0, 0, 1] = 1.0
    P[0, 1] = [p, 1.0 - p]
    P[1, :, 1] = 1.0
    return FiniteMDP(P, np.zeros((2, 2)), 1.0, ("a", "b"), terminal=np.array([False, True]))
