"""Shared fixtures of the algorithms tests: random finite MDPs, hand-solved models, oracles.

Random models come as hypothesis strategies: ``st.from_type(FiniteMDP)`` draws a dense
continuing MDP (registered below), and the ``episodic_mdps`` fixture returns a strategy of
models with absorbing terminal states at ``gamma = 1``. The oracles are slow and obvious
(explicit loops, brute force over every deterministic policy) and share no code with the
package.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import strategies as st

from bellman.mdp import FiniteMDP


def _weights(draw, shape, high):
    """``shape`` nonnegative integer weights; a row of zeros gets one certain successor."""
    n = int(np.prod(shape))
    w = np.array(draw(st.lists(st.integers(0, high), min_size=n, max_size=n)), float)
    w = w.reshape(shape)
    succ = draw(st.lists(st.integers(0, shape[-1] - 1), min_size=n // shape[-1],
                         max_size=n // shape[-1]))  # fmt: skip
    empty = w.sum(axis=-1) == 0
    w.reshape(-1, shape[-1])[empty.ravel(), np.array(succ)[empty.ravel()]] = 1.0
    return w / w.sum(axis=-1, keepdims=True)


@st.composite
def _finite_mdps(draw, max_states=5, max_actions=3, high=9):
    """A dense continuing MDP, S <= 5 and A <= 3.

    Rows of P on the simplex (some zeros), R[s, a, s'] in [-10, 10] on a grid of 0.1, gamma in
    {0, 0.05, ..., 0.95}.
    """
    n_s, n_a = draw(st.integers(1, max_states)), draw(st.integers(1, max_actions))
    P = _weights(draw, (n_s, n_a, n_s), high)
    size = n_s * n_a * n_s
    R = np.array(draw(st.lists(st.integers(-100, 100), min_size=size, max_size=size)), float)
    gamma = draw(st.integers(0, 19)) / 20.0
    return FiniteMDP(P, R.reshape(n_s, n_a, n_s) / 10.0, gamma, tuple(f"a{i}" for i in range(n_a)))


st.register_type_strategy(FiniteMDP, _finite_mdps())


@st.composite
def _episodic(draw, max_states=5, max_actions=3):
    """A model at gamma = 1 whose last ``k >= 1`` states are absorbing terminal states.

    Weights in {0, 1} leave many transitions out, so improper policies are common.
    """
    n_s, n_a = draw(st.integers(2, max_states)), draw(st.integers(1, max_actions))
    k = draw(st.integers(1, n_s - 1))
    P = _weights(draw, (n_s, n_a, n_s), 1)
    P[n_s - k :] = 0.0
    P[np.arange(n_s - k, n_s), :, np.arange(n_s - k, n_s)] = 1.0
    R = np.array(draw(st.lists(st.integers(-9, 9), min_size=n_s * n_a, max_size=n_s * n_a)))
    R = R.reshape(n_s, n_a).astype(float)
    R[n_s - k :] = 0.0
    term = np.arange(n_s) >= n_s - k
    if draw(st.booleans()):
        P = sp.csr_array(P.reshape(n_s * n_a, n_s))
    return FiniteMDP(P, R, 1.0, tuple(f"a{i}" for i in range(n_a)), terminal=term)


@pytest.fixture(scope="session")
def episodic_mdps():
    """Strategy of episodic models (dense or sparse ``P``), ``gamma = 1``."""
    return _episodic()


@pytest.fixture(scope="session")
def two_state():
    """The two-state MDP solvable by hand: ``two_state(gamma=0.5, order=..., sparse=False)``.

    States 0 and 1; ``stay`` pays 1 in state 0 and 2 in state 1 and stays; ``go`` pays 0 and
    moves to the other state. At gamma = 1/2: ``v*(1) = 2 / (1 - 1/2) = 4``; in state 0
    staying is worth ``1 / (1 - 1/2) = 2`` and going ``4 / 2 = 2``, a tie; ``q* = [[2, 2],
    [4, 1]]``. Value iteration from 0 gives ``V_t = (2 - 2^(1-t), 4 - 2^(2-t))`` (staying is
    greedy every sweep), residual ``4 / 2^t``. Uniform policy: ``v_pi = (5/4, 7/4)``.
    """

    def make(gamma=0.5, order=("stay", "go"), sparse=False):
        P, R = np.zeros((2, 2, 2)), np.zeros((2, 2))
        for s in (0, 1):
            P[s, 0, s] = P[s, 1, 1 - s] = 1.0
            R[s, 0] = 1.0 + s
        idx = [("stay", "go").index(name) for name in order]
        P, R = P[:, idx], R[:, idx]
        return FiniteMDP(sp.csr_array(P.reshape(4, 2)) if sparse else P, R, gamma, order)

    return make


@pytest.fixture(scope="session")
def proper():
    """An episodic model in which every policy terminates (2 is terminal), by hand.

    0 --a--> 1 (reward 1), 0 --b--> 2 (0); 1 --a--> 2 (2), 1 --b--> {1: 1/2, 2: 1/2} (3).
    Longest expected walk ``xi = (3, 2, 0)`` (a then b); ``v* = (7, 6, 0)``: ``v*(1) = 3 +
    v*(1)/2``. Under (a, b) value iteration and iterative evaluation from 0 both give
    ``V_t(1) = 6 - 6/2^t``, ``V_t(0) = 7 - 6/2^(t-1)``: the residual of sweep ``t >= 2`` is
    ``6 / 2^(t-1)``.
    """

    def make(gamma=1.0, sparse=False):
        P = np.zeros((3, 2, 3))
        P[0, 0, 1] = P[0, 1, 2] = P[1, 0, 2] = 1.0
        P[1, 1] = [0.0, 0.5, 0.5]
        P[2, :, 2] = 1.0
        R = np.array([[1.0, 0.0], [2.0, 3.0], [0.0, 0.0]])
        term = np.array([False, False, True])
        return FiniteMDP(sp.csr_array(P.reshape(6, 3)) if sparse else P, R, gamma, ("a", "b"),
                         ("s0", "s1", "end"), terminal=term)  # fmt: skip

    return make


def _dense(mdp):
    P = (
        mdp.P.toarray().reshape(mdp.n_states, mdp.n_actions, mdp.n_states)
        if mdp.is_sparse
        else mdp.P
    )
    R = mdp.R if mdp.R.ndim == 3 else np.repeat(mdp.R[:, :, None], mdp.n_states, axis=2)
    return np.asarray(P), np.asarray(R)


def _q_loops(mdp, v):
    """Eq. 4.6 by loops over s, a, s'; terminal rows 0."""
    P, R = _dense(mdp)
    q = np.zeros((mdp.n_states, mdp.n_actions))
    for s, a, t in itertools.product(*map(range, P.shape)):
        q[s, a] += P[s, a, t] * (R[s, a, t] + mdp.gamma * v[t])
    if mdp.terminal is not None:
        q[mdp.terminal] = 0.0
    return q


@pytest.fixture(scope="session")
def q_loops():
    """``q_loops(mdp, v)``: ``sum_s' P[s,a,s'] (R[s,a,s'] + gamma v[s'])`` by explicit loops."""
    return _q_loops


@pytest.fixture(scope="session")
def brute_force():
    """``brute_force(mdp)``: ``(A^S, S)`` values of every deterministic policy.

    Each by ``numpy.linalg.solve`` on ``(I - gamma P_pi) v = r_pi`` over the non-terminal
    states (terminal values 0); ``v*`` is the componentwise maximum.
    """

    def values(mdp):
        P, R = _dense(mdp)
        r = (P * R).sum(axis=2)
        keep = mdp.nonterminal
        out = []
        for acts in itertools.product(range(mdp.n_actions), repeat=mdp.n_states):
            rows = np.arange(mdp.n_states)
            Q, b = P[rows, acts][np.ix_(keep, keep)], r[rows, acts][keep]
            v = np.zeros(mdp.n_states)
            v[keep] = np.linalg.solve(np.eye(keep.sum()) - mdp.gamma * Q, b)
            out.append(v)
        return np.array(out)

    return values


@pytest.fixture(scope="session")
def reaches_terminal():
    """``reaches_terminal(P_pi, terminal)``: whether each state has a path to a terminal one.

    Transitive closure by repeated boolean squaring of ``I + (P_pi > 0)``.
    """

    def reach(Ppi, terminal):
        M = (np.asarray(Ppi) > 0) | np.eye(len(terminal), dtype=bool)
        for _ in range(len(terminal)):
            M = (M.astype(int) @ M.astype(int)) > 0
        return M[:, terminal].any(axis=1)

    return reach


@pytest.fixture(scope="session")
def rollouts():
    """``rollouts(mdp, pi, start, n, horizon, rng)``: discounted returns of sampled episodes."""

    def returns(mdp, pi, start, n, horizon, rng):
        P, R = _dense(mdp)
        states, total, discount = np.full(n, start), np.zeros(n), 1.0
        for _ in range(horizon):
            a = (rng.random(n)[:, None] > np.cumsum(pi, axis=1)[states]).sum(axis=1)
            a = np.minimum(a, mdp.n_actions - 1)
            nxt = (rng.random(n)[:, None] > np.cumsum(P, axis=2)[states, a]).sum(axis=1)
            nxt = np.minimum(nxt, mdp.n_states - 1)
            total += discount * R[states, a, nxt]
            discount *= mdp.gamma
            states = nxt
        return total

    return returns
