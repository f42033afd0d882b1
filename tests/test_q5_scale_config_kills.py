"""Appendix (planning at scale): the study's settings, cut-offs and fits, checked by hand.

Written for the mutants of ``bellman.experiments.scale``: the size cut-offs are inclusive (a
size equal to ``dense_max_size`` or ``krylov_max_size`` is solved that way, one above is not),
a fit over fewer than two rows is ``None``, the fitted exponent of an exact power law is its
power, and the refusals are matched in full.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.envs.gridworld import Gridworld
from bellman.experiments.scale import MEASURES, ScaleConfig, dense_lu_work, growth_exponent, run
from helpers import raises_exactly as _raises


def test_q5_scale_config_record_and_messages():
    cfg = ScaleConfig(sizes=np.array([5, 7]), gamma=np.float64(0.5), tol=1e-6, dense_max_size=0,
                      krylov_max_size=np.int64(7), fit_min_size=5)  # fmt: skip
    assert cfg.as_json() == {"sizes": (5, 7), "gamma": 0.5, "tol": 1e-6, "dense_max_size": 0,
                             "krylov_max_size": 7, "fit_min_size": 5}  # fmt: skip
    assert all(type(n) is int for n in cfg.sizes) and type(cfg.krylov_max_size) is int
    _raises("sizes must be a non-empty tuple of integers, got '5' (str)", ScaleConfig, sizes="5")
    _raises("sizes must be a non-empty tuple of integers, got 5 (int)", ScaleConfig, sizes=5)
    _raises("sizes must be a non-empty tuple of integers, got ()", ScaleConfig, sizes=())
    _raises("sizes must be a non-empty tuple of integers, got (5, True)", ScaleConfig,
            sizes=(5, True))  # fmt: skip
    _raises("sizes must be a non-empty tuple of integers, got (5, 6.0)", ScaleConfig,
            sizes=(5, 6.0))  # fmt: skip
    _raises("sizes must be >= 5 (A, B and their targets lie in a 5 x 5 corner), got (4, 10)",
            ScaleConfig, sizes=(4, 10))  # fmt: skip
    _raises("sizes must be strictly increasing, got (5, 10, 10)", ScaleConfig, sizes=(5, 10, 10))
    _raises("sizes must be strictly increasing, got (10, 5)", ScaleConfig, sizes=(10, 5))
    _raises("at least two sizes must be >= fit_min_size = 6 to fit a growth exponent, got sizes "
            "(5, 6)", ScaleConfig, sizes=(5, 6), fit_min_size=6)  # fmt: skip
    assert ScaleConfig(sizes=(5, 6), fit_min_size=5).fit_min_size == 5
    assert ScaleConfig(sizes=(5, 6), fit_min_size=0, dense_max_size=0).dense_max_size == 0
    with pytest.raises(ValueError, match="^gamma must"):
        ScaleConfig(gamma=0.0)
    with pytest.raises(ValueError, match="^tol must"):
        ScaleConfig(tol=-1.0)
    _raises("config must be a ScaleConfig, got 3 (int)", run, 3)


def test_q5_scale_dense_work_and_growth_exponent_by_hand():
    assert [dense_lu_work(s) for s in (1, 2, 3, 4)] == [0, 1, 5, 14]  # sum_k (S - 1 - k)^2
    assert dense_lu_work(np.int64(10)) == 285
    s = np.array([4.0, 16.0, 64.0, 256.0])
    assert_allclose(growth_exponent(s, 7.0 * s**1.5), 1.5, rtol=1e-12)
    assert_allclose(growth_exponent([2, 8], [3, 3]), 0.0, atol=1e-15)
    assert_allclose(growth_exponent([1, 10], [5, 0.5]), -1.0, rtol=1e-12)
    need = "need two 1-D arrays of one length >= 2, got shapes {} and {}"
    _raises(need.format("(1,)", "(1,)"), growth_exponent, [1.0], [1.0])
    _raises(need.format("(2,)", "(3,)"), growth_exponent, [1.0, 2.0], [1.0, 2.0, 3.0])
    _raises(need.format("(2, 1)", "(2, 1)"), growth_exponent, [[1.0], [2.0]], [[1.0], [2.0]])
    positive = "states and costs must be positive to fit on log-log axes"
    _raises(positive, growth_exponent, [0.0, 2.0], [1.0, 2.0])
    _raises(positive, growth_exponent, [1.0, 2.0], [1.0, -2.0])


@pytest.fixture
def cutoffs():  # not module-scoped: each test calls run(), so mutmut runs each on run's mutants
    return run(ScaleConfig(sizes=(5, 6, 7), dense_max_size=6, krylov_max_size=5, fit_min_size=6))


def test_q5_scale_cutoffs_are_inclusive(cutoffs):
    rows = {r["size"]: r for r in cutoffs["rows"]}
    assert list(rows) == [5, 6, 7]
    assert [rows[n]["dense_run"] for n in (5, 6, 7)] == [True, True, False]
    assert ["dense_vs_splu_max_difference" in rows[n] for n in (5, 6, 7)] == [True, True, False]
    assert ["gmres_work" in rows[n] for n in (5, 6, 7)] == [True, False, False]
    for key in ("gmres_matvecs", "gmres_error_bound", "gmres_vs_splu_max_difference"):
        assert key in rows[5] and key not in rows[6]
    for n in (5, 6):
        assert 0.0 <= rows[n]["dense_vs_splu_max_difference"] < 1e-9
    assert 0.0 <= rows[5]["gmres_vs_splu_max_difference"] < 1e-6
    # v*(A) and v_uniform(A) do not depend on the board's size here
    assert rows[5]["v_star_at_a"] == pytest.approx(rows[7]["v_star_at_a"], abs=1e-6)


def test_q5_scale_fits_only_what_two_rows_have(cutoffs):
    exps = cutoffs["growth_exponents"]
    assert list(exps) == list(MEASURES)
    assert exps["gmres_work"] is None  # no fitted row (sizes 6, 7) ran GMRES
    rows = [r for r in cutoffs["rows"] if r["size"] >= 6]
    for key in ("vi_work", "vi_storage", "splu_work", "splu_factor_nnz", "dense_work",
                "dense_storage"):  # fmt: skip
        want = growth_exponent([r["states"] for r in rows], [r[key] for r in rows])
        assert exps[key] == want, key
    assert_allclose(exps["dense_storage"], 2.0, rtol=1e-12)
    assert_allclose(exps["vi_storage"], 1.0, rtol=1e-12)
    assert cutoffs["config"]["fit_min_size"] == 6 and cutoffs["config"]["sizes"] == (5, 6, 7)


def test_q5_scale_settings_keep_python_numbers():
    cfg = ScaleConfig(sizes=(5, 6), gamma=np.float64(0.5), tol=np.float64(1e-6), fit_min_size=5)
    assert type(cfg.gamma) is float and type(cfg.tol) is float
    assert type(dense_lu_work(3)) is int and dense_lu_work(3) == 5
    _raises("n_states must be an integer >= 1, got 0 (int)", dense_lu_work, 0)
    with pytest.raises(ValueError, match="^states must"):
        growth_exponent("abc", [1.0, 2.0])
    with pytest.raises(ValueError, match="^cost must"):
        growth_exponent([1.0, 2.0], "abc")


def _uniform_at_a(n: int, gamma: float) -> tuple[float, int]:
    """v_uniform(A) by a dense solve built from the step function, and nnz(I - gamma P_pi)."""
    world = Gridworld(size=n)
    S = world.n_states
    P, r = np.zeros((S, S)), np.zeros(S)
    for s in range(S):
        for a in ("north", "south", "east", "west"):
            nxt, reward = world.step(world.cell(s), a)
            P[s, world.state(nxt)] += 0.25
            r[s] += 0.25 * reward
    A = np.eye(S) - gamma * P
    return float(np.linalg.solve(A, r)[world.state(world.a)]), int(np.count_nonzero(A))


def test_q5_scale_rows_by_their_definitions_at_another_discount():
    """Each row computed here (no shared fixture): gamma 0.5, both cut-offs at the first size."""
    out = run(ScaleConfig(sizes=(5, 6), gamma=0.5, tol=1e-9, dense_max_size=5,
                          krylov_max_size=5, fit_min_size=5))  # fmt: skip
    for row in out["rows"]:
        n, s = row["size"], row["size"] ** 2
        v_a, nnz = _uniform_at_a(n, 0.5)
        assert row["states"] == s
        assert row["vi_work"] == row["vi_sweeps"] * s * 4 and type(row["vi_sweeps"]) is int
        assert row["vi_storage"] == 2 * s * 4 + 2 * s
        assert row["splu_matrix_nnz"] == nnz
        assert row["v_uniform_at_a"] == pytest.approx(v_a, abs=1e-9)
        # v*(A) at gamma 0.5: the A -> A' -> A cycle is 5 steps, 10 / (1 - 0.5^5)
        assert row["v_star_at_a"] == pytest.approx(10 / (1 - 0.5**5), abs=1e-8)
    first = out["rows"][0]
    assert type(first["gmres_matvecs"]) is int and first["gmres_matvecs"] > 0
    assert first["gmres_work"] == first["gmres_matvecs"] * first["splu_matrix_nnz"]
    assert first["gmres_error_bound"] <= 1e-9
    assert 0.0 <= first["dense_vs_splu_max_difference"] < 1e-9


def test_q5_scale_gmres_follows_the_tolerance():
    loose, tight = (
        run(
            ScaleConfig(sizes=(5, 6), tol=tol, dense_max_size=0, krylov_max_size=5, fit_min_size=5)
        )["rows"][0]  # fmt: skip
        for tol in (1e-2, 1e-12)
    )
    assert loose["gmres_matvecs"] < tight["gmres_matvecs"]
    assert loose["gmres_error_bound"] <= 1e-2 and tight["gmres_error_bound"] <= 1e-12
