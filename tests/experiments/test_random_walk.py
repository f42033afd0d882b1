"""The EC studies (bellman.experiments.random_walk), each checked by a route independent of it."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.envs.random_walk import RandomWalk
from bellman.experiments.random_walk import (
    BiasVarianceConfig,
    RandomWalkConfig,
    episode_batches,
    episode_length_check,
    episode_length_moments,
    key,
    minimizers,
    rms_totals,
    run,
    run_bias_variance,
    shared_runs,
    start_returns,
    value_estimates,
)
from bellman.learning.returns import lambda_return, n_step_return
from bellman.learning.td import (
    n_step_td_batch,
    n_step_td_episode,
    offline_lambda_return_episode,
    pad_episodes,
)
from bellman.reporting.io import dumps_json

SMALL = RandomWalkConfig(n_states=5, n_runs=3, n_episodes=4, seed=3, ns=(1, 3, 64),
                         lambdas=(0.0, 0.6, 1.0), alphas=(0.0, 0.05, 0.2, 0.7))  # fmt: skip
WALK5 = RandomWalk(5, left_reward=-1.0, right_reward=1.0)
BV = BiasVarianceConfig(n_states=5, n_samples=400, seed=7, ns=(1, 2, 64), lambdas=(0.0, 0.5, 1.0))


def small():  # computed in each test (not a fixture): mutation testing then sees every use
    res = run(SMALL)
    return res, json.loads(dumps_json(res.to_dict()))


def bias_variance():
    res = run_bias_variance(BV)
    return res, json.loads(dumps_json(res.to_dict()))


def test_ec_run_equals_the_one_episode_algorithms():
    """Each curve is the one-episode learners' RMS error, run by run, on the seeded episodes."""
    res, out = small()
    walk, truth = WALK5, WALK5.true_values()
    runs = [walk.episodes(np.random.default_rng(s), 4) for s in np.random.SeedSequence(3).spawn(3)]
    assert res.mean_episode_length == pytest.approx(np.mean([e.length for r in runs for e in r]))

    def totals(update, param):  # [run, alpha]: each run's RMS error summed over its episodes
        out = np.zeros((3, len(SMALL.alphas)))
        for j, a in enumerate(SMALL.alphas):
            for i, episodes in enumerate(runs):
                V = np.zeros(6)
                for ep in episodes:
                    V = update(V, ep.states, ep.rewards, param, a)
                    out[i, j] += np.sqrt(np.mean((V[:5] - truth) ** 2))
        return out

    batches = episode_batches(SMALL)
    per_run = rms_totals(SMALL, batches, n_step_td_batch, SMALL.ns)
    for k, n in enumerate(SMALL.ns):
        want = totals(n_step_td_episode, n)
        assert_allclose(per_run[k], want, rtol=1e-12, atol=1e-14)
        assert_allclose(res.n_step_rms[k], want.mean(axis=0) / 4, rtol=1e-12, atol=1e-14)
    for k, lam in enumerate(SMALL.lambdas):
        want = totals(offline_lambda_return_episode, lam).mean(axis=0) / 4
        assert_allclose(res.lambda_return_rms[k], want, rtol=1e-12, atol=1e-14)
    # alpha = 0 learns nothing: the error is that of V = 0, the RMS of the true values
    assert_allclose(out["n_step_rms"]["3"]["0"], np.sqrt(np.mean(truth**2)), rtol=1e-12)


