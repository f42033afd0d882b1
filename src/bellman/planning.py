"""Planning with a known model: Bellman operators, policy evaluation, value and policy iteration.

Notation (the report's): for a finite MDP with transition array ``P[s, a, s']``, reward
``R_a(s, s')`` and discount ``gamma``,

- action values from state values (Sutton & Barto 2018, eq. 4.6):
  :math:`q_v(s, a) = \\sum_{s'} p(s' \\mid s, a) [R_a(s, s') + \\gamma v(s')]`;
- the Bellman expectation operator (eq. 4.5, report eq. ``eq:bellman-expectation``):
  :math:`(T^\\pi v)(s) = \\sum_a \\pi(a \\mid s) q_v(s, a)`;
- the Bellman optimality operator (eq. 4.10, report eq. ``eq:bellman-optimality``):
  :math:`(T^* v)(s) = \\max_a q_v(s, a)`.

Terminal (absorbing) states have value 0 by definition; every operator returns 0 there.
All operators are vectorized over states; none loops over states.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from bellman.mdp import (
    FiniteMDP,
    P_pi,
    check_gamma,
    check_policy,
    expected_steps,
    max_expected_steps,
    r_pi,
    require_termination,
)
from bellman.validation import as_array, as_bool, as_choice, as_float, as_int, fail

#: Relative/absolute tolerance within which two action values count as tied.
TIE_ATOL = 1e-9

#: Largest condition number ``kappa = ||A||_inf ||A^{-1}||_inf`` of ``A = I - gamma P_pi``
#: that :func:`policy_evaluation` solves: a backward-stable solve then errs by at most about
#: ``kappa * eps``, a relative 2e-4 (``gamma = 1 - 1e-11`` gives ``kappa`` about 2e11).
MAX_CONDITION = 1e12


class ConvergenceError(RuntimeError):
    """An iterative solver did not meet its tolerance within ``max_iter`` iterations."""

    def __init__(self, method: str, iterations: int, residual: float, tol: float) -> None:
        super().__init__(
            f"{method} did not converge in {iterations} iterations: last sup-norm residual "
            f"{residual:.3e}, tolerance {tol:.3e}"
        )
        self.iterations = iterations
        self.residual = residual
        self.tol = tol


@dataclass(frozen=True)
class PlanningResult:
    """What an iterative planner returns (cf. ``scipy.optimize.OptimizeResult``).

    Attributes
    ----------
    values
        ``(S,)`` final state values.
    q
        ``(S, A)`` action values ``q_v`` of the final ``values``.
    policy
        ``(S, A)`` boolean mask of the greedy (maximizing) actions, ties kept.
    iterations
        Number of sweeps (value iteration) or improvement steps (policy iteration).
    residuals
        ``residuals[t-1] = ||V_t - V_{t-1}||_inf`` for each iteration ``t``.
    converged
        Whether the stopping rule was met.
    history
        ``(iterations + 1, S)`` array of ``V_0 .. V_T`` when requested, else ``None``.
    """

    values: np.ndarray
    q: np.ndarray
    policy: np.ndarray
    iterations: int
    residuals: np.ndarray
    converged: bool
    history: np.ndarray | None = field(default=None, repr=False)


def _check_mdp(mdp: Any) -> FiniteMDP:
    if not isinstance(mdp, FiniteMDP):
        raise fail("mdp", "a FiniteMDP", mdp)
    return mdp


def _check_values(mdp: FiniteMDP, v: Any, name: str = "v") -> np.ndarray:
    v = as_array(v, name, finite=False)
    if v.shape != (mdp.n_states,):
        raise ValueError(f"{name} must have shape (S,) = ({mdp.n_states},), got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return v


def check_tolerance(tol: Any, max_iter: Any) -> tuple[float, int]:
    """``tol`` as a positive float and ``max_iter`` as a positive int, or ``ValueError``."""
    try:
        tol = as_float(tol, "tol", low=0.0, low_open=True)
    except ValueError:
        raise fail("tol", "a positive number", tol) from None
    try:
        max_iter = as_int(max_iter, "max_iter", minimum=1)
    except ValueError:
        raise fail("max_iter", "a positive integer", max_iter) from None
    return tol, max_iter


def q_from_v(mdp: FiniteMDP, v: Any) -> np.ndarray:
    """Action values of state values: ``q(s, a) = sum_{s'} P[s,a,s'] (R[s,a,s'] + gamma v[s'])``.

    Sutton & Barto (2018), eq. 4.6. Returns ``(S, A)``; rows of terminal states are 0.
    """
    return _q(_check_mdp(mdp), _check_values(mdp, v))


def _q(mdp: FiniteMDP, v: np.ndarray) -> np.ndarray:
    """:func:`q_from_v` without the argument checks (for the planners' inner loops)."""
    n_s, n_a = mdp.n_states, mdp.n_actions
    if mdp.is_sparse:
        future = (mdp.P @ v).reshape(n_s, n_a)
    else:
        future = (mdp.P.reshape(n_s * n_a, n_s) @ v).reshape(n_s, n_a)
    q = mdp.expected_reward + mdp.gamma * future
    if mdp.terminal is not None:
        q[mdp.terminal] = 0.0
    return q


def bellman_expectation(mdp: FiniteMDP, pi: Any, v: Any) -> np.ndarray:
    """Apply the Bellman expectation operator: ``(T^pi v)(s) = sum_a pi(a|s) q_v(s, a)``.

    Sutton & Barto (2018), eq. 4.5; the report's eq. (``eq:bellman-expectation``).
    """
    pi = check_policy(mdp, pi)
    return np.einsum("sa,sa->s", pi, q_from_v(mdp, v))


def bellman_optimality(mdp: FiniteMDP, v: Any) -> np.ndarray:
    """Apply the Bellman optimality operator: ``(T* v)(s) = max_a q_v(s, a)``.

    Sutton & Barto (2018), eq. 4.10; the report's eq. (``eq:bellman-optimality``).
    """
    return q_from_v(mdp, v).max(axis=1)


def linear_system(mdp: FiniteMDP, pi: Any) -> tuple[Any, np.ndarray]:
    """The policy-evaluation system ``A v = b`` with ``A = I - gamma P_pi`` and ``b = r_pi``.

    The report's eq. (``eq:linear-system``). Rows of terminal states read ``v(s) = 0``.
    Dense ``A`` for a dense MDP, sparse CSR for a sparse one.
    """
    Ppi = P_pi(mdp, pi)
    b = r_pi(mdp, pi)
    n = mdp.n_states
    if mdp.is_sparse:
        A = sp.identity(n, format="csr") - mdp.gamma * Ppi
        if mdp.terminal is not None:
            keep = sp.diags(mdp.nonterminal.astype(float))
            A = sp.csr_array(keep @ A + sp.diags(mdp.terminal.astype(float)))
        else:
            A = sp.csr_array(A)
    else:
        A = np.eye(n) - mdp.gamma * Ppi
        if mdp.terminal is not None:
            A[mdp.terminal] = 0.0
            A[mdp.terminal, mdp.terminal] = 1.0
    if mdp.terminal is not None:
        b = np.where(mdp.terminal, 0.0, b)
    return A, b


def policy_evaluation(mdp: FiniteMDP, pi: Any, method: str = "auto") -> np.ndarray:
    """Exact policy evaluation: solve ``(I - gamma P_pi) v = r_pi`` (report ``eq:linear-system``).

    Sutton & Barto (2018), §4.1 (eq. 4.4 as a linear system). Never forms an inverse.

    Parameters
    ----------
    mdp
        The model.
    pi
        ``(S, A)`` policy.
    method
        ``"dense"`` (LU factorization, as ``numpy.linalg.solve`` does), ``"sparse"``
        (SuperLU, ``scipy.sparse.linalg.splu``) or ``"auto"`` (sparse when the MDP is stored
        sparse or has more than 2000 states). Both solve with the same factors for ``v`` and
        for ``w = A^{-1} 1``; as ``A^{-1} >= 0`` entrywise (``A`` is an M-matrix),
        ``||A^{-1}||_inf = max(w)``, which gives the condition number ``kappa`` exactly.

    Returns
    -------
    numpy.ndarray
        ``(S,)`` values ``v_pi``.

    Raises
    ------
    ValueError
        For bad arguments; for ``gamma = 1`` unless ``pi`` reaches a terminal state with
        probability 1 from every state (decided on the model's graph by
        :func:`bellman.mdp.improper_states` before solving; otherwise ``I - P_pi`` is
        singular); and, the system being nonsingular otherwise, when it is ill-conditioned:
        ``kappa`` above :data:`MAX_CONDITION` (``gamma`` within about ``1e-12`` of 1 on a
        continuing task), dense and sparse alike.
    """
    method = as_choice(method, "method", ("auto", "dense", "sparse"))
    _check_mdp(mdp)
    if mdp.gamma == 1.0 and mdp.terminal is None:
        raise ValueError(
            "gamma = 1 makes I - gamma P_pi singular (P_pi has eigenvalue 1): use gamma < 1, "
            "or mark absorbing terminal states"
        )
    require_termination(mdp, check_policy(mdp, pi), caller="policy_evaluation")
    A, b = linear_system(mdp, pi)
    use_sparse = method == "sparse" or (method == "auto" and (mdp.is_sparse or mdp.n_states > 2000))
    ones = np.ones(mdp.n_states)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        # a zero or tiny pivot is reported below, by the condition number, as a ValueError
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        if use_sparse:
            A = sp.csc_array(A)
            try:
                lu = spla.splu(A)
            except RuntimeError:  # SuperLU: "Factor is exactly singular"
                raise _ill_conditioned(mdp.gamma, np.inf) from None
            v, w = lu.solve(b), lu.solve(ones)
        else:
            A = A.toarray() if sp.issparse(A) else A
            factors = scipy.linalg.lu_factor(A, check_finite=False)
            v = scipy.linalg.lu_solve(factors, b, check_finite=False)
            w = scipy.linalg.lu_solve(factors, ones, check_finite=False)
        kappa = float(abs(A).sum(axis=1).max()) * float(np.max(np.abs(w)))
    if not (np.all(np.isfinite(v)) and np.isfinite(kappa)) or kappa > MAX_CONDITION:
        raise _ill_conditioned(mdp.gamma, kappa)
    return np.asarray(v, dtype=float)


def _ill_conditioned(gamma: float, kappa: float) -> ValueError:
    return ValueError(
        f"I - gamma P_pi is ill-conditioned (not singular) for gamma = {gamma!r}: its condition "
        f"number is about {kappa:.1e}, above {MAX_CONDITION:.0e}, so a solve could lose all "
        "but a few significant digits; use a smaller gamma"
    )


def stopping_threshold(gamma: float, tol: float) -> float:
    """Residual below which ``||V_t - V*|| <= tol`` is guaranteed (report eq. ``eq:a-posteriori``).

    ``||V_t - V*||_inf <= gamma / (1 - gamma) ||V_t - V_{t-1}||_inf``, so stopping once the
    residual is at most ``tol (1 - gamma) / gamma`` meets ``tol``. For ``gamma = 0`` one sweep
    is exact. ``gamma = 1`` has no such sup-norm bound: the residual itself is returned, and the
    planners do not use it there (they stop by the episodic bounds documented with them).
    """
    if gamma == 0.0:
        return np.inf
    if gamma >= 1.0:
        return tol
    return tol * (1.0 - gamma) / gamma


def iterative_policy_evaluation(
    mdp: FiniteMDP,
    pi: Any,
    tol: float = 1e-10,
    max_iter: int = 100_000,
    v0: Any = None,
) -> PlanningResult:
    """Iterative policy evaluation: ``V_{t+1} = T^pi V_t`` until ``||V_t - v_pi|| <= tol``.

    Sutton & Barto (2018), §4.1 (synchronous sweeps). For ``gamma < 1``, ``T^pi`` is a
    gamma-contraction, so the a-posteriori bound of the report's Q5 applies and gives the
    stopping rule ``gamma / (1 - gamma) ||V_t - V_{t-1}||_inf <= tol``.

    ``gamma = 1`` is accepted only when ``pi`` reaches a terminal state with probability 1 from
    every state (checked on the model; otherwise ``ValueError``). ``T^pi`` is then no
    sup-norm contraction, and the stopping rule uses the bound that holds for an absorbing
    chain: with ``Q`` the chain restricted to the non-terminal states, ``v_pi - V_t =
    (N - I)(V_t - V_{t-1})`` for the fundamental matrix ``N = (I - Q)^{-1}``, so
    ``||V_t - v_pi||_inf <= (m - 1) ||V_t - V_{t-1}||_inf`` with ``m`` the largest expected
    number of steps to termination (:func:`bellman.mdp.expected_steps`, the row sums of
    ``N``). Either way a converged result is within ``tol`` of ``v_pi`` in the sup norm.

    Raises
    ------
    ValueError
        Bad arguments, or ``gamma = 1`` with a policy that may never terminate.
    ConvergenceError
        If the tolerance is not met within ``max_iter`` sweeps.
    """
    pi = check_policy(_check_mdp(mdp), pi)
    tol, max_iter = check_tolerance(tol, max_iter)
    v = np.zeros(mdp.n_states) if v0 is None else _check_values(mdp, v0, "v0").copy()
    if mdp.gamma >= 1.0:
        if mdp.terminal is None:
            raise ValueError(
                "iterative_policy_evaluation: gamma = 1 needs terminal states that the policy "
                "reaches with probability 1; this MDP has none: use gamma < 1"
            )
        require_termination(mdp, pi, caller="iterative_policy_evaluation")
        m = float(expected_steps(mdp, pi).max())
        threshold = np.inf if m <= 1.0 else tol / (m - 1.0)
    else:
        threshold = stopping_threshold(mdp.gamma, tol)
    residuals = []
    for _ in range(max_iter):
        v_new = np.einsum("sa,sa->s", pi, _q(mdp, v))
        residuals.append(float(np.max(np.abs(v_new - v))))
        v = v_new
        if residuals[-1] <= threshold:
            q = q_from_v(mdp, v)
            return PlanningResult(
                v, q, greedy_policy(mdp, v), len(residuals), np.asarray(residuals), True
            )
    raise ConvergenceError("iterative_policy_evaluation", max_iter, residuals[-1], tol)


def greedy_policy(mdp: FiniteMDP, v: Any, atol: float = TIE_ATOL) -> np.ndarray:
    """All greedy actions of ``v``: ``mask[s, a] = q_v(s, a) >= max_a' q_v(s, a') - tie``.

    Sutton & Barto (2018), eq. 4.9 (policy improvement). Ties are kept: an action counts as
    maximizing when it is within ``tie = atol * max(1, |max_a q_v(s, a)|)`` of the best.
    Returns an ``(S, A)`` boolean mask with at least one ``True`` per row.
    """
    return greedy_mask(q_from_v(mdp, v), as_float(atol, "atol", low=0.0))


def greedy_mask(q: Any, atol: float = TIE_ATOL, slack: float = 0.0) -> np.ndarray:
    """The maximizing actions of an ``(..., A)`` array of action values, ties kept.

    ``mask[..., a] = q[..., a] >= best - max(atol * max(1, |best|), slack)``: ``atol`` is the
    relative floating-point tie tolerance, ``slack`` an absolute one for values that are only
    known to within an error (value iteration passes ``2 gamma tol``).
    """
    q = as_array(q, "q")
    if q.ndim == 0 or q.shape[-1] == 0:
        raise ValueError(f"q must have an action axis of length >= 1, got shape {q.shape}")
    atol = as_float(atol, "atol", low=0.0)
    slack = as_float(slack, "slack", low=0.0)
    best = q.max(axis=-1, keepdims=True)
    return q >= best - np.maximum(atol * np.maximum(1.0, np.abs(best)), slack)


def _check_mask(mask: Any) -> np.ndarray:
    """An ``(S, A)`` boolean mask with a ``True`` in every row (never strings or numbers)."""
    if isinstance(mask, str | bytes) or mask is None:
        raise fail("mask", "an (S, A) boolean array with at least one True per row", mask)
    arr = np.asarray(mask)
    if arr.dtype != bool:
        raise ValueError(f"mask must be an (S, A) boolean array, got dtype {arr.dtype}")
    if arr.ndim != 2 or not np.all(arr.any(axis=1)):
        raise ValueError("mask must be (S, A) with at least one True per row")
    return arr


def greedy_action(mask: Any) -> np.ndarray:
    """One action per state from a mask of optimal actions: the first in the action order.

    The deterministic tie-break used wherever a single action is needed: with the gridworld's
    order (north, south, east, west), north wins ties, then south, then east.
    """
    mask = _check_mask(mask)
    return np.argmax(mask, axis=1)


def policy_from_mask(mask: Any) -> np.ndarray:
    """The stochastic policy that spreads probability uniformly over the ``True`` actions."""
    mask = _check_mask(mask)
    return mask / mask.sum(axis=1, keepdims=True)


def value_iteration(
    mdp: FiniteMDP,
    tol: float = 1e-10,
    max_iter: int = 100_000,
    v0: Any = None,
    record_history: bool = False,
) -> PlanningResult:
    """Value iteration: ``V_{t+1} = T* V_t`` from ``V_0`` (zero by default), Algorithm 1 of Q5.

    Sutton & Barto (2018), §4.4, in synchronous form. The stopping rule comes from the bound
    proved in the report's Q5 (eq. ``eq:a-posteriori``): once
    ``gamma / (1 - gamma) * ||V_t - V_{t-1}||_inf <= tol`` the result satisfies
    ``||V_t - V*||_inf <= tol``.

    At ``gamma = 1`` (episodic tasks) the MDP must have terminal states that *every* policy
    reaches with probability 1 (checked on the model by
    :func:`bellman.mdp.improper_states`; otherwise ``ValueError``). ``T*`` is then a
    contraction in the weighted norm ``||x||_xi = max_s |x(s)| / xi(s)``, where ``xi(s)`` is
    the largest expected number of steps to termination over all policies
    (:func:`bellman.mdp.max_expected_steps`): ``sum_s' P[s,a,s'] xi(s') <= xi(s) - 1``, so the
    modulus is ``beta = max_s (xi(s) - 1) / xi(s) < 1`` (Bertsekas & Tsitsiklis 1996,
    Prop. 2.2). The stopping rule is the same a-posteriori bound in that norm, converted to
    the sup norm: ``max(xi) * beta / (1 - beta) * ||V_t - V_{t-1}||_xi <= tol``. Either way
    a converged result is within ``tol`` of ``v*`` in the sup norm.

    Parameters
    ----------
    mdp
        The model; ``gamma = 1`` only when every policy terminates surely (see above).
    tol
        Sup-norm accuracy promised for the returned values.
    max_iter
        Maximum number of sweeps.
    v0
        Initial values ``(S,)``; zeros when omitted, as in Algorithm 1.
    record_history
        Keep every iterate ``V_0 .. V_T`` in ``result.history``.

    Returns
    -------
    PlanningResult
        Values, their action values and greedy actions (ties kept), iterations, residuals.
        The returned ``q`` is within ``gamma * tol`` of ``q*``, so the mask keeps every action
        within ``2 gamma tol`` of the best (and :data:`TIE_ATOL`): every optimal action is in
        it, whatever ``tol``.

    Raises
    ------
    ValueError
        If ``tol`` or ``max_iter`` is not positive, or ``gamma = 1`` on a continuing MDP (no
        terminal states) or on one where some policy may never terminate, where ``v*`` need
        not exist and no stopping rule can be derived.
    ConvergenceError
        If the stopping rule is not met within ``max_iter`` sweeps (with the count and residual).
    """
    _check_mdp(mdp)
    tol, max_iter = check_tolerance(tol, max_iter)
    record_history = as_bool(record_history, "record_history")
    if mdp.gamma >= 1.0 and mdp.terminal is None:
        raise ValueError(
            "value_iteration needs gamma < 1 on a continuing MDP (the Q5 bound and the stopping "
            f"rule need a contraction), got gamma = {mdp.gamma}; mark terminal states for "
            "an episodic task"
        )
    require_termination(mdp, None, caller="value_iteration")
    v = np.zeros(mdp.n_states) if v0 is None else _check_values(mdp, v0, "v0").copy()
    if mdp.gamma >= 1.0:
        xi = max_expected_steps(mdp)
        keep = mdp.nonterminal
        xi_max = float(xi.max())
        weight = np.where(keep, 1.0 / np.where(keep, xi, 1.0), 0.0)
        factor = xi_max * (xi_max - 1.0)  # max(xi) * beta / (1 - beta) with beta = 1 - 1/max xi

        def done(diff: np.ndarray) -> bool:
            return factor * float(np.max(np.abs(diff) * weight)) <= tol

    else:
        threshold = stopping_threshold(mdp.gamma, tol)

        def done(diff: np.ndarray) -> bool:
            return float(np.max(np.abs(diff))) <= threshold

    history = [v] if record_history else None
    residuals = []
    for _ in range(max_iter):
        q = _q(mdp, v)
        v_new = q.max(axis=1)
        diff = v_new - v
        residuals.append(float(np.max(np.abs(diff))))
        v = v_new
        if history is not None:
            history.append(v)
        if done(diff):
            q = q_from_v(mdp, v)
            mask = greedy_mask(q, slack=2.0 * mdp.gamma * tol)
            hist = None if history is None else np.asarray(history)
            return PlanningResult(v, q, mask, len(residuals), np.asarray(residuals), True, hist)
    raise ConvergenceError("value_iteration", max_iter, residuals[-1], tol)


def policy_iteration(mdp: FiniteMDP, max_iter: int = 1000, method: str = "auto") -> PlanningResult:
    """Policy iteration: exact evaluation, then greedy improvement, until the policy is stable.

    Sutton & Barto (2018), §4.3. Starts from the deterministic policy taking the first action
    everywhere. Robust to ties: the current action is kept whenever it is among the greedy
    actions (within :data:`TIE_ATOL`), so the loop cannot cycle between equally good policies.
    Requires ``gamma < 1`` (or a model in which every policy is proper).

    Returns
    -------
    PlanningResult
        ``values`` = v of the final policy; ``residuals[k]`` = sup-norm change of the value
        at improvement step ``k``; ``iterations`` = number of evaluations.
    """
    check_gamma(_check_mdp(mdp).gamma)
    _, max_iter = check_tolerance(1.0, max_iter)
    method = as_choice(method, "method", ("auto", "dense", "sparse"))
    require_termination(mdp, None, caller="policy_iteration")
    n_s = mdp.n_states
    actions = np.zeros(n_s, dtype=int)
    v_old = None
    residuals = []
    for k in range(1, max_iter + 1):
        pi = np.zeros((n_s, mdp.n_actions))
        pi[np.arange(n_s), actions] = 1.0
        v = policy_evaluation(mdp, pi, method=method)
        if v_old is not None:
            residuals.append(float(np.max(np.abs(v - v_old))))
        v_old = v
        q = q_from_v(mdp, v)
        mask = greedy_mask(q)
        keep = mask[np.arange(n_s), actions]
        if np.all(keep):
            return PlanningResult(v, q, mask, k, np.asarray(residuals), True)
        actions = np.where(keep, actions, greedy_action(mask))
    raise ConvergenceError(
        "policy_iteration", max_iter, residuals[-1] if residuals else np.inf, 0.0
    )


def value_iteration_in_place(
    mdp: FiniteMDP, tol: float = 1e-10, max_iter: int = 100_000, v0: Any = None
) -> PlanningResult:
    """Value iteration with in-place sweeps (Gauss-Seidel), as Sutton & Barto's box in §4.4.

    One sweep visits the states in order ``s = 0 .. S-1`` and overwrites each value at once,
    so the states after ``s`` in the same sweep already use its new value:

    .. math:: V(s) \\leftarrow \\max_a \\sum_{s'} p(s' \\mid s, a) [R_a(s, s') + \\gamma V(s')].

    ``V_t`` is the array after sweep ``t``. The sweep map ``G: V_{t-1} -> V_t`` is a
    ``gamma``-contraction in the sup norm with fixed point ``v*``: by induction over the states
    of a sweep, ``|G(U)(s) - G(W)(s)| <= gamma max(max_{s'<s} |G(U)(s') - G(W)(s')|,
    max_{s'>=s} |U(s') - W(s')|) <= gamma ||U - W||_inf``. So the a-posteriori bound of the
    report's Q5 holds for it as for the synchronous sweep, ``||V_t - v*||_inf <= gamma /
    (1 - gamma) ||V_t - V_{t-1}||_inf``, and the same stopping rule (stop once the right-hand
    side is at most ``tol``) returns values within ``tol`` of ``v*``.

    Parameters
    ----------
    mdp
        The model, with ``gamma < 1`` (the bound needs a contraction).
    tol
        Sup-norm accuracy promised for the returned values.
    max_iter
        Maximum number of sweeps.
    v0
        Initial values ``(S,)``; zeros when omitted.

    Returns
    -------
    PlanningResult
        As :func:`value_iteration`: values, their action values and greedy actions (ties kept
        within ``2 gamma tol`` and :data:`TIE_ATOL`), sweeps, residuals
        ``||V_t - V_{t-1}||_inf``; no history.

    Raises
    ------
    ValueError
        Bad arguments, or ``gamma = 1``.
    ConvergenceError
        If the stopping rule is not met within ``max_iter`` sweeps.
    """
    _check_mdp(mdp)
    tol, max_iter = check_tolerance(tol, max_iter)
    if mdp.gamma >= 1.0:
        raise ValueError(
            f"value_iteration_in_place needs gamma < 1 (the stopping rule needs a sup-norm "
            f"contraction), got gamma = {mdp.gamma}; use value_iteration for episodic tasks"
        )
    v = np.zeros(mdp.n_states) if v0 is None else _check_values(mdp, v0, "v0").copy()
    n_s, n_a = mdp.n_states, mdp.n_actions
    rows = mdp.P if mdp.is_sparse else mdp.P.reshape(n_s * n_a, n_s)
    reward = mdp.expected_reward
    live = np.ones(n_s, dtype=bool) if mdp.terminal is None else ~mdp.terminal
    v[~live] = 0.0
    threshold = stopping_threshold(mdp.gamma, tol)
    residuals = []
    for _ in range(max_iter):
        old = v.copy()
        for s in np.flatnonzero(live):
            v[s] = np.max(reward[s] + mdp.gamma * (rows[s * n_a : (s + 1) * n_a] @ v))
        residuals.append(float(np.max(np.abs(v - old))))
        if residuals[-1] <= threshold:
            q = q_from_v(mdp, v)
            policy = greedy_mask(q, slack=2.0 * mdp.gamma * tol)
            return PlanningResult(v, q, policy, len(residuals), np.asarray(residuals), True)
    raise ConvergenceError("value_iteration_in_place", max_iter, residuals[-1], tol)
