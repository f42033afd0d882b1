"""Q7: the Q-learning update (equation 3) and epsilon-greedy action selection."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from bellman.learning.q_learning import epsilon_greedy, greedy_actions, q_learning_update
from bellman.validation import describe


class StubGenerator(np.random.Generator):
    """A Generator whose ``random(size)`` returns prescribed uniforms; records the sizes."""

    def __init__(self, values) -> None:
        super().__init__(np.random.PCG64(0))
        self.values = np.asarray(values, dtype=float)
        self.sizes: list[tuple[int, ...]] = []

    def random(self, size=None, dtype=np.float64, out=None):  # noqa: D102
        self.sizes.append(tuple(np.atleast_1d(size)))
        return self.values.reshape(size)


def equation_3(q, s, a, r, s2, terminated, alpha, gamma):
    """The update read from the homework's equation, in plain Python floats."""
    q = q.copy()
    target = r if terminated else r + gamma * max(q[s2].tolist())
    q[s, a] = q[s, a] + alpha * (target - q[s, a])
    return q


finite = st.floats(-1e3, 1e3, allow_nan=False)


@given(
    table=st.lists(st.lists(finite, min_size=3, max_size=3), min_size=4, max_size=4),
    step=st.tuples(st.integers(0, 3), st.integers(0, 2), finite, st.integers(0, 3), st.booleans()),
    alpha=st.floats(0, 1),
    gamma=st.floats(0, 1),
)
def test_q7_update_is_equation_3_bit_for_bit(table, step, alpha, gamma):
    q = np.array(table)
    s, a, r, s2, term = step
    new = q_learning_update(q, s, a, r, s2, term, alpha=alpha, gamma=gamma)
    assert new.tobytes() == equation_3(q, s, a, r, s2, term, alpha, gamma).tobytes()
    assert_array_equal(q, np.array(table))  # the default returns a new table
    changed = np.argwhere(new != q)
    assert all((i, j) == (s, a) for i, j in changed)


def test_q7_update_by_hand_termination_truncation_and_self_loop():
    q = np.array([[0.0, 0.0], [2.0, 5.0], [-1.0, -3.0]])
    # bootstrap: 1 + 0.9 * max(2, 5) = 5.5, halfway from 0
    assert q_learning_update(q, 0, 1, 1.0, 1, False, alpha=0.5, gamma=0.9)[0, 1] == 2.75
    # a termination: the target is R alone, whatever Q(S') holds
    assert q_learning_update(q, 0, 0, 1.0, 1, True, alpha=0.5, gamma=0.9)[0, 0] == 0.5
    # a truncation is passed as terminated=False and bootstraps through the cut
    assert q_learning_update(q, 0, 0, 1.0, 1, False, alpha=1.0, gamma=0.9)[0, 0] == 5.5
    # S' = S reads the old value: 1 + 0.5 * 5 = 3.5; 5 + 0.5 (3.5 - 5) = 4.25
    assert q_learning_update(q, 1, 1, 1.0, 1, False, alpha=0.5, gamma=0.5)[1, 1] == 4.25


def test_q7_update_in_place_batched_and_one_at_a_time_agree():
    rng = np.random.default_rng(2)
    q = rng.normal(size=(4, 5, 3))
    s, a, s2 = rng.integers(5, size=4), rng.integers(3, size=4), rng.integers(5, size=4)
    r, term = rng.normal(size=4), np.array([True, False, False, True])
    alpha = 1.0 / (1.0 + np.arange(4))
    batched = q_learning_update(q, s, a, r, s2, term, alpha=alpha, gamma=0.9)
    for i in range(4):
        one = q_learning_update(q[i], s[i], a[i], r[i], s2[i], term[i], alpha=alpha[i], gamma=0.9)
        assert_array_equal(batched[i], one)
    inplace, spare = q.copy(), np.empty_like(q)
    assert (
        q_learning_update(inplace, s, a, r, s2, term, alpha=alpha, gamma=0.9, out=inplace)
        is inplace
    )
    q_learning_update(q, s, a, r, s2, term, alpha=alpha, gamma=0.9, out=spare)
    assert_array_equal(inplace, batched)
    assert_array_equal(spare, batched)
    none = q_learning_update(q[:0], s[:0], a[:0], r[:0], s2[:0], term[:0], alpha=0.5, gamma=0.9)
    assert none.shape == (0, 5, 3)  # a batch of no agents is no update, not an error


@pytest.mark.parametrize(
    "kwargs, phrase, shows_value",
    [
        (dict(state=5), "indices in [0, 3)", False),
        (dict(action=1.0), "indices in [0, 2)", True),
        (dict(next_state=-1), "indices in [0, 3)", False),
        (dict(reward=np.nan), "finite", False),
        (dict(terminated=1), "booleans", True),
        (dict(alpha=1.5), "<= 1", False),
        (dict(alpha=-0.5), ">= 0", False),
        (dict(gamma=-0.1), "[0, 1]", True),
        (dict(q=np.zeros((3, 0))), "S, A >= 1", True),
        (dict(out=np.zeros((2, 2))), "shape of q", True),
        (dict(out=np.zeros((3, 2), dtype=np.float32)), "dtype float64", True),
    ],
)
def test_q7_update_refuses_bad_arguments_by_name(kwargs, phrase, shows_value):
    """The message starts with the parameter's name; one about a value ends with it."""
    args = dict(q=np.zeros((3, 2)), state=0, action=1, reward=1.0, next_state=2, terminated=False)
    args |= dict(alpha=0.5, gamma=0.9) | kwargs
    ((name, value),) = kwargs.items()
    with pytest.raises(ValueError, match=f"^{name} must ") as info:
        q_learning_update(**args)
    assert phrase in str(info.value)
    assert not shows_value or str(info.value).endswith(f", got {describe(value)}")


