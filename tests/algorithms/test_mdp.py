"""The finite MDP (bellman.mdp): storage, the chain a policy induces, and termination."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman.mdp import (
    FiniteMDP,
    P_pi,
    check_distribution_rows,
    check_gamma,
    check_policy,
    deterministic_policy,
    expected_steps,
    improper_states,
    max_expected_steps,
    policy_from_probabilities,
    r_pi,
    require_termination,
    uniform_policy,
)


def _sparse(mdp):
    n_s, n_a = mdp.n_states, mdp.n_actions
    P = sp.csr_array(np.asarray(mdp.P).reshape(n_s * n_a, n_s))
    return FiniteMDP(P, mdp.expected_reward, mdp.gamma, mdp.action_names, terminal=mdp.terminal)


def _policy(data, mdp):
    w = np.array(data.draw(st.lists(st.integers(0, 3), min_size=mdp.n_states * mdp.n_actions,
                                    max_size=mdp.n_states * mdp.n_actions)), float)  # fmt: skip
    w = w.reshape(mdp.n_states, mdp.n_actions)
    w[w.sum(axis=1) == 0, 0] = 1.0
    return w / w.sum(axis=1, keepdims=True)


@given(mdp=st.from_type(FiniteMDP), data=st.data())
def test_q2_the_chain_of_a_policy_is_the_mixture_of_its_actions(mdp, data):
    """P_pi[s] = sum_a pi(a|s) P[s, a], r_pi[s] = sum_a pi(a|s) sum_s' P R; sparse = dense."""
    pi = _policy(data, mdp)
    r = np.einsum("sat,sat->sa", mdp.P, mdp.R)
    assert_allclose(mdp.expected_reward, r, rtol=1e-12, atol=1e-12)
    loops = sum(pi[:, a, None] * mdp.P[:, a] for a in range(mdp.n_actions))
    assert_allclose(P_pi(mdp, pi), loops, rtol=1e-12, atol=1e-15)
    assert_allclose(P_pi(mdp, pi).sum(axis=1), 1.0, rtol=0, atol=1e-12)
    assert_allclose(r_pi(mdp, pi), (pi * r).sum(axis=1), rtol=1e-12, atol=1e-12)
    sparse = _sparse(mdp)
    assert sparse.is_sparse and not mdp.is_sparse
    assert (sparse.n_states, sparse.n_actions) == (mdp.n_states, mdp.n_actions)
    assert sp.issparse(P_pi(sparse, pi))
    assert_allclose(P_pi(sparse, pi).toarray(), P_pi(mdp, pi), rtol=1e-12, atol=1e-15)
    assert_allclose(r_pi(sparse, pi), r_pi(mdp, pi), rtol=1e-12, atol=1e-12)
    assert_array_equal(mdp.transition_matrix().toarray(), mdp.P.reshape(-1, mdp.n_states))
    assert sparse.transition_matrix() is sparse.P
    acts = np.arange(mdp.n_states) % mdp.n_actions
    one_hot = deterministic_policy(mdp, acts)
    assert_array_equal(one_hot, np.eye(mdp.n_actions)[acts])
    assert_array_equal(P_pi(mdp, one_hot), mdp.P[np.arange(mdp.n_states), acts])
    assert_allclose(uniform_policy(mdp), 1.0 / mdp.n_actions, rtol=0, atol=0)
    assert_array_equal(mdp.nonterminal, True)


def test_q2_the_homework_policy_by_action_name(two_state):
    mdp = two_state()
    assert_array_equal(
        policy_from_probabilities(mdp, {"go": 0.25, "stay": 0.75}), [[0.75, 0.25]] * 2
    )
    assert_array_equal(policy_from_probabilities(mdp, {"go": 1}), [[0.0, 1.0]] * 2)
    assert mdp.action_index("go") == 1
    assert_array_equal(check_policy(mdp, [[1, 0], [0, 1]]), np.eye(2))
    assert check_policy(mdp, [[1, 0], [0, 1]]).dtype == float


