"""The planning-at-scale appendix: every claim of the scale section at its edges.

Written against a survivor of a sixth random sample of ``bellman.reporting.sections.scale``
(the rise of the uniform policy's v_pi(A) judged on the next-to-last size instead of the last).
appendix.tex says v_pi(A) "rises from \\ScaleVUniformAMin at N = \\ScaleMinSize to
\\ScaleVUniformAMax": the claim holds when no step from one size to the next falls by more than
tol and the value at the largest size is above the one at the smallest. The fixture is the
hand-made three-size study of ``test_q5_scale_render.py`` (N = 5, 10, 20; v_pi(A) = 8.79,
9.79, 9.84; tol = 1e-8; GMRES products 49, 59, 60). Each case edits it by hand so that exactly
the named claim sits just inside or just outside its bound; every other claim stays true.
"""

from __future__ import annotations

import copy
import json

import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import scale
from test_q5_scale_render import results  # noqa: F401  (the fixture)


def _v_pi(*values):
    """An edit setting v_pi(A) at N = 5, 10, 20 in that order."""

    def edit(s):
        for row, v in zip(s["rows"], values, strict=True):
            row["v_uniform_at_a"] = v

    return edit


def _exp(**exponents):
    return lambda s: s["growth_exponents"].update(**exponents)


def _rows(key, *values):
    """An edit setting ``key`` of the rows at N = 5, 10, 20 in that order."""

    def edit(s):
        for row, v in zip(s["rows"], values, strict=True):
            row[key] = v

    return edit


def _exact_tol(*v_star):
    # tol = 2^-20 and v*(A) values 24 and 24 + k 2^-20 are exact in binary, so the spread
    # max - min is exactly k 2^-20: k = 1 is "within tol" (<=), k = 2 is not.
    def edit(s):
        s["config"]["tol"] = 2.0**-20
        for row, v in zip(s["rows"], v_star, strict=True):
            row["v_star_at_a"] = v

    return edit


def _exact_tol_v_pi(*v_pi):
    # tol = 2^-20 and v_pi(A) values whose differences are exact multiples of 2^-20
    def edit(s):
        s["config"]["tol"] = 2.0**-20
        _v_pi(*v_pi)(s)

    return edit


