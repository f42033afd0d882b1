"""Planning at scale: value iteration on deterministic models, sparse policy evaluation.

The general planners of :mod:`bellman.planning` work on any :class:`~bellman.mdp.FiniteMDP`.
Two special cases matter for large gridworlds (a million states at ``n = 1000``):

- a *deterministic* model, given as tables ``next_state[s, a]`` and ``reward[s, a]``
  (what :meth:`bellman.envs.gridworld.Gridworld.tables` returns), for which the Bellman
  optimality operator (Sutton & Barto 2018, eq. 4.10) is a gather and a maximum,

  .. math:: (T^* v)(s) = \\max_a \\bigl[ r(s, a) + \\gamma\\, v(\\mathrm{next}(s, a)) \\bigr];

  :func:`value_iteration_deterministic` applies it in cache-sized blocks of states, so one
  sweep reads the tables once and writes ``v`` once, close to the memory-bandwidth limit;
- a *sparse* model, for which :func:`policy_evaluation_sparse` solves the linear system
  ``(I - gamma P_pi) v = r_pi`` (report eq. ``eq:linear-system``) either by a sparse LU
  factorization with a fill-reducing ordering or by GMRES with a stopping rule that
  guarantees a sup-norm error.

Both return the same kind of answer as :mod:`bellman.planning` and use its stopping rule.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from bellman.mdp import FiniteMDP, check_gamma, check_policy
from bellman.planning import (
    ConvergenceError,
    PlanningResult,
    check_tolerance,
    greedy_mask,
    linear_system,
    stopping_threshold,
)
from bellman.validation import as_array, as_bool, as_choice, as_int, fail

#: States per block of a sweep: the ``(A, BLOCK)`` work buffer (512 KiB for four actions)
#: stays in the L2 cache, so the gathered action values never travel to main memory.
BLOCK = 16_384


def check_tables(next_state: Any, reward: Any) -> tuple[np.ndarray, np.ndarray]:
    """Validate a deterministic model ``next_state[s, a]``, ``reward[s, a]``, both ``(S, A)``.

    Returns the tables as an integer array and a float array. ``ValueError`` (naming what was
    expected and what arrived) for a shape mismatch, a non-integer or out-of-range successor,
    or a non-finite reward.
    """
    if isinstance(next_state, str | bytes) or next_state is None:
        raise fail("next_state", "an (S, A) array of integers", next_state)
    nxt = np.asarray(next_state)
    if nxt.dtype == bool:
        raise ValueError(f"next_state must hold integers, got dtype {nxt.dtype}")
    rew = as_array(reward, "reward", finite=False)
    if nxt.ndim != 2 or nxt.shape[0] == 0 or nxt.shape[1] == 0:
        raise ValueError(f"next_state must have shape (S, A) with S, A >= 1, got {nxt.shape}")
    if not np.issubdtype(nxt.dtype, np.integer):
        raise ValueError(f"next_state must hold integers, got dtype {nxt.dtype}")
    if rew.shape != nxt.shape:
        raise ValueError(f"reward must have the shape of next_state {nxt.shape}, got {rew.shape}")
    n_s = nxt.shape[0]
    lo, hi = int(nxt.min()), int(nxt.max())
    if lo < 0 or hi >= n_s:
        bad = lo if lo < 0 else hi
        raise ValueError(f"next_state entries must lie in [0, {n_s}), got {bad}")
    if not np.all(np.isfinite(rew)):
        raise ValueError("reward contains NaN or infinite entries")
    return nxt, rew


def deterministic_tables(mdp: FiniteMDP) -> tuple[np.ndarray, np.ndarray]:
    """``next_state[s, a]`` and ``r(s, a)`` of an MDP whose every transition is certain.

    ``ValueError`` if some ``P[s, a, :]`` is not a point mass, or if the MDP has terminal
    states (the deterministic planners here are for continuing tasks).
    """
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    if mdp.terminal is not None:
        raise ValueError("deterministic_tables supports continuing MDPs only (no terminal states)")
    n_s, n_a = mdp.n_states, mdp.n_actions
    P = sp.csr_array(mdp.transition_matrix(), copy=True)
    P.sum_duplicates()
    P.eliminate_zeros()
    # Rows were validated to sum to 1, so a row with a single stored entry is a point mass.
    certain = np.diff(P.indptr) == 1
    if not np.all(certain):
        s, a = divmod(int(np.flatnonzero(~certain)[0]), n_a)
        raise ValueError(f"P[{s}, {a}, :] is not a point mass: the MDP is not deterministic")
    return P.indices.reshape(n_s, n_a).astype(np.int64), mdp.expected_reward.copy()


@dataclass(frozen=True)
class BlockedSweep:
    """Action-major tables for the blocked sweep ``out = T* v`` (built once per solve)."""

    next_t: np.ndarray  # (A, S) int32 (or int64 for huge S), C order
    reward_t: np.ndarray  # (A, S) float64, C order
    gamma: float
    block: int

    @classmethod
    def build(cls, nxt: np.ndarray, rew: np.ndarray, gamma: float, block: int) -> BlockedSweep:
        """Action-major copies of validated ``(S, A)`` tables, int32 indices when they fit."""
        itype = np.int32 if nxt.shape[0] < 2**31 else np.int64
        return cls(
            np.ascontiguousarray(nxt.T, dtype=itype),
            np.ascontiguousarray(rew.T, dtype=float),
            gamma,
            int(block),
        )

    def sweep(self, v: np.ndarray, out: np.ndarray, work: np.ndarray, diff: np.ndarray) -> float:
        """``out = T* v``, block by block; returns ``||out - v||_inf``."""
        n_s = v.shape[0]
        if n_s <= self.block:
            # One block: the same operations without slicing (small models are overhead-bound).
            # The array methods and ufunc reductions skip numpy's Python-level wrappers.
            v.take(self.next_t, out=work, mode="clip")
            np.multiply(work, self.gamma, out=work)
            np.add(work, self.reward_t, out=work)
            np.maximum.reduce(work, axis=0, out=out)
            np.subtract(out, v, out=diff)
            np.abs(diff, out=diff)
            return float(np.maximum.reduce(diff))
        hi_diff, lo_diff = -np.inf, np.inf
        for lo in range(0, n_s, self.block):
            hi = min(lo + self.block, n_s)
            q = work[:, : hi - lo]
            # Indices were range-checked on entry, so "clip" never clips; it also lets numpy
            # write straight into ``q`` (mode "raise" buffers ``out``).
            v.take(self.next_t[:, lo:hi], out=q, mode="clip")
            q *= self.gamma
            q += self.reward_t[:, lo:hi]
            blk = out[lo:hi]
            np.maximum.reduce(q, axis=0, out=blk)
            d = np.subtract(blk, v[lo:hi], out=diff[: hi - lo])
            hi_diff = max(hi_diff, float(np.maximum.reduce(d)))
            lo_diff = min(lo_diff, float(np.minimum.reduce(d)))
        return max(hi_diff, -lo_diff)


def bellman_optimality_deterministic(
    next_state: Any, reward: Any, gamma: float, v: Any, block: int = BLOCK
) -> np.ndarray:
    """``(T* v)(s) = max_a [r(s, a) + gamma v(next(s, a))]`` for a deterministic model.

    Sutton & Barto (2018), eq. 4.10, with ``p(s' | s, a) = 1`` for ``s' = next(s, a)``.
    Returns ``(S,)``; equals :func:`bellman.planning.bellman_optimality` on the same model.
    """
    nxt, rew = check_tables(next_state, reward)
    g = check_gamma(gamma)
    v = _check_v(v, nxt.shape[0], "v")
    sw = BlockedSweep.build(nxt, rew, g, _check_block(block))
    out = np.empty_like(v)
    sw.sweep(v, out, np.empty((nxt.shape[1], min(sw.block, v.size))), np.empty(v.size))
    return out


def value_iteration_deterministic(
    next_state: Any,
    reward: Any,
    gamma: float,
    tol: float = 1e-10,
    max_iter: int = 100_000,
    v0: Any = None,
    record_history: bool = False,
    block: int = BLOCK,
) -> PlanningResult:
    """Value iteration ``V_{t+1} = T* V_t`` on a deterministic model, in cache-sized blocks.

    The same algorithm, stopping rule and result as :func:`bellman.planning.value_iteration`
    (Sutton & Barto 2018, §4.4; the report's Q5): stop once
    ``gamma / (1 - gamma) * ||V_t - V_{t-1}||_inf <= tol``, which guarantees
    ``||V_t - V*||_inf <= tol``. Only the representation differs: ``P[s, a, s'] = 1`` for
    ``s' = next_state[s, a]``, so a sweep is a gather ``v[next_state]`` and a maximum over
    actions. States are processed in blocks of ``block``: the ``(A, block)`` action values
    live in cache, and a sweep reads ``next_state``, ``reward`` and ``v`` once and writes
    ``V_{t+1}`` once, with no ``(S, A)`` temporaries.

    Parameters
    ----------
    next_state
        ``(S, A)`` integers in ``[0, S)``: the successor of ``s`` under ``a``.
    reward
        ``(S, A)`` rewards ``r(s, a)``.
    gamma
        Discount factor in ``[0, 1)`` (continuing task: there are no terminal states).
    tol, max_iter, v0, record_history
        As in :func:`bellman.planning.value_iteration`.
    block
        States per block (a tuning knob; any positive value gives the same result).

    Returns
    -------
    PlanningResult
        Values, their action values, the greedy mask (every action within ``2 gamma tol`` of
        the best, ties kept), iterations and residuals ``||V_t - V_{t-1}||_inf``.

    Raises
    ------
    ValueError
        For malformed tables, ``tol`` or ``max_iter`` not positive, or ``gamma`` outside
        ``[0, 1)``.
    ConvergenceError
        If the stopping rule is not met within ``max_iter`` sweeps.

    Examples
    --------
    >>> from bellman.envs.gridworld import Gridworld
    >>> nxt, rew = Gridworld().tables()
    >>> res = value_iteration_deterministic(nxt, rew, 0.9, tol=1e-8)
    >>> round(float(res.values[1]), 1)       # v*(A) of the homework's gridworld
    24.4
    """
    nxt, rew = check_tables(next_state, reward)
    tol, max_iter = check_tolerance(tol, max_iter)
    record_history = as_bool(record_history, "record_history")
    g = check_gamma(gamma)
    if g >= 1.0:
        raise ValueError(
            "value_iteration_deterministic needs gamma < 1 (the Q5 bound and the stopping rule "
            f"need a contraction; there are no terminal states here), got gamma = {gamma}"
        )
    n_s, n_a = nxt.shape
    v = np.zeros(n_s) if v0 is None else _check_v(v0, n_s, "v0").copy()
    sw = BlockedSweep.build(nxt, rew, g, _check_block(block))
    work, diff = np.empty((n_a, min(sw.block, n_s))), np.empty(min(sw.block, n_s))
    v_new = np.empty(n_s)
    threshold = stopping_threshold(g, tol)
    history = [v.copy()] if record_history else None
    residuals: list[float] = []  # grows with the sweeps made, never with max_iter
    for _ in range(max_iter):
        residuals.append(sw.sweep(v, v_new, work, diff))
        v, v_new = v_new, v  # ping-pong: no allocation per sweep
        if history is not None:
            history.append(v.copy())
        if residuals[-1] <= threshold:
            q = rew + g * v[nxt]
            return PlanningResult(
                v,
                q,
                greedy_mask(q, slack=2.0 * g * tol),
                len(residuals),
                np.asarray(residuals),
                True,
                None if history is None else np.asarray(history),
            )
    raise ConvergenceError("value_iteration_deterministic", max_iter, residuals[-1], tol)


def _check_v(v: Any, n_s: int, name: str) -> np.ndarray:
    v = as_array(v, name, finite=False)
    if v.shape != (n_s,):
        raise ValueError(f"{name} must have shape (S,) = ({n_s},), got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return v


def _check_block(block: Any) -> int:
    return as_int(block, "block", minimum=1)


@dataclass(frozen=True)
class SparseEvaluation:
    """The answer of :func:`policy_evaluation_sparse`, with what the solve cost.

    Attributes
    ----------
    values
        ``(S,)`` values ``v_pi``.
    method
        ``"splu"`` or ``"gmres"``.
    residual
        ``||A v - b||_inf`` of the returned values, ``A = I - gamma P_pi``, ``b = r_pi``.
    error_bound
        ``residual / (1 - gamma)``: since ``||A^{-1}||_inf <= 1 / (1 - gamma)``, a bound on
        ``||values - v_pi||_inf`` that holds whatever the solver did.
    matrix_nnz
        Stored entries of ``A``.
    factor_nnz
        ``nnz(L) + nnz(U)`` of the sparse LU factors (``"splu"``), else ``None``.
    factor_work
        Multiply-adds of the factorization, :func:`lu_multiply_adds` of the factors
        (``"splu"``), else ``None``.
    matvecs
        Products with ``A`` that GMRES used (``"gmres"``), else ``None``.
    """

    values: np.ndarray
    method: str
    residual: float
    error_bound: float
    matrix_nnz: int
    factor_nnz: int | None = None
    matvecs: int | None = None
    factor_work: int | None = None


def lu_multiply_adds(L: Any, U: Any) -> int:
    """Multiply-adds of Gaussian elimination that produces the factors ``L`` and ``U``.

    Step ``k`` of right-looking elimination updates ``a_ij -= l_ik u_kj`` for every stored
    ``l_ik`` (``i > k``) of column ``k`` of ``L`` and every stored ``u_kj`` (``j > k``) of
    row ``k`` of ``U``, so the factorization costs

    .. math:: W = \\sum_k \\bigl(\\mathrm{nnz}(L_{:,k}) - 1\\bigr)
              \\bigl(\\mathrm{nnz}(U_{k,:}) - 1\\bigr)

    multiply-adds (the ``- 1`` drops the diagonals, which both factors store), plus one
    division per stored ``l_ik``. A deterministic measure of the work, fixed by the
    sparsity of the factors alone; entries that SuperLU stores as zeros inside its
    supernodes count, as it computes with them. For a full ``n x n`` matrix it is
    ``(n - 1) n (2 n - 1) / 6``, about ``n^3 / 3`` (the ``2 n^3 / 3`` flops of dense LU).

    Parameters
    ----------
    L, U
        ``(n, n)`` sparse lower and upper triangular factors, diagonals stored (as
        ``scipy.sparse.linalg.splu`` returns them in ``.L`` and ``.U``).

    Returns
    -------
    int
        ``W``, exactly (no floating point).
    """
    # Column-compressed both (what splu returns, so no copy): entries per column of L from
    # the column pointers, entries per row of U by counting row indices.
    for name, M in (("L", L), ("U", U)):
        if not sp.issparse(M) and not isinstance(M, np.ndarray):
            raise fail(name, "a sparse or dense (n, n) matrix", M)
        if M.ndim != 2:
            raise fail(name, "a 2-d (n, n) matrix", M)
    L = sp.csc_array(L)
    U = sp.csc_array(U)
    if L.shape != U.shape or L.shape[0] != L.shape[1]:
        raise ValueError(f"L and U must be square of one shape, got {L.shape} and {U.shape}")
    # In CSC, column j's row indices are indices[indptr[j]:indptr[j + 1]]; a stored entry
    # (i, j) lies below the diagonal when i > j. Swapped factors fail here too.
    for name, M, lower in (("L", L, True), ("U", U, False)):
        cols = np.repeat(np.arange(M.shape[1]), np.diff(M.indptr))
        wrong = M.indices < cols if lower else M.indices > cols
        if np.any(wrong):
            k = int(np.flatnonzero(wrong)[0])
            side = "lower" if lower else "upper"
            raise ValueError(
                f"{name} must be {side} triangular (the {side} factor of an LU), but it "
                f"stores an entry at ({int(M.indices[k])}, {int(cols[k])})"
            )
    below = np.diff(L.indptr).astype(np.int64) - 1
    right = np.bincount(U.indices, minlength=U.shape[0]).astype(np.int64) - 1
    if np.any(below < 0) or np.any(right < 0):
        raise ValueError("L and U must store their diagonals (as splu's factors do)")
    return int(np.dot(below, right))


def policy_evaluation_sparse(
    mdp: FiniteMDP,
    pi: Any,
    method: str = "splu",
    tol: float = 1e-10,
    permc_spec: str = "MMD_AT_PLUS_A",
    restart: int = 10,
    maxiter: int = 1000,
) -> SparseEvaluation:
    """Exact policy evaluation at scale: solve ``(I - gamma P_pi) v = r_pi`` with sparse ``A``.

    Sutton & Barto (2018), §4.1, as the linear system of the report's Q2
    (eq. ``eq:linear-system``), built by :func:`bellman.planning.linear_system`.

    - ``"splu"``: SuperLU's sparse LU factorization with the column ordering ``permc_spec``.
      The default, minimum degree on ``A^T + A``, suits the gridworld's structurally
      (nearly) symmetric five-point pattern: on a 700 x 700 grid it keeps half the fill of
      SuperLU's default ``COLAMD`` and factorizes about three times faster.
    - ``"gmres"``: restarted GMRES (it cannot break down on a nonsingular ``A``, as BiCGSTAB
      does on the cycles of a deterministic policy), stopped once
      ``||A v - b||_2 <= tol (1 - gamma)``. As
      ``||A^{-1}||_inf <= 1 / (1 - gamma)`` for ``A = I - gamma P_pi``, this guarantees
      ``||v - v_pi||_inf <= tol``; the bound is checked again on the true residual.

    Parameters
    ----------
    mdp
        The model (dense or sparse ``P``); ``gamma < 1``.
    pi
        ``(S, A)`` policy.
    method
        ``"splu"`` or ``"gmres"``.
    tol
        Sup-norm accuracy promised by ``"gmres"`` (``"splu"`` is checked against it too).
    permc_spec
        SuperLU column ordering for ``"splu"``.
    restart, maxiter
        GMRES restart length and maximum number of restart cycles.

    Returns
    -------
    SparseEvaluation
        Values, residual, error bound and the deterministic cost measures of the solve.

    Raises
    ------
    ValueError
        For an unknown method, ``gamma = 1``, or a non-positive ``tol``.
    ConvergenceError
        If the error bound ``residual / (1 - gamma)`` exceeds ``tol``.
    """
    if method not in ("splu", "gmres"):
        raise ValueError(f"method must be 'splu' or 'gmres', got {method!r}")
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    g = check_gamma(mdp.gamma, allow_one=False)
    tol, _ = check_tolerance(tol, 1)
    restart = as_int(restart, "restart", minimum=1)
    maxiter = as_int(maxiter, "maxiter", minimum=1)
    permc_spec = as_choice(
        permc_spec, "permc_spec", ("NATURAL", "MMD_ATA", "MMD_AT_PLUS_A", "COLAMD")
    )
    pi = check_policy(mdp, pi)
    A, b = linear_system(mdp, pi)
    A = sp.csc_array(A) if method == "splu" else sp.csr_array(A)
    factor_nnz = factor_work = matvecs = None
    if method == "splu":
        lu = spla.splu(A, permc_spec=permc_spec)
        v = lu.solve(b)
        L, U = lu.L, lu.U
        factor_nnz = int(L.nnz + U.nnz)
        factor_work = lu_multiply_adds(L, U)
    else:
        count = [0]

        def matvec(x: np.ndarray) -> np.ndarray:
            count[0] += 1
            return A @ x

        op = spla.LinearOperator(A.shape, matvec=matvec, dtype=float)
        v, info = spla.gmres(
            op, b, rtol=0.0, atol=tol * (1.0 - g), restart=restart, maxiter=maxiter
        )
        matvecs = count[0]
        if info < 0:
            raise ValueError(f"gmres reported an illegal input (info = {info})")
    residual = float(np.max(np.abs(A @ v - b)))
    bound = residual / (1.0 - g)
    if not np.isfinite(bound) or bound > tol:
        raise ConvergenceError(f"policy_evaluation_sparse ({method})", matvecs or 1, bound, tol)
    return SparseEvaluation(
        np.asarray(v, dtype=float),
        method,
        residual,
        bound,
        int(A.nnz),
        factor_nnz,
        matvecs,
        factor_work,
    )
