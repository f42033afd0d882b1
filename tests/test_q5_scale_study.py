"""Q5 at scale, the appendix study: its answers, its cost measures, its report section.

Independent routes: the study's values against the general ``planning.value_iteration`` and
a ``numpy.linalg.solve`` of the dense system built here from ``P``; every cost measure
recomputed from its definition (nonzeros counted by scipy on a matrix built here, the LU
work by coordinates rather than by the diagonal-stored column pointers the package uses, the
dense formula by an explicit sum and by the LU of a full matrix).
"""

from __future__ import annotations

import json
import re

import matplotlib
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.testing import assert_allclose

from bellman import paths
from bellman.envs.gridworld import Gridworld
from bellman.experiments.scale import (
    MEASURES,
    ScaleConfig,
    dense_lu_work,
    growth_exponent,
    run,
)
from bellman.planning import value_iteration
from bellman.planning_fast import lu_multiply_adds
from bellman.reporting.io import dumps_json
from bellman.reporting.sections.scale import render

matplotlib.use("Agg")

SMALL = ScaleConfig(sizes=(5, 6, 8), dense_max_size=6, krylov_max_size=8, fit_min_size=5)


@pytest.fixture(scope="module")
def small():
    return run(SMALL)


def _uniform_system(n: int, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """``A = I - gamma P_pi`` and ``r_pi`` of the uniform policy, from the dense ``P``, ``R``."""
    mdp = Gridworld(size=n).to_mdp(gamma, sparse=False)
    P = np.asarray(mdp.P)
    R = np.asarray(mdp.expected_reward)
    n_s, n_a = R.shape
    P_pi = P.sum(axis=1) / n_a
    return np.eye(n_s) - gamma * P_pi, R.mean(axis=1)


def _lu_work_by_coordinates(L, U) -> int:
    lc, uc = sp.coo_array(L), sp.coo_array(U)
    n = L.shape[0]
    below = np.bincount(lc.col[lc.row > lc.col], minlength=n)
    right = np.bincount(uc.row[uc.col > uc.row], minlength=n)
    return int(sum(int(b) * int(r) for b, r in zip(below, right, strict=True)))


def test_q5_study_values_equal_planning_and_the_dense_solve(small):
    for row in small["rows"]:
        world = Gridworld(size=row["size"])
        a = world.state(world.a)
        ref = value_iteration(world.to_mdp(SMALL.gamma), tol=SMALL.tol)
        assert row["vi_sweeps"] == ref.iterations
        assert_allclose(row["v_star_at_a"], ref.values[a], rtol=0, atol=1e-12)
        A, b = _uniform_system(row["size"], SMALL.gamma)
        assert_allclose(row["v_uniform_at_a"], np.linalg.solve(A, b)[a], rtol=0, atol=1e-12)
        assert row["splu_error_bound"] <= SMALL.tol and row["gmres_error_bound"] <= SMALL.tol
        assert row["gmres_vs_splu_max_difference"] <= SMALL.tol
        if row["dense_run"]:
            assert row["dense_vs_splu_max_difference"] <= 1e-12
        else:
            assert "dense_vs_splu_max_difference" not in row


def test_q5_study_v_star_at_a_does_not_depend_on_the_grid_size(small):
    v = [row["v_star_at_a"] for row in small["rows"]]
    assert_allclose(v, v[0], rtol=0, atol=SMALL.tol)


def test_q5_study_cost_measures_are_their_definitions(small):
    for row in small["rows"]:
        n = row["size"]
        s = n * n
        A, _ = _uniform_system(n, SMALL.gamma)
        assert row["states"] == s
        assert row["vi_work"] == row["vi_sweeps"] * s * 4
        assert row["vi_storage"] == 2 * s * 4 + 2 * s
        assert row["splu_matrix_nnz"] == np.count_nonzero(A)
        lu = spla.splu(sp.csc_array(A), permc_spec="MMD_AT_PLUS_A")
        assert row["splu_factor_nnz"] == lu.L.nnz + lu.U.nnz
        assert row["splu_work"] == _lu_work_by_coordinates(lu.L, lu.U)
        assert row["gmres_work"] == row["gmres_matvecs"] * np.count_nonzero(A)
        assert row["dense_work"] == sum((s - 1 - k) ** 2 for k in range(s))
        assert row["dense_storage"] == s * s
        assert row["dense_run"] == (n <= SMALL.dense_max_size)


def test_q5_lu_work_of_a_full_matrix_is_the_dense_formula():
    # A full, diagonally dominant matrix: its factors are full, so the sparse count is the
    # dense one, (n - 1) n (2 n - 1) / 6 ~ n^3 / 3 multiply-adds.
    rng = np.random.default_rng(0)
    n = 40
    M = rng.uniform(0.5, 1.0, (n, n)) + n * np.eye(n)
    lu = spla.splu(sp.csc_array(M), permc_spec="NATURAL")
    assert lu.L.nnz + lu.U.nnz == n * n + n
    assert lu_multiply_adds(lu.L, lu.U) == dense_lu_work(n) == (n - 1) * n * (2 * n - 1) // 6
    assert_allclose(dense_lu_work(10_000) / (10_000**3 / 3), 1.0, rtol=2e-4, atol=0)


def test_q5_lu_work_of_a_tridiagonal_matrix_is_linear():
    # No fill: each step updates one entry, so n - 1 multiply-adds.
    n = 50
    T = sp.diags([-np.ones(n - 1), 4 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csc")
    lu = spla.splu(T, permc_spec="NATURAL")
    assert lu_multiply_adds(lu.L, lu.U) == n - 1


def test_q5_lu_work_refuses_factors_without_diagonals():
    L = sp.csc_array(np.array([[0.0, 0.0], [1.0, 0.0]]))
    with pytest.raises(ValueError, match="must store their diagonals"):
        lu_multiply_adds(L, sp.identity(2, format="csc"))
    with pytest.raises(ValueError, match="square of one shape"):
        lu_multiply_adds(sp.identity(2, format="csc"), sp.identity(3, format="csc"))


def test_q5_growth_exponent_recovers_a_power_law_and_the_study_fits_it(small):
    s = np.array([1e2, 1e3, 1e4, 1e6])
    assert_allclose(growth_exponent(s, 3.0 * s**1.5), 1.5, rtol=1e-12, atol=0)
    assert_allclose(growth_exponent(s, 7.0 * s * np.log(s)), 1.0, rtol=0.2, atol=0)
    exp = small["growth_exponents"]
    assert set(exp) == set(MEASURES)
    states = [r["states"] for r in small["rows"]]
    assert_allclose(exp["dense_storage"], 2.0, rtol=1e-12, atol=0)
    assert_allclose(
        exp["splu_work"], growth_exponent(states, [r["splu_work"] for r in small["rows"]]), 0, 0
    )
    # Equal sweep counts at every size make value iteration's work exactly linear in S.
    assert_allclose(exp["vi_work"], 1.0, rtol=1e-12, atol=0)
    with pytest.raises(ValueError, match="positive"):
        growth_exponent([1.0, 2.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="length >= 2"):
        growth_exponent([1.0], [1.0])


def test_q5_study_is_deterministic(small):
    again = run(SMALL)
    assert again == small
    assert dumps_json(again) == dumps_json(small)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sizes": (3, 10)}, r"sizes must be >= 5 .* got \(3, 10\)"),
        ({"sizes": (10, 5)}, r"strictly increasing, got \(10, 5\)"),
        ({"sizes": ()}, "non-empty tuple of integers"),
        ({"sizes": (5, 6.5)}, "non-empty tuple of integers"),
        ({"gamma": 1.0}, r"gamma must be a finite number in \(0, 1\), got 1.0"),
        ({"tol": 0.0}, r"tol must be a finite number in \(0, inf\), got 0.0"),
        ({"fit_min_size": 2000}, "at least two sizes must be >= fit_min_size = 2000"),
        ({"dense_max_size": -1}, "dense_max_size must be an integer >= 0, got -1"),
    ],
)
def test_q5_study_refuses_a_bad_config(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ScaleConfig(**kwargs)


def test_q5_study_section_renders_every_macro_the_appendix_uses(small, claims_not_enforced):
    results = json.loads(dumps_json({"scale": small}))
    files = render(results)
    assert set(files) == {"scale_macros.tex", "scale_table.tex", "claims_scale.json"}
    tex = (paths.REPORT / "sections" / "appendix.tex").read_text(encoding="utf-8")
    used = set(re.findall(r"\\(Scale[A-Za-z]+)", tex))
    defined = set(re.findall(r"\\newcommand\{\\(Scale[A-Za-z]+)\}", files["scale_macros.tex"]))
    assert used <= defined, f"used in appendix.tex but not generated: {sorted(used - defined)}"
    assert r"\newcommand{\ScaleMaxStates}{64}" in files["scale_macros.tex"]
    body = files["scale_table.tex"].split("\\midrule")[1].split("\\bottomrule")[0]
    assert body.count(r"\\") == len(SMALL.sizes)
    # No number is typed into the appendix by hand: no decimal point outside macros.
    assert not re.search(r"\d\.\d", tex)


def test_q5_study_section_refuses_results_that_contradict_the_text(small):
    results = json.loads(dumps_json({"scale": small}))
    results["scale"]["rows"][-1]["v_star_at_a"] += 1e-3
    with pytest.raises(ValueError, match=r"v\*\(A\) is the same at every size"):
        render(results)
    results = json.loads(dumps_json({"scale": small}))
    results["scale"]["rows"][-1]["v_uniform_at_a"] = 0.0
    with pytest.raises(ValueError, match=r"v_pi\(A\) rises with the size"):
        render(results)


def test_q5_study_figure_is_log_log_with_a_legend(small):
    import matplotlib.pyplot as plt

    from bellman.plots.scale import plot_scale_costs

    fig, (ax_w, ax_s) = plt.subplots(1, 2)
    try:
        plot_scale_costs(ax_w, ax_s, small["rows"], small["growth_exponents"])
        for ax in (ax_w, ax_s):
            assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
            assert ax.get_xlabel() and ax.get_ylabel()
        labels = [t.get_text() for t in ax_w.get_legend().get_texts()]
        assert len(labels) == 4 and any("value iteration" in t for t in labels)
        assert any("sparse LU" in t for t in labels) and any("dense LU" in t for t in labels)
    finally:
        plt.close(fig)


def test_q5_study_section_rounds_bounds_up_as_the_text_says_below(small, claims_not_enforced):
    files = render(json.loads(dumps_json({"scale": small})))["scale_macros.tex"]
    rows = small["rows"]
    for name, value in (
        ("ScaleLUErrorBound", max(r["splu_error_bound"] for r in rows)),
        ("ScaleGmresErrorBound", max(r["gmres_error_bound"] for r in rows)),
        ("ScaleGmresVsSparse", max(r["gmres_vs_splu_max_difference"] for r in rows)),
    ):
        m, e = re.search(rf"\\{name}\}}\{{(\d) \\times 10\^\{{(-?\d+)\}}\}}", files).groups()
        assert value <= int(m) * 10.0 ** int(e) < 10 * value
