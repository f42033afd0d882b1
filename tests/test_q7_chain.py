"""Q7(i): the chain of part 7 as an environment and a model; Q-learning converges to q*."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from numpy.testing import assert_allclose

from bellman.envs.chain import LEFT, RIGHT, ChainEnv, chain_mdp
from bellman.experiments.chain import ChainConfig, run
from bellman.learning.schedules import Constant
from bellman.planning import value_iteration

GAMMA = 0.9


def _q_star_closed_form() -> np.ndarray:
    # Going right from state s (0 = A .. 4 = E) reaches +10 after 5 - s steps: v*(s) = 10 g^(4-s).
    # q*(s, right) = v*(s); q*(A, left) = 1; q*(s, left) = g v*(s - 1) for s > A.
    v = 10.0 * GAMMA ** (4 - np.arange(5))
    q = np.empty((5, 2))
    q[:, RIGHT] = v
    q[0, LEFT] = 1.0
    q[1:, LEFT] = GAMMA * v[:-1]
    return q


@pytest.mark.filterwarnings("ignore:.*render modes.*")
@pytest.mark.filterwarnings("ignore:.*spec.*")
def test_env_passes_gymnasium_checker():
    check_env(ChainEnv(), skip_render_check=True)
    check_env(ChainEnv(n_states=3, max_steps=4), skip_render_check=True)


def test_env_dynamics_by_hand():
    env = ChainEnv()
    env.reset(seed=0)
    env._state = 0  # start in A
    assert env.step(RIGHT)[:4] == (1, 0.0, False, False)
    assert env.step(LEFT)[:4] == (0, 0.0, False, False)
    assert env.step(LEFT)[:4] == (5, 1.0, True, False)
    env._state = 4
    assert env.step(RIGHT)[:4] == (5, 10.0, True, False)
    with pytest.raises(RuntimeError):
        env.step(LEFT)
    env = ChainEnv(max_steps=2)
    env.reset(seed=1)
    env._state = 2
    assert env.step(LEFT)[3] is False
    assert env.step(RIGHT)[3] is True  # truncated, not terminated
    starts = np.bincount([ChainEnv().reset(seed=s)[0] for s in range(500)], minlength=5)
    assert starts.min() > 60  # roughly uniform over the five states


def test_model_value_iteration_matches_closed_form():
    res = value_iteration(chain_mdp(gamma=GAMMA), tol=1e-12)
    assert_allclose(res.q[:5], _q_star_closed_form(), rtol=0, atol=1e-10)
    assert res.policy[:5, RIGHT].all() and not res.policy[:5, LEFT].any()


def test_model_agrees_with_the_env():
    mdp = chain_mdp()
    env = ChainEnv()
    for s in range(5):
        for a in (LEFT, RIGHT):
            env.reset(seed=0)
            env._state = s
            s2, r, term, _, _ = env.step(a)
            assert mdp.P[s, a, s2] == 1.0 and mdp.expected_reward[s, a] == r
            assert bool(mdp.terminal[s2]) == term


def test_q_learning_reaches_q_star():
    # Tolerance 1e-6 on ||Q - q*||_inf after the configured 2000 episodes (the run reaches ~1e-10).
    res = run(ChainConfig(), progress=False)
    assert_allclose(res.q_star, _q_star_closed_form(), rtol=0, atol=1e-10)
    assert_allclose(res.explore.q, _q_star_closed_form(), rtol=0, atol=1e-6)
    assert res.explore.errors[-1] < 1e-6
    assert res.explore.visits.min() > 100  # every pair is tried many times
    # without exploration the agent settles on a policy without having tried all pairs
    assert res.greedy.errors[-1] > 1.0


def test_chain_run_is_deterministic():
    cfg = ChainConfig(n_episodes=50, epsilon=Constant(0.3))
    a, b = run(cfg, progress=False), run(cfg, progress=False)
    assert np.array_equal(a.explore.q, b.explore.q)
    assert np.array_equal(a.explore.errors, b.explore.errors)