CASES = [
    # v_pi(A): flat, then up only at the last size: never falls, ends higher -> holds
    ("v_uniform_a_rises", _v_pi(8.79, 8.79, 9.84), True),
    # up at the middle size only, back to the start at the end (a fall of 5e-9 < tol):
    # never falls by more than tol, but does not end higher -> false
    ("v_uniform_a_rises", _v_pi(8.79, 8.79 + 5e-9, 8.79), False),
    # ends 5e-9 below the start after two flat steps -> false
    ("v_uniform_a_rises", _v_pi(8.79, 8.79, 8.79 - 5e-9), False),
    # a dip of 5e-9 < tol at the first step, then up -> holds
    ("v_uniform_a_rises", _v_pi(8.79, 8.79 - 5e-9, 9.84), True),
    # a fall of exactly tol (tol = 2^-20, values exact in binary) is still "never falls" -> holds
    ("v_uniform_a_rises", _exact_tol_v_pi(8.0, 8.0 - 2.0**-20, 9.0), True),
    ("v_uniform_a_rises", _exact_tol_v_pi(8.0, 8.0 - 2.0**-19, 9.0), False),
    # a fall of 0.79 > tol at the first step, though it ends higher -> false
    ("v_uniform_a_rises", _v_pi(8.79, 8.0, 9.84), False),
    # a fall of 2e-8 > tol at the last step, though it ends higher -> false
    ("v_uniform_a_rises", _v_pi(8.79, 9.84, 9.84 - 2e-8), False),
    # v*(A): spread exactly tol holds, twice tol does not; wherever the extremes sit
    ("v_star_a_constant", _exact_tol(24.0, 24.0 + 2.0**-20, 24.0), True),
    ("v_star_a_constant", _exact_tol(24.0 + 2.0**-20, 24.0, 24.0 + 2.0**-20), True),
    ("v_star_a_constant", _exact_tol(24.0 + 2.0**-19, 24.0, 24.0), False),
    ("v_star_a_constant", _exact_tol(24.0, 24.0, 24.0 + 2.0**-19), False),
    # sweeps: one size off, first or last -> false
    ("sweeps_same_at_every_size", _rows("vi_sweeps", 218, 219, 219), False),
    ("sweeps_same_at_every_size", _rows("vi_sweeps", 219, 219, 218), False),
    # value iteration's exponents: each within 0.05 of 1 on both sides
    ("vi_work_linear", _exp(vi_work=0.96, vi_storage=1.04), True),
    ("vi_work_linear", _exp(vi_storage=1.06), False),
    ("vi_work_linear", _exp(vi_storage=0.94), False),
    # GMRES products: max <= 1.5 min, the extremes anywhere (60 = 1.5 * 40 holds, 1.5 * 39
    # = 58.5 < 60 does not; 73 <= 1.5 * 49 = 73.5 holds, 74 does not)
    ("gmres_nearly_constant", _rows("gmres_matvecs", 60, 40, 59), True),
    ("gmres_nearly_constant", _rows("gmres_matvecs", 60, 39, 59), False),
    ("gmres_nearly_constant", _rows("gmres_matvecs", 49, 73, 60), True),
    ("gmres_nearly_constant", _rows("gmres_matvecs", 49, 74, 60), False),
    # sparse LU: both exponents above 1
    ("lu_superlinear", _exp(splu_factor_nnz=1.01, splu_work=1.01), True),
    ("lu_superlinear", _exp(splu_factor_nnz=1.0), False),
    ("lu_superlinear", _exp(splu_work=1.0), False),
    # LU / VI work: the ratio must grow strictly at every step. VI work 21 900, 87 600,
    # 350 400; LU work 1e3, 2e4 gives 0.0457, 0.228; an LU work of 2e4 * 4 = 8e4 at N = 20
    # repeats 0.228 at the last step (false), 8.1e4 is just above it (holds)
    ("lu_vi_gap_widens", _rows("splu_work", 1.0e3, 2.0e4, 8.0e4), False),
    ("lu_vi_gap_widens", _rows("splu_work", 1.0e3, 2.0e4, 8.1e4), True),
    # GMRES's work exponent within 0.05 of 1 on both sides
    ("gmres_work_linear", _exp(gmres_work=0.96), True),
    ("gmres_work_linear", _exp(gmres_work=1.04), True),
    ("gmres_work_linear", _exp(gmres_work=1.06), False),
]


@pytest.mark.parametrize(("claim", "edit", "holds"), CASES)
def test_q5_scale_every_claim_at_its_edges(results, claim, edit, holds):  # noqa: F811
    r = copy.deepcopy(results)
    edit(r["scale"])
    if holds:
        record = json.loads(scale.render(r)["claims_scale.json"])
        decided = {d["name"]: d["holds"] for d in record["claims"] if d["kind"] == "require"}
        assert decided[claim] is True
        assert all(decided.values())
    else:
        with pytest.raises(ClaimError, match=f"^claim scale:{claim} is contradicted"):
            scale.render(r)


def test_q5_scale_v_uniform_rise_on_two_sizes(results):  # noqa: F811
    # A study of two sizes (N = 5 and 20): the rise is judged from the first to the last size.
    r = copy.deepcopy(results)
    r["scale"]["rows"] = [r["scale"]["rows"][0], r["scale"]["rows"][2]]
    r["scale"]["config"]["fit_min_size"] = 5
    record = json.loads(scale.render(r)["claims_scale.json"])
    rises = {d["name"]: d for d in record["claims"]}["v_uniform_a_rises"]
    assert rises["holds"] is True and rises["numbers"] == {"v_uniform_at_a": [8.79, 9.84]}
    r["scale"]["rows"][1]["v_uniform_at_a"] = 8.79  # flat: does not end higher
    with pytest.raises(ClaimError, match="^claim scale:v_uniform_a_rises is contradicted"):
        scale.render(r)
