"""Appendix: planning at scale, with costs that do not depend on the clock.

For N x N gridworlds up to 1000 x 1000 (a million states), this study solves for ``v*`` by
value iteration on the deterministic tables and evaluates the uniform policy exactly by a
sparse LU factorization (and by GMRES), and a dense LU solve where it fits. It records
*deterministic* cost measures, all in multiply-adds (work) or numbers stored (storage), so
that two builds write the same results.json:

- dense LU solve: ``(S - 1) S (2 S - 1) / 6 ~ S^3 / 3`` multiply-adds (the ``2 S^3 / 3``
  flops of an LU factorization) and ``S^2`` stored numbers, from the formulas; the dense
  solve itself is run, and checked against the sparse one, up to ``dense_max_size`` only;
- sparse LU solve: the multiply-adds of elimination given the sparsity of SuperLU's factors
  (:func:`bellman.planning_fast.lu_multiply_adds`, minimum-degree ordering), and
  ``nnz(L) + nnz(U)`` stored numbers;
- GMRES: products with ``A = I - gamma P_pi`` times ``nnz(A)`` (orthogonalization not
  counted);
- value iteration: sweeps times ``nnz(P) = S A`` (one multiply-add per transition), storage
  ``2 S A + 2 S`` (the tables and two value vectors);
- the ratios the report states (LU's work over value iteration's, the dense work over LU's,
  LU's stored numbers per state) and where the uniform policy's ``v_pi(A)`` stops changing
  with the size (:func:`plateau`).

:func:`growth_exponent` fits ``cost ~ c S^p`` to each measure over the larger grids.
Wall-clock times are measured only by ``make bench`` (build/bench.json).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from bellman.envs.gridworld import Gridworld
from bellman.mdp import uniform_policy
from bellman.planning import policy_evaluation
from bellman.planning_fast import policy_evaluation_sparse, value_iteration_deterministic
from bellman.validation import as_array, as_float, as_int, fail

#: The cost measures whose growth exponent in ``S`` the study fits (keys of a row).
MEASURES = (
    "vi_work",
    "vi_storage",
    "splu_work",
    "splu_factor_nnz",
    "gmres_work",
    "dense_work",
    "dense_storage",
)


@dataclass(frozen=True)
class ScaleConfig:
    """Configuration of the planning-at-scale study (the report's appendix)."""

    sizes: tuple[int, ...] = (5, 10, 20, 40, 100, 200, 400, 1000)
    """Grid side lengths N, increasing; the gridworld has S = N^2 states (A, B as in Q3)."""
    gamma: float = 0.9
    """Discount factor, as in the main results."""
    tol: float = 1e-8
    """Sup-norm accuracy promised by value iteration and by GMRES."""
    dense_max_size: int = 40
    """Largest N at which the dense LU solve is run (S = 1600: a 20 MB matrix)."""
    krylov_max_size: int = 400
    """Largest N at which GMRES is run (it is slower than the sparse LU here)."""
    fit_min_size: int = 100
    """Growth exponents are fitted over the sizes N >= fit_min_size (at least two)."""

    def __post_init__(self) -> None:
        if isinstance(self.sizes, str | bytes) or not isinstance(
            self.sizes, tuple | list | np.ndarray
        ):
            raise fail("sizes", "a non-empty tuple of integers", self.sizes)
        sizes = tuple(self.sizes)
        if not sizes or any(
            isinstance(n, bool | np.bool_) or not isinstance(n, int | np.integer) for n in sizes
        ):
            raise ValueError(f"sizes must be a non-empty tuple of integers, got {self.sizes!r}")
        sizes = tuple(int(n) for n in sizes)
        if min(sizes) < 5:
            raise ValueError(
                f"sizes must be >= 5 (A, B and their targets lie in a 5 x 5 corner), got {sizes}"
            )
        if list(sizes) != sorted(set(sizes)):
            raise ValueError(f"sizes must be strictly increasing, got {sizes}")
        checked: dict[str, Any] = {
            "sizes": sizes,
            "gamma": as_float(
                self.gamma, "gamma", low=0.0, high=1.0, low_open=True, high_open=True
            ),
            "tol": as_float(self.tol, "tol", low=0.0, low_open=True),
        }
        for name in ("dense_max_size", "krylov_max_size", "fit_min_size"):
            checked[name] = as_int(getattr(self, name), name, minimum=0)
        for name, value in checked.items():
            object.__setattr__(self, name, value)
        if sum(n >= self.fit_min_size for n in sizes) < 2:
            raise ValueError(
                f"at least two sizes must be >= fit_min_size = {self.fit_min_size} to fit a "
                f"growth exponent, got sizes {sizes}"
            )

    def to_dict(self) -> dict[str, Any]:
        """The configuration as plain JSON values."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def dense_lu_work(n_states: int) -> int:
    """Multiply-adds of LU on a full ``S x S`` matrix: ``sum_k (S-1-k)^2 = (S-1) S (2S-1) / 6``."""
    s = as_int(n_states, "n_states", minimum=1)
    return (s - 1) * s * (2 * s - 1) // 6


def growth_exponent(states: Any, cost: Any) -> float:
    """Least-squares slope ``p`` of ``log cost = log c + p log S``: the fitted ``cost ~ c S^p``.

    ``ValueError`` for fewer than two points, unequal lengths, non-positive values, or states
    that are all the same size (no slope to fit).
    """
    s = as_array(states, "states")
    c = as_array(cost, "cost")
    if s.shape != c.shape or s.ndim != 1 or s.size < 2:
        raise ValueError(
            f"need two 1-D arrays of one length >= 2, got shapes {s.shape} and {c.shape}"
        )
    if np.any(s <= 0) or np.any(c <= 0):
        raise ValueError("states and costs must be positive to fit on log-log axes")
    if np.unique(s).size < 2:
        raise ValueError(
            f"states must hold at least two distinct sizes to fit a slope, got {s.tolist()}"
        )
    x, y = np.log(s), np.log(c)
    x = x - x.mean()
    return float(np.dot(x, y - y.mean()) / np.dot(x, x))


def _one_size(n: int, config: ScaleConfig) -> dict[str, Any]:
    world = Gridworld(size=n)
    nxt, rew = world.tables()
    n_s, n_a = nxt.shape
    vi = value_iteration_deterministic(nxt, rew, config.gamma, tol=config.tol)
    mdp = world.to_mdp(config.gamma, sparse=True)
    pi = uniform_policy(mdp)
    lu = policy_evaluation_sparse(mdp, pi, method="splu", tol=config.tol)
    a = world.state(world.a)
    row: dict[str, Any] = {
        "size": n,
        "states": n_s,
        "vi_sweeps": vi.iterations,
        "vi_work": vi.iterations * n_s * n_a,
        "vi_storage": 2 * n_s * n_a + 2 * n_s,
        "v_star_at_a": float(vi.values[a]),
        "splu_work": lu.factor_work,
        "splu_factor_nnz": lu.factor_nnz,
        "splu_matrix_nnz": lu.matrix_nnz,
        "splu_error_bound": lu.error_bound,
        "v_uniform_at_a": float(lu.values[a]),
        "dense_work": dense_lu_work(n_s),
        "dense_storage": n_s**2,
        "dense_run": n <= config.dense_max_size,
        "splu_factor_nnz_per_state": lu.factor_nnz / n_s,
        "splu_over_vi_work": lu.factor_work / (vi.iterations * n_s * n_a),
        "dense_over_splu_work": dense_lu_work(n_s) / lu.factor_work,
    }
    if n <= config.dense_max_size:
        v_dense = policy_evaluation(world.to_mdp(config.gamma, sparse=False), pi, method="dense")
        row["dense_vs_splu_max_difference"] = float(np.max(np.abs(v_dense - lu.values)))
    if n <= config.krylov_max_size:
        kr = policy_evaluation_sparse(mdp, pi, method="gmres", tol=config.tol)
        row["gmres_matvecs"] = kr.matvecs
        row["gmres_work"] = kr.matvecs * kr.matrix_nnz
        row["gmres_error_bound"] = kr.error_bound
        row["gmres_vs_splu_max_difference"] = float(np.max(np.abs(kr.values - lu.values)))
    return row


def run(config: ScaleConfig = ScaleConfig()) -> dict[str, Any]:  # noqa: B008 (frozen)
    """Solve every size; return the configuration, one row of cost measures per size, and fits.

    Returns
    -------
    dict
        ``config`` (the fields of ``config``), ``rows`` (one dict per size, keys as in the
        module docstring) and ``growth_exponents``: for each of :data:`MEASURES`, the
        :func:`growth_exponent` over the rows with ``size >= fit_min_size`` that have it
        (``None`` if fewer than two do).
    """
    if not isinstance(config, ScaleConfig):
        raise fail("config", "a ScaleConfig", config)
    rows = [_one_size(int(n), config) for n in config.sizes]
    fitted = [r for r in rows if r["size"] >= config.fit_min_size]
    exponents: dict[str, float | None] = {}
    for key in MEASURES:
        have = [r for r in fitted if key in r]
        exponents[key] = (
            growth_exponent([r["states"] for r in have], [r[key] for r in have])
            if len(have) >= 2
            else None
        )
    return {
        "config": config.to_dict(),
        "rows": rows,
        "growth_exponents": exponents,
        "v_uniform_at_a_plateau": plateau(
            [r["size"] for r in rows], [r["v_uniform_at_a"] for r in rows]
        ),
    }


def plateau(sizes: Any, values: Any) -> dict[str, Any]:
    """Where a sequence of values stops changing, and the value it stops at.

    The first size from which every later value equals it exactly (a tie is exact, no
    tolerance): ``{"from_size": sizes[k], "value": values[k]}`` for the least ``k`` with
    ``values[k] == values[j]`` for every ``j > k`` (the last size if the last two differ).
    """
    sizes, values = list(sizes), list(values)
    if not sizes or len(sizes) != len(values):
        raise ValueError(
            f"sizes and values must be non-empty and of one length, got {len(sizes)} and "
            f"{len(values)}"
        )
    k = len(values) - 1
    while k > 0 and values[k - 1] == values[-1]:
        k -= 1
    return {"from_size": int(sizes[k]), "value": float(values[k])}
