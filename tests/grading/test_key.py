"""The grading key, each part by a route independent of the one that computes it."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.envs.gridworld import Gridworld
from bellman.experiments import random_walk as rw
from bellman.grading import key
from bellman.learning.td import n_step_td_batch, offline_lambda_return_batch
from bellman.mdp import uniform_policy
from bellman.planning import iterative_policy_evaluation, value_iteration


def test_ec_key_per_run_rms_averages_to_the_studys_rms():
    config = rw.RandomWalkConfig(n_runs=6, ns=(1, 4), lambdas=(0.0, 0.9), alphas=(0.0, 0.2, 0.6))
    batches = rw.episode_batches(config)
    for learner, params in (
        (n_step_td_batch, config.ns),
        (offline_lambda_return_batch, config.lambdas),
    ):
        per_run = key.per_run_rms(config, batches, learner, params)
        assert per_run.shape == (6, 2, 3)
        study = rw.rms_study(config, batches, learner, params)
        assert_allclose(per_run.mean(axis=0), study, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("reading", key.READINGS)
def test_q6_key_v_star_by_policy_iteration_matches_value_iteration(reading):
    vi = value_iteration(Gridworld(interpretation=reading).to_mdp(0.9), tol=1e-10)
    assert_allclose(key.optimal(reading).v.ravel(), vi.values, rtol=0, atol=1e-9)
    assert_allclose(key.optimal(reading).q, vi.q, rtol=0, atol=1e-9)
    iterates = key.value_iteration_iterates(reading)
    assert_allclose(iterates[0], 0.0)
    assert_allclose(iterates[-1], key.optimal(reading).v, atol=1e-9)
    # The first sweep from V_0 = 0 is the best immediate reward in each cell.
    mdp = Gridworld(interpretation=reading).to_mdp(0.9)
    best_reward = np.max(mdp.expected_reward, axis=1)
    assert_allclose(iterates[1].ravel(), best_reward, atol=1e-12)


@pytest.mark.parametrize(("reading", "gamma"), [("in", 0.9), ("enter", 0.9), ("in", 0.8)])
def test_q3_key_values_match_iterative_policy_evaluation(reading, gamma):
    mdp = Gridworld(interpretation=reading).to_mdp(gamma)
    v = iterative_policy_evaluation(mdp, uniform_policy(mdp), tol=1e-12).values
    assert_allclose(key.grid_values(reading, "uniform", gamma).ravel(), v, atol=1e-9)


def test_q7_key_chain_q_star_satisfies_the_bellman_optimality_equation():
    q = key.chain_q_star()
    # By hand: right is optimal everywhere, q*(s, right) = 10 * 0.9^(4 - s).
    assert_allclose(q[:, 1], 10 * 0.9 ** np.arange(4, -1, -1), rtol=1e-12, atol=1e-12)
    assert_allclose(q[0, 0], 1.0, atol=1e-12)  # left from A: +1, the episode ends
    assert_allclose(q[1:, 0], 0.9 * q[:-1].max(axis=1), rtol=1e-12, atol=1e-12)


def test_the_key_is_read_only():
    with pytest.raises(ValueError, match="read-only"):
        key.optimal("in").v[0, 0] = 1.0
