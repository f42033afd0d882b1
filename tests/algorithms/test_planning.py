"""Planning with a model (bellman.planning): Q1 recursion, Q2 linear system, Q4 optimality, Q5.

Every answer is checked by another route: explicit loops over s, a, s'; brute force over
every deterministic policy; iterative evaluation against the linear solve; Monte Carlo
rollouts; the contraction bound at every iteration; sums worked by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import FiniteMDP, improper_states
from bellman.planning import (
    ConvergenceError,
    bellman_expectation,
    bellman_optimality,
    greedy_action,
    greedy_mask,
    greedy_policy,
    iterative_policy_evaluation,
    linear_system,
    policy_evaluation,
    policy_from_mask,
    policy_iteration,
    q_from_v,
    stopping_threshold,
    value_iteration,
    value_iteration_in_place,
)

MDPS = st.from_type(FiniteMDP)
GAMMAS = st.sampled_from([0.0, 0.3, 0.5, 0.8, 0.9, 0.95])
VALUES = st.lists(st.floats(-50, 50), min_size=5, max_size=5).map(np.array)


def _policy(data, mdp):
    n = mdp.n_states * mdp.n_actions
    w = np.array(data.draw(st.lists(st.integers(1, 9), min_size=n, max_size=n)), float)
    w = w.reshape(mdp.n_states, mdp.n_actions)
    return w / w.sum(axis=1, keepdims=True)


def _swap(gamma, rewards=(1.0, 0.0)):
    """Two states swapping under the one action: v = (r0 + g r1, r1 + g r0) / (1 - g^2)."""
    return FiniteMDP(np.array([[[0.0, 1.0]], [[1.0, 0.0]]]), np.array(rewards)[:, None], gamma,
                     ("go",))  # fmt: skip


# --- Q1: the recursion ----------------------------------------------------------------------


@given(mdp=MDPS, data=st.data())
def test_q1_solved_values_satisfy_the_recursion_at_every_state(mdp, data, q_loops):
    pi = _policy(data, mdp)
    v = policy_evaluation(mdp, pi)
    assert_allclose((pi * q_loops(mdp, v)).sum(axis=1), v, rtol=1e-10, atol=1e-9)
    u = data.draw(VALUES)[: mdp.n_states]
    assert_allclose(bellman_expectation(mdp, pi, u), (pi * q_loops(mdp, u)).sum(axis=1),
                    rtol=1e-12, atol=1e-10)  # fmt: skip


def test_q1_values_equal_mean_monte_carlo_returns(rng, rollouts):
    """Each v_pi(s) is the mean return of rollouts from s.

    Within 4 standard errors plus the truncation bias; a value off by 0.1 is outside that
    bound (the check has power).
    """
    n_s, gamma, n = 4, 0.8, 10_000
    P = rng.dirichlet(np.ones(n_s), size=(n_s, 2))
    mdp = FiniteMDP(P, rng.uniform(-1, 1, size=(n_s, 2, n_s)), gamma, ("l", "r"))
    pi = rng.dirichlet(np.ones(2), size=n_s)
    v = policy_evaluation(mdp, pi)
    horizon = int(np.ceil(np.log(1e-3 * (1 - gamma)) / np.log(gamma)))
    for s in range(n_s):
        g = rollouts(mdp, pi, s, n, horizon, rng)
        bound = 4.0 * g.std(ddof=1) / np.sqrt(n) + gamma**horizon / (1 - gamma)
        assert abs(g.mean() - v[s]) <= bound
        assert abs(g.mean() - (v[s] + 0.1)) > bound


# --- Q2: the linear system ------------------------------------------------------------------


def test_q2_the_report_two_state_system_by_hand():
    """The system of the report's example, worked by hand.

    s0 -> s1 paying 2, s1 -> s0 paying -1, gamma 1/2: A = [[1, -1/2], [-1/2, 1]],
    v0 = (2 - 1/2) / (3/4) = 2, v1 = (-1 + 1) / (3/4) = 0.
    """
    A, b = linear_system(_swap(0.5, (2.0, -1.0)), [[1.0], [1.0]])
    assert_allclose(A, [[1.0, -0.5], [-0.5, 1.0]], rtol=0, atol=0)
    assert_array_equal(b, [2.0, -1.0])
    assert_allclose(policy_evaluation(_swap(0.5, (2.0, -1.0)), [[1.0], [1.0]]), [2, 0], atol=1e-15)


@given(data=st.data())
def test_q2_system_entries_and_terminal_rows(episodic_mdps, data, brute_force):
    """A = I - gamma sum_a pi P[:, a], b = sum_a pi r[:, a]; a terminal row reads v(s) = 0."""
    mdp = data.draw(episodic_mdps).with_gamma(data.draw(st.sampled_from([0.5, 0.9, 1.0])))
    pi = _policy(data, mdp)
    P = mdp.P.toarray().reshape(mdp.n_states, mdp.n_actions, -1) if mdp.is_sparse else mdp.P
    A, b = linear_system(mdp, pi)
    A = A.toarray() if sp.issparse(A) else A
    want = np.eye(mdp.n_states) - mdp.gamma * sum(
        pi[:, a, None] * P[:, a] for a in range(P.shape[1])
    )
    want[mdp.terminal] = np.eye(mdp.n_states)[mdp.terminal]
    assert_allclose(A, want, rtol=1e-12, atol=1e-15)
    assert_allclose(b, np.where(mdp.terminal, 0, (pi * mdp.expected_reward).sum(1)), atol=1e-14)
    if mdp.gamma < 1 or improper_states(mdp, pi).size == 0:
        v = policy_evaluation(mdp, pi)
        assert_array_equal(v[mdp.terminal], 0.0)
        it = iterative_policy_evaluation(mdp, pi, tol=1e-8)
        assert_allclose(it.values, v, rtol=0, atol=1e-8)
        acts = np.argmax(pi, axis=1)
        every = brute_force(mdp) if mdp.gamma < 1 or improper_states(mdp).size == 0 else None
        if every is not None:
            index = np.ravel_multi_index(acts, (mdp.n_actions,) * mdp.n_states)
            assert_allclose(policy_evaluation(mdp, np.eye(mdp.n_actions)[acts]), every[index],
                            rtol=1e-9, atol=1e-9)  # fmt: skip
    else:
        with pytest.raises(ValueError, match="^policy_evaluation: gamma = 1 needs the policy pi"):
            policy_evaluation(mdp, pi)


@given(mdp=MDPS, gamma=GAMMAS, data=st.data())
def test_q2_linear_solve_equals_iterative_evaluation_and_the_sparse_solve(mdp, gamma, data):
    mdp, pi = mdp.with_gamma(gamma), _policy(data, mdp)
    exact = policy_evaluation(mdp, pi, method="dense")
    it = iterative_policy_evaluation(mdp, pi, tol=1e-9)
    assert it.converged and it.residuals.size == it.iterations
    assert_allclose(it.values, exact, rtol=0, atol=1e-9)
    assert_allclose(policy_evaluation(mdp, pi, method="sparse"), exact, rtol=1e-10, atol=1e-10)
    # it stops at the first sweep with gamma / (1 - gamma) * residual <= tol
    rule = gamma / (1 - gamma) * it.residuals
    assert rule[-1] <= 1e-9 and np.all(rule[:-1] > 1e-9)
    assert_allclose(it.q, q_from_v(mdp, it.values), rtol=0, atol=0)


@pytest.mark.parametrize(("n", "sparse", "method", "solver"), [
    (2000, False, "auto", "dense"), (2001, False, "auto", "sparse"), (3, True, "auto", "sparse"),
    (3, False, "sparse", "sparse"), (3, True, "dense", "dense"), (3, False, "dense", "dense"),
])  # fmt: skip
def test_q2_policy_evaluation_runs_the_documented_solver(monkeypatch, n, sparse, method, solver):
    calls = []
    for mod, name in ((spla, "splu"), (scipy.linalg, "lu_factor")):
        real = getattr(mod, name)
        tag = "sparse" if name == "splu" else "dense"
        monkeypatch.setattr(
            mod, name, lambda *a, _r=real, _t=tag, **k: calls.append(_t) or _r(*a, **k)
        )
    rows = np.arange(n)
    P = sp.csr_array((np.ones(n), (rows, (rows + 1) % n)), shape=(n, n))
    mdp = FiniteMDP(P if sparse else P.toarray()[:, None, :], np.ones((n, 1)), 0.5, ("go",))
    v = policy_evaluation(mdp, np.ones((n, 1)), method=method)
    assert calls == [solver] and v.dtype == float and v.shape == (n,)
    assert_allclose(v, 2.0, rtol=0, atol=1e-12)  # 1 / (1 - 1/2) on a cycle


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_q2_an_ill_conditioned_system_is_solved_alike_or_refused_alike(method):
    """Dense and sparse solves agree near gamma = 1.

    At gamma = 1 - 1e-11 (condition number 2e11) both give the closed form; at 1 - 1e-15
    (2e15) both refuse, as ill-conditioned, not singular. 1 - gamma = 2^-34 under "stay" has
    condition number 1 and the exact answer.
    """
    g = 1 - 1e-11
    v = policy_evaluation(_swap(g), [[1.0], [1.0]], method=method)
    assert_allclose(v, np.array([1.0, g]) / (1 - g * g), rtol=1e-4)
    ill = r"^I - gamma P_pi is ill-conditioned \(not singular\) for gamma = 0.9{15}: .* 2.0e\+15"
    with pytest.raises(ValueError, match=ill):
        policy_evaluation(_swap(1 - 1e-15), [[1.0], [1.0]], method=method)
    stay = FiniteMDP(np.eye(2)[:, None, :], np.array([[1.0], [2.0]]), 1 - 2.0**-34, ("stay",))
    assert_array_equal(policy_evaluation(stay, [[1.0], [1.0]], method=method), [2.0**34, 2.0**35])


def test_q2_gamma_one_is_refused_unless_the_policy_terminates(proper):
    with pytest.raises(ValueError, match="^gamma = 1 makes I - gamma P_pi singular"):
        policy_evaluation(_swap(1.0), [[1.0], [1.0]])
    assert_allclose(policy_evaluation(proper(), [[1, 0], [0, 1], [1, 0]]), [7, 6, 0], atol=1e-12)
    P = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [0.0, 1.0]]])
    mdp = FiniteMDP(P, np.zeros((2, 2)), 1.0, ("stay", "end"), terminal=np.array([False, True]))
    for call in (policy_evaluation, iterative_policy_evaluation):
        with pytest.raises(ValueError, match=f"^{call.__name__}: gamma = 1 needs the policy pi"):
            call(mdp, [[1.0, 0.0], [1.0, 0.0]])
    none = "^iterative_policy_evaluation: gamma = 1 needs terminal .* policy reaches with probab"
    with pytest.raises(ValueError, match=none):
        iterative_policy_evaluation(_swap(1.0), [[1.0], [1.0]])


def test_q2_iterative_evaluation_at_gamma_one_stops_by_the_expected_steps(proper):
    """The episodic rule (m - 1) * residual <= tol, counted by hand.

    Under (a, b) the residual of sweep t >= 2 is 6 / 2^(t-1) and m = 3 steps, so the rule
    2 * residual <= 1e-3 is first met at t = 15 (6 / 2^14 = 3.7e-4); one-step walks (m = 1)
    are exact after one sweep.
    """
    res = iterative_policy_evaluation(proper(), [[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]], tol=1e-3)
    assert res.iterations == 15
    assert_allclose(res.residuals, [3.0] + [6 / 2 ** (t - 1) for t in range(2, 16)], rtol=1e-12)
    assert np.max(np.abs(res.values - [7.0, 6.0, 0.0])) <= 1e-3
    one = FiniteMDP(np.array([[[0.0, 1.0]], [[0.0, 1.0]]]), np.array([[3.0], [0.0]]), 1.0, ("a",),
                    terminal=np.array([False, True]))  # fmt: skip
    res = iterative_policy_evaluation(one, [[1.0], [1.0]], v0=[5.0, 0.0])
    assert res.iterations == 1
    assert_array_equal(res.values, [3.0, 0.0])


def test_q2_iterative_evaluation_gives_up_with_the_count_and_the_last_residual(two_state):
    with pytest.raises(ConvergenceError, match="^iterative_policy_evaluation did not converge in"
                                               " 3 iterations") as info:  # fmt: skip
        iterative_policy_evaluation(two_state(), [[1.0, 0.0], [1.0, 0.0]], max_iter=3)
    assert (info.value.iterations, info.value.residual, info.value.tol) == (3, 0.5, 1e-10)


# --- Q4: optimality -------------------------------------------------------------------------


@given(data=st.data())
def test_q4_q_from_v_and_the_optimality_operator_are_the_definition(data, q_loops, episodic_mdps):
    mdp = data.draw(st.one_of(MDPS, episodic_mdps))
    u, w = data.draw(VALUES)[: mdp.n_states], data.draw(VALUES)[: mdp.n_states]
    assert_allclose(q_from_v(mdp, u), q_loops(mdp, u), rtol=1e-12, atol=1e-10)
    assert_allclose(bellman_optimality(mdp, u), q_loops(mdp, u).max(axis=1), rtol=1e-12, atol=1e-10)
    gap = np.max(np.abs(bellman_optimality(mdp, u) - bellman_optimality(mdp, w)))
    assert gap <= mdp.gamma * np.max(np.abs(u - w)) * (1 + 1e-12) + 1e-10  # a contraction


@given(mdp=MDPS)
def test_q4_policy_iteration_finds_v_star_q_star_and_every_optimal_action(
    mdp, brute_force, q_loops
):
    """Policy iteration against brute force over every deterministic policy.

    v* is the componentwise maximum (attained by one policy); q* satisfies equation (2); every
    greedy policy of v* is worth v*; no optimal action is left out of the mask.
    """
    every = brute_force(mdp)
    v_star = every.max(axis=0)
    assert np.any(np.all(every >= v_star - 1e-9 * (1 + np.abs(v_star)), axis=1))
    res = policy_iteration(mdp)
    assert res.converged and res.residuals.size == res.iterations - 1
    assert_allclose(res.values, v_star, rtol=1e-9, atol=1e-8)
    q_star = q_loops(mdp, v_star)
    assert_allclose(res.q, q_star, rtol=1e-9, atol=1e-8)
    assert_allclose(q_star.max(axis=1), v_star, rtol=1e-9, atol=1e-8)
    assert np.all(res.policy[q_star >= q_star.max(axis=1, keepdims=True) - 1e-12])
    mask = greedy_policy(mdp, v_star)
    assert_array_equal(mask, greedy_mask(q_from_v(mdp, v_star)))
    for pi in (policy_from_mask(mask), np.eye(mdp.n_actions)[greedy_action(mask)]):
        assert_allclose(policy_evaluation(mdp, pi), v_star, rtol=1e-9, atol=1e-8)


def test_q4_q_star_and_the_kept_tie_by_hand(two_state):
    for order in (("stay", "go"), ("go", "stay")):
        for sparse in (False, True):
            res = policy_iteration(two_state(order=order, sparse=sparse))
            stay = order.index("stay")
            assert_allclose(res.values, [2.0, 4.0], rtol=0, atol=1e-12)
            assert_allclose(res.q[:, stay], [2, 4], atol=1e-12)
            assert_allclose(res.q[:, 1 - stay], [2, 1], atol=1e-12)
            assert res.policy[0].all() and res.policy[1, stay] and not res.policy[1, 1 - stay]
            # from "go" everywhere (v = 0) one improvement reaches "stay", a change of 4
            assert res.iterations == 1 + stay
            assert_array_equal(res.residuals, [4.0] * stay)


def test_q4_policy_iteration_keeps_a_current_action_that_ties():
    """The textbook's stopping rule keeps the current action when it is among the greedy ones.

    gamma = 1/2. State 0: a0 -> 1 (3), a1 -> 0 (2); state 1: a0 stay (0), a1 stay (2);
    state 2: a0 -> 1 (2), a1 -> 0 (2). From a0 everywhere v = (3, 0, 2); every state switches
    to a1: v = (4, 4, 4), a change of 4. Now state 0 goes back to a0 (5 > 4) while in state 2
    a0 and a1 tie at 4: a1 is kept, v = (5, 4, 4.5), a change of 1, and the policy is stable.
    Switching state 2 to the first tied action instead (a0, worth 4) costs a fourth step.
    """
    nxt = np.array([[1, 0], [1, 1], [1, 0]])
    P = np.zeros((3, 2, 3))
    P[np.arange(3)[:, None], np.arange(2), nxt] = 1.0
    res = policy_iteration(FiniteMDP(P, np.array([[3.0, 2], [0, 2], [2, 2]]), 0.5, ("a0", "a1")))
    assert res.iterations == 3
    assert_array_equal(res.residuals, [4.0, 1.0])
    assert_allclose(res.values, [5.0, 4.0, 4.5], rtol=0, atol=1e-12)


def test_q4_policy_iteration_at_gamma_one_and_when_it_gives_up(proper, two_state):
    res = policy_iteration(proper())
    assert_allclose(res.values, [7.0, 6.0, 0.0], rtol=0, atol=1e-12)
    assert_array_equal(res.policy[:2], [[True, False], [False, True]])
    with pytest.raises(ConvergenceError, match="^policy_iteration did not converge in 1 iter"):
        policy_iteration(two_state(order=("go", "stay")), max_iter=1)
    with pytest.raises(ConvergenceError) as info:
        policy_iteration(two_state(order=("go", "stay")), max_iter=1)
    assert info.value.residual == np.inf and info.value.iterations == 1
    P, R = np.zeros((3, 2, 3)), np.zeros((3, 2))  # stay or step right; staying in 2 pays 1
    for s in range(3):
        P[s, 0, s] = P[s, 1, min(s + 1, 2)] = 1.0
    R[2, 0] = 1.0
    walk = FiniteMDP(P, R, 0.5, ("stay", "right"))  # the better action spreads one state a step
    assert_array_equal(policy_iteration(walk).residuals, [1.0, 0.5])  # v(1): 0, 1; v(0): 0, 1/2
    with pytest.raises(ConvergenceError) as info:
        policy_iteration(walk, max_iter=2)
    assert (info.value.iterations, info.value.residual) == (2, 1.0)  # the last change, not inf
    with pytest.raises(ValueError, match="^policy_iteration: gamma = 1 needs every policy"):
        policy_iteration(FiniteMDP(np.ones((1, 1, 1)), np.zeros((1, 1)), 1.0, ("a",),
                                   terminal=np.array([False])))  # fmt: skip


def test_q4_greedy_mask_ties_are_relative_above_one_and_absolute_below():
    q = np.array([[1.0, 1.0 + 1e-12, 0.5], [3.0, 2.0, 3.0 - 1e-3], [-1.0, -1.0, -1.0]])
    assert_array_equal(greedy_mask(q), [[1, 1, 0], [1, 0, 0], [1, 1, 1]])
    assert_array_equal(greedy_mask(q, slack=2e-3)[1], [1, 0, 1])
    assert_array_equal(greedy_mask(q, atol=0.0)[0], [0, 1, 0])
    # 1e-9 * max(1, |best|): 5e-4 <= 1e-3 at 1e6, 5e-10 <= 1e-9 below 1, 2e-9 is not
    assert_array_equal(greedy_mask([[1e6, 1e6 - 5e-4, 1e6 - 5e-3]]), [[1, 1, 0]])
    assert_array_equal(greedy_mask([0.5, 0.5 - 5e-10, 0.5 - 2e-9]), [1, 1, 0])
    assert greedy_mask(np.zeros((2, 3, 4))).shape == (2, 3, 4)
    mask = np.array([[False, True, True], [True, False, True], [False, False, True]])
    assert_array_equal(greedy_action(mask), [1, 0, 2])
    assert_array_equal(policy_from_mask(mask), [[0, 0.5, 0.5], [0.5, 0, 0.5], [0, 0, 1]])


# --- Q5: value iteration --------------------------------------------------------------------


@given(mdp=MDPS, gamma=GAMMAS, v0=VALUES)
def test_q5_error_bound_holds_at_every_iteration(mdp, gamma, v0):
    """Q5's bound ||V_t - V*|| <= gamma^t ||V_0 - V*||, and the a-posteriori one.

    The a-posteriori bound ||V_t - V*|| <= gamma / (1 - gamma) ||V_t - V_{t-1}|| is the one
    behind the stopping rule.
    """
    mdp = mdp.with_gamma(gamma)
    v_star = policy_iteration(mdp).values
    res = value_iteration(mdp, tol=1e-9, v0=v0[: mdp.n_states], record_history=True)
    assert_array_equal(res.history[0], v0[: mdp.n_states])
    errors = np.max(np.abs(res.history - v_star), axis=1)
    assert np.all(errors <= gamma ** np.arange(errors.size) * errors[0] + 1e-9)
    steps = np.max(np.abs(np.diff(res.history, axis=0)), axis=1)
    assert_array_equal(steps, res.residuals)
    assert np.all(errors[1:] <= gamma / (1 - gamma) * steps + 1e-9)


@pytest.mark.parametrize("tol", [1e-1, 1e-10])
@given(mdp=MDPS, gamma=st.sampled_from([0.5, 0.9, 0.95]))
def test_q5_value_iteration_meets_its_tolerance_and_keeps_every_optimal_action(tol, mdp, gamma):
    mdp = mdp.with_gamma(gamma)
    exact = policy_iteration(mdp)
    res = value_iteration(mdp, tol=tol)
    assert res.converged and res.history is None and res.iterations == res.residuals.size
    assert np.max(np.abs(res.values - exact.values)) <= tol + 1e-11
    rule = gamma / (1 - gamma) * res.residuals
    assert rule[-1] <= tol and np.all(rule[:-1] > tol)
    q = exact.q
    assert np.all(res.policy[q >= q.max(axis=1, keepdims=True) - 1e-12])


@pytest.mark.parametrize("solver", [value_iteration, value_iteration_in_place])
def test_q5_value_iteration_keeps_actions_within_twice_gamma_tol_of_the_best(solver):
    # both actions loop on the one state, so their q differ by the reward gap d whatever v is;
    # q is within gamma tol of q*, so two optimal actions can look 2 gamma tol apart (= 1e-3)
    for d, kept in ((0.9e-3, True), (1.1e-3, False)):
        mdp = FiniteMDP(np.ones((1, 2, 1)), np.array([[1.0, 1.0 - d]]), 0.5, ("a", "b"))
        assert solver(mdp, tol=1e-3).policy.tolist() == [[True, kept]]


@given(data=st.data())
def test_q5_value_iteration_at_gamma_one_meets_its_tolerance(episodic_mdps, data, brute_force):
    mdp = data.draw(episodic_mdps)
    if improper_states(mdp).size:
        with pytest.raises(ValueError, match="^value_iteration: gamma = 1 needs every policy"):
            value_iteration(mdp)
        return
    res = value_iteration(mdp, tol=1e-6)
    assert np.max(np.abs(res.values - brute_force(mdp).max(axis=0))) <= 1e-6


def test_q5_every_iterate_and_residual_by_hand(two_state):
    """Value iteration on the two-state model, sweep by sweep.

    V_t = (2 - 2^(1-t), 4 - 2^(2-t)), residual 4 / 2^t; the rule residual <= tol (gamma = 1/2)
    first holds at 4 / 2^t <= 1e-3, t = 12; a residual equal to the threshold stops.
    """
    res = value_iteration(two_state(), tol=1e-3, record_history=True)
    t = np.arange(13)
    assert_allclose(res.history, np.stack([2 - 2.0 ** (1 - t), 4 - 2.0 ** (2 - t)], 1), atol=1e-15)
    assert_array_equal(res.residuals, 4 / 2.0 ** t[1:])
    assert res.iterations == 12
    assert value_iteration(two_state(), tol=4 / 2**10).iterations == 10
    res = value_iteration(two_state(), tol=1e-3, v0=[2.0, 4.0])
    assert res.iterations == 1 and res.residuals[0] == 0.0
    gave_up = "^value_iteration did not converge in 3 iterations: last sup-norm residual 5.000e-01"
    with pytest.raises(ConvergenceError, match=gave_up) as info:
        value_iteration(two_state(), max_iter=3)
    assert (info.value.iterations, info.value.residual, info.value.tol) == (3, 0.5, 1e-10)
    # the residual that guarantees tol: tol (1 - gamma) / gamma; gamma 0 is exact, 1 has none
    thresholds = [stopping_threshold(g, 0.5) for g in (0.0, 0.5, 0.75, 1.0)]
    assert thresholds == [np.inf, 0.5, 1 / 6, 0.5]
    # in place, the same residuals here (staying is greedy in both states whatever the order)
    assert value_iteration_in_place(two_state(), tol=4 / 2**10).iterations == 10
    with pytest.raises(ConvergenceError, match="^value_iteration_in_place did not converge in 3"):
        value_iteration_in_place(two_state(), max_iter=3)
    zero = value_iteration(two_state(gamma=0.0), tol=1e-300)
    assert zero.iterations == 1
    assert_array_equal(zero.values, [1.0, 2.0])


def test_q5_value_iteration_at_gamma_one_stops_at_the_hand_counted_sweep(proper):
    """The weighted-norm rule at gamma = 1, counted by hand.

    With xi = (3, 2) the rule is 3 * 2 * max |diff| / xi <= tol; the weighted change of sweep
    t is 4 / 2^t (state 0), so tol = 1e-3 stops at 2^t >= 24000, t = 15.
    """
    res = value_iteration(proper(sparse=True), tol=1e-3)
    assert res.iterations == 15
    assert np.max(np.abs(res.values - [7.0, 6.0, 0.0])) <= 1e-3
    res = value_iteration(proper(), tol=1e-3, v0=[0.0, 0.0, 9.0])  # a terminal start is reset
    assert res.values[2] == 0 and np.max(np.abs(res.values - [7.0, 6.0, 0.0])) <= 1e-3


@pytest.mark.parametrize("tol", [1e-1, 1e-3, 1e-6])
def test_q5_a_loose_tolerance_still_keeps_every_tied_action(tol):
    """A mask within 2 gamma tol of the best keeps the tie whatever the tolerance.

    State 0 goes to state 1 or 2, self-loops paying 1 (v* = 10 at gamma 0.9): from V_0 =
    (0, 0, 5) the iterates of 1 and 2 differ by 0.9^t 5, yet both actions are kept.
    """
    P = np.zeros((3, 2, 3))
    P[0, 0, 1] = P[0, 1, 2] = P[1, :, 1] = P[2, :, 2] = 1.0
    mdp = FiniteMDP(P, np.array([[0.0, 0], [1, 1], [1, 1]]), 0.9, ("to1", "to2"))
    res = value_iteration(mdp, tol=tol, v0=np.array([0.0, 0.0, 5.0]))
    assert res.q[0, 1] - res.q[0, 0] > 1e-9
    assert res.policy.all()
    assert_allclose(res.values, [9.0, 10.0, 10.0], rtol=0, atol=tol)


M = FiniteMDP(np.ones((2, 1, 2)) / 2, np.zeros((2, 1)), 0.5, ("a",))
REFUSED = [
    (lambda: q_from_v("mdp", [0, 0]), "^mdp must be a FiniteMDP, got 'mdp'"),
    (lambda: q_from_v(M, [0.0]), r"^v must have shape \(S,\) = \(2,\), got \(1,\)"),
    (lambda: q_from_v(M, [0.0, np.inf]), "^v contains NaN or infinite values"),
    (lambda: bellman_expectation(M, [[0.5], [1]], [0, 0]), r"^pi\[s, :\] rows must sum to 1"),
    (lambda: value_iteration(M, v0=[0.0]), r"^v0 must have shape \(S,\) = \(2,\)"),
    (lambda: value_iteration(M, tol=0.0), "^tol must be a positive number, got 0.0"),
    (lambda: value_iteration(M, tol="small"), "^tol must be a positive number, got 'small'"),
    (lambda: value_iteration(M, tol=np.inf), "^tol must be a positive number"),
    (lambda: value_iteration(M, max_iter=0), "^max_iter must be a positive integer, got 0"),
    (lambda: value_iteration(M, max_iter=2.5), "^max_iter must be a positive integer, got 2.5"),
    (lambda: value_iteration(M, record_history=1), "^record_history must be True or False"),
    (
        lambda: value_iteration(M.with_gamma(1.0)),
        "^value_iteration needs gamma < 1 on a continuing MDP",
    ),
    (lambda: value_iteration(None), "^mdp must be a FiniteMDP"),
    (lambda: iterative_policy_evaluation(M, [[1], [1]], tol=-1), "^tol must be a positive number"),
    (lambda: iterative_policy_evaluation(M, [[1], [1]], v0=[1, 2, 3]), "^v0 must have shape"),
    (lambda: policy_iteration(M, max_iter=True), "^max_iter must be a positive integer"),
    (lambda: policy_iteration(M, method="lu"), "^method must be one of 'auto', 'dense', 'sparse'"),
    (
        lambda: policy_evaluation(M, [[1], [1]], method="lu"),
        "^method must be one of 'auto', 'dense'",
    ),
    (lambda: policy_evaluation([M], [[1], [1]]), "^mdp must be a FiniteMDP"),
    (lambda: greedy_policy(M, [0, 0], atol=-1.0), r"^atol must be a finite number in \[0, inf\)"),
    (lambda: greedy_mask([[1.0]], atol=-1.0), r"^atol must be a finite number in \[0, inf\)"),
    (lambda: greedy_mask([]), r"^q must have an action axis of length >= 1, got shape \(0,\)"),
    (lambda: greedy_mask(3.0), r"^q must have an action axis of length >= 1, got shape \(\)"),
    (lambda: greedy_mask([[1.0]], slack=-1), "^slack must be a finite number"),
    (lambda: greedy_mask([["a"]]), "^q must be an array of finite numbers"),
    (lambda: greedy_action([[0, 1]]), r"^mask must be an \(S, A\) boolean array, got dtype int64"),
    (lambda: greedy_action("ab"), r"^mask must be an \(S, A\) boolean array .*, got 'ab'"),
    (lambda: greedy_action(None), "^mask must be an"),
    (lambda: policy_from_mask([[False, False]]), r"^mask must be \(S, A\) with at least one True"),
    (lambda: policy_from_mask([True]), r"^mask must be \(S, A\) with at least one True per row"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_q5_bad_arguments_to_the_planners_are_refused_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()
