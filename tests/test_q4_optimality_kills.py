"""Q4: q*, greedy policies with ties, and policy iteration on MDPs solved by hand.

The two-state MDP of ``kills_fixtures`` has a tie in state 0 (staying and going are both worth
2) that must be kept; policy iteration is run from both orders of the actions, so that it
starts once from the optimal policy and once from the worst (mutation testing).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.planning import (
    ConvergenceError,
    bellman_expectation,
    bellman_optimality,
    greedy_action,
    greedy_mask,
    greedy_policy,
    policy_from_mask,
    policy_iteration,
    q_from_v,
)
from kills_fixtures import episodic, two_state

TOL = 1e-12


@pytest.mark.parametrize("sparse", [False, True])
def test_q4_q_star_and_the_kept_tie(sparse):
    mdp = two_state(sparse=sparse)
    q = q_from_v(mdp, [2.0, 4.0])
    assert_allclose(q, [[2.0, 2.0], [4.0, 1.0]], rtol=0, atol=TOL)
    assert_allclose(bellman_optimality(mdp, [2.0, 4.0]), [2.0, 4.0], rtol=0, atol=TOL)
    assert_array_equal(greedy_policy(mdp, [2.0, 4.0]), [[True, True], [True, False]])
    # q_v for another v: q(0) = (1 + 1/2, 3/2), q(1) = (2 + 3/2, 1/2)
    assert_allclose(q_from_v(mdp, [1.0, 3.0]), [[1.5, 1.5], [3.5, 0.5]], rtol=0, atol=TOL)
    pi = [[0.25, 0.75], [1.0, 0.0]]
    assert_allclose(bellman_expectation(mdp, pi, [1.0, 3.0]), [1.5, 3.5], rtol=0, atol=TOL)


def test_q4_terminal_rows_of_q_are_zero():
    mdp = episodic(sparse=False)
    q = q_from_v(mdp, [5.0, 7.0, 0.0])
    assert_allclose(q, [[-1 + 7.0, -2 + 5.0], [-1 + 0.0, -2 + 7.0], [0.0, 0.0]], atol=TOL)


@pytest.mark.parametrize("order", [("stay", "go"), ("go", "stay")])
@pytest.mark.parametrize("sparse", [False, True])
def test_q4_policy_iteration_by_hand(order, sparse):
    """From "stay" everywhere: v = (2, 4) is already greedy (one evaluation, no residual).

    From "go" everywhere: v = 0 (the walker swaps states forever for nothing); improving gives
    "stay" everywhere, v = (2, 4), residual 4, then stable (the tie in state 0 keeps "stay").
    """
    res = policy_iteration(two_state(order=order, sparse=sparse))
    assert_allclose(res.values, [2.0, 4.0], rtol=0, atol=1e-12)
    stay = order.index("stay")
    assert res.policy[0].all() and res.policy[1, stay] and not res.policy[1, 1 - stay]
    if order[0] == "stay":
        assert res.iterations == 1
        assert res.residuals.size == 0
    else:
        assert res.iterations == 2
        assert_allclose(res.residuals, [4.0], rtol=0, atol=1e-12)
    assert res.converged is True
    assert_allclose(res.q, q_from_v(two_state(order=order), res.values), rtol=0, atol=TOL)


def test_q4_policy_iteration_gives_up_and_checks_its_arguments():
    with pytest.raises(ConvergenceError) as info:
        policy_iteration(two_state(order=("go", "stay")), max_iter=1)
    assert info.value.iterations == 1
    for bad in (0, True, 1.5):
        with pytest.raises(ValueError, match="max_iter"):
            policy_iteration(two_state(), max_iter=bad)


def test_q4_greedy_mask_tolerances_by_hand():
    q = np.array([[1.0, 1.0 - 5e-10, 0.9], [100.0, 100.0 - 5e-8, 99.0], [-3.0, -3.2, -2.9]])
    # relative tie 1e-9 * max(1, |best|): 5e-10 <= 1e-9; 5e-8 <= 1e-7 (best = 100)
    assert_array_equal(greedy_mask(q), [[1, 1, 0], [1, 1, 0], [0, 0, 1]])
    assert_array_equal(greedy_mask(q, atol=1e-10)[0], [1, 0, 0])
    assert_array_equal(greedy_mask(q, slack=0.15)[2], [1, 0, 1])  # -3 >= -2.9 - 0.15
    assert_array_equal(greedy_mask(q, slack=0.35)[2], [1, 1, 1])
    assert_array_equal(greedy_mask(q, slack=0.15)[0], [1, 1, 1])
    assert greedy_mask(np.zeros((2, 3, 4))).shape == (2, 3, 4)


def test_q4_greedy_action_and_policy_from_mask():
    mask = np.array([[False, True, True], [True, False, False], [True, True, True]])
    assert_array_equal(greedy_action(mask), [1, 0, 0])  # the first True in action order
    assert_allclose(policy_from_mask(mask), [[0, 0.5, 0.5], [1, 0, 0], [1 / 3, 1 / 3, 1 / 3]])
    for f in (greedy_action, policy_from_mask):
        with pytest.raises(ValueError, match="at least one True"):
            f([[True, False], [False, False]])
        with pytest.raises(ValueError, match="at least one True"):
            f([True, False])
