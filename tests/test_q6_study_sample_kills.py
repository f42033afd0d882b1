"""Q5--Q6: the optimal gridworld study's closed-form check and refusals, by two routes.

Written against a random sample of mutants of ``bellman.experiments.optimal_gridworld`` that
the earlier tests let survive: the gap between value iteration and the closed forms must be
that of value iteration run at the study's own ``tol`` (a loose tol makes it visible), and the
closed forms refuse a non-gridworld in full.
"""

from __future__ import annotations

import numpy as np
import pytest

from bellman.experiments import optimal_gridworld as og
from helpers import raises_exactly as _raises


def test_closed_forms_refuse_what_is_not_a_gridworld_in_full():
    _raises("world must be a Gridworld, got 'grid' (str)", og.closed_form_values, "grid", 0.9)
    _raises("world must be a Gridworld, got None (NoneType)", og.closed_form_values, None, 0.5)


def test_value_iteration_against_the_closed_forms_runs_at_the_study_s_tol():
    # At tol = 1e-2 value iteration stops early: ||V_T - V*|| is of the order of the tol (and
    # at most the tol, by Q5's bound). The study's gap to the closed forms must be that error:
    # (1) for the main reading it equals the last error of the study's own error curve
    #     (V* from policy iteration; the closed forms agree with it to rounding);
    # (2) at the main gamma it equals the gap of the study's main value-iteration run.
    config = og.OptimalGridworldConfig(tol=1e-2)
    res = og.run(config)
    for g in sorted({*config.bound_gammas, config.gamma}):
        err = res.vi_errors_by_gamma[g][-1]
        assert 1e-6 < err <= config.tol  # the loose tol shows (a tight run would be ~1e-11)
        gap = res.solved["in"].vi_vs_closed_by_gamma[g]
        assert gap == pytest.approx(err, rel=0, abs=1e-9)
    for interp, solved in res.solved.items():
        main = solved.vi_vs_closed_by_gamma[config.gamma]
        assert main == np.max(np.abs(solved.closed_form.values - solved.v_star)), interp
        assert 1e-6 < main <= config.tol
