"""The scale appendix's renderer on a hand-made study: macros and tables print their data.

Bounds are rounded up, as the prose says "below" them, and every claim flips.
"""

from __future__ import annotations

import json
import math
import re

import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.results import ResultsError
from bellman.reporting.sections import scale


def _rows(r):
    return sorted(r["scale"]["rows"], key=lambda x: x["states"])


def _last(r, key):
    return _rows(r)[-1][key]


def _p(r, key):
    return r["scale"]["growth_exponents"][key]


NUMBERS = {
    "ScaleGamma": lambda r: r["scale"]["config"]["gamma"],
    "ScaleTol": lambda r: r["scale"]["config"]["tol"],
    "ScaleMinSize": lambda r: _rows(r)[0]["size"],
    "ScaleMaxSize": lambda r: _last(r, "size"),
    "ScaleMaxStates": lambda r: _last(r, "states"),
    "ScaleDenseMaxSize": lambda r: r["scale"]["config"]["dense_max_size"],
    "ScaleDenseMaxStates": lambda r: r["scale"]["config"]["dense_max_size"] ** 2,
    "ScaleKrylovMaxSize": lambda r: r["scale"]["config"]["krylov_max_size"],
    "ScaleFitMinSize": lambda r: r["scale"]["config"]["fit_min_size"],
    "ScaleFitMinStates": lambda r: r["scale"]["config"]["fit_min_size"] ** 2,
    "ScaleSweeps": lambda r: _rows(r)[0]["vi_sweeps"],
    "ScaleVStarA": lambda r: _last(r, "v_star_at_a"),
    "ScaleVUniformAMin": lambda r: _rows(r)[0]["v_uniform_at_a"],
    "ScaleVUniformAMax": lambda r: r["scale"]["v_uniform_at_a_plateau"]["value"],
    "ScaleVUniformAPlateauSize": lambda r: r["scale"]["v_uniform_at_a_plateau"]["from_size"],
    "ScaleVIWorkMax": lambda r: _last(r, "vi_work"),
    "ScaleLUWorkMax": lambda r: _last(r, "splu_work"),
    "ScaleLUOverVIWork": lambda r: _last(r, "splu_over_vi_work"),
    "ScaleLUNnzMax": lambda r: _last(r, "splu_factor_nnz"),
    "ScaleLUPerStateMax": lambda r: _last(r, "splu_factor_nnz_per_state"),
    "ScaleLUPerStateFitMin": lambda r: _rows(r)[1]["splu_factor_nnz_per_state"],
    "ScaleDenseStorageMax": lambda r: _last(r, "dense_storage"),
    "ScaleDenseWorkMax": lambda r: _last(r, "dense_work"),
    "ScaleDenseOverLUWork": lambda r: _last(r, "dense_over_splu_work"),
    "ScaleDenseTBMax": lambda r: 8 * _last(r, "dense_storage") / 1e12,
    "ScaleLinearTol": lambda r: scale.LINEAR_ATOL,
    "ScaleNearlyConstant": lambda r: scale.NEARLY_CONSTANT,
}
for _key, _suffix in {
    "vi_work": "VIWork",
    "vi_storage": "VIStorage",
    "splu_work": "LUWork",
    "splu_factor_nnz": "LUNnz",
    "gmres_work": "GmresWork",
    "dense_work": "DenseWork",
    "dense_storage": "DenseStorage",
}.items():
    NUMBERS[f"ScaleExp{_suffix}"] = lambda r, k=_key: _p(r, k)
#: Upper bounds, printed rounded up to one digit: the datum <= the print < 10 x the datum.
UPPER = {
    "ScaleLUErrorBound": lambda r: max(x["splu_error_bound"] for x in _rows(r)),
    "ScaleGmresErrorBound": lambda r: max(x.get("gmres_error_bound", 0) for x in _rows(r)),
    "ScaleGmresVsSparse": lambda r: max(x.get("gmres_vs_splu_max_difference", 0) for x in _rows(r)),
    "ScaleDenseVsSparse": lambda r: max(x.get("dense_vs_splu_max_difference", 0) for x in _rows(r)),
}