def test_ec_to_dict_reads_its_numbers_off_the_curves(undeclared):
    """Best step sizes, best n and lambda, shared step sizes, the Monte Carlo gap, closed forms."""
    res, out = small()
    assert undeclared(out, "random_walk") == []
    alphas = np.array(SMALL.alphas)
    for table, best, params in (
        ("n_step_rms", "n_step_best", SMALL.ns),
        ("lambda_return_rms", "lambda_return_best", SMALL.lambdas),
    ):
        assert list(out[table]) == [f"{p:g}" for p in params]
        for p in params:
            row = np.array([out[table][f"{p:g}"][f"{a:g}"] for a in alphas])
            assert out[best][f"{p:g}"] == {"alpha": alphas[np.argmin(row)], "rms": row.min()}
    for name, best, params in (("n", "n_step_best", SMALL.ns),
                               ("lambda", "lambda_return_best", SMALL.lambdas)):  # fmt: skip
        rms = {p: out[best][f"{p:g}"]["rms"] for p in params}
        top = out[f"best_{name}"]
        assert top[name] == [p for p in params if rms[p] == min(rms.values())]
        assert top["rms"] == min(rms.values())
        assert top["alpha"] == out[best][f"{top[name][0]:g}"]["alpha"]
        kind = "n_step" if name == "n" else "lambda_return"
        a = [out[best][f"{p:g}"]["alpha"] for p in params]
        assert out["shared_best_alpha"][kind] == shared_runs(list(params), a)
    gap = np.abs(res.n_step_rms[SMALL.ns.index(64)] - res.lambda_return_rms[-1]).max()
    assert out["max_n_monte_carlo_gap"] == pytest.approx(gap, rel=1e-15)
    assert out["smallest_positive_alpha"] == 0.05 and out["config"]["ns"] == list(SMALL.ns)
    assert out["true_values_gap"] <= 1e-15
    length = out["episode_length"]
    assert length["start_position"] == 3 and length["n_episodes"] == 12
    assert (length["expected"], length["variance"]) == episode_length_moments(5, 2)
    se = np.sqrt(length["variance"] / 12)
    assert length["standard_error"] == pytest.approx(se, rel=1e-15)
    assert length["z"] == pytest.approx(abs(res.mean_episode_length - length["expected"]) / se)


