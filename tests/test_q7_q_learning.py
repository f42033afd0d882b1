"""Q7: the Q-learning update (equation 3) and epsilon-greedy action selection."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.learning.q_learning import epsilon_greedy, greedy_actions, q_learning_update
from helpers import StubGenerator


def _table() -> np.ndarray:
    q = np.zeros((3, 2))
    q[1] = [2.0, 5.0]
    q[2] = [-1.0, -3.0]
    return q


# --- the update ---------------------------------------------------------------------------------


def test_update_hand_computed_bootstrap():
    # target = 1 + 0.9 * max(2, 5) = 5.5; Q(0, right) = 0 + 0.5 * (5.5 - 0) = 2.75
    q = _table()
    new = q_learning_update(q, 0, 1, 1.0, 1, False, alpha=0.5, gamma=0.9)
    expected = _table()
    expected[0, 1] = 2.75
    assert_allclose(new, expected, rtol=0, atol=1e-15)
    assert_allclose(q, _table(), rtol=0, atol=0)  # the default returns a new table


def test_update_hand_computed_negative_values_and_existing_estimate():
    # Q(1, left) = 2; target = -2 + 0.5 * max(-1, -3) = -2.5; 2 + 0.25 * (-2.5 - 2) = 0.875
    q = _table()
    q_learning_update(q, 1, 0, -2.0, 2, False, alpha=0.25, gamma=0.5, out=q)
    assert_allclose(q[1, 0], 0.875, rtol=0, atol=1e-15)
    assert_allclose(q[1, 1], 5.0, rtol=0, atol=0)


def test_no_bootstrap_at_termination():
    # terminated: target = R only, whatever Q(S', .) holds
    q = _table()
    q[1] = [1e6, 1e6]
    new = q_learning_update(q, 0, 0, 1.0, 1, True, alpha=0.5, gamma=0.9)
    assert_allclose(new[0, 0], 0.5, rtol=0, atol=1e-15)


def test_bootstrap_at_truncation():
    # a time-limit cut is passed as terminated=False: the target still bootstraps
    q = _table()
    new = q_learning_update(q, 0, 0, 1.0, 1, False, alpha=1.0, gamma=0.9)
    assert_allclose(new[0, 0], 1.0 + 0.9 * 5.0, rtol=0, atol=1e-12)


def test_alpha_one_replaces_and_alpha_zero_keeps():
    q = _table()
    one = q_learning_update(q, 2, 1, 3.0, 1, False, alpha=1.0, gamma=1.0)
    assert_allclose(one[2, 1], 8.0, rtol=0, atol=1e-15)
    assert_array_equal(q_learning_update(q, 2, 1, 3.0, 1, False, alpha=0.0, gamma=1.0), q)


def test_self_loop_reads_the_old_value():
    # S' = S: the target uses Q(S, .) before the update. Q(1) = [2, 5]; update (1, right):
    # target = 1 + 0.5 * 5 = 3.5; 5 + 0.5 * (3.5 - 5) = 4.25.
    q = _table()
    q_learning_update(q, 1, 1, 1.0, 1, False, alpha=0.5, gamma=0.5, out=q)
    assert_allclose(q[1], [2.0, 4.25], rtol=0, atol=1e-15)


def test_alpha_and_gamma_are_keyword_only():
    q = _table()
    with pytest.raises(TypeError):
        q_learning_update(q, 0, 1, 1.0, 1, False, 0.5, 0.9)  # type: ignore[misc]


def test_out_argument_forms_agree():
    # out=None (a copy), out=q (in place) and out=another array give the same table.
    rng = np.random.default_rng(1)
    q1 = rng.normal(size=(6, 3))
    q2, q3 = q1.copy(), q1.copy()
    spare = np.empty_like(q1)
    for _ in range(200):
        s, a, s2 = int(rng.integers(6)), int(rng.integers(3)), int(rng.integers(6))
        r, term, al = float(rng.normal()), bool(rng.random() < 0.2), float(rng.random())
        kw = dict(alpha=al, gamma=0.95)
        q_learning_update(q1, s, a, r, s2, term, **kw, out=q1)
        q2 = q_learning_update(q2, s, a, r, s2, term, **kw)
        q_learning_update(q3, s, a, r, s2, term, **kw, out=spare)
        q3, spare = spare, q3
    assert_array_equal(q1, q2)
    assert_array_equal(q1, q3)


def _loop_update(q, s, a, r, s2, term, alpha, gamma):
    """Equation (3) for one agent with plain Python floats, written from the equation."""
    q = q.copy()
    target = r if term else r + gamma * max(q[s2])
    q[s, a] = q[s, a] + alpha * (target - q[s, a])
    return q


def test_batched_update_equals_one_agent_at_a_time_with_decaying_alpha_and_gamma_below_one():
    rng = np.random.default_rng(2)
    q = rng.normal(size=(4, 5, 3))
    s, a, s2 = rng.integers(5, size=4), rng.integers(3, size=4), rng.integers(5, size=4)
    r, term = rng.normal(size=4), np.array([True, False, False, True])
    alpha = 1.0 / (1.0 + np.arange(4))  # a decaying step size, one per agent
    batched = q_learning_update(q, s, a, r, s2, term, alpha=alpha, gamma=0.9)
    for i in range(4):
        one = q_learning_update(
            q[i], s[i], a[i], r[i], s2[i], term[i], alpha=alpha[i], gamma=0.9
        )  # numpy scalars for one agent
        assert_array_equal(batched[i], one)
        want = _loop_update(q[i], s[i], a[i], r[i], s2[i], term[i], alpha[i], 0.9)
        assert_allclose(batched[i], want, rtol=0, atol=1e-14)
    # two batch axes, scalar alpha broadcast: only one entry per table changes
    q2 = rng.normal(size=(2, 3, 5, 2))
    idx = rng.integers(5, size=(2, 3))
    out = q_learning_update(
        q2, idx, idx % 2, 1.0, idx, np.zeros((2, 3), bool), alpha=0.5, gamma=0.9
    )
    assert out.shape == q2.shape
    assert np.count_nonzero(out != q2) <= 6


def test_update_of_many_random_steps_matches_the_loop_reference():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(7, 2))
    ref = q.copy()
    for t in range(500):
        s, a, s2 = int(rng.integers(7)), int(rng.integers(2)), int(rng.integers(7))
        r, term = float(rng.choice([0.0, 1.0])), bool(rng.random() < 0.1)
        alpha = 1.0 / (1.0 + t) ** 0.7
        q_learning_update(q, s, a, r, s2, term, alpha=alpha, gamma=0.8, out=q)
        ref = _loop_update(ref, s, a, r, s2, term, alpha, 0.8)
    assert_allclose(q, ref, rtol=0, atol=1e-12)


# --- epsilon-greedy ------------------------------------------------------------------------------


def _grid_uniforms(n_actions: int, m_coin: int, m_pick: int) -> np.ndarray:
    """Every combination of a coin grid, a random-action grid and a strict order of the keys.

    Coin and random-action uniforms are midpoints of equal cells; the tie-break keys run over
    all permutations of distinct values, each order once. Under the rule, the share of
    combinations that picks an action is then exactly its probability.
    """
    coins = (np.arange(m_coin) + 0.5) / m_coin
    picks = (np.arange(m_pick) + 0.5) / m_pick
    keys = [np.array(p) / (n_actions + 1) for p in itertools.permutations(range(1, n_actions + 1))]
    rows = [[c, p, *k] for c in coins for p in picks for k in keys]
    return np.asarray(rows)


@pytest.mark.parametrize(
    "values, eps",
    [
        ([0.0, 1.0, 0.5], Fraction(3, 10)),  # one greedy action
        ([2.0, 2.0, 1.0], Fraction(1, 5)),  # two tied
        ([7.0, 7.0, 7.0], Fraction(1, 2)),  # all tied
        ([-1.0, 3.0], Fraction(0)),  # greedy only
        ([4.0, 4.0], Fraction(1)),  # always random
        ([1.0, -2.0, 1.0, 0.0], Fraction(2, 5)),  # two tied, four actions
    ],
)
def test_epsilon_greedy_exact_probabilities_from_its_uniforms(values, eps):
    # P(a) = eps / |A| + (1 - eps) / k if a is one of the k greedy actions, eps / |A| otherwise.
    n_actions = len(values)
    grid = _grid_uniforms(n_actions, m_coin=10, m_pick=n_actions * 3)
    stub = StubGenerator(grid)
    q = np.tile(np.asarray(values), (len(grid), 1))
    actions = epsilon_greedy(q, float(eps), stub)
    assert stub.sizes == [(len(grid), n_actions + 2)]  # A + 2 uniforms per agent, one draw
    greedy = [a for a, v in enumerate(values) if v == max(values)]
    for a in range(n_actions):
        p = eps / n_actions + ((1 - eps) / len(greedy) if a in greedy else 0)
        assert Fraction(int(np.sum(actions == a)), len(grid)) == p, (a, p)


def test_epsilon_greedy_rule_on_chosen_uniforms():
    row = np.array([1.0, 3.0, 3.0])
    # coin 0.2 < eps 0.25: explore, action floor(3 * 0.7) = 2
    assert epsilon_greedy(row, 0.25, StubGenerator([0.2, 0.7, 0.0, 0.0, 0.0])) == 2
    # coin equal to eps does not explore (strict <); the larger key of the tied 1 and 2 wins
    assert epsilon_greedy(row, 0.25, StubGenerator([0.25, 0.7, 0.9, 0.1, 0.4])) == 2
    assert epsilon_greedy(row, 0.25, StubGenerator([0.5, 0.7, 0.9, 0.6, 0.4])) == 1
    # the largest key of a non-greedy action never wins
    assert epsilon_greedy(row, 0.0, StubGenerator([0.5, 0.7, 0.99, 0.0, 0.0])) == 1
    # a uniform just below 1 still maps to the last action
    assert epsilon_greedy(row, 1.0, StubGenerator([0.5, np.nextafter(1.0, 0.0), 0, 0, 0])) == 2


def test_epsilon_greedy_batch_matches_sequential_calls():
    q = np.random.default_rng(5).normal(size=(50, 3)).round(0)  # rounding makes ties
    eps = np.linspace(0, 1, 50)
    batch = epsilon_greedy(q, eps, np.random.default_rng(6))
    rng = np.random.default_rng(6)
    seq = np.array([epsilon_greedy(q[i], eps[i], rng) for i in range(50)])
    assert_array_equal(batch, seq)
    assert batch.shape == (50,)
    assert isinstance(epsilon_greedy(q[0], 0.1, rng), int)


def test_epsilon_greedy_refuses_non_finite_values_and_bad_generators():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="epsilon"):
        epsilon_greedy(np.zeros(2), 1.2, rng)
    with pytest.raises(ValueError, match="rng"):
        epsilon_greedy(np.zeros(2), 0.1, np.random.RandomState(0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="q_values"):
        epsilon_greedy(np.array([np.nan, 0.0]), 0.0, rng)
    with pytest.raises(ValueError, match="q_values"):
        epsilon_greedy(np.array([np.inf, 0.0]), 0.0, rng)


def test_greedy_actions_ties_to_the_lowest_index():
    assert greedy_actions(np.array([1.0, 3.0, 3.0])) == 1
    assert_array_equal(greedy_actions(np.array([[0.0, 1.0], [2.0, 2.0], [-1.0, -5.0]])), [1, 0, 0])
    q = np.random.default_rng(7).integers(0, 3, size=(200, 4)).astype(float)
    assert_array_equal(greedy_actions(q), np.argmax(q, axis=1))  # numpy's first maximum
    with pytest.raises(ValueError, match="q_values"):
        greedy_actions(np.array([np.nan, 1.0]))
