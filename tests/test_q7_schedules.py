"""Q7: step-size and exploration schedules."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.learning.schedules import (
    Constant,
    ExponentialDecay,
    InverseTimeDecay,
    LinearDecay,
    LogarithmicDecay,
    from_dict,
)


def test_values_by_hand():
    assert Constant(0.3)(7) == 0.3
    lin = LinearDecay(start=1.0, end=0.2, steps=4)
    assert_allclose(lin(np.arange(6)), [1.0, 0.8, 0.6, 0.4, 0.2, 0.2], atol=1e-15)
    assert_allclose(
        ExponentialDecay(start=0.5, rate=0.5, minimum=0.1)(np.arange(4)),
        [0.5, 0.25, 0.125, 0.1],
        atol=1e-15,
    )
    assert_allclose(
        InverseTimeDecay(start=1.0, scale=2.0)(np.array([0, 2, 6])), [1.0, 0.5, 0.25], atol=1e-15
    )


def test_logarithmic_decay_is_the_peer_formula():
    sched = LogarithmicDecay(minimum=0.1, ratio=25)
    for t in (0, 10, 24, 25, 60, 100, 249, 1000):
        expected = max(0.1, min(1.0, 1.0 - math.log10((t + 1) / 25)))
        assert_allclose(sched(t), expected, rtol=0, atol=1e-15)
    assert sched(24) == 1.0 and sched(249) == pytest.approx(0.1, abs=1e-12)


def test_robbins_monro_partial_sums():
    # 1/(1+t)^0.8: partial sums of alpha grow without bound, of alpha^2 stay bounded
    sched = InverseTimeDecay(start=1.0, scale=1.0, power=0.8)
    a = sched(np.arange(10**6))
    assert a.sum() > 4 * a[: 10**4].sum() / 2  # still growing like t^0.2
    assert (a**2).sum() < 1 + 1 / (1.6 - 1)  # integral bound of sum t^-1.6


def test_round_trip_and_errors():
    for s in (
        Constant(0.1),
        LinearDecay(start=1, end=0.1, steps=10),
        ExponentialDecay(start=1, rate=0.9),
        LogarithmicDecay(minimum=0.01, ratio=25),
        InverseTimeDecay(start=1, scale=5, power=0.7, minimum=0.01),
    ):
        assert from_dict(s.to_dict()) == s
        assert isinstance(s.describe(), str)
    with pytest.raises(ValueError, match="kind must be one of"):
        from_dict({"kind": "cosine"})
    with pytest.raises(ValueError, match=r"value must be a finite number in \[0, 1\]"):
        Constant(1.5)
    with pytest.raises(ValueError, match="rate"):
        ExponentialDecay(start=1.0, rate=0.0)
    with pytest.raises(ValueError, match="non-negative integer"):
        Constant(0.5)(-1)


def test_decaying_schedules_match_their_formulas_step_by_step():
    # Each schedule against its formula in plain Python floats, over steps past the floor.
    cases = [
        (
            LinearDecay(start=0.9, end=0.2, steps=7),
            lambda t: max(0.2, 0.9 + (0.2 - 0.9) * min(t / 7, 1.0)),
        ),
        (ExponentialDecay(start=0.8, rate=0.7, minimum=0.05), lambda t: max(0.05, 0.8 * 0.7**t)),
        (
            InverseTimeDecay(start=0.6, scale=3.0, power=0.75, minimum=0.02),
            lambda t: max(0.02, 0.6 / (1 + t / 3.0) ** 0.75),
        ),
        (
            LogarithmicDecay(minimum=0.01, ratio=10, start=0.8),
            lambda t: max(0.01, min(0.8, 1 - math.log10((t + 1) / 10))),
        ),
    ]
    ts = np.arange(400)
    for sched, formula in cases:
        want = [formula(int(t)) for t in ts]
        assert_allclose(sched(ts), want, rtol=1e-14, atol=0)
        assert all(sched(int(t)) == v for t, v in zip(ts[:50], sched(ts[:50]), strict=True))
        assert np.all(np.diff(sched(ts)) <= 0)  # non-increasing: a decay


def test_floor_equal_to_start_is_a_constant():
    assert_allclose(
        ExponentialDecay(start=0.3, rate=0.5, minimum=0.3)(np.arange(5)), 0.3, rtol=0, atol=0
    )
    assert_allclose(LinearDecay(start=0.4, end=0.4, steps=3)(np.arange(5)), 0.4, rtol=0, atol=0)
    assert_allclose(
        LogarithmicDecay(minimum=0.2, ratio=25, start=0.2)(np.arange(5)), 0.2, rtol=0, atol=0
    )


@pytest.mark.parametrize(
    "make",
    [
        lambda: LinearDecay(1.0, 0.1, 10),
        lambda: ExponentialDecay(1.0, 0.9),
        lambda: LogarithmicDecay(0.1, 25.0),
        lambda: InverseTimeDecay(1.0, 5.0),
    ],
)
def test_q7_schedules_with_two_rates_take_keywords_only(make):
    """Every decaying schedule takes its parameters by keyword only.

    Two floats in [0, 1] side by side (a start and an end, a floor and a start) cannot be
    swapped by position.
    """
    with pytest.raises(TypeError, match="positional"):
        make()
