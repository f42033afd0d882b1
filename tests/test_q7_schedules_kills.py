"""Q7: the schedules' values, types, texts, records and refusals, each worked out by hand.

Written against the mutants of ``bellman.learning.schedules`` that the earlier Q7 tests let
survive: a single step must give a Python float (an array of steps an array), every default
parameter must be the documented one, ``describe()`` and ``to_dict()`` must be the documented
text and record (the report's hyperparameter table and results.json read them), and every
refusal must name the parameter and the bound it breaks. Decaying schedules are built with
keyword arguments only.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.learning.schedules import (
    SCHEDULES,
    Constant,
    ExponentialDecay,
    InverseTimeDecay,
    LinearDecay,
    LogarithmicDecay,
    from_dict,
)
from helpers import raises_exactly as _raises


def test_q7_one_step_is_a_float_and_an_array_of_steps_an_array():
    # 0.5 * 0.5**3 = 0.0625 exactly; linear 1 -> 0 over 4 steps: 1 - 3/4 = 0.25
    cases = [
        (Constant(value=0.25), 3, 0.25),
        (LinearDecay(start=1.0, end=0.0, steps=4), 3, 0.25),
        (ExponentialDecay(start=0.5, rate=0.5), 3, 0.0625),
        (InverseTimeDecay(start=1.0, scale=1.0), 3, 0.25),
        (LogarithmicDecay(minimum=0.0, ratio=1.0), 9, 0.0),  # 1 - log10(10 / 1) = 0
    ]
    for sched, t, want in cases:
        one = sched(t)
        assert type(one) is float and one == want, sched
        assert type(sched(np.int64(t))) is float and sched(np.int64(t)) == want
        assert type(sched(np.array(t))) is float  # a 0-d array is one step too
        many = sched(np.array([t, t]))
        assert isinstance(many, np.ndarray) and many.shape == (2,) and many.dtype == float
        assert_array_equal(many, [want, want])
        assert sched([t]).shape == (1,)
        nested = sched(np.array([[0, t]]))
        assert nested.shape == (1, 2) and nested[0, 1] == want
        empty = sched(np.array([], dtype=np.int64))
        assert isinstance(empty, np.ndarray) and empty.shape == (0,)


def test_q7_default_parameters_are_the_documented_ones():
    # ExponentialDecay: minimum 0, so 1 * 0.5**10 = 2**-10 (no floor)
    exp = ExponentialDecay(start=1.0, rate=0.5)
    assert exp.minimum == 0.0 and exp(10) == 2.0**-10
    # LogarithmicDecay: start 1, so at t + 1 = ratio the value is min(1, 1 - 0) = 1
    log = LogarithmicDecay(minimum=0.0, ratio=10.0)
    assert log.start == 1.0 and log(0) == 1.0 and log(99) == pytest.approx(0.0, abs=1e-15)
    assert log(9) == 1.0
    # InverseTimeDecay: power 1 and minimum 0: 1 / (1 + 6/2) = 1/4, 1 / (1 + 998/2) = 1/500
    inv = InverseTimeDecay(start=1.0, scale=2.0)
    assert inv.power == 1.0 and inv.minimum == 0.0
    assert inv(6) == 0.25 and inv(998) == pytest.approx(1 / 500, rel=1e-15)


def test_q7_values_by_hand_on_both_sides_of_the_floor():
    # linear 0.8 -> 0.2 over 3 steps: 0.8, 0.6, 0.4, 0.2, then flat at 0.2
    lin = LinearDecay(start=0.8, end=0.2, steps=3)
    assert lin(np.arange(6)) == pytest.approx([0.8, 0.6, 0.4, 0.2, 0.2, 0.2], abs=1e-15)
    # exponential 1 * 0.5**t with floor 0.2: 1, 0.5, 0.25, then 0.2
    exp = ExponentialDecay(start=1.0, rate=0.5, minimum=0.2)
    assert_array_equal(exp(np.arange(5)), [1.0, 0.5, 0.25, 0.2, 0.2])
    # inverse time 1 / (1 + 2t)**2 with floor 0.05: 1, 1/9, then 0.05 (1/25 < 0.05)
    inv = InverseTimeDecay(start=1.0, scale=0.5, power=2.0, minimum=0.05)
    assert inv(np.arange(5)) == pytest.approx([1.0, 1 / 9, 0.05, 0.05, 0.05], abs=1e-15)
    # logarithmic: start 0.9 caps the first steps (1 - log10(1/100) = 3 > 0.9), floor 0.1
    log = LogarithmicDecay(minimum=0.1, ratio=100.0, start=0.9)
    assert log(0) == 0.9 and log(99) == 0.9
    assert log(999) == pytest.approx(0.1)  # 1 - log10(10) = 0, floored at 0.1
    assert log(199) == pytest.approx(1 - np.log10(2), abs=1e-15)  # 0.699 inside the band


def test_q7_describe_is_the_formula_in_words():
    assert Constant(value=0.25).describe() == "0.25"
    assert LinearDecay(start=1.0, end=0.05, steps=200).describe() == (
        "linear 1 to 0.05 over 200 episodes"
    )
    assert ExponentialDecay(start=0.5, rate=0.99, minimum=0.01).describe() == (
        "max(0.01, 0.5 x 0.99^t)"
    )
    assert LogarithmicDecay(minimum=0.1, ratio=25.0, start=0.8).describe() == (
        "max(0.1, min(0.8, 1 - log10((t+1)/25)))"
    )
    assert InverseTimeDecay(start=0.5, scale=100.0, power=0.75).describe() == (
        "0.5 / (1 + t/100)^0.75"
    )
    assert InverseTimeDecay(start=0.5, scale=100.0, power=0.75, minimum=0.02).describe() == (
        "max(0.02, 0.5 / (1 + t/100)^0.75)"
    )


def test_q7_to_dict_is_the_kind_and_the_parameters():
    assert Constant(value=0.25).to_dict() == {"kind": "constant", "value": 0.25}
    assert LinearDecay(start=1.0, end=0.5, steps=7).to_dict() == {
        "kind": "linear", "start": 1.0, "end": 0.5, "steps": 7,
    }  # fmt: skip
    assert ExponentialDecay(start=1.0, rate=0.9).to_dict() == {
        "kind": "exponential", "start": 1.0, "rate": 0.9, "minimum": 0.0,
    }  # fmt: skip
    assert LogarithmicDecay(minimum=0.1, ratio=25.0).to_dict() == {
        "kind": "logarithmic", "minimum": 0.1, "ratio": 25.0, "start": 1.0,
    }  # fmt: skip
    assert InverseTimeDecay(start=1.0, scale=5.0).to_dict() == {
        "kind": "inverse_time", "start": 1.0, "scale": 5.0, "power": 1.0, "minimum": 0.0,
    }  # fmt: skip
    assert sorted(SCHEDULES) == ["constant", "exponential", "inverse_time", "linear",
                                 "logarithmic"]  # fmt: skip
    # parameters are stored as Python numbers whatever was passed
    lin = LinearDecay(start=np.float32(0.5), end=0, steps=np.int64(3))
    assert type(lin.start) is float and type(lin.end) is float and type(lin.steps) is int


def test_q7_from_dict_rebuilds_and_names_what_is_wrong():
    spec = {"kind": "inverse_time", "start": 0.5, "scale": 4.0}
    assert from_dict(spec) == InverseTimeDecay(start=0.5, scale=4.0)
    assert spec == {"kind": "inverse_time", "start": 0.5, "scale": 4.0}  # the caller's dict kept
    assert from_dict({"kind": "constant", "value": 0.5}) == Constant(value=0.5)
    _raises("spec must be a dict with a 'kind' and the schedule's parameters, got "
            "'constant' (str)", from_dict, "constant")  # fmt: skip
    kinds = "['constant', 'exponential', 'inverse_time', 'linear', 'logarithmic']"
    _raises(f"kind must be one of {kinds}, got None (NoneType)", from_dict, {"value": 0.5})
    _raises(f"kind must be one of {kinds}, got 'cosine' (str)", from_dict, {"kind": "cosine"})
    _raises(
        "rate is not a parameter of a linear schedule (those are ['start', 'end', 'steps'])",
        from_dict,
        {"kind": "linear", "start": 1.0, "end": 0.0, "steps": 3, "rate": 0.5},
    )
    _raises("steps is missing from the linear schedule's parameters", from_dict,
            {"kind": "linear", "start": 1.0, "end": 0.0})  # fmt: skip
    _raises("start is missing from the exponential schedule's parameters", from_dict,
            {"kind": "exponential", "rate": 0.5})  # fmt: skip
    _raises("value is missing from the constant schedule's parameters", from_dict,
            {"kind": "constant"})  # fmt: skip
    # parameters with defaults may be left out
    assert from_dict({"kind": "logarithmic", "minimum": 0.1, "ratio": 5.0}).start == 1.0


def test_q7_schedule_refusals_name_the_parameter_and_its_bound():
    unit = "a finite number in [0, 1]"
    _raises(f"value must be {unit}, got 1.5 (float)", Constant, value=1.5)
    _raises(f"start must be {unit}, got 2 (int)", LinearDecay, start=2, end=0.0, steps=3)
    _raises(f"end must be {unit}, got -0.1 (float)", LinearDecay, start=1.0, end=-0.1, steps=3)
    _raises("end must be at most start (0.3) for a decaying schedule, got 0.5",
            LinearDecay, start=0.3, end=0.5, steps=3)  # fmt: skip
    _raises("steps must be an integer >= 1, got 0 (int)", LinearDecay, start=1.0, end=0.0,
            steps=0)  # fmt: skip
    _raises(f"minimum must be {unit}, got 1.5 (float)", ExponentialDecay, start=1.0, rate=0.5,
            minimum=1.5)  # fmt: skip
    _raises("minimum must be at most start (0.25) for a decaying schedule, got 0.5",
            ExponentialDecay, start=0.25, rate=0.5, minimum=0.5)  # fmt: skip
    _raises("rate must be a finite number in (0, 1], got 0.0 (float)", ExponentialDecay,
            start=1.0, rate=0.0)  # fmt: skip
    _raises("rate must be a finite number in (0, 1], got 1.5 (float)", ExponentialDecay,
            start=1.0, rate=1.5)  # fmt: skip
    assert ExponentialDecay(start=1.0, rate=1.0)(5) == 1.0  # rate 1: constant, allowed
    _raises("ratio must be a finite number in (0, inf), got 0 (int)", LogarithmicDecay,
            minimum=0.1, ratio=0)  # fmt: skip
    _raises("minimum must be at most start (0.2) for a decaying schedule, got 0.5",
            LogarithmicDecay, minimum=0.5, ratio=25.0, start=0.2)  # fmt: skip
    _raises(f"start must be {unit}, got 1.5 (float)", LogarithmicDecay, minimum=0.1,
            ratio=25.0, start=1.5)  # fmt: skip
    _raises("scale must be a finite number in (0, inf), got -5 (int)", InverseTimeDecay,
            start=1.0, scale=-5)  # fmt: skip
    _raises("power must be a finite number in (0, inf), got 0 (int)", InverseTimeDecay,
            start=1.0, scale=5.0, power=0)  # fmt: skip
    _raises("minimum must be at most start (0.3) for a decaying schedule, got 0.4",
            InverseTimeDecay, start=0.3, scale=5.0, minimum=0.4)  # fmt: skip
    # small positive ratios, scales and powers are accepted (only 0 and below are refused)
    assert LogarithmicDecay(minimum=0.0, ratio=0.5)(0) == pytest.approx(1 - np.log10(2))
    assert InverseTimeDecay(start=1.0, scale=0.25, power=0.5)(1) == pytest.approx(1 / 5**0.5)


def test_q7_steps_must_be_non_negative_integers():
    sched = LinearDecay(start=1.0, end=0.0, steps=4)
    expected = "t must be a non-negative integer or an array of them, got "
    _raises(expected + "-1 (int)", sched, -1)
    _raises(expected + "1.0 (float)", sched, 1.0)
    _raises(expected + "'3' (str)", sched, "3")
    _raises(expected + "b'3' (bytes)", sched, b"3")
    _raises(expected + "None (NoneType)", sched, None)
    _raises(expected + "[0, -2] (list)", sched, [0, -2])
    assert sched(0) == 1.0 and sched(np.uint8(2)) == 0.5  # 0 and unsigned integers are steps
