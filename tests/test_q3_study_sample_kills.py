"""Q3: the stationary distribution's rounding tolerance, at its very edge.

Written against a random sample of mutants of ``bellman.experiments.policy_evaluation`` that
the earlier tests let survive. ``stationary_distribution`` counts a component down to -1e-12
as rounding (clipped to 0) and refuses anything more negative; the model may have rows summing
to 1 within ``PROB_ATOL`` (1e-9), which is what makes a slightly negative solution possible.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bellman.experiments.policy_evaluation import stationary_distribution
from bellman.mdp import FiniteMDP

#: State 0 keeps itself with "probability" 1 + 1e-13 (a row sum within PROB_ATOL of 1).
KEEP = 1.0 + 1e-13


def _chain(q: float) -> FiniteMDP:
    """Two states, one action: 0 -> 0 with KEEP; 1 -> 0 with q, 1 -> 1 with 1 - q."""
    P = np.array([[[KEEP, 0.0]], [[q, 1.0 - q]]])
    return FiniteMDP(P, np.zeros((2, 1)), 0.9, ("a",))


def _solution(q: float) -> np.ndarray:
    """The system the docstring states: ``(P^T - I) d = 0``, last row the normalisation."""
    A = np.array([[KEEP, 0.0], [q, 1.0 - q]]).T - np.eye(2)
    A[-1, :] = 1.0
    return np.linalg.solve(A, np.array([0.0, 1.0]))


def _q_at_edge() -> float:
    # By hand: d0 (KEEP - 1) + d1 q = 0 and d0 + d1 = 1 give d1 = -delta d0 / q with
    # delta = KEEP - 1, so d1 = -1e-12 near q = delta (1 + 1e-12) / 1e-12; the exact double is
    # found among q's neighbours.
    delta = KEEP - 1.0
    q0 = delta * (1 + 1e-12) / 1e-12
    for i in range(-2000, 2001):
        q = q0 + i * math.ulp(q0)
        if _solution(q).min() == -1e-12:
            return q
    pytest.skip("no q within 2000 ulps gives a component of exactly -1e-12 here")


def test_a_component_of_exactly_minus_1e12_is_rounding_and_clipped_to_zero():
    q = _q_at_edge()
    d = stationary_distribution(_chain(q), np.ones((2, 1)))
    assert d[1] == 0.0 and d[0] == pytest.approx(1.0, abs=2e-12)
    assert d[0] == _solution(q)[0]


def test_a_component_below_minus_1e12_is_refused():
    q = _q_at_edge() / 2  # halving q doubles |d1|: about -2e-12
    assert _solution(q).min() < -1.5e-12
    with pytest.raises(ValueError, match=r"^pi induces no unique stationary distribution \(got "):
        stationary_distribution(_chain(q), np.ones((2, 1)))
