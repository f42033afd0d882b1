"""The appendix's scale study (bellman.experiments.scale) on small boards, by its definitions.

Each row is recomputed by another route: value iteration by the general planner, the uniform
policy's value by a dense solve built from the step function, the LU counts from SuperLU's
factors by coordinates, the dense count from its sum; the fits and the plateau by hand.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import example, given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.experiments import scale
from bellman.experiments.scale import (
    MEASURES,
    ScaleConfig,
    dense_lu_work,
    growth_exponent,
    plateau,
    run,
)
from bellman.planning import policy_evaluation, value_iteration
from bellman.reporting.io import dumps_json

SMALL = ScaleConfig(sizes=(5, 6, 7), gamma=0.8, tol=1e-9, dense_max_size=6, krylov_max_size=5,
                    fit_min_size=6)  # fmt: skip


@pytest.fixture  # not module-scoped: mutation testing credits run() to the tests that call it
def small():
    return run(SMALL)


def _uniform_system(n, gamma):
    """``A = I - gamma P_pi`` and ``r_pi`` of the uniform policy, from the step function."""
    world = Gridworld(size=n)
    P, r = np.zeros((n * n, n * n)), np.zeros(n * n)
    for s in range(n * n):
        for a in ACTIONS:
            nxt, reward = world.step(world.cell(s), a)
            P[s, world.state(nxt)] += 0.25
            r[s] += 0.25 * reward
    return np.eye(n * n) - gamma * P, r


def _lu_work(L, U):
    """``sum_k (nnz(L[:, k]) - 1)(nnz(U[k, :]) - 1)`` by coordinates (strict parts)."""
    lc, uc = sp.coo_array(L), sp.coo_array(U)
    below = np.bincount(lc.col[lc.row > lc.col], minlength=L.shape[0])
    right = np.bincount(uc.row[uc.col > uc.row], minlength=L.shape[0])
    return int(np.dot(below, right))


@pytest.mark.parametrize(
    ("settings", "match"),
    [
        ({"sizes": (3, 10)}, "sizes.*>= 5"),
        ({"sizes": (10, 5)}, "sizes.*increasing"),
        ({"sizes": ()}, "sizes"),
        ({"sizes": (5, 6.5)}, "sizes"),
        ({"sizes": "5"}, "sizes"),
        ({"sizes": (True, 10)}, "sizes"),
        ({"gamma": 1.0}, "gamma"),
        ({"gamma": 0.0}, "gamma"),
        ({"tol": 0.0}, "tol"),
        ({"dense_max_size": -1}, "dense_max_size"),
        ({"krylov_max_size": 1.5}, "krylov_max_size"),
        ({"fit_min_size": 2000}, "at least two sizes.*fit_min_size"),
    ],
)
def test_scale_config_refuses_bad_settings_by_name(settings, match):
    with pytest.raises(ValueError, match="^" + match):
        ScaleConfig(**settings)


@pytest.mark.parametrize("name", ["dense_max_size", "krylov_max_size", "fit_min_size"])
def test_scale_config_size_limits_accept_zero(name):
    config = ScaleConfig(sizes=(5, 6), **{"fit_min_size": 5, name: 0})  # 0: never, or all
    assert getattr(config, name) == 0 and config.to_dict()[name] == 0


def test_scale_helpers_refuse_bad_input_by_name():
    for call, match in (
        (lambda: run({"sizes": (5, 10)}), "config must be a ScaleConfig, got .*dict"),
        (lambda: dense_lu_work(2.5), "n_states"),
        (lambda: dense_lu_work(0), "n_states"),
        (lambda: growth_exponent("abc", [1, 2, 3]), "states"),
        (lambda: growth_exponent([1.0], [1.0]), "need two 1-D arrays"),
        (lambda: growth_exponent([1.0, 2.0], [1.0, -2.0]), "states and costs must be positive"),
        (lambda: growth_exponent([4.0, 4.0, 4.0], [1.0, 2.0, 3.0]), "states.*distinct"),
        (lambda: plateau([5, 6], [1.0]), "sizes and values must be.*one length"),
    ):
        with pytest.raises(ValueError, match="^" + match):
            call()


def test_scale_rows_equal_the_general_planner_and_a_dense_solve(small):
    for row in small["rows"]:
        world = Gridworld(size=row["size"])
        a = world.state(world.a)
        ref = value_iteration(world.to_mdp(SMALL.gamma), tol=SMALL.tol)
        assert row["vi_sweeps"] == ref.iterations
        assert_allclose(row["v_star_at_a"], ref.values[a], rtol=0, atol=1e-12)
        A, b = _uniform_system(row["size"], SMALL.gamma)
        assert_allclose(row["v_uniform_at_a"], np.linalg.solve(A, b)[a], rtol=0, atol=1e-12)
        assert row["splu_error_bound"] <= SMALL.tol
        if "gmres_matvecs" in row:
            assert row["gmres_error_bound"] <= SMALL.tol
            assert row["gmres_vs_splu_max_difference"] <= SMALL.tol
        if row["dense_run"]:
            assert row["dense_vs_splu_max_difference"] <= 1e-12
    # v*(A) at gamma 0.8: the 5-step cycle A -> A' -> A, whatever the size
    assert_allclose([r["v_star_at_a"] for r in small["rows"]], 10 / (1 - 0.8**5), atol=SMALL.tol)


def test_scale_cost_measures_are_their_definitions(small):
    for row in small["rows"]:
        n, s = row["size"], row["size"] ** 2
        A, _ = _uniform_system(n, SMALL.gamma)
        assert (row["states"], row["vi_work"]) == (s, row["vi_sweeps"] * s * 4)
        assert row["vi_storage"] == 2 * s * 4 + 2 * s
        assert row["splu_matrix_nnz"] == np.count_nonzero(A)
        lu = spla.splu(sp.csc_array(A), permc_spec="MMD_AT_PLUS_A")
        assert row["splu_factor_nnz"] == lu.L.nnz + lu.U.nnz
        assert row["splu_work"] == _lu_work(lu.L, lu.U)
        assert row["dense_work"] == sum((s - 1 - k) ** 2 for k in range(s))
        assert row["dense_storage"] == s * s
        assert row["dense_run"] == (n <= SMALL.dense_max_size)  # the cut-offs are inclusive
        assert ("gmres_matvecs" in row) == (n <= SMALL.krylov_max_size)
        if "gmres_matvecs" in row:
            assert row["gmres_work"] == row["gmres_matvecs"] * np.count_nonzero(A)
        assert row["splu_factor_nnz_per_state"] == row["splu_factor_nnz"] / s
        assert row["splu_over_vi_work"] == row["splu_work"] / row["vi_work"]
        assert row["dense_over_splu_work"] == row["dense_work"] / row["splu_work"]


def test_scale_fits_every_measure_two_fitted_rows_have(small):
    exps, fitted = small["growth_exponents"], [r for r in small["rows"] if r["size"] >= 6]
    assert list(exps) == list(MEASURES) and exps["gmres_work"] is None  # GMRES ran at N = 5 only
    for key in MEASURES:
        if key != "gmres_work":
            want = growth_exponent([r["states"] for r in fitted], [r[key] for r in fitted])
            assert exps[key] == want, key
    assert_allclose([exps["dense_storage"], exps["vi_storage"]], [2.0, 1.0], rtol=1e-12)
    v = [r["v_uniform_at_a"] for r in small["rows"]]
    assert small["v_uniform_at_a_plateau"] == plateau(SMALL.sizes, v)


@given(st.lists(st.integers(1, 10**6), min_size=2, max_size=8, unique=True),
       st.floats(-3, 3), st.floats(0.1, 100))  # fmt: skip
@example([999_990, 999_995, 10**6], 2.0, 1.0)  # close sizes: the fit must centre both axes
def test_scale_growth_exponent_recovers_a_power_law(states, p, c):
    s = np.asarray(states, dtype=float)
    assert_allclose(growth_exponent(s, c * s**p), p, rtol=1e-7, atol=1e-7)


@given(st.integers(1, 300))
def test_scale_dense_lu_work_is_its_sum(s):
    work = dense_lu_work(s)
    assert type(work) is int  # an exact count, also past 2**53
    assert work == sum((s - 1 - k) ** 2 for k in range(s))


def test_scale_dense_comparison_uses_the_dense_solver_at_any_size(monkeypatch):
    # the planner's default picks the sparse solver above 2000 states (N >= 45)
    calls = []

    def spy(mdp, pi, method="auto"):
        calls.append(method)
        return policy_evaluation(mdp, pi, method)

    monkeypatch.setattr(scale, "policy_evaluation", spy)
    rows = run(SMALL)["rows"]
    assert calls == ["dense"] * sum(r["dense_run"] for r in rows)


def test_scale_plateau_by_hand():
    assert plateau([5, 10, 20, 40], [1.0, 2.0, 3.0, 3.0]) == {"from_size": 20, "value": 3.0}
    assert plateau([5, 10, 20], [1.0, 2.0, 3.0]) == {"from_size": 20, "value": 3.0}
    assert plateau([5, 10, 20], [2.0, 2.0, 2.0]) == {"from_size": 5, "value": 2.0}
    # a tie is exact: a value one ulp away still changes
    assert plateau([5, 10], [1.0, np.nextafter(1.0, 2.0)])["from_size"] == 10


def test_scale_study_is_deterministic():
    cfg = ScaleConfig(sizes=(5, 6), dense_max_size=5, krylov_max_size=6, fit_min_size=5)
    assert dumps_json(run(cfg)) == dumps_json(run(cfg))
    assert json.loads(dumps_json(run(cfg)))["config"]["sizes"] == [5, 6]
