"""EC environments: the five- and 19-state random walks and their true values.

The analytic true values are checked against an exact linear solve of the walk's model
(``planning.policy_evaluation`` on :meth:`RandomWalk.to_mdp`), against the spec's numbers
(1/6 .. 5/6 and -0.9 .. 0.9, as written in spec.md), and the sampled episodes against the
walk's rules.
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from numpy.testing import assert_allclose

import bellman.envs.random_walk as random_walk_module
from bellman.envs.random_walk import RandomWalk, five_state_walk, nineteen_state_walk
from bellman.mdp import uniform_policy
from bellman.planning import policy_evaluation


def test_ec_true_values_as_the_spec_states_them():
    """Five states: 1/6 .. 5/6; nineteen states: -0.9, -0.8, .., 0.9 (spec.md)."""
    assert_allclose(five_state_walk().true_values(), np.arange(1, 6) / 6, rtol=1e-12, atol=1e-12)
    assert_allclose(
        nineteen_state_walk().true_values(), np.arange(-9, 10) / 10, rtol=1e-12, atol=1e-12
    )


@pytest.mark.parametrize("walk", [five_state_walk(), nineteen_state_walk(), RandomWalk(7, 2, -3)])
def test_ec_true_values_solve_the_model_exactly(walk):
    """The closed form equals (I - P_pi) v = r_pi solved on the walk's MDP (gamma = 1)."""
    mdp = walk.to_mdp()
    v = policy_evaluation(mdp, uniform_policy(mdp))
    assert_allclose(v[: walk.n_states], walk.true_values(), rtol=1e-10, atol=1e-12)
    assert_allclose(v[walk.terminal], 0.0, rtol=0, atol=1e-12)


def test_ec_episodes_follow_the_walk(rng):
    """Steps of +-1 from the middle, the terminal state last, the exit's reward on the last step."""
    walk = nineteen_state_walk()
    for ep in walk.episodes(rng, 50):
        s = ep.states
        assert s[0] == walk.start and s[-1] == walk.terminal
        assert np.all((s[:-1] >= 0) & (s[:-1] < walk.n_states))
        assert np.all(np.abs(np.diff(s[:-1])) == 1)
        assert s[-2] in (0, walk.n_states - 1)
        assert np.all(ep.rewards[:-1] == 0)
        assert ep.rewards[-1] == (-1.0 if s[-2] == 0 else 1.0)


def test_ec_exit_frequencies_match_true_values():
    """From C, the five-state walk leaves on the right with probability v(C) = 1/2."""
    walk = five_state_walk()
    rng = np.random.default_rng(3)
    right = np.mean([walk.episode(rng).rewards[-1] for _ in range(4000)])
    assert_allclose(right, 0.5, rtol=0, atol=0.03)  # 4 standard errors


def test_ec_same_seed_same_episodes():
    """Same seed, same episodes, bit for bit; another seed, other episodes."""
    walk = nineteen_state_walk()
    a = walk.episodes(np.random.default_rng(5), 5)
    b = walk.episodes(np.random.default_rng(5), 5)
    c = walk.episodes(np.random.default_rng(6), 5)
    for x, y in zip(a, b, strict=True):
        assert x.states.tobytes() == y.states.tobytes()
        assert x.rewards.tobytes() == y.rewards.tobytes()
    assert any(
        x.states.shape != z.states.shape or np.any(x.states != z.states)
        for x, z in zip(a, c, strict=True)
    )


def test_ec_walk_docstring_examples():
    """The environment's documented examples run as written."""
    result = doctest.testmod(random_walk_module, raise_on_error=False)
    assert result.failed == 0 and result.attempted > 0


@pytest.mark.parametrize("n", [0, 4, -1, 2.0, True])
def test_ec_walk_refuses_bad_sizes(n):
    """The size must be a positive odd integer (the middle start must exist)."""
    with pytest.raises(ValueError, match="n_states"):
        RandomWalk(n)


def test_ec_walk_refuses_bad_start():
    """A start outside the row raises ValueError with the offending value."""
    with pytest.raises(ValueError, match="start must lie"):
        five_state_walk().episode(np.random.default_rng(0), start=5)
