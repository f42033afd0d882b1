"""Q7: every parameter of every schedule is stored checked, and refused by its name.

Written against the mutants of ``bellman.learning.schedules`` that the first measured run let
survive: a ``__post_init__`` that checks a parameter but stores it under another name (leaving
the caller's value in the field), or checks it under another name (so a refusal names the
wrong parameter). The fields must come back as Python floats whatever number type was passed
(results.json and the report's table read them), and each refusal must name its parameter.
"""

from __future__ import annotations

import numpy as np

from bellman.learning.schedules import (
    Constant,
    ExponentialDecay,
    InverseTimeDecay,
    LogarithmicDecay,
)
from helpers import raises_exactly as _raises

UNIT = "a finite number in [0, 1]"


def _floats(sched, **want):
    for name, value in want.items():
        got = getattr(sched, name)
        assert type(got) is float and got == value, (name, got)


def test_q7_constant_stores_a_python_float():
    _floats(Constant(value=1), value=1.0)
    _floats(Constant(value=np.float32(0.25)), value=0.25)
    assert type(Constant(value=0).to_dict()["value"]) is float


def test_q7_exponential_decay_stores_python_floats():
    # integers and numpy numbers in, Python floats out (0.5 and 0.25 are exact in float32)
    sched = ExponentialDecay(start=1, rate=np.float32(0.5), minimum=np.float32(0.25))
    _floats(sched, start=1.0, rate=0.5, minimum=0.25)
    sched = ExponentialDecay(start=np.float32(0.5), rate=1, minimum=0)
    _floats(sched, start=0.5, rate=1.0, minimum=0.0)
    # the stored floats are the ones used: 0.5 * 0.5**2 = 0.125, above the floor 0.0625
    sched = ExponentialDecay(start=np.float32(0.5), rate=np.float32(0.5), minimum=0.0625)
    assert sched(2) == 0.125 and sched(4) == 0.0625


def test_q7_logarithmic_decay_stores_python_floats():
    sched = LogarithmicDecay(minimum=0, ratio=np.int64(10), start=np.float32(0.5))
    _floats(sched, minimum=0.0, ratio=10.0, start=0.5)
    sched = LogarithmicDecay(minimum=np.float32(0.25), ratio=np.float32(2.0))
    _floats(sched, minimum=0.25, ratio=2.0, start=1.0)
    sched = LogarithmicDecay(minimum=0.0, ratio=4, start=1)
    _floats(sched, ratio=4.0, start=1.0)


def test_q7_inverse_time_decay_stores_python_floats():
    sched = InverseTimeDecay(start=1, scale=np.int64(4), power=np.float32(0.5), minimum=0)
    _floats(sched, start=1.0, scale=4.0, power=0.5, minimum=0.0)
    sched = InverseTimeDecay(start=np.float32(0.5), scale=2, minimum=np.float32(0.25))
    _floats(sched, start=0.5, scale=2.0, power=1.0, minimum=0.25)


def test_q7_decaying_schedules_refuse_each_parameter_by_its_name():
    _raises(f"start must be {UNIT}, got 1.5 (float)", ExponentialDecay, start=1.5, rate=0.5)
    _raises(f"start must be {UNIT}, got -1 (int)", ExponentialDecay, start=-1, rate=0.5)
    _raises(f"start must be {UNIT}, got 2 (int)", InverseTimeDecay, start=2, scale=1.0)
    _raises(
        f"minimum must be {UNIT}, got -0.5 (float)",
        InverseTimeDecay,
        start=1.0,
        scale=1.0,
        minimum=-0.5,
    )
    _raises(f"minimum must be {UNIT}, got 1.5 (float)", LogarithmicDecay, minimum=1.5, ratio=2.0)
    _raises(f"minimum must be {UNIT}, got -1 (int)", LogarithmicDecay, minimum=-1, ratio=2.0)
