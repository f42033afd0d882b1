"""EC studies: determinism, the bias/variance measurement against the reference returns.

The study code is checked by routes independent of it: the start-state returns against
:func:`n_step_return` and :func:`lambda_return` on a few episodes, the exactly unbiased case
V = v_pi, and a reduced study run twice (same seed, byte-identical JSON).
"""

from __future__ import annotations

import json
import re

import numpy as np
from numpy.testing import assert_allclose

from bellman import paths
from bellman.envs.random_walk import nineteen_state_walk
from bellman.experiments.random_walk import (
    BiasVarianceConfig,
    RandomWalkConfig,
    key,
    run,
    run_bias_variance,
    start_returns,
)
from bellman.learning.returns import lambda_return, n_step_return
from bellman.learning.td import pad_episodes
from bellman.reporting.io import dumps_json
from bellman.reporting.sections.ec import render

SMALL = RandomWalkConfig(n_runs=6, n_episodes=3, ns=(1, 4, 64), lambdas=(0.0, 0.8, 1.0),
                         alphas=(0.0, 0.1, 0.6))  # fmt: skip


def test_ec_start_returns_match_reference_functions(rng):
    """G^(n)_0 and G^lam_0 as TD-error sums equal eqs. 7.1 and 12.3 computed literally."""
    walk = nineteen_state_walk()
    eps = [walk.episode(rng, start=s) for s in (0, 9, 17, 4)]
    V = np.append(rng.uniform(-1, 1, walk.n_states), 0.0)
    ns, lams = (1, 3, 16, 1000), (0.0, 0.5, 0.9, 1.0)
    Gn, Gl = start_returns(pad_episodes(eps), V, ns, lams)
    for b, ep in enumerate(eps):
        values = V[ep.states]
        for j, n in enumerate(ns):
            assert_allclose(
                Gn[b, j], n_step_return(ep.rewards, values, n)[0], rtol=1e-10, atol=1e-10
            )
        for j, lam in enumerate(lams):
            assert_allclose(
                Gl[b, j], lambda_return(ep.rewards, values, lam)[0], rtol=1e-10, atol=1e-10
            )


def test_ec_bias_variance_behaves_as_argued():
    """V = v_pi: no bias at any n; V = 0: bias shrinks and variance grows from n = 1 to MC."""
    cfg = BiasVarianceConfig(n_samples=400, ns=(1, 512), lambdas=(0.0, 1.0))
    res = run_bias_variance(cfg)
    truth = res.true_values
    true_n = res.summary(res.n_step_bias["true"], res.n_step_variance["true"])
    # Unbiased: the squared bias is 0 up to sampling noise (variance / samples ~ 1e-3).
    assert_allclose(true_n["squared_bias"], 0.0, rtol=0, atol=5e-3)
    zero_n = res.summary(res.n_step_bias["zero"], res.n_step_variance["zero"])
    # V = 0, n = 1: G = R_1 is 0 except next to an exit, so the squared bias is near mean(v^2).
    assert zero_n["squared_bias"][0] > 0.5 * np.mean(truth**2)
    assert zero_n["squared_bias"][1] < 5e-3
    assert zero_n["variance"][1] > 5 * zero_n["variance"][0]
    # Monte Carlo variance of a +-1 exit reward: 1 - v(s)^2, averaged over the states.
    assert_allclose(zero_n["variance"][1], np.mean(1 - truth**2), rtol=0.1, atol=0)
    # lam = 0 is n = 1, lam = 1 is Monte Carlo (n = 512 exceeds nearly every episode).
    assert_allclose(res.lambda_bias["zero"][0], res.n_step_bias["zero"][0], rtol=0, atol=1e-12)


def test_ec_same_seed_same_numbers():
    """The reduced study run twice writes the same bytes; a different seed changes them."""
    a = dumps_json(run(SMALL).as_json())
    b = dumps_json(run(SMALL).as_json())
    assert a == b
    other = RandomWalkConfig(**{**SMALL.__dict__, "seed": SMALL.seed + 1})
    assert dumps_json(run(other).as_json()) != a


def test_ec_results_keys_are_strings_as_spec_says():
    """random_walk.n_step_rms is {str(n): {f"{alpha:g}": rms}}; alpha = 0 is the V = 0 error."""
    out = json.loads(dumps_json(run(SMALL).as_json()))
    assert list(out["n_step_rms"]) == ["1", "4", "64"]
    assert list(out["lambda_return_rms"]) == ["0", "0.8", "1"]
    assert list(out["n_step_rms"]["4"]) == ["0", "0.1", "0.6"]
    assert key(0.975) == "0.975"
    # With alpha = 0 nothing is learned: the error is the RMS of the true values themselves.
    rms0 = np.sqrt(np.mean(nineteen_state_walk().true_values() ** 2))
    assert_allclose(out["n_step_rms"]["1"]["0"], rms0, rtol=1e-12, atol=0)
    assert_allclose(out["lambda_return_rms"]["1"]["0"], rms0, rtol=1e-12, atol=0)


def test_ec_bias_variance_same_seed_same_bytes():
    """The bias/variance measurement is reproducible to the bit (sequential sums, no BLAS)."""
    cfg = BiasVarianceConfig(n_samples=50, ns=(1, 8), lambdas=(0.0, 0.9, 1.0))
    assert dumps_json(run_bias_variance(cfg).as_json()) == dumps_json(
        run_bias_variance(cfg).as_json()
    )


def test_ec_section_renders_every_macro_and_table(claims_not_enforced):
    """The LaTeX renderer turns a (reduced) fragment into the macros and tables ec.tex inputs."""
    bv = run_bias_variance(BiasVarianceConfig(n_samples=50, ns=(1, 8), lambdas=(0.0, 1.0)))
    results = json.loads(
        dumps_json({"random_walk": {**run(SMALL).as_json(), "bias_variance": bv.as_json()}})
    )
    files = render(results)
    assert set(files) == {
        "claims_ec.json",
        "ec_macros.tex",
        "ec_best_alpha_table.tex",
        "ec_bias_variance_n_table.tex",
        "ec_bias_variance_lambda_table.tex",
    }
    tex = (paths.REPORT / "sections" / "ec.tex").read_text(encoding="utf-8")
    used = set(re.findall(r"\\(EC[A-Za-z]+)", tex))
    defined = set(re.findall(r"\\newcommand\{\\(EC[A-Za-z]+)\}", files["ec_macros.tex"]))
    assert used <= defined, f"macros used in ec.tex but not generated: {sorted(used - defined)}"
    assert r"\newcommand{\ECNList}{1, 4, 64}" in files["ec_macros.tex"]