@pytest.mark.parametrize("sparse", [False, True])
def test_the_model_is_a_frozen_copy_of_what_was_given(sparse):
    """Editing the caller's arrays (a sparse P's data and indices too) never changes the model."""
    dense = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [1.0, 0.0]]])
    P = sp.csr_array(dense.reshape(4, 2)) if sparse else dense.copy()
    R, term = np.array([[1.0, 0.0], [2.0, 0.0]]), np.array([False, False])
    mdp = FiniteMDP(P, R, 0.5, ["stay", "go"], ["x", "y"], terminal=term)
    if sparse:
        assert P.data.flags.writeable and P.indices.flags.writeable  # still the caller's
        P.data[:] = 0.5
        P.indices[:] = 0
        parts = (mdp.P.data, mdp.P.indices, mdp.P.indptr)
    else:
        P[:] = 0.5
        parts = (mdp.P,)
    R[:], term[:] = 9.0, True
    stored = mdp.P.toarray().reshape(2, 2, 2) if sparse else mdp.P
    assert_array_equal(stored, dense)
    assert_array_equal(mdp.R, [[1.0, 0.0], [2.0, 0.0]])
    assert_array_equal(mdp.terminal, [False, False])
    for part in (*parts, mdp.R, mdp.terminal, mdp.expected_reward):
        with pytest.raises(ValueError, match="read-only"):
            part[0] = 1
    assert (mdp.action_names, mdp.state_names) == (("stay", "go"), ("x", "y"))
    assert type(mdp.gamma) is float
    other = mdp.with_gamma(0.25)
    assert other.gamma == 0.25 and other.state_names == ("x", "y") and other.is_sparse is sparse
    assert_array_equal(other.expected_reward, mdp.expected_reward)


def test_a_sparse_model_of_one_state_and_a_stored_zero():
    one = FiniteMDP(sp.csr_array(np.ones((2, 1), int)), np.array([[1.0, 2.0]]), 0.5, ("a", "b"))
    assert one.P.dtype == float  # integer probabilities are stored as floats
    assert (one.n_states, one.n_actions) == (1, 2) and one.state_names is None
    # 0 --b--> 0 surely; the stored zero towards the terminal state 1 is no transition
    rows, cols = np.array([0, 1, 1, 2, 3]), np.array([1, 0, 1, 1, 1])
    P = sp.csr_array((np.array([1.0, 1.0, 0.0, 1.0, 1.0]), (rows, cols)), shape=(4, 2))
    mdp = FiniteMDP(P, np.zeros((2, 2)), 1.0, ("a", "b"), terminal=np.array([False, True]))
    assert mdp.P.nnz == 5
    assert_array_equal(improper_states(mdp), [0])
    assert_array_equal(improper_states(mdp, [[0.5, 0.5], [1.0, 0.0]]), [])
    assert mdp.P.nnz == 5  # the support is computed on a copy


@pytest.mark.parametrize("leak", [1e-6, 1e-8, 5e-9])
@pytest.mark.parametrize("sparse", [False, True])
def test_a_terminal_state_must_be_absorbing_within_1e_9(leak, sparse):
    def model(eps):
        P = np.array([[[1.0, 0.0]], [[eps, 1.0 - eps]]])
        P = sp.csr_array(P.reshape(2, 2)) if sparse else P
        return FiniteMDP(P, np.zeros((2, 1)), 0.5, ("a",), terminal=np.array([False, True]))

    with pytest.raises(ValueError, match="^terminal state 1 must be absorbing under every action"):
        model(leak)
    assert model(5e-10).terminal[1]


