"""The planning-at-scale appendix's renderer on a hand-made three-size fixture; claims flipped.

(The appendix extends Q5's value iteration, hence the file name.) Hand values: at N = 20,
S = 400 and A = 4, so 219 sweeps cost 219 * 400 * 4 = 350 400 multiply-adds; an LU work of
3.504e6 is 10 times that.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import scale
from helpers import parse_macros


def _row(n, lu_work, matvecs, v_pi, dense):
    s = n * n
    row = {
        "size": n,
        "states": s,
        "vi_sweeps": 219,
        "vi_work": 219 * s * 4,
        "splu_work": lu_work,
        "splu_factor_nnz": 6 * s,
        "splu_matrix_nnz": 5 * s,
        "splu_error_bound": 3e-12,
        "dense_storage": s * s,
        "dense_work": s**3 / 3,
        "dense_run": dense,
        "gmres_matvecs": matvecs,
        "gmres_error_bound": 5e-9,
        "gmres_vs_splu_max_difference": 2e-9,
        "v_star_at_a": 24.419428,
        "v_uniform_at_a": v_pi,
    }
    if dense:
        row["dense_vs_splu_max_difference"] = 4e-13
    return row


@pytest.fixture
def results() -> dict:
    return {
        "scale": {
            "config": {
                "dense_max_size": 10,
                "fit_min_size": 10,
                "gamma": 0.9,
                "krylov_max_size": 20,
                "sizes": [5, 10, 20],
                "tol": 1e-8,
            },
            "rows": [
                _row(5, 1.0e3, 49, 8.79, True),
                _row(10, 2.0e4, 59, 9.79, True),
                _row(20, 3.504e6, 60, 9.84, False),
            ],
            "growth_exponents": {
                "vi_work": 1.0,
                "vi_storage": 1.0,
                "splu_work": 1.6,
                "splu_factor_nnz": 1.16,
                "gmres_work": 1.01,
                "dense_work": 3.0,
                "dense_storage": 2.0,
            },
        }
    }


def test_q5_scale_render_hand_computed_macros(results):
    out = scale.render(results)
    m = parse_macros(out["scale_macros.tex"])
    assert m["ScaleMaxSize"] == "20"
    assert m["ScaleMaxStates"] == "400"
    assert m["ScaleSweeps"] == "219"
    assert m["ScaleLUOverVIWork"] == "10"
    assert m["ScaleDenseMaxStates"] == "100"
    assert m["ScaleGmresMatvecs"] == "49$--$60"
    assert m["ScaleLUErrorBound"] == "3 \\times 10^{-12}"
    assert m["ScaleExpLUWork"] == "1.60"
    assert m["ScaleLUOrderWords"].startswith("comes close")
    assert all(d["holds"] for d in json.loads(out["claims_scale.json"])["claims"])


def _flip(results, edit):
    r = copy.deepcopy(results)
    edit(r["scale"])
    return r


FLIPS = [
    ("v_star_a_constant", lambda s: s["rows"][1].__setitem__("v_star_at_a", 24.5)),
    ("v_uniform_a_rises", lambda s: s["rows"][2].__setitem__("v_uniform_at_a", 9.0)),
    ("sweeps_same_at_every_size", lambda s: s["rows"][2].__setitem__("vi_sweeps", 220)),
    ("gmres_nearly_constant", lambda s: s["rows"][2].__setitem__("gmres_matvecs", 120)),
    ("lu_vi_gap_widens", lambda s: s["rows"][2].__setitem__("splu_work", 1.0e4)),
    ("lu_superlinear", lambda s: s["growth_exponents"].__setitem__("splu_factor_nnz", 0.99)),
    ("vi_work_linear", lambda s: s["growth_exponents"].__setitem__("vi_storage", 1.1)),
    ("gmres_work_linear", lambda s: s["growth_exponents"].__setitem__("gmres_work", 1.1)),
]


@pytest.mark.parametrize(("claim", "edit"), FLIPS)
def test_q5_scale_render_refuses_a_false_claim(results, claim, edit):
    with pytest.raises(ClaimError, match=f"scale:{claim} "):
        scale.render(_flip(results, edit))


def test_q5_scale_render_words_follow_the_data(results):
    before = parse_macros(scale.render(results)["scale_macros.tex"])["ScaleLUOrderWords"]
    r = _flip(results, lambda s: s["growth_exponents"].__setitem__("splu_work", 1.97))
    m = parse_macros(scale.render(r)["scale_macros.tex"])
    assert before == "comes close (its exponent is within $0.2$ of $3/2$)"  # 1.60
    assert m["ScaleLUOrderWords"] == "does not come close on these grids"


def test_q5_scale_every_claim_has_a_flip_test(results):
    # A new claim in the renderer must come with a case above that makes it false.
    record = json.loads(scale.render(results)["claims_scale.json"])
    required = sorted(d["name"] for d in record["claims"] if d["kind"] == "require")
    worded = sorted(d["name"] for d in record["claims"] if d["kind"] == "choose")
    assert required == sorted(name for name, _ in FLIPS)
    assert worded == ["ScaleLUOrderWords"]  # both wordings: test_..._words_follow_the_data


def test_q5_scale_gmres_claims_only_where_gmres_ran(results):
    # Without Krylov rows or a GMRES exponent the two GMRES claims are not made at all.
    r = copy.deepcopy(results)
    del r["scale"]["growth_exponents"]["gmres_work"]
    names = {d["name"] for d in json.loads(scale.render(r)["claims_scale.json"])["claims"]}
    assert "gmres_work_linear" not in names


def test_q5_scale_render_every_macro_by_hand(results):
    """Every macro from the fixture, worked out by hand.

    N = 5, 10, 20 (S = 25, 100, 400); VI work 219 * 4 * S = 21 900, 87 600, 350 400. At
    N = 20: LU work 3.504e6 (10 x VI), nnz 6 S = 2 400, dense storage S^2 = 1.6e5, dense work
    S^3 / 3 = 2.13e7 (6.1 x LU). Fitted sizes start at N = 10. Every bound is rounded up to
    one digit.
    """
    m = parse_macros(scale.render(results)["scale_macros.tex"])
    assert m == {
        "ScaleGamma": "0.9",
        "ScaleTol": "1 \\times 10^{-8}",
        "ScaleMinSize": "5",
        "ScaleMaxSize": "20",
        "ScaleMaxStates": "400",
        "ScaleDenseMaxSize": "10",
        "ScaleDenseMaxStates": "100",
        "ScaleKrylovMaxSize": "20",
        "ScaleFitMinSize": "10",
        "ScaleFitMinStates": "100",
        "ScaleSweeps": "219",
        "ScaleVStarA": "24.42",
        "ScaleVUniformAMin": "8.79",
        "ScaleVUniformAMax": "9.84",
        "ScaleVIWorkMax": "3.50 \\times 10^{5}",
        "ScaleLUWorkMax": "3.50 \\times 10^{6}",
        "ScaleLUOverVIWork": "10",
        "ScaleLUNnzMax": "2.40 \\times 10^{3}",
        "ScaleLUPerStateMax": "6.0",
        "ScaleLUPerStateFitMin": "6.0",
        "ScaleLUErrorBound": "3 \\times 10^{-12}",
        "ScaleDenseStorageMax": "2 \\times 10^{5}",
        "ScaleDenseWorkMax": "2.1 \\times 10^{7}",
        "ScaleDenseOverLUWork": "6 \\times 10^{0}",
        "ScaleDenseTBMax": "0",
        "ScaleLUOrderWords": "comes close (its exponent is within $0.2$ of $3/2$)",
        "ScaleExpVIWork": "1.00",
        "ScaleExpVIStorage": "1.00",
        "ScaleExpLUWork": "1.60",
        "ScaleExpLUNnz": "1.16",
        "ScaleExpGmresWork": "1.01",
        "ScaleExpDenseWork": "3.00",
        "ScaleExpDenseStorage": "2.00",
        "ScaleDenseVsSparse": "4 \\times 10^{-13}",
        "ScaleGmresMatvecs": "49$--$60",
        "ScaleGmresErrorBound": "5 \\times 10^{-9}",
        "ScaleGmresVsSparse": "2 \\times 10^{-9}",
    }


def test_q5_scale_render_table_by_hand(results):
    table = scale.render(results)["scale_table.tex"]
    assert table == (
        "\\begin{tabular}{rrrrrrrrr}\n\\toprule\n"
        "$N$ & $S=N^2$ & sweeps $T$ & VI work & $\\mathrm{nnz}(L+U)$ & per state & LU work & "
        "GMRES & dense work \\\\\n\\midrule\n"
        "$5$ & $25$ & $219$ & $2.19 \\times 10^{4}$ & $1.50 \\times 10^{2}$ & $6.0$ & "
        "$1.00 \\times 10^{3}$ & $49$ & $5.2 \\times 10^{3}$ \\\\\n"
        "$10$ & $100$ & $219$ & $8.76 \\times 10^{4}$ & $6.00 \\times 10^{2}$ & $6.0$ & "
        "$2.00 \\times 10^{4}$ & $59$ & $3.3 \\times 10^{5}$ \\\\\n"
        "$20$ & $400$ & $219$ & $3.50 \\times 10^{5}$ & $2.40 \\times 10^{3}$ & $6.0$ & "
        "$3.50 \\times 10^{6}$ & $60$ & $2.1 \\times 10^{7}$$^\\dagger$ \\\\\n"
        "\\bottomrule\n\\end{tabular}\n"
    )


def test_q5_scale_render_picks_the_right_row_for_each_macro(results):
    """Rows given out of order, each with its own fill and bounds, so each macro's row shows.

    nnz per state 4.0 (N = 5), 5.5 (N = 10, the first fitted), 6.25 (N = 20); LU error
    bounds 1e-12, 7.2e-12, 2e-12 (largest 7.2e-12, up to 8e-12); dense storage at N = 20 of
    2.56e12 entries = 20.48 TB at 8 bytes, rounded to 20 TB.
    """
    r = copy.deepcopy(results)
    rows = r["scale"]["rows"]
    rows[0].update(splu_factor_nnz=100, splu_error_bound=1e-12, v_uniform_at_a=8.0)
    rows[1].update(splu_factor_nnz=550, splu_error_bound=7.2e-12)
    rows[1].update(dense_vs_splu_max_difference=9.5e-13, gmres_error_bound=1.01e-8)
    rows[2].update(splu_factor_nnz=2500, splu_error_bound=2e-12, dense_storage=2.56e12)
    rows[2].update(gmres_vs_splu_max_difference=3.3e-9)
    del rows[0]["gmres_matvecs"]
    r["scale"]["rows"] = [rows[2], rows[0], rows[1]]
    r["scale"]["config"].update(gamma=0.95, tol=4e-6)
    r["scale"]["growth_exponents"] = {
        "vi_work": 1.02,
        "vi_storage": 0.99,
        "splu_work": 1.6,
        "splu_factor_nnz": 1.2,
    }  # no GMRES or dense exponents: their macros are not written
    out = scale.render(r)
    m = parse_macros(out["scale_macros.tex"])
    assert m["ScaleGamma"] == "0.95"
    assert m["ScaleTol"] == "4 \\times 10^{-6}"
    assert m["ScaleMinSize"] == "5" and m["ScaleMaxSize"] == "20"
    assert m["ScaleLUNnzMax"] == "2.50 \\times 10^{3}"
    assert m["ScaleLUPerStateMax"] == "6.2"  # 6.25 to one decimal, half to even
    assert m["ScaleLUPerStateFitMin"] == "5.5"
    assert m["ScaleLUErrorBound"] == "8 \\times 10^{-12}"
    assert m["ScaleVUniformAMin"] == "8.00"
    assert m["ScaleDenseStorageMax"] == "3 \\times 10^{12}"
    assert m["ScaleDenseTBMax"] == "20"
    assert m["ScaleDenseVsSparse"] == "1 \\times 10^{-12}"  # 9.5e-13 rounds up past 9
    assert m["ScaleGmresMatvecs"] == "59$--$60"
    assert m["ScaleGmresErrorBound"] == "2 \\times 10^{-8}"
    assert m["ScaleGmresVsSparse"] == "4 \\times 10^{-9}"
    assert [k for k in m if k.startswith("ScaleExp")] == [
        "ScaleExpVIWork",
        "ScaleExpVIStorage",
        "ScaleExpLUWork",
        "ScaleExpLUNnz",
    ]
    assert m["ScaleExpVIWork"] == "1.02" and m["ScaleExpLUNnz"] == "1.20"
    lines = out["scale_table.tex"].splitlines()
    assert lines[4].startswith("$5$ & $25$ & ") and " & -- & " in lines[4]
    assert lines[5].startswith("$10$ & ") and lines[6].startswith("$20$ & ")
    assert lines[5].split(" & ")[5] == "$5.5$"


def test_q5_scale_render_without_dense_or_krylov_rows(results):
    r = copy.deepcopy(results)
    for row in r["scale"]["rows"]:
        row["dense_run"] = False
        row.pop("dense_vs_splu_max_difference", None)
        del row["gmres_matvecs"]
    m = parse_macros(scale.render(r)["scale_macros.tex"])
    for name in ("ScaleDenseVsSparse", "ScaleGmresMatvecs", "ScaleGmresErrorBound"):
        assert name not in m
    assert "ScaleGmresVsSparse" not in m
    table = scale.render(r)["scale_table.tex"]
    assert table.count("$^\\dagger$") == 3 and table.count(" & -- & ") == 3
    r["scale"]["rows"][0]["dense_run"] = "yes"
    with pytest.raises(ValueError, match="dense_run"):
        scale.render(r)


def test_q5_scale_upper_rounds_up_to_one_digit():
    assert scale._upper(0.0) == "0" and scale._upper(-2.0) == "0"
    assert scale._upper(3e-12) == "3 \\times 10^{-12}"  # an exact digit stays
    assert scale._upper(3.01e-12) == "4 \\times 10^{-12}"
    assert scale._upper(100.0) == "1 \\times 10^{2}"
    assert scale._upper(1.01) == "2 \\times 10^{0}"
    assert scale._upper(9.5e-3) == "1 \\times 10^{-2}"  # 10 x 10^-3 is written 1 x 10^-2
    assert scale._upper(np.float32(0.25)) == "3 \\times 10^{-1}"
    assert scale._range([3, 3]) == "3"
    assert scale._range([5, 2, 9]) == "2$--$9"
    assert scale._range([1000, 12000]) == "1\\,000$--$12\\,000"


def _exp(**exponents):
    """An edit setting growth exponents."""
    return lambda s: s["growth_exponents"].update(**exponents)


@pytest.mark.parametrize(
    ("claim", "edit", "holds"),
    [
        # v*(A) may differ by tol at most
        ("v_star_a_constant", lambda s: s["rows"][1].update(v_star_at_a=24.419428 + 5e-9), True),
        ("v_star_a_constant", lambda s: s["rows"][1].update(v_star_at_a=24.419428 + 2e-8), False),
        # v_pi(A) may dip by less than tol, but must end higher than it starts
        ("v_uniform_a_rises", lambda s: s["rows"][2].update(v_uniform_at_a=9.79 - 5e-9), True),
        ("v_uniform_a_rises", lambda s: s["rows"][1].update(v_uniform_at_a=9.9), False),
        ("v_uniform_a_rises", lambda s: [r.update(v_uniform_at_a=8.79) for r in s["rows"]], False),
        # exponents within 0.05 of 1
        ("vi_work_linear", _exp(vi_work=1.04, vi_storage=0.96), True),
        ("vi_work_linear", _exp(vi_work=1.06), False),
        ("vi_work_linear", _exp(vi_work=0.94), False),
        ("gmres_work_linear", _exp(gmres_work=0.94), False),
        # GMRES products within a factor 1.5
        ("gmres_nearly_constant", lambda s: s["rows"][0].update(gmres_matvecs=40), True),
        ("gmres_nearly_constant", lambda s: s["rows"][0].update(gmres_matvecs=39), False),
        ("lu_superlinear", _exp(splu_work=1.0), False),
        ("lu_superlinear", _exp(splu_factor_nnz=1.0), False),
        # the LU / VI ratio must grow strictly: 1e3 / 21 900 < 2e4 / 87 600 < 3.504e6 / 350 400
        ("lu_vi_gap_widens", lambda s: s["rows"][1].update(splu_work=87600 * 1e3 / 21900), False),
    ],
)  # fmt: skip
def test_q5_scale_render_claims_at_their_edges(results, claim, edit, holds):
    r = _flip(results, edit)
    if holds:
        record = json.loads(scale.render(r)["claims_scale.json"])
        assert {d["name"]: d["holds"] for d in record["claims"]}[claim] is True
    else:
        with pytest.raises(ClaimError, match=f"scale:{claim} "):
            scale.render(r)


@pytest.mark.parametrize(
    ("exponent", "close"), [(1.31, True), (1.69, True), (1.29, False), (1.71, False)]
)
def test_q5_scale_render_lu_order_words_within_two_tenths(results, exponent, close):
    r = _flip(results, _exp(splu_work=exponent))
    m = parse_macros(scale.render(r)["scale_macros.tex"])
    assert m["ScaleLUOrderWords"].startswith("comes close" if close else "does not come close")


def test_q5_scale_render_claims_record_their_numbers(results):
    record = json.loads(scale.render(results)["claims_scale.json"])
    d = {x["name"]: x["numbers"] for x in record["claims"]}
    assert d["v_star_a_constant"] == {"v_star_at_a": [24.419428] * 3, "tol": 1e-8}
    assert d["v_uniform_a_rises"] == {"v_uniform_at_a": [8.79, 9.79, 9.84]}
    assert d["sweeps_same_at_every_size"] == {"sweeps": [219, 219, 219]}
    assert d["vi_work_linear"] == {"vi_work": 1.0, "vi_storage": 1.0}
    assert d["gmres_nearly_constant"] == {"matvecs": [49, 59, 60]}
    assert d["lu_superlinear"] == {"nnz": 1.16, "work": 1.6}
    assert d["ScaleLUOrderWords"] == {"work": 1.6}
    assert d["lu_vi_gap_widens"]["ratio"] == pytest.approx([1e3 / 21900, 2e4 / 87600, 10.0])
    assert d["gmres_work_linear"] == {"gmres_work": 1.01}
