"""Checks at the public boundary: one validator per kind of argument, used everywhere.

Every public function and config of the package checks its arguments with these helpers, so a
bad argument is refused in one way wherever it arrives:

- Python and numpy numbers are accepted alike (``3``, ``np.int64(3)``, ``0.5``, ``np.float32(.5)``);
  lists, tuples and arrays alike where a sequence is meant.
- ``bool`` is refused where a number is meant (``True`` is an ``int`` to Python, never to us),
  ``str`` wherever a number is meant (``"0.9"`` is not 0.9), a float where an integer is meant
  (``1.5`` seeds, ``2.0`` states), and NaN or infinity where a finite value is meant.
- The :class:`ValueError` names the parameter, what was expected and what arrived:
  ``gamma must be a number in [0, 1), got 1.2 (float)``.

The helpers return the value in a canonical type (``int``, ``float``, ``bool``, a tuple of
``int``, or a new numpy array), so callers store what was checked, not what was passed.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = [
    "as_array",
    "as_bool",
    "as_choice",
    "as_float",
    "as_index_array",
    "as_int",
    "as_int_sequence",
    "as_float_sequence",
    "as_probability",
    "describe",
    "fail",
]


def describe(value: Any) -> str:
    """``repr`` of ``value`` (shortened) with its type, for error messages."""
    if isinstance(value, np.ndarray):
        text = np.array2string(value, threshold=6, edgeitems=2)
        return f"{text} (array of shape {value.shape}, dtype {value.dtype})"
    text = repr(value)
    if len(text) > 80:
        text = text[:77] + "..."
    return f"{text} ({type(value).__name__})"


def fail(name: str, expected: str, value: Any) -> ValueError:
    """The package's error for a bad argument: ``name must be expected, got value (type)``."""
    return ValueError(f"{name} must be {expected}, got {describe(value)}")


def _is_bool(value: Any) -> bool:
    return isinstance(value, bool | np.bool_)


def _interval(low: float | None, high: float | None, low_open: bool, high_open: bool) -> str:
    if low is None and high is None:
        return ""
    left = "(" if low_open or low is None else "["
    right = ")" if high_open or high is None else "]"
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    return f" in {left}{lo}, {hi}{right}"