def test_q2_improper_states_of_a_policy_and_of_every_policy_by_hand(proper):
    """A ladder 0 -> 1 -> 2 -> 3 (terminal) where action b in 0 loops with probability 1/2."""
    P = np.zeros((4, 2, 4))
    P[0, 0, 1], P[0, 1] = 1.0, [0.5, 0.0, 0.0, 0.5]
    P[1, :, 2] = P[2, :, 3] = P[3, :, 3] = 1.0
    term = np.array([False, False, False, True])
    ladder = FiniteMDP(P, np.zeros((4, 2)), 1.0, ("a", "b"), terminal=term)
    assert_array_equal(improper_states(ladder), [])  # the loop is left with probability 1
    P[0, 1] = [1.0, 0.0, 0.0, 0.0]
    looping = FiniteMDP(P, np.zeros((4, 2)), 1.0, ("a", "b"), terminal=term)
    assert_array_equal(improper_states(looping), [0])
    assert_array_equal(improper_states(looping, deterministic_policy(looping, [1, 0, 0, 0])), [0])
    assert_array_equal(improper_states(looping, uniform_policy(looping)), [])
    # 1 may stay forever (b), so 0, which can only go to 1, is improper too: found in two rounds
    P[1, 1] = [0.0, 1.0, 0.0, 0.0]
    P[0, 1] = [0.0, 1.0, 0.0, 0.0]
    chain = FiniteMDP(P, np.zeros((4, 2)), 1.0, ("a", "b"), terminal=term)
    assert_array_equal(improper_states(chain), [0, 1])
    swap = FiniteMDP(np.array([[[0.0, 1.0]], [[1.0, 0.0]]]), np.zeros((2, 1)), 1.0, ("go",))
    assert_array_equal(improper_states(swap), [0, 1])
    assert_array_equal(improper_states(swap, [[1.0], [1.0]]), [0, 1])
    assert_array_equal(
        expected_steps(proper(), deterministic_policy(proper(), [0, 1, 0])), [3, 2, 0]
    )


@given(data=st.data())
def test_q2_improper_states_are_those_some_policy_never_ends(episodic_mdps, data, reaches_terminal):
    """Brute force over deterministic policies, by transitive closure of each policy's chain.

    Without a policy: the union over deterministic policies of the states with no path to a
    terminal state; with one: the states of its own chain with no such path.
    """
    mdp = data.draw(episodic_mdps)
    pi = _policy(data, mdp)
    union = np.zeros(mdp.n_states, bool)
    for acts in np.ndindex(*(mdp.n_actions,) * mdp.n_states):
        Ppi = P_pi(mdp, deterministic_policy(mdp, np.array(acts, dtype=int)))
        union |= ~reaches_terminal(Ppi.toarray() if sp.issparse(Ppi) else Ppi, mdp.terminal)
    assert_array_equal(improper_states(mdp), np.flatnonzero(union))
    Ppi = P_pi(mdp, pi)
    bad = ~reaches_terminal(Ppi.toarray() if sp.issparse(Ppi) else Ppi, mdp.terminal)
    assert_array_equal(improper_states(mdp, pi), np.flatnonzero(bad))


@given(data=st.data())
def test_q2_expected_steps_are_the_neumann_series_and_xi_their_maximum(episodic_mdps, data):
    """Expected steps m = sum_k Q^k 1 over the non-terminal block; xi is their maximum."""
    mdp = data.draw(episodic_mdps)
    pi = _policy(data, mdp)
    if improper_states(mdp, pi).size:
        with pytest.raises(ValueError, match="^expected_steps: gamma = 1 needs the policy pi"):
            expected_steps(mdp, pi)
        return
    Ppi = P_pi(mdp, pi)
    Q = (Ppi.toarray() if sp.issparse(Ppi) else Ppi) * mdp.nonterminal[None, :]
    Q[mdp.terminal] = 0.0
    S, Qn = np.eye(mdp.n_states), Q  # S = sum_{k < n} Q^k, doubled: S_2n = S_n + Q^n S_n
    for _ in range(60):
        S, Qn = S + Qn @ S, Qn @ Qn
    m = S @ mdp.nonterminal
    assert_allclose(expected_steps(mdp, pi), m, rtol=1e-6, atol=1e-9)
    if improper_states(mdp).size == 0 and mdp.n_actions**mdp.n_states <= 81:  # every policy
        best = np.zeros(mdp.n_states)
        for acts in np.ndindex(*(mdp.n_actions,) * mdp.n_states):
            best = np.maximum(best, expected_steps(mdp, deterministic_policy(mdp, list(acts))))
        assert_allclose(max_expected_steps(mdp), best, rtol=1e-9, atol=1e-9)


