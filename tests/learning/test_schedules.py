"""Q7: the step-size and exploration schedules (bellman.learning.schedules)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from bellman.learning.schedules import (
    SCHEDULES,
    Constant,
    ExponentialDecay,
    InverseTimeDecay,
    LinearDecay,
    LogarithmicDecay,
    from_dict,
)

#: Each schedule with its formula in plain Python floats.
CASES = [
    (Constant(0.3), lambda t: 0.3),
    (LinearDecay(start=0.9, end=0.2, steps=7), lambda t: max(0.2, 0.9 - 0.7 * min(t / 7, 1.0))),
    (ExponentialDecay(start=0.8, rate=0.7, minimum=0.05), lambda t: max(0.05, 0.8 * 0.7**t)),
    (ExponentialDecay(start=0.5, rate=0.5), lambda t: 0.5 * 0.5**t),
    (LogarithmicDecay(minimum=0.01, ratio=10, start=0.8),
     lambda t: max(0.01, min(0.8, 1 - math.log10((t + 1) / 10)))),
    (LogarithmicDecay(minimum=0.1, ratio=25),
     lambda t: max(0.1, min(1, 1 - math.log10((t + 1) / 25)))),
    (InverseTimeDecay(start=0.6, scale=3.0, power=0.75, minimum=0.02),
     lambda t: max(0.02, 0.6 / (1 + t / 3.0) ** 0.75)),
    (InverseTimeDecay(start=1.0, scale=2.0), lambda t: 1.0 / (1 + t / 2.0)),
]  # fmt: skip
IDS = [f"{s.kind}{i}" for i, (s, _) in enumerate(CASES)]


def _evaluate(text, t):
    """The value of ``describe()``'s formula at step ``t`` (or of "linear a to b over n")."""
    linear = re.fullmatch(r"linear (\S+) to (\S+) over (\S+) episodes", text)
    if linear:
        a, b, n = map(float, linear.groups())
        return max(b, a + (b - a) * min(t / n, 1.0))
    code = text.replace("^", "**").replace(" x ", " * ")
    return eval(code, {"max": max, "min": min, "log10": math.log10, "t": t})  # noqa: S307


@pytest.mark.parametrize(("sched", "formula"), CASES, ids=IDS)
def test_q7_every_schedule_is_its_formula_and_its_description(sched, formula):
    ts = np.arange(400)
    values = sched(ts)
    assert values.dtype == float and values.shape == ts.shape
    assert_allclose(values, [formula(int(t)) for t in ts], rtol=1e-14, atol=0)
    assert np.all(np.diff(values) <= 0)  # non-increasing
    for t in (0, 1, 7, 24, 25, 399):
        one = sched(t)
        assert type(one) is float and one == values[t] == sched(np.int64(t))
        assert _evaluate(sched.describe(), t) == pytest.approx(one, rel=1e-12)
    assert_array_equal(sched(np.array([[0, 1], [2, 3]])), values[:4].reshape(2, 2))
    spec = sched.to_dict()
    assert spec["kind"] == sched.kind and SCHEDULES[sched.kind] is type(sched)
    assert from_dict(spec) == sched and from_dict(spec).to_dict() == spec
    assert all(type(v) in (float, int, str) for v in spec.values())


def test_q7_parameters_are_stored_as_python_numbers_and_the_defaults_are_the_documented_ones():
    s = InverseTimeDecay(start=np.float32(0.5), scale=np.int64(4))
    assert s.to_dict() == {"kind": "inverse_time", "start": 0.5, "scale": 4.0, "power": 1.0,
                           "minimum": 0.0}  # fmt: skip
    assert type(s.start) is float and type(s.scale) is float
    log = LogarithmicDecay(minimum=0, ratio=np.int64(25))
    assert log.start == 1.0 and type(log.ratio) is float and type(log.minimum) is float
    assert ExponentialDecay(start=1, rate=0.5).minimum == 0.0
    assert type(ExponentialDecay(start=1, rate=0.5, minimum=np.float32(0.25)).minimum) is float
    linear = LinearDecay(start=1, end=0, steps=np.int64(3))
    assert type(linear.steps) is int and type(linear.end) is float
    assert (
        InverseTimeDecay(start=1, scale=1, minimum=0.25).describe() == "max(0.25, 1 / (1 + t/1)^1)"
    )
    # a floor equal to the start is a constant
    assert_array_equal(ExponentialDecay(start=0.3, rate=0.5, minimum=0.3)(np.arange(5)), 0.3)