def test_scale_every_macro_prints_its_datum(scale_results, macros, printed, number, prose):
    out = macros(scale.render(scale_results)["scale_macros.tex"])
    m = [x["gmres_matvecs"] for x in _rows(scale_results) if "gmres_matvecs" in x]
    assert out["ScaleGmresMatvecs"] == f"{min(m)}$--${max(m)}"
    assert out["ScaleLUOrderWords"].startswith("comes close")
    assert set(out) == set(NUMBERS) | set(UPPER) | {"ScaleGmresMatvecs", "ScaleLUOrderWords"}
    for name, datum in NUMBERS.items():
        shown, half = number(out[name])
        value = float(datum(scale_results))
        # A ratio or a count printed as a whole number is rounded to it.
        assert abs(shown - value) <= max(half, 0.5) * (1 + 1e-9), name
        if "." in out[name] or "times" in out[name]:
            printed(out[name], value, name)
    for name, datum in UPPER.items():
        shown, _ = number(out[name])
        assert datum(scale_results) <= shown < 10 * datum(scale_results), name
        assert re.fullmatch(r"\d \\times 10\^\{-?\d+\}", out[name]), name
        unit = 10.0 ** math.floor(math.log10(shown))  # one digit below is below the datum
        assert (round(shown / unit) - 1) * unit < datum(scale_results) * (1 - 1e-9), name
    used = set(re.findall(r"\\(Scale[A-Za-z]+)", prose("appendix")[1]))
    assert used <= set(out), f"the prose uses undefined macros: {used - set(out)}"


def test_scale_table_prints_every_row(scale_results, cells, printed):
    rows = cells(scale.render(scale_results)["scale_table.tex"])
    data = _rows(scale_results)
    assert len(rows) == len(data)
    for row, d in zip(rows, data, strict=True):
        keys = ["size", "states", "vi_sweeps", "vi_work", "splu_factor_nnz"]
        keys += ["splu_factor_nnz_per_state", "splu_work"]
        for cell, key in zip(row, keys, strict=False):
            printed(cell, d[key], key)
        if "gmres_matvecs" in d:
            printed(row[7], d["gmres_matvecs"], "gmres")
        else:
            assert row[7] == "--"
        printed(row[8], d["dense_work"], "dense")
        assert row[8].endswith("$^\\dagger$") != d["dense_run"]


def test_scale_render_decides_exactly_the_claims_the_prose_names(scale_results, prose, decisions):
    record = decisions(scale.render(scale_results))
    named, tex = prose("appendix")
    assert {d["name"] for d in record if d["kind"] == "require"} == named
    assert "\\ScaleLUOrderWords" in tex and all(d["holds"] for d in record)
    assert all(v is not None for d in record for v in d["numbers"].values())


def _row(i, key, value):
    def edit(r):
        r["scale"]["rows"][i][key] = value

    return edit


def _exp(key, value):
    def edit(r):
        r["scale"]["growth_exponents"][key] = value

    return edit


FLIPS = {
    "scale-solves-agree": _row(0, "gmres_error_bound", 2e-8),
    "scale-sweeps-same-at-every-size": _row(2, "vi_sweeps", 220),
    "scale-vi-work-linear": _exp("vi_storage", 1.06),
    "scale-v-star-a-constant": _row(3, "v_star_at_a", 24.4),
    "scale-v-uniform-a-rises": _row(1, "v_uniform_at_a", 8.0),
    "scale-gmres-nearly-constant": _row(2, "gmres_matvecs", 80),
    "scale-gmres-work-linear": _exp("gmres_work", 1.2),
    "scale-lu-superlinear": _exp("splu_factor_nnz", 0.99),
    "scale-lu-vi-gap-widens": _row(3, "splu_over_vi_work", 0.01),
    "scale-linear-methods": _exp("splu_work", 1.04),
}


def test_scale_every_claim_has_a_flip(scale_results, decisions):
    record = decisions(scale.render(scale_results))
    assert set(FLIPS) == {d["name"] for d in record if d["kind"] == "require"}


@pytest.mark.parametrize("name", sorted(FLIPS))
def test_scale_claim_refused_when_the_data_contradict_it(scale_results, name):
    FLIPS[name](scale_results)
    with pytest.raises(ClaimError) as err:
        scale.render(scale_results)
    assert err.value.claim == name and err.value.section == "scale"


def test_scale_words_follow_the_lu_exponent(scale_results, macros):
    scale_results["scale"]["growth_exponents"]["splu_work"] = 1.75
    out = macros(scale.render(scale_results)["scale_macros.tex"])
    assert out["ScaleLUOrderWords"].startswith("does not come close")


