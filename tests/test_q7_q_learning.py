"""Q7: the Q-learning update (equation 3) and epsilon-greedy action selection."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.learning.q_learning import epsilon_greedy, greedy_actions, q_learning_update


def _table() -> np.ndarray:
    q = np.zeros((3, 2))
    q[1] = [2.0, 5.0]
    q[2] = [-1.0, -3.0]
    return q


def test_update_hand_computed_bootstrap():
    # target = 1 + 0.9 * max(2, 5) = 5.5; Q(0, right) = 0 + 0.5 * (5.5 - 0) = 2.75
    q = _table()
    new = q_learning_update(q, 0, 1, 1.0, 1, False, 0.5, 0.9)
    expected = _table()
    expected[0, 1] = 2.75
    assert_allclose(new, expected, rtol=0, atol=1e-15)
    assert_allclose(q, _table(), rtol=0, atol=0)  # the default returns a new table


def test_update_hand_computed_negative_values_and_existing_estimate():
    # Q(1, left) = 2; target = -2 + 0.5 * max(-1, -3) = -2.5; 2 + 0.25 * (-2.5 - 2) = 0.875
    q = _table()
    q_learning_update(q, 1, 0, -2.0, 2, False, 0.25, 0.5, out=q)
    assert_allclose(q[1, 0], 0.875, rtol=0, atol=1e-15)
    assert_allclose(q[1, 1], 5.0, rtol=0, atol=0)


def test_no_bootstrap_at_termination():
    # terminated: target = R only, whatever Q(S', .) holds
    q = _table()
    q[1] = [1e6, 1e6]
    new = q_learning_update(q, 0, 0, 1.0, 1, True, 0.5, 0.9)
    assert_allclose(new[0, 0], 0.5, rtol=0, atol=1e-15)


def test_bootstrap_at_truncation():
    # a time-limit cut is passed as terminated=False: the target still bootstraps
    q = _table()
    new = q_learning_update(q, 0, 0, 1.0, 1, False, 1.0, 0.9)
    assert_allclose(new[0, 0], 1.0 + 0.9 * 5.0, rtol=0, atol=1e-12)


def test_alpha_one_replaces_and_alpha_zero_keeps():
    q = _table()
    assert_allclose(q_learning_update(q, 2, 1, 3.0, 1, False, 1.0, 1.0)[2, 1], 8.0, atol=1e-15)
    assert_allclose(q_learning_update(q, 2, 1, 3.0, 1, False, 0.0, 1.0), q, atol=0)


def test_in_place_and_copy_paths_agree():
    rng = np.random.default_rng(1)
    q1 = rng.normal(size=(6, 3))
    q2 = q1.copy()
    for _ in range(200):
        s, a, s2 = int(rng.integers(6)), int(rng.integers(3)), int(rng.integers(6))
        r, term, al = float(rng.normal()), bool(rng.random() < 0.2), float(rng.random())
        q_learning_update(q1, s, a, r, s2, term, al, 0.95, out=q1)
        q2 = q_learning_update(q2, s, a, r, s2, term, al, 0.95)
    assert_allclose(q1, q2, rtol=0, atol=1e-12)


def test_batched_update_equals_one_agent_at_a_time():
    rng = np.random.default_rng(2)
    q = rng.normal(size=(4, 5, 2))
    s, a, s2 = rng.integers(5, size=4), rng.integers(2, size=4), rng.integers(5, size=4)
    r, term, al = rng.normal(size=4), np.array([True, False, False, True]), rng.random(4)
    batched = q_learning_update(q, s, a, r, s2, term, al, 0.9)
    for i in range(4):
        one = q_learning_update(q[i], int(s[i]), int(a[i]), r[i], int(s2[i]), term[i], al[i], 0.9)
        assert_allclose(batched[i], one, rtol=0, atol=1e-14)
    # two batch axes, scalar alpha broadcast
    q2 = rng.normal(size=(2, 3, 5, 2))
    idx = rng.integers(5, size=(2, 3))
    out = q_learning_update(q2, idx, idx % 2, 1.0, idx, np.zeros((2, 3), bool), 0.5, 0.9)
    assert out.shape == q2.shape
    assert np.count_nonzero(out != q2) <= 6


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(state=3), "state must lie"),
        (dict(action=2), "action must lie"),
        (dict(state=0.5), "state must be an integer"),
        (dict(alpha=1.5), "alpha must lie"),
        (dict(gamma=-0.1), "gamma must lie"),
    ],
)
def test_update_refuses_bad_input(kwargs, match):
    args = dict(state=0, action=0, reward=1.0, next_state=1, terminated=False, alpha=0.5, gamma=0.9)
    args.update(kwargs)
    q = _table()
    with pytest.raises(ValueError, match=match):
        q_learning_update(q, **args, out=q)
    with pytest.raises(ValueError):
        q_learning_update(q, **args)


def test_update_refuses_bad_table():
    with pytest.raises(ValueError, match="shape"):
        q_learning_update(np.zeros(3), 0, 0, 1.0, 0, False, 0.5, 0.9)


def test_epsilon_greedy_frequencies():
    # P(greedy) = 1 - eps + eps / |A|, P(other) = eps / |A|
    rng = np.random.default_rng(3)
    n, eps = 30_000, 0.3
    counts = np.bincount(
        [epsilon_greedy(np.array([0.0, 1.0, 0.5]), eps, rng) for _ in range(n)], minlength=3
    )
    p = np.array([eps / 3, 1 - eps + eps / 3, eps / 3])
    sigma = np.sqrt(p * (1 - p) / n)
    assert np.all(np.abs(counts / n - p) < 4.5 * sigma), (counts / n, p)


def test_epsilon_greedy_breaks_ties_uniformly_and_never_picks_a_worse_action():
    rng = np.random.default_rng(4)
    n = 20_000
    counts = np.bincount(
        [epsilon_greedy(np.array([2.0, 2.0, 1.0]), 0.0, rng) for _ in range(n)], minlength=3
    )
    assert counts[2] == 0
    assert abs(counts[0] / n - 0.5) < 4.5 * np.sqrt(0.25 / n)


def test_epsilon_greedy_batch_matches_sequential_calls():
    q = np.random.default_rng(5).normal(size=(50, 3)).round(0)  # rounding makes ties
    eps = np.linspace(0, 1, 50)
    batch = epsilon_greedy(q, eps, np.random.default_rng(6))
    rng = np.random.default_rng(6)
    seq = np.array([epsilon_greedy(q[i], eps[i], rng) for i in range(50)])
    assert_array_equal(batch, seq)
    assert batch.shape == (50,)


def test_epsilon_greedy_validation_and_greedy_actions():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="epsilon"):
        epsilon_greedy(np.zeros(2), 1.2, rng)
    with pytest.raises(ValueError, match="Generator"):
        epsilon_greedy(np.zeros(2), 0.1, np.random.RandomState(0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="NaN"):
        epsilon_greedy(np.array([np.nan, 0.0]), 0.0, rng)
    assert greedy_actions(np.array([1.0, 3.0, 3.0])) == 1
    assert_array_equal(greedy_actions(np.array([[0.0, 1.0], [2.0, 2.0]])), [1, 0])
