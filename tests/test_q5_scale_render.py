"""The planning-at-scale appendix's renderer on a hand-made three-size fixture; claims flipped.

(The appendix extends Q5's value iteration, hence the file name.) Hand values: at N = 20,
S = 400 and A = 4, so 219 sweeps cost 219 * 400 * 4 = 350 400 multiply-adds; an LU work of
3.504e6 is 10 times that.
"""

from __future__ import annotations

import copy
import json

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