def test_q7_update_of_a_float32_table_is_equation_3_in_float64_rounded_once():
    q = np.random.default_rng(3).normal(size=(2, 4, 3)).astype(np.float32)
    s, a, r, s2, term = [1, 3], [2, 0], [0.3, -1.7], [0, 3], [False, True]
    got = q_learning_update(q, s, a, r, s2, term, alpha=[0.5, 0.25], gamma=0.9)
    for i, alpha in enumerate((0.5, 0.25)):
        want = equation_3(q[i].astype(np.float64), s[i], a[i], r[i], s2[i], term[i], alpha, 0.9)
        assert_array_equal(got[i], want.astype(np.float32))
    assert got.dtype == np.float32 and not np.shares_memory(got, q)


def grid_uniforms(n_actions: int, m_coin: int, m_pick: int) -> np.ndarray:
    """Every combination of a coin grid, a random-action grid and a strict order of the keys."""
    coins = (np.arange(m_coin) + 0.5) / m_coin
    picks = (np.arange(m_pick) + 0.5) / m_pick
    keys = [np.array(p) / (n_actions + 1) for p in itertools.permutations(range(1, n_actions + 1))]
    return np.asarray([[c, p, *k] for c in coins for p in picks for k in keys])


@pytest.mark.parametrize(
    "values, eps",
    [
        ([0.0, 1.0, 0.5], Fraction(3, 10)),
        ([2.0, 2.0, 1.0], Fraction(1, 5)),
        ([7.0, 7.0, 7.0], Fraction(1, 2)),
        ([-1.0, 3.0], Fraction(0)),
        ([4.0, 4.0], Fraction(1)),
        ([1.0, -2.0, 1.0, 0.0], Fraction(2, 5)),
    ],
)
def test_q7_epsilon_greedy_exact_probabilities_from_its_uniforms(values, eps):
    # P(a) = eps / |A| + (1 - eps) / k if a is one of the k greedy actions, eps / |A| otherwise:
    # on a grid of the rule's uniforms, each action's share is exactly its probability.
    n_actions = len(values)
    grid = grid_uniforms(n_actions, m_coin=10, m_pick=n_actions * 3)
    stub = StubGenerator(grid)
    actions = epsilon_greedy(np.tile(values, (len(grid), 1)), float(eps), stub)
    assert stub.sizes == [(len(grid), n_actions + 2)]  # A + 2 uniforms per agent, one draw
    greedy = [a for a, v in enumerate(values) if v == max(values)]
    for a in range(n_actions):
        p = eps / n_actions + ((1 - eps) / len(greedy) if a in greedy else 0)
        assert Fraction(int(np.sum(actions == a)), len(grid)) == p


def test_q7_epsilon_greedy_rule_on_chosen_uniforms():
    row = np.array([1.0, 3.0, 3.0])
    assert epsilon_greedy(row, 0.25, StubGenerator([0.2, 0.7, 0.0, 0.0, 0.0])) == 2  # explore
    assert epsilon_greedy(row, 0.25, StubGenerator([0.25, 0.7, 0.9, 0.1, 0.4])) == 2  # strict <
    assert epsilon_greedy(row, 0.25, StubGenerator([0.5, 0.7, 0.9, 0.6, 0.4])) == 1
    assert epsilon_greedy(row, 0.0, StubGenerator([0.5, 0.7, 0.99, 0.0, 0.0])) == 1
    assert epsilon_greedy(row, 1.0, StubGenerator([0.5, np.nextafter(1.0, 0.0), 0, 0, 0])) == 2


def test_q7_epsilon_greedy_batch_is_sequential_calls():
    q = np.random.default_rng(5).normal(size=(50, 3)).round(0)  # rounding makes ties
    eps = np.linspace(0, 1, 50)
    batch = epsilon_greedy(q, eps, np.random.default_rng(6))
    rng = np.random.default_rng(6)
    assert_array_equal(batch, [epsilon_greedy(q[i], eps[i], rng) for i in range(50)])
    assert isinstance(epsilon_greedy(q[0], 0.1, rng), int)


@pytest.mark.parametrize(
    "q_values, eps, rng, match",
    [
        ([0.0, 0.0], 1.2, np.random.default_rng(0), "epsilon"),
        ([0.0, 0.0], 0.1, np.random.RandomState(0), "rng must be a numpy.random.Generator"),
        ([np.nan, 0.0], 0.0, np.random.default_rng(0), "q_values"),
        ([], 0.0, np.random.default_rng(0), "q_values"),
    ],
)
def test_q7_epsilon_greedy_refuses_bad_arguments(q_values, eps, rng, match):
    with pytest.raises(ValueError, match=f"^{match.split()[0]} must ") as info:
        epsilon_greedy(np.array(q_values), eps, rng)
    assert str(info.value).startswith(match)


def test_q7_greedy_actions_tie_to_the_lowest_index():
    q = np.random.default_rng(7).integers(0, 3, size=(200, 4)).astype(float)
    assert_array_equal(greedy_actions(q), np.argmax(q, axis=1))  # numpy's first maximum
    one = greedy_actions(np.array([1.0, 3.0, 3.0]))
    assert one == 1 and type(one) is int  # one row: a Python int, as epsilon_greedy gives
    with pytest.raises(ValueError, match="q_values"):
        greedy_actions(np.array([np.nan, 1.0]))
