"""``scale``: the appendix, value iteration and exact evaluation on large gridworlds."""

from __future__ import annotations

from bellman.schema import Entry, Section

_R = "scale.rows[]"

_ENTRIES = [
    Entry("scale.config.sizes", "int", ("*",), "cells", "the grid sizes N"),
    Entry("scale.config.{gamma,tol}", "float", (), "", "the discount and the tolerance"),
    Entry("scale.config.{dense_max_size,krylov_max_size,fit_min_size}", "int", (), "cells",
          "the largest N solved densely and by GMRES, the smallest N in the growth fit"),
    Entry("scale.rows", "records", (), "", "one row per N x N grid"),
    Entry(f"{_R}.size", "int", (), "cells", "N"),
    Entry(f"{_R}.states", "int", (), "states", "S = N^2"),
    Entry(f"{_R}.vi_sweeps", "int", (), "sweeps", "value-iteration sweeps"),
    Entry(f"{_R}.{{vi_work,splu_work,gmres_work,dense_work}}", "int", (), "multiply-adds",
          "the work of value iteration, the sparse LU solve, GMRES and the dense solve"),
    Entry(f"{_R}.{{vi_storage,dense_storage}}", "int", (), "numbers",
          "the storage of value iteration and of the dense solve"),
    Entry(f"{_R}.{{splu_factor_nnz,splu_matrix_nnz}}", "int", (), "numbers",
          "non-zeros of the LU factors and of the matrix"),
    Entry(f"{_R}.{{splu_error_bound,gmres_error_bound}}", "float", (), "reward",
          "bound on ||v - v_pi||_inf from the residual"),
    Entry(f"{_R}.gmres_matvecs", "int", (), "products", "GMRES matrix-vector products"),
    Entry(f"{_R}.{{gmres_vs_splu_max_difference,dense_vs_splu_max_difference}}", "float", (),
          "reward", "sup-norm difference from the sparse LU solve, where GMRES (the dense "
          "solve) ran", nullable=True),
    Entry(f"{_R}.dense_run", "bool", (), "", "whether the dense solve ran at this size"),
    Entry(f"{_R}.{{v_star_at_a,v_uniform_at_a}}", "float", (), "reward",
          "v_* and the uniform policy's value at A"),
    Entry(f"{_R}.splu_factor_nnz_per_state", "float", (), "numbers",
          "non-zeros of the LU factors per state"),
    Entry(f"{_R}.{{splu_over_vi_work,dense_over_splu_work}}", "float", (), "",
          "the sparse LU's work over value iteration's, the dense solve's over the sparse LU's"),
    Entry("scale.v_uniform_at_a_plateau.from_size", "int", (), "cells",
          "the least N from which the uniform policy's v_pi(A) no longer changes (exactly)"),
    Entry("scale.v_uniform_at_a_plateau.value", "float", (), "reward", "that value"),
    Entry("scale.growth_exponents.<measure>", "float", (), "",
          "least-squares slope p of log(cost) against log S for vi_work, vi_storage, "
          "splu_work, splu_factor_nnz, gmres_work, dense_work, dense_storage"),
]  # fmt: skip

SECTION = Section(
    name="scale",
    title="Appendix: scale",
    intro=(
        "Notebook `appendix_scale`. The gridworld's dynamics on N x N boards (A in the top "
        "row, as in the 5 x 5 one): what value iteration and exact evaluation cost as the "
        "number of states S = N^2 grows."
    ),
    entries=tuple(_ENTRIES),
)
