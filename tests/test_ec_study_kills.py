"""EC studies (bellman.experiments.random_walk) checked by routes independent of their code.

Written against the mutants of ``bellman.experiments.random_walk`` that the EC tests let
survive. The RMS protocol is fed a learner whose values are known after every episode (so
each run's summed error is a closed form); the studies' curves are recomputed with the
one-episode algorithms of :mod:`bellman.learning.td` (a loop over runs and step sizes instead
of the batched code); the bias/variance measurement is recomputed from the returns of
:mod:`bellman.learning.returns` at gamma < 1 as well as 1; records and refusals are written out
by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.random_walk import RandomWalk
from bellman.experiments.random_walk import (
    BiasVarianceConfig,
    BiasVarianceResult,
    RandomWalkConfig,
    RandomWalkResult,
    episode_batches,
    key,
    rms_study,
    rms_totals,
    run,
    run_bias_variance,
    start_returns,
    value_estimates,
)
from bellman.learning.returns import lambda_return, n_step_return
from bellman.learning.td import (
    n_step_td_episode,
    offline_lambda_return_episode,
    pad_episodes,
)
from helpers import raises_exactly as _raises

THREE = [-0.5, 0.0, 0.5]  # v_pi of the 3-state walk paying -1 / +1: 2 (s + 1) / 4 - 1


# --- configurations --------------------------------------------------------------------------


def test_ec_config_edges_and_record():
    cfg = RandomWalkConfig(n_states=1, n_runs=1, n_episodes=1, seed=0, ns=(1,), lambdas=(0.0,),
                           alphas=(1.0,))  # fmt: skip
    assert (cfg.n_states, cfg.n_runs, cfg.n_episodes, cfg.seed) == (1, 1, 1, 0)
    cfg = RandomWalkConfig(n_states=np.int64(3), n_runs=np.int32(2), ns=[2, 1],
                           lambdas=[1, 0.5], alphas=np.array([0.0, 0.25]))  # fmt: skip
    assert type(cfg.n_states) is int and type(cfg.n_runs) is int
    assert cfg.ns == (2, 1) and cfg.lambdas == (1.0, 0.5) and cfg.alphas == (0.0, 0.25)
    walk = cfg.walk()
    assert isinstance(walk, RandomWalk) and walk.n_states == 3
    assert_allclose(walk.true_values(), THREE, rtol=0, atol=1e-12)
    assert key(0.975) == "0.975" and key(1.0) == "1" and key(0) == "0" and key(1e-7) == "1e-07"


def test_ec_config_refusals_name_the_field():
    _raises("n_states must be a positive odd integer, got 4 (int)", RandomWalkConfig, n_states=4)
    _raises("n_states must be a positive odd integer, got 2 (int)", BiasVarianceConfig,
            n_states=2)  # fmt: skip
    _raises("n_states must be an integer >= 1, got 0 (int)", RandomWalkConfig, n_states=0)
    _raises("n_runs must be an integer >= 1, got 0 (int)", RandomWalkConfig, n_runs=0)
    _raises("n_episodes must be an integer >= 1, got 0 (int)", RandomWalkConfig, n_episodes=0)
    _raises("seed must be an integer >= 0, got -1 (int)", RandomWalkConfig, seed=-1)
    _raises(
        "lambdas must differ in their first 6 significant digits (their JSON keys), got two "
        "values written '0.1'",
        RandomWalkConfig,
        lambdas=(0.1, 0.1000001),
    )
    _raises(
        "alphas must differ in their first 6 significant digits (their JSON keys), got two "
        "values written '0.5'",
        RandomWalkConfig,
        alphas=(0.0, 0.5, 0.50000001),
    )
    for name in ("ns", "lambdas", "alphas"):
        with pytest.raises(ValueError, match=f"^{name} must"):
            RandomWalkConfig(**{name: (1, 1)})
    with pytest.raises(ValueError, match=r"^ns\[0\] must be an integer >= 1"):
        RandomWalkConfig(ns=(0, 1))
    with pytest.raises(ValueError, match=r"^lambdas\[1\] must"):
        RandomWalkConfig(lambdas=(0.5, 1.5))


def test_ec_bias_variance_config_edges_and_refusals():
    cfg = BiasVarianceConfig(n_states=np.int64(3), n_samples=2, seed=0, ns=[1], lambdas=[0],
                             noise_scale=0, estimates=["true", "zero"])  # fmt: skip
    assert (cfg.n_states, cfg.n_samples, cfg.seed, cfg.ns, cfg.lambdas) == (3, 2, 0, (1,), (0.0,))
    assert cfg.noise_scale == 0.0 and cfg.estimates == ("true", "zero")
    assert type(cfg.n_states) is int and type(cfg.noise_scale) is float
    _raises("n_samples must be an integer >= 2, got 1 (int)", BiasVarianceConfig, n_samples=1)
    _raises("seed must be an integer >= 0, got -2 (int)", BiasVarianceConfig, seed=-2)
    _raises("estimates must not repeat a value, got ('zero', 'zero')", BiasVarianceConfig,
            estimates=("zero", "zero"))  # fmt: skip
    _raises("estimates[1] must be one of 'zero', 'perturbed', 'true', got 'bogus' (str)",
            BiasVarianceConfig, estimates=("zero", "bogus"))  # fmt: skip
    msg = "estimates must be a non-empty tuple of 'zero', 'perturbed', 'true', got {}"
    _raises(msg.format("'zero' (str)"), BiasVarianceConfig, estimates="zero")
    _raises(msg.format("() (tuple)"), BiasVarianceConfig, estimates=())
    _raises(msg.format("None (NoneType)"), BiasVarianceConfig, estimates=None)
    with pytest.raises(ValueError, match="^noise_scale must"):
        BiasVarianceConfig(noise_scale=-0.5)
    with pytest.raises(ValueError, match="^lambdas must"):
        BiasVarianceConfig(lambdas=(0.3, 0.3000000001))


def test_ec_functions_refuse_what_is_not_theirs():
    cfg = RandomWalkConfig(n_states=3, n_runs=2, n_episodes=2, alphas=(0.1,))
    batches = episode_batches(cfg)
    _raises("config must be a RandomWalkConfig, got 2 (int)", episode_batches, 2)
    _raises("config must be a RandomWalkConfig, got 1 (int)", run, 1)
    bv = BiasVarianceConfig()
    with pytest.raises(ValueError, match=r"^config must be a RandomWalkConfig, got BiasVarianceC"):
        rms_totals(bv, batches, lambda *a: a[0], (1,))
    for bad in ([], "ab", None, 3):
        with pytest.raises(ValueError, match="^batches must be a non-empty list of EpisodeBatch"):
            rms_totals(cfg, bad, lambda *a: a[0], (1,))
    with pytest.raises(ValueError, match=r"^learner must be a callable learner\(V, batch"):
        rms_totals(cfg, batches, "td", (1,))
    _raises("config must be a BiasVarianceConfig, got 7 (int)", run_bias_variance, 7)
    with pytest.raises(ValueError, match="^config must be a BiasVarianceConfig"):
        value_estimates(cfg, RandomWalk(3))
    _raises("walk must be a RandomWalk, got 'w' (str)", value_estimates, BiasVarianceConfig(), "w")


# --- the RMS protocol, with a learner whose values are known ---------------------------------


def _drift(V, batch, p, alphas):
    """After e episodes every entry is e * (p + alpha): a learner with a closed form."""
    assert V.shape == (batch.lengths.size, alphas.size, 4)
    return V + p + alphas[None, :, None]


def test_ec_rms_totals_and_study_by_hand():
    cfg = RandomWalkConfig(n_states=3, n_runs=2, n_episodes=3, alphas=(0.0, 0.25))
    batches = episode_batches(cfg)
    params = (0.5, -1.0, 0.0)
    totals = rms_totals(cfg, batches, _drift, params)
    assert totals.shape == (3, 2, 2)
    truth = np.array(THREE)
    for k, p in enumerate(params):
        for j, a in enumerate(cfg.alphas):
            want = sum(np.sqrt(np.mean((e * (p + a) - truth) ** 2)) for e in (1, 2, 3))
            assert_allclose(totals[k, :, j], want, rtol=1e-13, atol=0)
    study = rms_study(cfg, batches, _drift, params)
    assert study.shape == (3, 2)
    assert_allclose(study, totals.mean(axis=1) / 3, rtol=1e-13, atol=0)

    # a learner that differs between the runs: the runs are kept apart, then averaged
    def per_run(V, batch, p, alphas):
        return V + np.array([0.0, 1.0])[:, None, None]

    t = rms_totals(cfg, batches[:1], per_run, (0,))
    assert_allclose(t[0, 0], np.sqrt(np.mean(truth**2)), rtol=1e-13)
    assert_allclose(t[0, 1], np.sqrt(np.mean((1 - truth) ** 2)), rtol=1e-13)
    s = rms_study(cfg, batches[:1], per_run, (0,))
    assert_allclose(s[0], (t[0, 0] + t[0, 1]) / 2, rtol=1e-13)


def test_ec_episode_batches_are_each_runs_seeded_episodes():
    cfg = RandomWalkConfig(n_states=5, n_runs=3, n_episodes=4, seed=11)
    batches = episode_batches(cfg)
    assert len(batches) == 4
    walk = RandomWalk(5, left_reward=-1.0, right_reward=1.0)
    seeds = np.random.SeedSequence(11).spawn(3)
    runs = [walk.episodes(np.random.default_rng(s), 4) for s in seeds]
    for e, batch in enumerate(batches):
        assert batch.lengths.tolist() == [runs[i][e].length for i in range(3)]
        for i in range(3):
            T = runs[i][e].length
            assert_array_equal(batch.states[i, : T + 1], runs[i][e].states)
            assert_array_equal(batch.rewards[i, :T], runs[i][e].rewards)


# --- the studies against the one-episode algorithms -------------------------------------------


def test_ec_run_equals_the_one_episode_algorithms():
    cfg = RandomWalkConfig(n_states=5, n_runs=3, n_episodes=4, seed=3, ns=(1, 3),
                           lambdas=(0.0, 0.6), alphas=(0.0, 0.2, 0.7))  # fmt: skip
    res = run(cfg)
    walk = RandomWalk(5, left_reward=-1.0, right_reward=1.0)
    truth = walk.true_values()
    assert_allclose(res.true_values, truth, rtol=0, atol=1e-15)
    seeds = np.random.SeedSequence(3).spawn(3)
    runs = [walk.episodes(np.random.default_rng(s), 4) for s in seeds]
    lengths = [ep.length for r in runs for ep in r]
    assert res.mean_episode_length == pytest.approx(np.mean(lengths), rel=1e-15)

    def curve(update, param):
        out = np.zeros(len(cfg.alphas))
        for j, a in enumerate(cfg.alphas):
            for episodes in runs:
                V = np.zeros(6)
                for ep in episodes:
                    V = update(V, ep.states, ep.rewards, param, a)
                    out[j] += np.sqrt(np.mean((V[:5] - truth) ** 2))
        return out / (3 * 4)

    for k, n in enumerate(cfg.ns):
        assert_allclose(res.n_step_rms[k], curve(n_step_td_episode, n), rtol=1e-12, atol=1e-14)
    for k, lam in enumerate(cfg.lambdas):
        assert_allclose(res.lambda_return_rms[k], curve(offline_lambda_return_episode, lam),
                        rtol=1e-12, atol=1e-14)  # fmt: skip
    assert res.n_step_rms.shape == (2, 3) and res.lambda_return_rms.shape == (2, 3)


def test_ec_result_record_by_hand():
    cfg = RandomWalkConfig(n_states=3, n_runs=1, n_episodes=1, ns=(1, 4), lambdas=(0.0, 0.9, 1.0),
                           alphas=(0.0, 0.5))  # fmt: skip
    n_rms = np.array([[0.4, 0.3], [0.2, 0.6]])
    l_rms = np.array([[0.9, 0.8], [0.7, 0.7], [0.1, 0.5]])
    truth = np.array(THREE)
    out = RandomWalkResult(cfg, truth, n_rms, l_rms, 2.5).as_json()
    assert out["config"] == {
        "n_states": 3, "n_runs": 1, "n_episodes": 1, "seed": 20200424, "ns": (1, 4),
        "lambdas": (0.0, 0.9, 1.0), "alphas": (0.0, 0.5),
    }  # fmt: skip
    assert out["true_values"] is truth and out["mean_episode_length"] == 2.5
    assert out["n_step_rms"] == {"1": {"0": 0.4, "0.5": 0.3}, "4": {"0": 0.2, "0.5": 0.6}}
    assert out["lambda_return_rms"] == {
        "0": {"0": 0.9, "0.5": 0.8}, "0.9": {"0": 0.7, "0.5": 0.7}, "1": {"0": 0.1, "0.5": 0.5},
    }  # fmt: skip
    assert out["n_step_best"] == {"1": {"alpha": 0.5, "rms": 0.3}, "4": {"alpha": 0.0, "rms": 0.2}}
    # a tie keeps the first (smallest) step size
    assert out["lambda_return_best"] == {
        "0": {"alpha": 0.5, "rms": 0.8}, "0.9": {"alpha": 0.0, "rms": 0.7},
        "1": {"alpha": 0.0, "rms": 0.1},
    }  # fmt: skip
    for table in (out["n_step_best"], out["lambda_return_best"]):
        for entry in table.values():
            assert type(entry["alpha"]) is float and type(entry["rms"]) is float


# --- bias and variance -------------------------------------------------------------------------


def test_ec_value_estimates_by_their_documented_seeds():
    cfg = BiasVarianceConfig(n_states=5, seed=9, noise_scale=0.25,
                             estimates=("true", "perturbed", "zero"))  # fmt: skip
    walk = RandomWalk(5, left_reward=-1.0, right_reward=1.0)
    est = value_estimates(cfg, walk)
    assert list(est) == ["true", "perturbed", "zero"]
    truth = walk.true_values()
    noise = np.random.default_rng(np.random.SeedSequence(9).spawn(6)[5]).standard_normal(5)
    assert_array_equal(est["true"], truth)
    assert_array_equal(est["zero"], np.zeros(5))
    assert_allclose(est["perturbed"], truth + 0.25 * noise, rtol=0, atol=1e-15)


@pytest.mark.parametrize("gamma", [0.7, 1.0])
def test_ec_start_returns_at_a_discount(rng, gamma):
    walk = RandomWalk(5, left_reward=-1.0, right_reward=2.0)
    eps = [walk.episode(rng, start=s) for s in (0, 2, 4, 1, 3)]
    V = np.append(rng.uniform(-1, 1, 5), 0.0)
    ns, lams = (1, 2, 5, 400), (0.0, 0.3, 0.8, 1.0)
    Gn, Gl = start_returns(pad_episodes(eps), V, ns, lams, gamma)
    assert Gn.shape == (5, 4) and Gl.shape == (5, 4)
    for b, ep in enumerate(eps):
        values = V[ep.states]
        for j, n in enumerate(ns):
            want = n_step_return(ep.rewards, values, n, gamma)[0]
            assert_allclose(Gn[b, j], want, rtol=1e-12, atol=1e-12)
        for j, lam in enumerate(lams):
            want = lambda_return(ep.rewards, values, lam, gamma)[0]
            assert_allclose(Gl[b, j], want, rtol=1e-12, atol=1e-12)


def test_ec_start_returns_refusals():
    walk = RandomWalk(3)
    batch = pad_episodes([walk.episode(np.random.default_rng(0), start=1)])
    _raises("batch must be an EpisodeBatch (from pad_episodes), got [1] (list)", start_returns,
            [1], np.zeros(4), (1,), (0.0,))  # fmt: skip
    top = int(batch.states.max())
    _raises(f"V must cover every state of the batch (0 .. {top}) and be 0 at the terminal state, "
            "got 3 values", start_returns, batch, np.zeros(3), (1,), (0.0,))  # fmt: skip
    V = np.zeros(4)
    V[batch.states[0, -1]] = 1.0
    _raises(f"V must cover every state of the batch (0 .. {top}) and be 0 at the terminal state, "
            "got 4 values", start_returns, batch, V, (1,), (0.0,))  # fmt: skip
    for args, name in [(((0,), (0.0,), 1.0), "ns"), (((1,), (2.0,), 1.0), "lambdas"),
                       (((1,), (0.0,), 1.5), "gamma")]:  # fmt: skip
        with pytest.raises(ValueError, match=rf"^{name}(\[0\])? must"):
            start_returns(batch, np.zeros(4), *args)


def test_ec_bias_variance_equals_the_returns_module():
    cfg = BiasVarianceConfig(n_states=3, n_samples=6, seed=5, ns=(1, 2, 50),
                             lambdas=(0.0, 0.5, 1.0), noise_scale=0.3)  # fmt: skip
    res = run_bias_variance(cfg)
    walk = RandomWalk(3, left_reward=-1.0, right_reward=1.0)
    truth = walk.true_values()
    assert_allclose(res.true_values, truth, rtol=0, atol=1e-15)
    est = value_estimates(cfg, walk)
    seeds = np.random.SeedSequence(5).spawn(4)[:3]
    for s in range(3):
        eps = walk.episodes(np.random.default_rng(seeds[s]), 6, s)
        for name, v in est.items():
            table = np.append(v, 0.0)
            gn = np.array([[n_step_return(e.rewards, table[e.states], n)[0] for n in cfg.ns]
                           for e in eps])  # fmt: skip
            gl = np.array([[lambda_return(e.rewards, table[e.states], lam)[0]
                            for lam in cfg.lambdas] for e in eps])  # fmt: skip
            assert_allclose(res.n_step_bias[name][:, s], gn.mean(0) - truth[s], atol=1e-12)
            assert_allclose(res.n_step_variance[name][:, s], gn.var(0, ddof=1), atol=1e-12)
            assert_allclose(res.lambda_bias[name][:, s], gl.mean(0) - truth[s], atol=1e-12)
            assert_allclose(res.lambda_variance[name][:, s], gl.var(0, ddof=1), atol=1e-12)
            assert_array_equal(res.estimates[name], v)


def test_ec_bias_variance_summary_and_record_by_hand():
    cfg = BiasVarianceConfig(n_states=3, n_samples=4, ns=(1, 2), lambdas=(0.5,),
                             estimates=("zero", "true"))  # fmt: skip
    bias = np.array([[0.2, -0.4, 0.0], [1.0, 0.0, -1.0]])
    var = np.array([[0.4, 0.8, 1.2], [0.0, 4.0, 0.0]])
    res = BiasVarianceResult(
        cfg, np.array(THREE), {"zero": np.zeros(3), "true": np.array(THREE)},
        {"zero": bias, "true": -bias}, {"zero": var, "true": 2 * var},
        {"zero": bias[:1], "true": bias[1:]}, {"zero": var[:1], "true": var[1:]},
    )  # fmt: skip
    s = res.summary(bias, var)
    # (0.04 - 0.1 + 0.16 - 0.2 + 0 - 0.3) / 3 and (1 - 0 + 0 - 1 + 1 - 0) / 3
    assert_allclose(s["squared_bias"], [-0.4 / 3, 1.0 / 3], rtol=1e-12)
    assert_allclose(s["variance"], [0.8, 4.0 / 3], rtol=1e-12)
    assert_allclose(s["mse"], [0.8 - 0.4 / 3, 5.0 / 3], rtol=1e-12)
    out = res.as_json()
    assert set(out) == {"config", "true_values", "estimates"}
    assert out["config"]["n_samples"] == 4 and out["config"]["estimates"] == ("zero", "true")
    assert list(out["estimates"]) == ["zero", "true"]
    z, t = out["estimates"]["zero"], out["estimates"]["true"]
    assert_array_equal(t["values"], THREE)
    assert z["n_step"]["bias"] is bias and z["n_step"]["variance_per_state"] is var
    assert_allclose(z["n_step"]["squared_bias"], s["squared_bias"], rtol=1e-15)
    assert_allclose(t["n_step"]["variance"], 2 * s["variance"], rtol=1e-15)
    assert t["n_step"]["bias"] is res.n_step_bias["true"]
    assert_array_equal(z["lambda_return"]["bias"], bias[:1])
    assert_array_equal(t["lambda_return"]["variance_per_state"], var[1:])
    assert_allclose(t["lambda_return"]["mse"], res.summary(bias[1:], var[1:])["mse"], rtol=1e-15)
    assert set(z["n_step"]) == {"bias", "variance_per_state", "squared_bias", "variance", "mse"}
    assert set(z) == {"values", "n_step", "lambda_return"}
