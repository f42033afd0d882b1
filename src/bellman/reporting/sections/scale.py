"""Appendix, planning at scale: macros and the table of cost measures per grid size."""

from __future__ import annotations

import math
from typing import Any

from bellman.reporting.claims import Claims
from bellman.reporting.tex import fmt, fmt_int, fmt_sci, macro, tabular
from bellman.schema import read

#: Macro suffix for each fitted growth exponent (``\ScaleExp<suffix>``).
_EXPONENTS = {
    "vi_work": "VIWork",
    "vi_storage": "VIStorage",
    "splu_work": "LUWork",
    "splu_factor_nnz": "LUNnz",
    "gmres_work": "GmresWork",
    "dense_work": "DenseWork",
    "dense_storage": "DenseStorage",
}


#: "Grows linearly": a fitted exponent within this of 1 (the text states it).
LINEAR_ATOL = 0.05
#: "Nearly the same number at every size": the largest count within this factor of the least.
NEARLY_CONSTANT = 1.5


def _upper(x: float) -> str:
    """``m \\times 10^{e}`` with one digit ``m``, rounded *up*: the text says "below" it."""
    x = float(x)
    if x <= 0.0:
        return "0"
    e = math.floor(math.log10(x))
    m = math.ceil(x / 10.0**e * (1 - 1e-12))  # the factor absorbs rounding of an exact digit
    if m >= 10:
        m, e = 1, e + 1
    return f"{m} \\times 10^{{{e}}}"


def _range(values: list[int]) -> str:
    lo, hi = min(values), max(values)
    return fmt_int(lo) if lo == hi else f"{fmt_int(lo)}$--${fmt_int(hi)}"


