"""The extra credit's renderer refuses a bias/variance curve or a best run that holds no number.

Where a value is compared or written as a parameter before it is typeset, it is read with
:func:`bellman.reporting.results.lookup` (a curve as an array of one dimension, a best run's
RMS error and step size as finite numbers), so a ``null``, a ``true`` or a number written as a
string is refused with its key named: before, a best step size of ``true`` was typeset as
"1", and a ``null`` RMS error stopped the build on a bare ``TypeError``. A value that is
typeset first is refused by the formatter, whose error carries the value so that the build
names its key (``tests/test_report_build_kills.py`` covers that route). Messages are written
from lookup's and the formatter's documented formats.
"""

from __future__ import annotations

import copy
import re

import pytest

from bellman.reporting.results import view
from bellman.reporting.sections import ec
from bellman.reporting.tex import TexValueError
from helpers import refuses_read, spoil
from test_ec_render import results  # noqa: F401  (the hand-made three-state fixture)

SERIES = "an array of dimension 1 of finite numbers"
NUMBER = "a finite number"
BV = ("random_walk", "bias_variance", "estimates")
# What the renderer reads checked, the entry spoiled, and what it must be.
READS = [
    ((*BV, "zero", "n_step", "squared_bias"), (1,), SERIES),
    ((*BV, "perturbed", "lambda_return", "squared_bias"), (0,), SERIES),
    ((*BV, "true", "n_step", "variance"), (2,), SERIES),
    ((*BV, "perturbed", "lambda_return", "variance"), (2,), SERIES),
    ((*BV, "true", "lambda_return", "variance"), (1,), SERIES),
    (("random_walk", "n_step_best", "2"), ("rms",), NUMBER),
    (("random_walk", "lambda_return_best", "0.5"), ("alpha",), NUMBER),  # a key with a dot
    (("random_walk", "n_step_best", "1"), ("alpha",), NUMBER),  # TD(0)'s, a macro of its own
]
IDS = [".".join((*p, *map(str, a))) for p, a, _ in READS]


@pytest.mark.parametrize("bad", [None, True, "0.5"], ids=["null", "true", "string"])
@pytest.mark.parametrize("path, at, expected", READS, ids=IDS)
def test_ec_refuses_an_entry_that_is_no_number(results, path, at, expected, bad):  # noqa: F811
    spoilt = copy.deepcopy(results)
    spoil(spoilt, path, at, bad)
    key = ".".join(path if expected == SERIES else (*path, *at))
    refuses_read(ec.render, spoilt, key, expected)


def test_ec_refuses_a_curve_of_two_dimensions(results):  # noqa: F811
    spoilt = copy.deepcopy(results)
    # The lambda-return's squared bias: no entry of it is typeset before the claims read it.
    curve = (*BV, "perturbed", "lambda_return", "squared_bias")
    spoil(spoilt, curve[:-1], (curve[-1],), [[0.05, 0.03], [0.01, 0.0]])
    refuses_read(ec.render, spoilt, ".".join(curve), SERIES, "shape (2, 2)")


@pytest.mark.parametrize("bad", [None, True, "0.5"], ids=["null", "true", "string"])
def test_ec_typeset_curve_entry_is_refused_by_the_formatter_with_its_value(results, bad):  # noqa: F811
    # Monte Carlo's variance (the last lambda) is typeset (ECBV...VarMC) before any check reads
    # the curve: the formatter refuses it, and its error carries the value for the build.
    spoilt = copy.deepcopy(results)
    spoil(spoilt, (*BV, "perturbed", "lambda_return", "variance"), (3,), bad)
    found = f"{bad!r} ({type(bad).__name__})"
    with pytest.raises(
        TexValueError, match=f"^cannot typeset {re.escape(found)} as a number$"
    ) as info:
        ec.render(view(spoilt, "results.json"))
    assert info.value.value is bad
