"""The planning-at-scale appendix: every claim refused with its statement and its numbers.

Written against survivors of a third random sample of ``bellman.reporting.sections.scale``
(the sweeps claim's statement marked or shouted). The fixture is the hand-made three-size study
of ``test_q5_scale_render.py`` (N = 5, 10, 20; 219 sweeps; value-iteration work 219 * S * 4).
Each flip below makes one claim false; the message is that of :meth:`Claims.require`, with the
statement written out from appendix.tex's sentence and the numbers in the order it judges them.
"""

from __future__ import annotations

import copy
import json

import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import scale
from helpers import raises_exactly
from test_q5_scale_render import results  # noqa: F401  (the fixture)

# LU work 1e3, 2e4, then 1e4 at N = 20 over value iteration's 219 * S * 4: the ratio falls.
_RATIO = [1.0e3 / (219 * 25 * 4), 2.0e4 / (219 * 100 * 4), 1.0e4 / (219 * 400 * 4)]

CASES = [
    (
        "v_star_a_constant",
        "v*(A) is the same at every size",
        lambda s: s["rows"][1].__setitem__("v_star_at_a", 24.5),
        "v_star_at_a = [24.419428, 24.5, 24.419428], tol = 1e-08",
    ),
    (
        "v_uniform_a_rises",
        "the uniform policy's v_pi(A) rises with the size (never falls, ends higher)",
        lambda s: s["rows"][2].__setitem__("v_uniform_at_a", 9.0),
        "v_uniform_at_a = [8.79, 9.79, 9.0]",
    ),
    (
        "sweeps_same_at_every_size",
        "value iteration needs the same number of sweeps at every size",
        lambda s: s["rows"][2].__setitem__("vi_sweeps", 220),
        "sweeps = [219, 219, 220]",
    ),
    (
        "vi_work_linear",
        "value iteration's work and storage grow linearly in S (exponent within 0.05 of 1)",
        lambda s: s["growth_exponents"].__setitem__("vi_storage", 1.1),
        "vi_work = 1.0, vi_storage = 1.1",
    ),
    (
        "gmres_nearly_constant",
        "GMRES needs nearly the same number of products at every size (within a factor 1.5)",
        lambda s: s["rows"][2].__setitem__("gmres_matvecs", 120),  # 120 > 1.5 * 49
        "matvecs = [49, 59, 120]",
    ),
    (
        "lu_superlinear",
        "sparse LU's fill and work grow faster than linearly",
        lambda s: s["growth_exponents"].__setitem__("splu_factor_nnz", 0.99),
        "nnz = 0.99, work = 1.6",
    ),
    (
        "lu_vi_gap_widens",
        "the gap between LU's and value iteration's work widens with S",
        lambda s: s["rows"][2].__setitem__("splu_work", 1.0e4),
        f"ratio = {json.dumps(_RATIO)}",
    ),
    (
        "gmres_work_linear",
        "GMRES's work grows linearly in S too (exponent within 0.05 of 1)",
        lambda s: s["growth_exponents"].__setitem__("gmres_work", 1.1),
        "gmres_work = 1.1",
    ),
]


@pytest.mark.parametrize(("name", "statement", "edit", "numbers"), CASES, ids=[c[0] for c in CASES])
def test_q5_scale_claim_refused_with_its_statement_and_numbers(
    results,  # noqa: F811
    name,
    statement,
    edit,
    numbers,
):
    r = copy.deepcopy(results)
    edit(r["scale"])
    raises_exactly(
        f"claim scale:{name} is contradicted by the data: the report says '{statement}', "
        f"but {numbers}",
        scale.render,
        r,
        exc=ClaimError,
    )