def _rows(results: dict[str, Any]) -> list[dict[str, Any]]:
    """The rows of the study by increasing size, each leaf read through the schema."""
    n = len(read(results, "scale.rows"))
    rows = [
        {
            k: read(results, ("scale", "rows", str(i), k))
            for k in read(results, ("scale", "rows", str(i)))
        }
        for i in range(n)
    ]
    return sorted(rows, key=lambda r: r["states"])


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render ``scale_macros.tex`` and ``scale_table.tex`` from ``results['scale']``.

    :class:`~bellman.reporting.claims.ClaimError` if the results contradict what
    appendix.tex says of them (``claims_scale.json`` records every decision).
    """
    sc = read(results, "scale")
    cfg = sc["config"]
    rows = _rows(results)
    largest = rows[-1]
    dense = [r for r in rows if r["dense_run"]]
    krylov = [r for r in rows if "gmres_matvecs" in r]
    fitted = [r for r in rows if r["size"] >= cfg["fit_min_size"]]
    c = Claims("scale")
    words = _claims(sc, rows, c)
    m = [
        macro("ScaleGamma", fmt(cfg["gamma"], 1 if round(cfg["gamma"], 1) == cfg["gamma"] else 2)),
        macro("ScaleTol", fmt_sci(cfg["tol"], 0)),
        macro("ScaleMinSize", fmt_int(rows[0]["size"])),
        macro("ScaleMaxSize", fmt_int(largest["size"])),
        macro("ScaleMaxStates", fmt_int(largest["states"])),
        macro("ScaleDenseMaxSize", fmt_int(cfg["dense_max_size"])),
        macro("ScaleDenseMaxStates", fmt_int(cfg["dense_max_size"] ** 2)),
        macro("ScaleKrylovMaxSize", fmt_int(cfg["krylov_max_size"])),
        macro("ScaleFitMinSize", fmt_int(fitted[0]["size"])),
        macro("ScaleFitMinStates", fmt_int(fitted[0]["states"])),
        macro("ScaleSweeps", _range([r["vi_sweeps"] for r in rows])),
        macro("ScaleVStarA", fmt(largest["v_star_at_a"], 2)),
        macro("ScaleVUniformAMin", fmt(rows[0]["v_uniform_at_a"], 2)),
        macro("ScaleVUniformAMax", fmt(sc["v_uniform_at_a_plateau"]["value"], 2)),
        macro("ScaleVIWorkMax", fmt_sci(largest["vi_work"], 2)),
        macro("ScaleLUWorkMax", fmt_sci(largest["splu_work"], 2)),
        macro("ScaleLUOverVIWork", fmt_int(round(largest["splu_over_vi_work"]))),
        macro("ScaleLUNnzMax", fmt_sci(largest["splu_factor_nnz"], 2)),
        macro("ScaleLUPerStateMax", fmt(largest["splu_factor_nnz_per_state"], 1)),
        macro("ScaleLUPerStateFitMin", fmt(fitted[0]["splu_factor_nnz_per_state"], 1)),
        macro("ScaleLUErrorBound", _upper(max(r["splu_error_bound"] for r in rows))),
        macro("ScaleDenseStorageMax", fmt_sci(largest["dense_storage"], 0)),
        macro("ScaleDenseWorkMax", fmt_sci(largest["dense_work"], 1)),
        macro("ScaleDenseOverLUWork", fmt_sci(largest["dense_over_splu_work"], 0)),
        macro("ScaleLinearTol", fmt(LINEAR_ATOL, 2)),
        macro("ScaleNearlyConstant", fmt(NEARLY_CONSTANT, 1)),
        macro("ScaleVUniformAPlateauSize", fmt_int(sc["v_uniform_at_a_plateau"]["from_size"])),
        macro("ScaleDenseTBMax", fmt_int(round(8 * largest["dense_storage"] / 1e12))),
    ]
    m += words
    for key, suffix in _EXPONENTS.items():
        p = sc["growth_exponents"].get(key)
        if p is not None:
            m.append(macro(f"ScaleExp{suffix}", fmt(p, 2)))
    if dense:
        m.append(
            macro(
                "ScaleDenseVsSparse",
                _upper(max(r["dense_vs_splu_max_difference"] for r in dense)),
            )
        )
    if krylov:
        m += [
            macro("ScaleGmresMatvecs", _range([r["gmres_matvecs"] for r in krylov])),
            macro("ScaleGmresErrorBound", _upper(max(r["gmres_error_bound"] for r in krylov))),
            macro(
                "ScaleGmresVsSparse",
                _upper(max(r["gmres_vs_splu_max_difference"] for r in krylov)),
            ),
        ]
    table_rows = []
    for r in rows:
        dense_work = f"${fmt_sci(r['dense_work'], 1)}$" + ("" if r["dense_run"] else r"$^\dagger$")
        table_rows.append(
            [
                f"${fmt_int(r['size'])}$",
                f"${fmt_int(r['states'])}$",
                f"${fmt_int(r['vi_sweeps'])}$",
                f"${fmt_sci(r['vi_work'], 2)}$",
                f"${fmt_sci(r['splu_factor_nnz'], 2)}$",
                f"${fmt(r['splu_factor_nnz_per_state'], 1)}$",
                f"${fmt_sci(r['splu_work'], 2)}$",
                f"${fmt_int(r['gmres_matvecs'])}$" if "gmres_matvecs" in r else "--",
                dense_work,
            ]
        )
    table = tabular(
        [
            "$N$",
            "$S=N^2$",
            "sweeps $T$",
            r"VI work",
            r"$\mathrm{nnz}(L+U)$",
            r"per state",
            r"LU work",
            r"GMRES",
            r"dense work",
        ],
        table_rows,
        align="rrrrrrrrr",
    )
    return {
        "scale_macros.tex": "".join(m),
        "scale_table.tex": table,
        "claims_scale.json": c.record(),
    }


def _claims(sc: dict[str, Any], rows: list[dict[str, Any]], c: Claims) -> list[str]:
    """Decide every ``\\claim{scale-...}`` of appendix.tex; return the word macros."""
    m: list[str] = []
    cfg = sc["config"]
    tol = cfg["tol"]
    p = sc["growth_exponents"]
    krylov = [r for r in rows if "gmres_matvecs" in r]
    dense = [r for r in rows if r["dense_run"]]
    bounds = {
        "lu": max(r["splu_error_bound"] for r in rows),
        "gmres": max((r["gmres_error_bound"] for r in krylov), default=0.0),
        "gmres_vs_lu": max((r["gmres_vs_splu_max_difference"] for r in krylov), default=0.0),
        "dense_vs_lu": max((r["dense_vs_splu_max_difference"] for r in dense), default=0.0),
    }
    c.require(
        "scale-solves-agree",
        bool(krylov) and bool(dense) and bounds["gmres"] <= tol and bounds["gmres_vs_lu"] <= tol,
        tol=tol,
        **bounds,
    )
    sweeps = [r["vi_sweeps"] for r in rows]
    c.require("scale-sweeps-same-at-every-size", len(set(sweeps)) == 1, sweeps=sweeps)
    c.require(
        "scale-vi-work-linear",
        abs(p["vi_work"] - 1) < LINEAR_ATOL and abs(p["vi_storage"] - 1) < LINEAR_ATOL,
        vi_work=p["vi_work"],
        vi_storage=p["vi_storage"],
    )
    v_a = [r["v_star_at_a"] for r in rows]
    c.require("scale-v-star-a-constant", max(v_a) - min(v_a) <= tol, v_star_at_a=v_a, tol=tol)
    v_pi = [r["v_uniform_at_a"] for r in rows]
    flat = sc["v_uniform_at_a_plateau"]
    before = [r["v_uniform_at_a"] for r in rows if r["size"] <= flat["from_size"]]
    after = [r["v_uniform_at_a"] for r in rows if r["size"] >= flat["from_size"]]
    c.require(
        "scale-v-uniform-a-rises",
        len(before) > 1
        and all(b > a for a, b in zip(before, before[1:], strict=False))
        and all(x == flat["value"] for x in after),
        v_uniform_at_a=v_pi,
        plateau=flat,
    )
    matvecs = [r["gmres_matvecs"] for r in krylov]
    c.require(
        "scale-gmres-nearly-constant",
        bool(matvecs) and max(matvecs) <= NEARLY_CONSTANT * min(matvecs),
        matvecs=matvecs,
    )
    c.require(
        "scale-gmres-work-linear",
        p.get("gmres_work") is not None and abs(p["gmres_work"] - 1) < LINEAR_ATOL,
        gmres_work=p.get("gmres_work"),
    )
    c.require(
        "scale-lu-superlinear",
        p["splu_factor_nnz"] > 1 and p["splu_work"] > 1,
        nnz=p["splu_factor_nnz"],
        work=p["splu_work"],
    )
    m.append(
        c.word(
            "ScaleLUOrderWords",
            abs(p["splu_work"] - 1.5) < 0.2,
            "comes close (its exponent is within $0.2$ of $3/2$)",
            "does not come close on these grids (its exponent is not within $0.2$ of $3/2$)",
            work=p["splu_work"],
        )
    )
    ratio = [r["splu_over_vi_work"] for r in rows]
    c.require(
        "scale-lu-vi-gap-widens",
        all(b > a for a, b in zip(ratio, ratio[1:], strict=False)),
        ratio=ratio,
    )
    linear = {k: p.get(k) for k in ("vi_work", "gmres_work")}
    faster = {k: p.get(k) for k in ("splu_work", "dense_work")}
    c.require(
        "scale-linear-methods",
        all(x is not None and abs(x - 1) < LINEAR_ATOL for x in linear.values())
        and all(x is not None and x > 1 + LINEAR_ATOL for x in faster.values()),
        linear=linear,
        faster=faster,
    )
    return m