def test_scale_refuses_a_row_whose_dense_flag_is_no_bool(scale_results):
    scale_results["scale"]["rows"][0]["dense_run"] = 1
    with pytest.raises(ResultsError, match=r"scale\.rows\[0\]\.dense_run.*boolean"):
        scale.render(scale_results)


def test_scale_table_names_its_columns_and_prints_one_precision_each(scale_results, cells, digits):
    rows = cells(scale.render(scale_results)["scale_table.tex"], header=True)
    assert rows[0] == ["$N$", "$S=N^2$", "sweeps $T$", "VI work", "$\\mathrm{nnz}(L+U)$",
                       "per state", "LU work", "GMRES", "dense work"]  # fmt: skip
    for row in rows[1:]:
        assert [digits(row[i]) for i in range(7)] == [0, 0, 0, 2, 2, 1, 2]
        assert digits(row[8]) == 1


@pytest.mark.parametrize("step", [1, 2, 3])
def test_scale_a_dip_of_the_lu_vi_ratio_at_any_one_step_is_refused(scale_results, step):
    rows = _rows(scale_results)  # the ratio doubles at each step: 0.9 x the one before dips once
    rows[step]["splu_over_vi_work"] = 0.9 * rows[step - 1]["splu_over_vi_work"]
    with pytest.raises(ClaimError) as err:
        scale.render(scale_results)
    assert err.value.claim == "scale-lu-vi-gap-widens"


@pytest.mark.parametrize("key", ["splu_work", "dense_work"])
def test_scale_an_exponent_at_the_linear_limit_is_not_faster_than_linear(scale_results, key):
    scale_results["scale"]["growth_exponents"][key] = 1 + scale.LINEAR_ATOL
    with pytest.raises(ClaimError) as err:
        scale.render(scale_results)
    assert err.value.claim == "scale-linear-methods"


def test_scale_a_study_without_a_dense_solve_is_refused_on_numbers(scale_results):
    for row in scale_results["scale"]["rows"]:
        row["dense_run"] = False
        row.pop("dense_vs_splu_max_difference", None)
    with pytest.raises(ClaimError) as err:
        scale.render(scale_results)
    assert err.value.claim == "scale-solves-agree"
    judged = re.findall(r"(\w+) = ([^,]+)", str(err.value).split(": ", 1)[1])
    assert len(judged) == 5, judged  # tol and the four bounds, each a number (none measured: 0)
    assert all(isinstance(json.loads(v), float) for _, v in judged), judged


def test_scale_v_star_at_a_spread_by_exactly_the_tolerance_is_constant(scale_results, decisions):
    rows, cfg = scale_results["scale"]["rows"], scale_results["scale"]["config"]
    v = rows[0]["v_star_at_a"]
    rows[-1]["v_star_at_a"] = v + cfg["tol"]
    cfg["tol"] = rows[-1]["v_star_at_a"] - v  # the spread as the claim computes it, exactly
    (claim,) = [d for d in decisions(scale.render(scale_results)) if "v-star" in d["name"]]
    assert claim["holds"] and claim["numbers"]["tol"] == cfg["tol"] > 0


def test_scale_the_linear_methods_claim_records_every_exponent_it_compares(scale_results, recorded):
    exps = scale_results["scale"]["growth_exponents"]
    out = scale.render(scale_results)
    linear, faster = ("vi_work", "gmres_work"), ("splu_work", "dense_work")
    recorded(out, "scale-linear-methods", *({k: exps[k] for k in ks} for ks in (linear, faster)))


def test_scale_a_plateau_from_the_smallest_board_is_no_rise(scale_results):
    rows = scale_results["scale"]["rows"]
    flat = scale_results["scale"]["v_uniform_at_a_plateau"]
    for row in rows:
        row["v_uniform_at_a"] = flat["value"]
    flat["from_size"] = min(r["size"] for r in rows)  # one value before: nothing rises
    with pytest.raises(ClaimError) as err:
        scale.render(scale_results)
    assert err.value.claim == "scale-v-uniform-a-rises"


def test_scale_a_round_tolerance_prints_without_trailing_zeros(scale_results, macros, number):
    tol = scale_results["scale"]["config"]["tol"]
    assert f"{tol:.0e}" == "1e-08"  # the fixture's tolerance is a power of ten
    out = macros(scale.render(scale_results)["scale_macros.tex"])["ScaleTol"]
    assert "." not in out and number(out)[0] == pytest.approx(tol, rel=1e-12), out