def as_int(value: Any, name: str, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """An integer (Python or numpy, never bool or float) within ``[minimum, maximum]``."""
    bounds = ""
    if minimum is not None and maximum is not None:
        bounds = f" in [{minimum}, {maximum}]"
    elif minimum is not None:
        bounds = f" >= {minimum}"
    elif maximum is not None:
        bounds = f" <= {maximum}"
    expected = f"an integer{bounds}"
    if _is_bool(value) or not isinstance(value, numbers.Integral):
        raise fail(name, expected, value)
    out = int(value)
    if (minimum is not None and out < minimum) or (maximum is not None and out > maximum):
        raise fail(name, expected, value)
    return out


def as_float(
    value: Any,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    finite: bool = True,
) -> float:
    """A real number (Python or numpy int/float, never bool or str) within the given interval.

    ``low_open``/``high_open`` make the interval open at that end; ``finite=False`` admits
    ``inf`` (never NaN).
    """
    expected = ("a finite number" if finite else "a number") + _interval(
        low, high, low_open, high_open
    )
    if _is_bool(value) or not isinstance(value, numbers.Real):
        raise fail(name, expected, value)
    out = float(value)
    if math.isnan(out) or (finite and math.isinf(out)):
        raise fail(name, expected, value)
    if low is not None and (out < low or (low_open and out == low)):
        raise fail(name, expected, value)
    if high is not None and (out > high or (high_open and out == high)):
        raise fail(name, expected, value)
    return out


def as_probability(value: Any, name: str) -> float:
    """A number in ``[0, 1]`` (a probability, a step size, a trace-decay parameter)."""
    return as_float(value, name, low=0.0, high=1.0)


def as_bool(value: Any, name: str) -> bool:
    """``True`` or ``False`` (Python or numpy); never a string such as ``"False"``, never 0/1."""
    if not _is_bool(value):
        raise fail(name, "True or False", value)
    return bool(value)


def as_choice(value: Any, name: str, choices: Iterable[Any]) -> Any:
    """One of ``choices`` (compared with ``==`` after checking the type matches)."""
    options = tuple(choices)
    for option in options:
        # The same type (numpy's str_ counts as a str); never True for 1 or 1.0 for 1.
        same = type(value) is type(option) or (isinstance(option, str) and isinstance(value, str))
        if same and value == option:
            return option
    listed = ", ".join(repr(o) for o in options)
    raise fail(name, f"one of {listed}", value)


def _numeric_array(value: Any, name: str, expected: str) -> np.ndarray:
    if isinstance(value, str | bytes) or value is None:
        raise fail(name, expected, value)
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise fail(name, expected, value) from None
    if arr.dtype == object or arr.dtype.kind not in "iuf" or arr.dtype.kind == "b":
        raise fail(name, expected, value)
    return arr


def as_array(
    value: Any,
    name: str,
    *,
    ndim: int | None = None,
    shape: Sequence[int | None] | None = None,
    finite: bool = True,
    low: float | None = None,
    high: float | None = None,
) -> np.ndarray:
    """A new float array (from a list, tuple or array of numbers, never of bools or strings).

    ``shape`` may hold ``None`` for an axis of any length; ``finite`` refuses NaN and infinity;
    ``low``/``high`` bound every entry (closed interval).
    """
    if type(value) is float and ndim is None and shape is None:
        return _scalar_array(value, name, finite=finite, low=low, high=high)
    dims = f"{ndim}-d " if ndim is not None else ""
    if shape is not None:
        dims = "shape (" + ", ".join("*" if s is None else str(s) for s in shape) + ") "
    expected = f"{'a ' + dims if dims else 'an '}array of {'finite ' if finite else ''}numbers"
    arr = _numeric_array(value, name, expected).astype(float, copy=True)
    if ndim is not None and arr.ndim != ndim:
        raise fail(name, expected, value)
    if shape is not None:
        if arr.ndim != len(shape) or any(
            want is not None and got != want for got, want in zip(arr.shape, shape, strict=True)
        ):
            raise ValueError(f"{name} must have {dims.strip()}, got shape {arr.shape}")
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers, got NaN or infinity")
    if np.any(np.isnan(arr)):
        raise ValueError(f"{name} must not contain NaN")
    if low is not None and np.any(arr < low):
        raise ValueError(f"{name} must be >= {low:g} everywhere, got a minimum of {arr.min():g}")
    if high is not None and np.any(arr > high):
        raise ValueError(f"{name} must be <= {high:g} everywhere, got a maximum of {arr.max():g}")
    return arr


def _scalar_array(
    value: float, name: str, *, finite: bool, low: float | None, high: float | None
) -> np.ndarray:
    """:func:`as_array` of one Python float, without the array round trip.

    The same checks and messages: a training loop passes a scalar step size or reward every
    step.
    """
    if finite and not math.isfinite(value):
        raise ValueError(f"{name} must contain only finite numbers, got NaN or infinity")
    if math.isnan(value):
        raise ValueError(f"{name} must not contain NaN")
    if low is not None and value < low:
        raise ValueError(f"{name} must be >= {low:g} everywhere, got a minimum of {value:g}")
    if high is not None and value > high:
        raise ValueError(f"{name} must be <= {high:g} everywhere, got a maximum of {value:g}")
    return np.array(value)


def as_index_array(value: Any, name: str, size: int) -> np.ndarray:
    """An ``int64`` array of indices in ``[0, size)`` (integers only, never floats or bools)."""
    if type(value) is int and 0 <= value < size:  # one valid Python index: no array round trip
        return np.array(value, dtype=np.int64)
    expected = f"integer indices in [0, {size})"
    arr = _numeric_array(value, name, expected)
    if arr.dtype.kind not in "iu":
        raise fail(name, expected, value)
    out = arr.astype(np.int64, copy=True)
    if out.size and (out.min() < 0 or out.max() >= size):
        bad = out[(out < 0) | (out >= size)].flat[0]
        raise ValueError(f"{name} must hold {expected}, got {int(bad)}")
    return out


def _items(value: Any, name: str, kind: str) -> tuple[Any, ...]:
    """The items of a 1-d sequence (list, tuple or array), never of a string or a scalar."""
    if isinstance(value, str | bytes) or _is_bool(value) or not isinstance(value, Iterable):
        raise fail(name, f"a sequence of {kind}", value)
    if isinstance(value, np.ndarray) and value.ndim != 1:
        raise fail(name, f"a 1-d sequence of {kind}", value)
    return tuple(value)


def _check_count(
    out: tuple[Any, ...], value: Any, name: str, kind: str, *, nonempty: bool, unique: bool
) -> None:
    if nonempty and not out:
        raise fail(name, f"a non-empty sequence of {kind}", value)
    if unique and len(set(out)) != len(out):
        dup = next(v for v in out if out.count(v) > 1)
        shown = f"{dup:g}" if isinstance(dup, float) else str(dup)
        raise ValueError(f"{name} must not repeat a value, got {shown} twice")


def as_int_sequence(
    value: Any,
    name: str,
    *,
    minimum: int | None = None,
    maximum: int | None = None,
    nonempty: bool = True,
    unique: bool = False,
    length: int | None = None,
) -> tuple[int, ...]:
    """A tuple of integers (from a list, tuple or integer array), each checked by :func:`as_int`."""
    items = _items(value, name, "integers")
    out = tuple(
        as_int(v, f"{name}[{i}]", minimum=minimum, maximum=maximum) for i, v in enumerate(items)
    )
    _check_count(out, value, name, "integers", nonempty=nonempty, unique=unique)
    if length is not None and len(out) != length:
        raise fail(name, f"a sequence of {length} integers", value)
    return out


def as_float_sequence(
    value: Any,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    nonempty: bool = True,
    unique: bool = False,
) -> tuple[float, ...]:
    """A tuple of finite numbers (from a list, tuple or array), each checked by :func:`as_float`."""
    out = tuple(
        as_float(v, f"{name}[{i}]", low=low, high=high, low_open=low_open, high_open=high_open)
        for i, v in enumerate(_items(value, name, "numbers"))
    )
    _check_count(out, value, name, "numbers", nonempty=nonempty, unique=unique)
    return out
