"""The extra credit's claims: survivors of a fourth random mutation sample.

The noise tolerance of "no bias at all with V = v_pi" is inclusive, and "an intermediate lambda
wins" for the perturbed estimate accepts the second lambda of the grid (only its two ends are
refused). Uses the hand-made fixture of ``test_ec_render.py``; each test calls the renderer.
"""

from __future__ import annotations

import json

from bellman.reporting.sections import ec
from test_ec_render import _est, results  # noqa: F401  (results is the fixture)


def _claim(out: dict[str, str], name: str) -> dict:
    (claim,) = [d for d in json.loads(out["claims_ec.json"])["claims"] if d["name"] == name]
    return claim


def test_true_no_bias_holds_with_a_bias_exactly_at_the_noise_tolerance(results):  # noqa: F811
    # NOISE_TOL = 2e-3 is the sampling noise allowed, boundary included (as in _monotone's
    # d >= -tol): a squared bias of exactly 0.002, falling to 0 with n, is "no bias".
    assert ec.NOISE_TOL == 0.002
    est = results["random_walk"]["bias_variance"]["estimates"]["true"]
    est["n_step"]["squared_bias"] = [0.002, 0.0, 0.0]
    est["lambda_return"]["squared_bias"] = [0.002, 0.0, 0.0, 0.0]
    claim = _claim(ec.render(results), "true_no_bias")
    assert claim["numbers"] == {"n_step": [0.002, 0.0, 0.0], "lambda_return": [0.002, 0, 0, 0]}


def test_perturbed_best_lambda_at_the_second_grid_point_is_intermediate(results):  # noqa: F811
    # Perturbed lambda MSE = bias^2 + variance = 0.05+0.1, 0.03+0.06, 0.01+0.2, 0+0.3
    # = 0.15, 0.09, 0.21, 0.30: the best lambda is 0.5, the second of {0, 0.5, 0.8, 1}, which
    # is neither end of the grid. (V = 0 still has 0.8 and v_pi 0, so it moves down.)
    bv = results["random_walk"]["bias_variance"]["estimates"]
    bv["perturbed"] = _est(
        [0.05, 0.02, 0.0], [0.1, 0.15, 0.3], [0.05, 0.03, 0.01, 0.0], [0.1, 0.06, 0.2, 0.3]
    )
    out = ec.render(results)
    assert _claim(out, "best_lambda_perturbed_intermediate")["numbers"] == {"best": 0.5}