@given(st.integers(0, 7).map(lambda k: 2 * k + 1), st.data())
def test_ec_episode_length_moments_solve_the_walk(n, data):
    """E[T] and Var[T] of the closed form solve h = 1 + P h and m = 1 + P (2h + m)."""
    start = data.draw(st.integers(0, n - 1))
    P = RandomWalk(n, -1.0, 1.0).to_mdp().P.mean(axis=1)[:n, :n]  # the policy: 1/2 each way
    h = np.linalg.solve(np.eye(n) - P, np.ones(n))
    m = np.linalg.solve(np.eye(n) - P, 1 + 2 * P @ h)
    mean, var = episode_length_moments(n, start)
    assert_allclose([mean, var], [h[start], m[start] - h[start] ** 2], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(("n_states", "n_runs"), [(1, 2), (3, 50), (5, 3)])
def test_ec_episode_length_check_measures_the_gap_in_standard_errors(n_states, n_runs):
    """The gap in standard errors, whatever their size (se = 0 only on the one-state walk)."""
    cfg = RandomWalkConfig(n_states=n_states, n_runs=n_runs, n_episodes=2)
    mean, var = episode_length_moments(n_states, n_states // 2)
    se = np.sqrt(var / (2 * n_runs))
    out = episode_length_check(cfg, mean + 0.5)
    assert out["standard_error"] == pytest.approx(se, rel=1e-12)
    assert out["z"] == (pytest.approx(0.5 / se, rel=1e-12) if var else 0.0)


@given(st.lists(st.integers(0, 3), min_size=1, max_size=8))
def test_ec_minimizers_and_shared_runs_list_every_tie(values):
    params = list(range(10, 10 + len(values)))
    assert minimizers(params, values) == [
        p for p, v in zip(params, values, strict=True) if v == min(values)
    ]
    runs = shared_runs(params, values)
    covered = [p for r in runs for p in r]
    assert len(covered) == len(set(covered))  # disjoint runs, each of two or more
    for r in runs:
        i = params.index(r[0])
        assert len(r) >= 2 and r == params[i : i + len(r)]
        assert len({values[params.index(p)] for p in r}) == 1
    for i in range(1, len(values)):  # every equal neighbour pair lies in one run
        if values[i] == values[i - 1]:
            assert any(params[i - 1] in r and params[i] in r for r in runs)


def test_ec_same_seed_same_bytes():
    """Both studies are reproducible to the bit; another seed changes the curves."""
    assert dumps_json(run(SMALL).to_dict()) == dumps_json(small()[1])
    assert dumps_json(run_bias_variance(BV).to_dict()) == dumps_json(bias_variance()[1])
    other = RandomWalkConfig(**{**SMALL.__dict__, "seed": 4})
    assert json.loads(dumps_json(run(other).to_dict()))["n_step_rms"] != small()[1]["n_step_rms"]


@pytest.mark.parametrize("gamma", [0.7, 1.0])
def test_ec_start_returns_match_the_returns_written_out(rng, gamma):
    """G^(n)_0 and G^lambda_0 as TD-error sums equal eqs. 7.1 and 12.3 computed literally."""
    walk = RandomWalk(5, left_reward=-1.0, right_reward=2.0)
    eps = [walk.episode(rng, start=s) for s in (0, 2, 4, 1, 3)]
    V = np.append(rng.uniform(-1, 1, 5), 0.0)
    ns, lams = (1, 3, 1000), (0.0, 0.5, 1.0)
    Gn, Gl = start_returns(pad_episodes(eps), V, ns, lams, gamma)
    for b, ep in enumerate(eps):
        values = V[ep.states]
        for j, n in enumerate(ns):
            want = n_step_return(ep.rewards, values, n, gamma)[0]
            assert_allclose(Gn[b, j], want, rtol=1e-12, atol=1e-12)
        for j, lam in enumerate(lams):
            want = lambda_return(ep.rewards, values, lam, gamma)[0]
            assert_allclose(Gl[b, j], want, rtol=1e-12, atol=1e-12)


def test_ec_bias_variance_tables_and_what_they_record(undeclared):
    """The summary of each table, its least points, and the true estimate's zero bias."""
    res, out = bias_variance()
    assert undeclared(out, "random_walk", "bias_variance") == []
    truth = WALK5.true_values()
    assert out["monte_carlo_variance"] == pytest.approx(np.mean(1 - truth**2), rel=1e-15)
    for name in BV.estimates:
        for kind, params, bias, var in (
            ("n_step", BV.ns, res.n_step_bias, res.n_step_variance),
            ("lambda_return", BV.lambdas, res.lambda_bias, res.lambda_variance),
        ):
            t = out["estimates"][name][kind]
            sq = np.mean(bias[name] ** 2 - var[name] / BV.n_samples, axis=1)
            assert_allclose(t["squared_bias"], sq, rtol=1e-12, atol=1e-15)
            assert_allclose(t["variance"], var[name].mean(axis=1), rtol=1e-12)
            assert_allclose(t["mse"], sq + var[name].mean(axis=1), rtol=1e-12, atol=1e-15)
            assert t["least_mse_at"] == minimizers(list(params), t["mse"])
            assert t["least_variance_at"] == minimizers(list(params), t["variance"])
    # V = v_pi: every target is unbiased (sampling noise ~ variance / samples); the
    # lambda = 1 target is the full return, +-1, whose variance is 1 - v(s)^2
    true = out["estimates"]["true"]
    assert_allclose(true["n_step"]["squared_bias"], 0.0, atol=5e-3)
    assert_allclose(true["lambda_return"]["variance"][-1], out["monte_carlo_variance"], rtol=0.1)
    # one start state by hand: its seeded episodes, the returns written out, bias and variance
    s, V = 3, np.append(res.estimates["perturbed"], 0.0)
    seed = np.random.SeedSequence(BV.seed).spawn(6)[s]
    eps = WALK5.episodes(np.random.default_rng(seed), BV.n_samples, s)
    G = np.array([[n_step_return(e.rewards, V[e.states], n)[0] for n in BV.ns] for e in eps])
    assert_allclose(res.n_step_bias["perturbed"][:, s], G.mean(axis=0) - truth[s], atol=1e-12)
    assert_allclose(res.n_step_variance["perturbed"][:, s], G.var(axis=0, ddof=1), rtol=1e-9)
    # lambda = 0 is the one-step return, whatever the estimate
    for name in BV.estimates:
        assert_allclose(res.lambda_bias[name][0], res.n_step_bias[name][0], atol=1e-12)
        assert_allclose(res.lambda_variance[name][0], res.n_step_variance[name][0], rtol=1e-9)


def test_ec_value_estimates_by_their_documented_seeds():
    cfg = BiasVarianceConfig(n_states=5, seed=9, noise_scale=0.25, estimates=("true", "perturbed"))
    est = value_estimates(cfg, WALK5)
    noise = np.random.default_rng(np.random.SeedSequence(9).spawn(6)[5]).standard_normal(5)
    assert list(est) == ["true", "perturbed"]
    assert_array_equal(est["true"], WALK5.true_values())
    assert_allclose(est["perturbed"], WALK5.true_values() + 0.25 * noise, atol=1e-15)


BAD_CONFIGS = [
    (RandomWalkConfig, "n_states", (4, 0, -1, 1.5)), (RandomWalkConfig, "n_runs", (0, 1.5)),
    (RandomWalkConfig, "n_episodes", (0,)), (RandomWalkConfig, "seed", (-1,)),
    (RandomWalkConfig, "ns", ((0,), (1.5,), (), (2, 2), "12")),
    (RandomWalkConfig, "lambdas", ((2.0,), (-0.1,), (np.nan,), (0.1234567, 0.1234568))),
    (RandomWalkConfig, "alphas", ((1.5,), (True,))), (BiasVarianceConfig, "n_states", (2,)),
    (BiasVarianceConfig, "n_samples", (1, 0)), (BiasVarianceConfig, "lambdas", ((2.0,),)),
    (BiasVarianceConfig, "ns", ((0,),)), (BiasVarianceConfig, "seed", (-1,)),
    (BiasVarianceConfig, "noise_scale", (-1.0, np.nan)),
    (BiasVarianceConfig, "estimates", (("zero", "bogus"), "zero", (), ("zero", "zero"))),
]  # fmt: skip


@pytest.mark.parametrize(
    ("config", "field", "value"), [(c, f, v) for c, f, vs in BAD_CONFIGS for v in vs]
)
def test_ec_bad_settings_are_named(config, field, value):
    with pytest.raises(ValueError, match=rf"^{field}(\[\d+\])? must"):
        config(**{field: value})
    assert BiasVarianceConfig(n_samples=2).n_samples == 2  # the least a sample variance takes


def _one_episode_batch():
    return pad_episodes([WALK5.episode(np.random.default_rng(0))])


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: episode_length_moments(5, 5), "start.*\\[0, 4\\]"),
        (lambda: RandomWalkConfig(n_states=4), "^n_states must be a positive odd integer, got 4"),
        (lambda: RandomWalkConfig(lambdas=(0.5, 0.5)), "^lambdas must not repeat"),
        (lambda: minimizers([1], [[0.5]]), "^values must"),
        (lambda: rms_totals(SMALL, 5, None, (1,)), "batches.*non-empty"),
        (lambda: start_returns(_one_episode_batch(), np.zeros(6), (0,), (0.5,)), "^ns"),
        (lambda: start_returns(_one_episode_batch(), np.zeros(6), (1,), (0.5,), -0.5), "^gamma"),
        (lambda: minimizers([1, 2], [0.5]), "params and values"),
        (lambda: shared_runs([1, 2], [0.5]), "params and values"),
        (lambda: run(BiasVarianceConfig()), "config.*RandomWalkConfig"),
        (lambda: run_bias_variance(RandomWalkConfig()), "config.*BiasVarianceConfig"),
        (lambda: rms_totals(SMALL, "b", None, (1,)), "batches.*non-empty"),
        (lambda: rms_totals(SMALL, [_one_episode_batch()], None, (1,)), "learner.*callable"),
        (lambda: value_estimates(BiasVarianceConfig(), 5), "walk"),
        (lambda: key("0.5"), "x"),
        (lambda: key(True), "x"),
        (lambda: start_returns(_one_episode_batch(), np.ones(3), (1,), (0.5,)), "V must cover"),
        (lambda: start_returns("batch", np.ones(3), (1,), (0.5,)), "batch.*EpisodeBatch"),
    ],
)
def test_ec_bad_input_is_named(make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make()


@pytest.mark.parametrize(
    "call, name, bad",
    [
        (lambda bad: episode_length_moments(5, bad), "start", 5),
        (lambda bad: rms_totals(SMALL, bad, n_step_td_batch, (1,)), "batches", "b"),
        (lambda bad: rms_totals(bad, [], n_step_td_batch, (1,)), "config", "small"),
    ],
)
def test_random_walk_errors_name_the_parameter_and_show_the_bad_value(call, name, bad):
    with pytest.raises(ValueError, match=rf"^{name} must .*got {re.escape(repr(bad))}"):
        call(bad)
