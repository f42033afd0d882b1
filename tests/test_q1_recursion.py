"""Q1: the recursive value function v_pi(s) = sum_a pi(a|s) sum_s' P(s'|s,a)[R + gamma v_pi(s')].

Checked two independent ways on random finite MDPs: the exact solution satisfies the
recursion at every state (evaluated by plain loops, not by the package's operator), and it
agrees with the mean discounted return of Monte Carlo rollouts within a stated confidence bound.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman.mdp import FiniteMDP
from bellman.planning import bellman_expectation, policy_evaluation
from helpers import monte_carlo_returns, recursion_rhs_loops, reward_array
from strategies import finite_mdps


@st.composite
def mdp_and_policy(draw):
    mdp = draw(finite_mdps(max_states=6, max_actions=3))
    weights = np.array(
        draw(
            st.lists(
                st.integers(1, 9),
                min_size=mdp.n_states * mdp.n_actions,
                max_size=mdp.n_states * mdp.n_actions,
            )
        ),
        dtype=float,
    ).reshape(mdp.n_states, mdp.n_actions)
    return mdp, weights / weights.sum(axis=1, keepdims=True)


@given(mdp_and_policy())
def test_q1_solved_values_satisfy_the_recursion_at_every_state(case):
    mdp, pi = case
    v = policy_evaluation(mdp, pi)
    assert_allclose(recursion_rhs_loops(mdp, pi, v), v, rtol=1e-10, atol=1e-9)


@given(mdp_and_policy())
def test_q1_package_operator_agrees_with_the_loop_form(case):
    mdp, pi = case
    v = np.linspace(-3.0, 5.0, mdp.n_states)
    assert_allclose(
        bellman_expectation(mdp, pi, v), recursion_rhs_loops(mdp, pi, v), rtol=1e-12, atol=1e-12
    )


def test_q1_values_equal_mean_monte_carlo_returns(rng):
    """v_pi(s) = E[G_t | S_t = s], estimated from rollouts, within 4 standard errors.

    The returns are truncated at a horizon H with gamma^H * max|R| / (1 - gamma) < 1e-3,
    so the truncation bias is far below the statistical tolerance.
    """
    n_s, n_a, gamma = 4, 2, 0.8
    P = rng.dirichlet(np.ones(n_s), size=(n_s, n_a))
    R = rng.uniform(-1.0, 1.0, size=(n_s, n_a, n_s))
    pi = rng.dirichlet(np.ones(n_a), size=n_s)
    mdp = FiniteMDP(P, R, gamma, ("left", "right"))
    v = policy_evaluation(mdp, pi)
    horizon = int(np.ceil(np.log(1e-3 * (1 - gamma)) / np.log(gamma)))
    n = 20_000
    for s in range(n_s):
        g = monte_carlo_returns(mdp, pi, s, n, horizon, rng)
        stderr = g.std(ddof=1) / np.sqrt(n)
        bound = 4.0 * stderr + np.max(np.abs(reward_array(mdp))) * gamma**horizon / (1 - gamma)
        assert abs(g.mean() - v[s]) <= bound, (s, g.mean(), v[s], bound)


def test_q1_monte_carlo_detects_a_wrong_value(rng):
    """The Monte Carlo check has power: a value off by 0.1 is rejected."""
    n_s, gamma = 3, 0.7
    P = rng.dirichlet(np.ones(n_s), size=(n_s, 1))
    R = rng.uniform(-1.0, 1.0, size=(n_s, 1, n_s))
    mdp = FiniteMDP(P, R, gamma, ("go",))
    pi = np.ones((n_s, 1))
    v = policy_evaluation(mdp, pi)
    horizon = int(np.ceil(np.log(1e-3 * (1 - gamma)) / np.log(gamma)))
    g = monte_carlo_returns(mdp, pi, 0, 20_000, horizon, rng)
    stderr = g.std(ddof=1) / np.sqrt(g.size)
    assert abs(g.mean() - (v[0] + 0.1)) > 4.0 * stderr
