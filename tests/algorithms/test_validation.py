"""The boundary checks (bellman.validation): one validator per kind of argument."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from bellman.validation import (
    as_array,
    as_bool,
    as_choice,
    as_float,
    as_float_sequence,
    as_index_array,
    as_int,
    as_int_sequence,
    as_probability,
    describe,
    fail,
)


def _outcome(fn, *args, **kw):
    try:
        return "ok", fn(*args, **kw)
    except ValueError as err:
        return "error", str(err).split(", got ")[0]


@pytest.mark.parametrize(("lo", "hi"), [(None, None), (0, None), (None, 5), (-3, 3)])
@given(x=st.integers(-(2**40), 2**40), kind=st.sampled_from([np.int8, np.int64, np.uint64]))
def test_a_numpy_integer_is_checked_as_the_same_python_integer(lo, hi, x, kind):
    with np.errstate(over="ignore"):
        value = kind(x) if np.iinfo(kind).min <= x <= np.iinfo(kind).max else x
    got = _outcome(as_int, value, "n", minimum=lo, maximum=hi)
    assert got == _outcome(as_int, x, "n", minimum=lo, maximum=hi)
    assert (got[0] == "ok") == ((lo is None or x >= lo) and (hi is None or x <= hi))
    assert got[0] == "error" or (type(got[1]) is int and got[1] == x)


INTERVALS = [(None, None, False, False), (0.0, 1.0, False, True), (0.0, None, True, False)]


@pytest.mark.parametrize(("lo", "hi", "lo_open", "hi_open"), INTERVALS)
@given(x=st.floats(allow_nan=True, allow_infinity=True, width=32), finite=st.booleans())
def test_a_python_float_is_checked_as_the_same_numpy_float(lo, hi, lo_open, hi_open, x, finite):
    """as_float and as_array (and as_array's shortcut for one float) agree across types."""
    kw = dict(low=lo, high=hi, low_open=lo_open, high_open=hi_open, finite=finite)
    got = _outcome(as_float, float(x), "x", **kw)
    assert got == _outcome(as_float, np.float32(x), "x", **kw)
    inside = (lo is None or x > lo or (x == lo and not lo_open)) and (
        hi is None or x < hi or (x == hi and not hi_open)
    )
    assert (got[0] == "ok") == (inside and not np.isnan(x) and (np.isfinite(x) or not finite))
    assert got[0] == "error" or type(got[1]) is float
    one = _outcome(as_array, float(x), "a", finite=finite, low=lo, high=hi)
    many = _outcome(as_array, np.float64(x), "a", finite=finite, low=lo, high=hi)
    assert one[0] == many[0] and (one[0] == "ok" or one[1] == many[1])
    if one[0] == "ok":
        assert one[1].shape == () and one[1].dtype == float
        assert_array_equal(one[1], many[1])


@pytest.mark.parametrize("value", [0, 3, 4, 5, -1, 7])
def test_a_python_index_is_checked_as_the_same_numpy_index(value):
    got = _outcome(as_index_array, value, "state", 5)
    want = _outcome(as_index_array, np.int64(value), "state", 5)
    assert got[0] == want[0] == ("ok" if 0 <= value < 5 else "error")
    if got[0] == "ok":
        assert got[1].dtype == np.int64 and got[1].shape == () and int(got[1]) == value


def test_arrays_are_new_float_copies_of_lists_tuples_and_arrays():
    src = np.array([1, 2, 3])
    out = as_array(src, "x", ndim=1, shape=(None,), low=1, high=3)
    out[0] = 9.0
    assert src[0] == 1 and out.dtype == float
    assert_array_equal(as_array((1, 2.5), "x"), [1.0, 2.5])
    assert_array_equal(as_array([[1], [2]], "x", shape=(2, 1)), [[1.0], [2.0]])
    assert_array_equal(as_array([np.inf], "x", finite=False), [np.inf])
    assert_array_equal(as_index_array([[0, 4]], "s", 5), [[0, 4]])
    assert as_index_array(np.array([], dtype=np.int8), "s", 5).dtype == np.int64
    assert as_int_sequence(np.array([3, 1]), "ns") == (3, 1)
    assert as_int_sequence([], "ns", nonempty=False) == ()
    assert as_float_sequence((np.float32(0.5), 1), "xs", low=0, high=1) == (0.5, 1.0)
    assert as_probability(np.float32(0.5), "p") == 0.5 and as_bool(np.bool_(False), "b") is False
    assert as_choice(np.str_("in"), "i", ("in", "enter")) == "in"
    assert as_choice(2, "k", (1, 2)) == 2 and type(as_choice(np.str_("in"), "i", ["in"])) is str


def test_describe_shortens_long_values_and_fail_names_what_was_expected():
    assert describe(np.arange(100)).endswith("(array of shape (100,), dtype int64)")
    assert "..." in describe(np.arange(100)) and len(describe(np.arange(100))) < 90
    assert describe("x" * 200) == repr("x" * 200)[:77] + "... (str)"
    assert describe("x" * 78) == repr("x" * 78) + " (str)"
    err = fail("gamma", "a number in [0, 1]", 1.5)
    assert (
        isinstance(err, ValueError)
        and str(err) == "gamma must be a number in [0, 1], got 1.5 (float)"
    )


REFUSED = [
    (lambda: as_int(True, "n"), r"^n must be an integer, got True \(bool\)"),
    (lambda: as_int(2.0, "n"), r"^n must be an integer, got 2.0 \(float\)"),
    (lambda: as_int("2", "n"), "^n must be an integer, got '2'"),
    (lambda: as_int(0, "n", minimum=1), r"^n must be an integer >= 1, got 0 \(int\)"),
    (lambda: as_int(9, "n", maximum=5), "^n must be an integer <= 5, got 9"),
    (lambda: as_int(9, "n", minimum=1, maximum=5), r"^n must be an integer in \[1, 5\], got 9"),
    (lambda: as_float(np.bool_(1), "x"), "^x must be a finite number, got "),
    (lambda: as_float("0.9", "x"), "^x must be a finite number, got '0.9'"),
    (lambda: as_float(np.nan, "x", finite=False), "^x must be a number, got nan"),
    (lambda: as_float(np.inf, "x", low=0), r"^x must be a finite number in \[0, inf\), got inf"),
    (
        lambda: as_float(1.0, "x", low=0, high=1, high_open=True),
        r"^x must be .* in \[0, 1\), got 1.0",
    ),
    (lambda: as_float(0.0, "x", low=0, low_open=True), r"^x must be a finite number in \(0, inf\)"),
    (lambda: as_float(-2, "x", high=-3), r"^x must be a finite number in \(-inf, -3\], got -2"),
    (lambda: as_probability(1.5, "alpha"), r"^alpha must be a finite number in \[0, 1\], got 1.5"),
    (lambda: as_bool(1, "flag"), r"^flag must be True or False, got 1 \(int\)"),
    (lambda: as_bool("False", "flag"), "^flag must be True or False, got 'False'"),
    (lambda: as_choice(1.0, "k", (1, 2)), r"^k must be one of 1, 2, got 1.0 \(float\)"),
    (lambda: as_choice(True, "k", (1, 2)), "^k must be one of 1, 2, got True"),
    (lambda: as_choice(np.array("in"), "i", ("in",)), r"^i must be one of 'in', got 'in' \(array"),
    (lambda: as_array("1", "x"), "^x must be an array of finite numbers, got '1'"),
    (lambda: as_array(None, "x"), "^x must be an array of finite numbers, got None"),
    (lambda: as_array([True], "x"), "^x must be an array of finite numbers"),
    (lambda: as_array([1, "a"], "x"), "^x must be an array of finite numbers"),
    (lambda: as_array([[1], [1, 2]], "x"), "^x must be an array of finite numbers"),
    (lambda: as_array([1.0], "x", ndim=2), "^x must be a 2-d array of finite numbers, got"),
    (
        lambda: as_array([1.0], "x", shape=(None, 2)),
        r"^x must have shape \(\*, 2\), got shape \(1,\)",
    ),
    (
        lambda: as_array([[1.0]], "x", shape=(1, 2)),
        r"^x must have shape \(1, 2\), got shape \(1, 1\)",
    ),
    (lambda: as_array([np.inf], "x"), "^x must contain only finite numbers, got NaN or infinity"),
    (lambda: as_array(np.inf, "x"), "^x must contain only finite numbers, got NaN or infinity"),
    (lambda: as_array([np.nan], "x", finite=False), "^x must not contain NaN"),
    (lambda: as_array(np.nan, "x", finite=False), "^x must not contain NaN"),
    (lambda: as_array([0.5, -1], "x", low=0), "^x must be >= 0 everywhere, got a minimum of -1"),
    (lambda: as_array(-1.0, "x", low=0), "^x must be >= 0 everywhere, got a minimum of -1"),
    (lambda: as_array([2.0, 3], "x", high=1), "^x must be <= 1 everywhere, got a maximum of 3"),
    (lambda: as_array(3.0, "x", high=1), "^x must be <= 1 everywhere, got a maximum of 3"),
    (lambda: as_index_array(5, "s", 5), r"^s must hold integer indices in \[0, 5\), got 5"),
    (
        lambda: as_index_array([0, -2, 7], "s", 5),
        r"^s must hold integer indices in \[0, 5\), got -2",
    ),
    (lambda: as_index_array([1.0], "s", 5), r"^s must be integer indices in \[0, 5\), got"),
    (lambda: as_index_array(True, "s", 5), r"^s must be integer indices in \[0, 5\), got True"),
    (lambda: as_int_sequence("12", "ns"), "^ns must be a sequence of integers, got '12'"),
    (lambda: as_int_sequence(3, "ns"), "^ns must be a sequence of integers, got 3"),
    (lambda: as_int_sequence(True, "ns"), "^ns must be a sequence of integers, got True"),
    (lambda: as_int_sequence(np.ones((1, 1), int), "ns"), "^ns must be a 1-d sequence of integers"),
    (lambda: as_int_sequence([1, 2.5], "ns"), r"^ns\[1\] must be an integer, got 2.5"),
    (lambda: as_int_sequence([0], "ns", minimum=1), r"^ns\[0\] must be an integer >= 1"),
    (lambda: as_int_sequence([], "ns"), r"^ns must be a non-empty sequence of integers, got \[\]"),
    (
        lambda: as_int_sequence([1, 2, 1], "ns", unique=True),
        "^ns must not repeat a value, got 1 twice",
    ),
    (lambda: as_int_sequence([1], "ns", length=2), "^ns must be a sequence of 2 integers, got"),
    (lambda: as_float_sequence([0.5, 2], "xs", high=1), r"^xs\[1\] must be a finite number in"),
    (lambda: as_float_sequence([], "xs"), "^xs must be a non-empty sequence of numbers"),
    (
        lambda: as_float_sequence([0.5, 0.5], "xs", unique=True),
        "^xs must not repeat a value, got 0.5",
    ),
    (lambda: as_float_sequence("ab", "xs"), "^xs must be a sequence of numbers, got 'ab'"),
]


@pytest.mark.parametrize(("call", "match"), REFUSED)
def test_bad_arguments_are_refused_naming_the_parameter_the_expected_and_the_given(call, match):
    with pytest.raises(ValueError, match=match):
        call()