def test_q2_xi_of_the_hand_solved_model(proper, monkeypatch):
    calls = []
    real = spla.spsolve
    monkeypatch.setattr(spla, "spsolve", lambda A, b: calls.append(A.shape) or real(A, b))
    for sparse in (False, True):
        assert_allclose(max_expected_steps(proper(sparse=sparse)), [3.0, 2.0, 0.0], atol=1e-12)
    assert set(calls) == {(2, 2)}  # a sparse model is solved sparse, on its non-terminal block
    # a gain of 1.5e-9 steps is above the cut-off 1e-9 * max(1, best): b in 0 loops with p
    p = 1.5e-9
    P = np.array([[[0.0, 1.0], [p, 1 - p]], [[0.0, 1.0], [0.0, 1.0]]])
    one = FiniteMDP(P, np.zeros((2, 2)), 1.0, ("a", "b"), terminal=np.array([False, True]))
    assert_allclose(max_expected_steps(one), [1 / (1 - p), 0.0], rtol=0, atol=1e-15)
    # the first improvement (b in 1 gains 1 step over a) is above the 1e-9 relative cut-off
    assert_allclose(max_expected_steps(proper(), max_iter=2), [3.0, 2.0, 0.0], atol=1e-12)


def test_q2_termination_is_required_at_gamma_one_only(proper):
    P = np.zeros((3, 1, 3))
    P[0, 0, 0] = P[1, 0, 2] = P[2, 0, 2] = 1.0
    mdp = FiniteMDP(P, np.zeros((3, 1)), 1.0, ("a",), ("top", "mid", "end"),
                    terminal=np.array([False, False, True]))  # fmt: skip
    with pytest.raises(ValueError, match=r"^me: gamma = 1 needs every policy .* state 0 \(top\)"
                                         r" some policy never does \(1 such states\)"):  # fmt: skip
        require_termination(mdp, caller="me")
    with pytest.raises(ValueError, match=r"^gamma = 1 needs the policy pi .* from state 0 \(top\)"
                                         r" it never does .* I - P_pi is singular"):  # fmt: skip
        require_termination(mdp, [[1.0]] * 3)
    assert require_termination(mdp.with_gamma(0.99)) is None
    assert require_termination(proper(), [[1.0, 0.0]] * 3) is None
    unnamed = FiniteMDP(P, np.zeros((3, 1)), 1.0, ("a",), terminal=mdp.terminal)
    with pytest.raises(ValueError, match=r"^gamma = 1 needs every policy .* from state 0 some"):
        require_termination(unnamed)


def test_check_distribution_rows_names_the_first_bad_row():
    check_distribution_rows(np.array([[0.5, 0.5 + 5e-10]]), "M")  # within PROB_ATOL = 1e-9
    with pytest.raises(ValueError, match=r"^M must be non-negative, got .*-0\.25.* \(1, 0\)"):
        check_distribution_rows(np.array([[1.0, 0.0], [-0.25, 1.25]]), "M")
    with pytest.raises(ValueError, match=r"^M rows must sum to 1, but the row at index \(1,\)"):
        check_distribution_rows(np.array([[0.5, 0.5], [0.5, 0.5 + 5e-9]]), "M")
    with pytest.raises(ValueError, match="^M contains NaN or infinite entries"):
        check_distribution_rows(np.array([[np.inf, 0.0]]), "M")