def test_q7_inverse_time_decay_meets_the_robbins_monro_conditions():
    """1 / (1 + t)^0.8: the sum of alpha grows without bound, the sum of alpha^2 stays bounded."""
    a = InverseTimeDecay(start=1.0, scale=1.0, power=0.8)(np.arange(10**6))
    assert a.sum() > 2 * a[: 10**4].sum()  # still growing like t^0.2
    assert (a**2).sum() < 1 + 1 / (1.6 - 1)  # the integral bound of sum t^-1.6


@pytest.mark.parametrize(
    "kind", [LinearDecay, ExponentialDecay, LogarithmicDecay, InverseTimeDecay]
)
def test_q7_decaying_schedules_take_their_parameters_by_keyword_only(kind):
    with pytest.raises(TypeError, match="positional"):
        kind(0.5, 0.5, 5)


UNIT = r"must be a finite number in \[0, 1\]"
REFUSED = [
    (lambda: Constant(1.5), rf"^value {UNIT}, got 1.5"),
    (lambda: Constant(True), rf"^value {UNIT}, got True"),
    (lambda: LinearDecay(start=1.2, end=0.1, steps=5), rf"^start {UNIT}"),
    (lambda: LinearDecay(start=1, end=-0.1, steps=5), rf"^end {UNIT}"),
    (lambda: LinearDecay(start=0.5, end=0.6, steps=5), "^end must be at most start .* got 0.6"),
    (lambda: LinearDecay(start=1, end=0, steps=0), "^steps must be an integer >= 1, got 0"),
    (lambda: LinearDecay(start=1, end=0, steps=2.0), "^steps must be an integer >= 1, got 2.0"),
    (lambda: ExponentialDecay(start=1, rate=0.0), r"^rate must be a finite number in \(0, 1\]"),
    (lambda: ExponentialDecay(start=1, rate=1.5), r"^rate must be a finite number in \(0, 1\]"),
    (
        lambda: ExponentialDecay(start=0.2, rate=0.9, minimum=0.5),
        r"^minimum must be at most start \(0.2\)",
    ),
    (lambda: ExponentialDecay(start=2, rate=0.9), rf"^start {UNIT}"),
    (
        lambda: LogarithmicDecay(minimum=0.1, ratio=0),
        r"^ratio must be a finite number in \(0, inf\)",
    ),
    (lambda: LogarithmicDecay(minimum=1.1, ratio=5), rf"^minimum {UNIT}"),
    (lambda: LogarithmicDecay(minimum=0.5, ratio=5, start=0.4), "^minimum must be at most start"),
    (lambda: ExponentialDecay(start=1, rate=0.9, minimum=-1), rf"^minimum {UNIT}"),
    (lambda: LogarithmicDecay(minimum=0.1, ratio=5, start=1.5), rf"^start {UNIT}"),
    (lambda: InverseTimeDecay(start=1.5, scale=1), rf"^start {UNIT}"),
    (lambda: InverseTimeDecay(start=1, scale=1, minimum=2), rf"^minimum {UNIT}"),
    (lambda: InverseTimeDecay(start=1, scale=-1), r"^scale must be a finite number in \(0, inf\)"),
    (lambda: InverseTimeDecay(start=1, scale=1, power=0), r"^power must be a finite number in \(0"),
    (lambda: InverseTimeDecay(start=0.1, scale=1, minimum=0.2), "^minimum must be at most start"),
    (lambda: Constant(0.5)(-1), "^t must be a non-negative integer or an array of them, got -1"),
    (lambda: Constant(0.5)(1.0), "^t must be a non-negative integer or an array of them, got 1.0"),
    (lambda: Constant(0.5)([0, -2]), "^t must be a non-negative integer or an array of them"),
    (lambda: Constant(0.5)("3"), "^t must be a non-negative integer or an array of them, got '3'"),
    (
        lambda: Constant(0.5)(None),
        "^t must be a non-negative integer or an array of them, got None",
    ),
    (lambda: Constant(0.5)(True), "^t must be a non-negative integer or an array of them"),
    (lambda: from_dict([("kind", "constant")]), r"^spec must be a dict with a 'kind' .*, got \[\("),
    (lambda: from_dict({"kind": "cosine"}), r"^kind must be one of \['constant', .*got 'cosine'"),
    (lambda: from_dict({"value": 0.5}), "^kind must be one of"),
    (
        lambda: from_dict({"kind": "constant", "value": 0.5, "end": 0}),
        r"^end is not a parameter of a constant schedule \(those are \['value'\]\)",
    ),
    (
        lambda: from_dict({"kind": "linear", "start": 1, "end": 0}),
        "^steps is missing from the linear schedule's parameters",
    ),
    (lambda: from_dict({"kind": "constant", "value": 2}), rf"^value {UNIT}"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_q7_bad_schedules_and_steps_are_refused_naming_them(call, match):
    with pytest.raises(ValueError, match=match):
        call()
