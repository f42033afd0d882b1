"""Q6: the closed form's fixed-point guard refuses worths that are not a fixed point.

Written against a fourth random sample of mutants of ``bellman.experiments.optimal_gridworld``.
The docstring: "the winner is checked to be a fixed point" (``W_T = R_T + gamma v*(T')``). The
stand-in below shifts every solved worth by ``delta``: the same shift for all four choices, so
the same winner, but then ``R_T + gamma v*(T')`` moves by only ``gamma^k delta`` with k >= 1
and gamma < 1, so the shifted worths miss the fixed point by at least ``(1 - gamma) delta``.
"""

from __future__ import annotations

import numpy as np
import pytest

from bellman.envs.gridworld import Gridworld
from bellman.experiments import optimal_gridworld as og
from helpers import raises_exactly as _raises


@pytest.mark.parametrize("delta", [0.1, 1e-6])
def test_worths_off_the_fixed_point_are_refused(monkeypatch, delta):
    world = Gridworld()
    og.closed_form_values(world, 0.9)  # the true closed form passes its own check
    real_solve = np.linalg.solve
    monkeypatch.setattr(np.linalg, "solve", lambda a, b: real_solve(a, b) + delta)
    # Off by at least (1 - 0.9) delta = 1e-7 on worths of about 20: far beyond rounding.
    _raises(
        "closed form is not self-consistent; the gridworld is unusual",
        og.closed_form_values,
        world,
        0.9,
        exc=RuntimeError,
    )