def test_check_gamma_admits_the_closed_or_half_open_unit_interval():
    assert check_gamma(1) == 1.0 and type(check_gamma(np.float32(0.5))) is float
    assert check_gamma(0.999, allow_one=False) == 0.999 and check_gamma(0, allow_one=False) == 0
    with pytest.raises(ValueError, match=r"^gamma must be a number in \[0, 1\), got 1.0"):
        check_gamma(1.0, allow_one=False)
    with pytest.raises(ValueError, match=r"^g must be a number in \[0, 1\], got 'x' \(str\)"):
        check_gamma("x", name="g")


P2 = np.array([[[0.0, 1.0]], [[1.0, 0.0]]])
R2 = np.zeros((2, 1))
SP = sp.csr_array(P2.reshape(2, 2))
S22 = sp.csr_array([[1, 0], [0.5, 0.25], [1, 0], [0, 1]])  # S = A = 2, P[0, 1] sums to 3/4


def _m(P=P2, R=R2, gamma=0.5, actions=("go",), **kw):
    return FiniteMDP(P, R, gamma, actions, **kw)


def _mp(*args):
    return policy_from_probabilities(_m(), *args)


def _det(*args):
    return deterministic_policy(_m(), *args)


NOT_SUMMING = r"^P\[s, a, :\] must sum to 1, but P\[0, 1, :\] sums to"
REFUSED = [
    (lambda: _m(gamma=1.5), r"^gamma must be a number in \[0, 1\], got 1.5"),
    (lambda: _m(gamma=True), r"^gamma must be a number in \[0, 1\], got True"),
    (lambda: _m(P=np.zeros((2, 2))), r"^P must have shape \(S, A, S\) with S, A >= 1, got \(2, 2"),
    (lambda: _m(P=np.zeros((2, 0, 2))), r"^P must have shape \(S, A, S\) with S, A >= 1"),
    (lambda: _m(P=np.zeros((0, 1, 0))), r"^P must have shape \(S, A, S\)"),
    (lambda: _m(P=np.full((2, 1, 2), 0.25)), r"^P\[s, a, :\] rows must sum to 1, but the row at"),
    (lambda: _m(P=P2 * [[-1, 2]]), r"^P\[s, a, :\] must be non-negative"),
    (lambda: _m(P=np.where(P2 > 0, np.nan, 0)), "^P must not contain NaN"),
    (lambda: _m(P=[["a"]]), "^P must be an array of numbers"),
    (lambda: _m(P=SP.astype(bool)), "^P must be a sparse matrix of numbers"),
    (
        lambda: _m(P=sp.csr_array(np.ones((3, 2)))),
        r"^a sparse P must have shape \(S\*A, S\), got \(3",
    ),
    (lambda: _m(P=sp.csr_array((2, 0))), r"^a sparse P must have shape \(S\*A, S\), got \(2, 0"),
    (lambda: _m(P=S22, actions=("a", "b"), R=np.zeros((2, 2))), NOT_SUMMING),
    (lambda: _m(P=sp.csr_array([[1.5, -0.5], [1, 0]])), "^P contains negative, NaN or infinite"),
    (lambda: _m(P=sp.csr_array([[np.inf, 0], [1, 0]])), "^P contains negative, NaN or infinite"),
    (lambda: _m(P=SP, R=np.zeros((2, 1, 2))), r"^with a sparse P, R must be the \(S, A\) expected"),
    (lambda: _m(R=np.zeros((2, 2))), r"^R must have shape \(S, A\) = \(2, 1\) or \(S, A, S\) ="),
    (lambda: _m(R=[[np.inf], [0]]), "^R contains NaN or infinite entries"),
    (lambda: _m(R=[[np.nan], [0]]), "^R must not contain NaN"),
    (lambda: _m(actions=("a", "b")), r"^action_names must be 1 distinct names, got \('a', 'b'\)"),
    (lambda: _m(P=np.ones((1, 2, 1)), R=[[0, 0]], actions="ab"), "^action_names .* got 'ab'"),
    (lambda: _m(P=np.ones((1, 2, 1)), R=[[0, 0]], actions=("a", "a")), "^action_names must be 2 d"),
    (lambda: _m(actions=(1,)), r"^action_names\[0\] must be a string, got 1"),
    (lambda: _m(state_names=("x",)), "^state_names must be 2 distinct names"),
    (lambda: _m(state_names=("x", "x")), "^state_names must be 2 distinct names"),
    (lambda: _m(state_names=5), "^state_names must be a sequence of 2 distinct strings"),
    (lambda: _m(terminal=[0, 1]), r"^terminal must be a boolean mask of shape \(2,\), got int64"),
    (lambda: _m(terminal=[True]), r"^terminal must be a boolean mask of shape \(2,\), got bool"),
    (lambda: _m(terminal="ab"), r"^terminal must be a boolean mask of shape \(2,\), got 'ab'"),
    (lambda: _m(terminal=[False, True]), "^terminal state 1 must be absorbing under every action"),
    (lambda: _m(P=SP, terminal=[False, True]), "^terminal state 1 must be absorbing under every"),
    (lambda: _m().action_index("jump"), r"^unknown action 'jump'; known actions are \['go'\]"),
    (lambda: check_policy("mdp", [[1.0]]), "^mdp must be a FiniteMDP, got 'mdp'"),
    (lambda: check_policy(_m(), np.ones((2, 2))), r"^policy must have shape \(S, A\) = \(2, 1\)"),
    (lambda: check_policy(_m(), [[0.5], [1.0]]), r"^pi\[s, :\] rows must sum to 1, but the row"),
    (lambda: r_pi(_m(), [[-1.0], [1.0]]), r"^pi\[s, :\] must be non-negative"),
    (lambda: check_policy(_m(), "pi"), "^pi must be an array of numbers"),
    (lambda: uniform_policy(None), "^mdp must be a FiniteMDP, got None"),
    (lambda: policy_from_probabilities(None, {}), "^mdp must be a FiniteMDP"),
    (lambda: _mp([("go", 1.0)]), r"^probs must be a dict from action name .*, got \[\("),
    (lambda: _mp({1: 1.0}), "^probs key must be an action name"),
    (lambda: _mp({"go": 1.5}), r"^probs\['go'\] must be a finite number in \[0, 1\]"),
    (lambda: _mp({"up": 1.0}), "^unknown action 'up'"),
    (lambda: _mp({"go": 0.5}), "^the action probabilities rows must sum to 1"),
    (lambda: deterministic_policy(None, [0]), "^mdp must be a FiniteMDP"),
    (lambda: _det("00"), "^actions must be 2 integers, got '00'"),
    (lambda: _det([0, 0, 0]), r"^actions must be 2 integers, got int64 \(3,\)"),
    (lambda: _det([0.0, 0.0]), r"^actions must be 2 integers, got float64 \(2,\)"),
    (lambda: _det([0, 1]), r"^actions must lie in \[0, 1\), got "),
    (lambda: _det([-1, 0]), r"^actions must lie in \[0, 1\)"),
    (lambda: improper_states([1]), "^mdp must be a FiniteMDP"),
    (lambda: require_termination([1]), "^mdp must be a FiniteMDP"),
    (lambda: expected_steps([1], None), "^mdp must be a FiniteMDP"),
    (lambda: max_expected_steps([1]), "^mdp must be a FiniteMDP"),
    (lambda: max_expected_steps(_m(), max_iter=0), "^max_iter must be an integer >= 1, got 0"),
    (lambda: max_expected_steps(_m()), "^max_expected_steps: gamma = 1 needs every policy"),
    (lambda: expected_steps(_m(), [[1.0], [1.0]]), "^expected_steps: gamma = 1 needs the policy"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_q2_bad_models_and_policies_are_refused_naming_the_parameter(call, match):
    with pytest.raises(ValueError, match=match):
        call()
