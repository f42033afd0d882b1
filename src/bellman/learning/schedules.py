"""Schedules for the step size alpha and the exploration rate epsilon.

A schedule is a small frozen object mapping a step count ``t = 0, 1, 2, ...`` (here the
index of the training episode) to a value: ``schedule(t)``. It accepts an integer or an
integer array and returns a float or a float array. ``describe()`` gives the formula as text
for the report's hyperparameter table, ``to_dict()`` its parameters for results.json.

The stochastic-approximation conditions under which Q-learning converges (Watkins & Dayan
1992; Sutton & Barto 2018, eq. 2.7) ask of the step sizes that

.. math:: \\sum_t \\alpha_t = \\infty, \\qquad \\sum_t \\alpha_t^2 < \\infty .

:class:`InverseTimeDecay` with ``power`` in ``(1/2, 1]`` meets both; a constant step meets
only the first; :class:`ExponentialDecay` without a floor meets only the second.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from bellman.validation import as_float, as_int, as_probability, fail


def _t(t: Any) -> np.ndarray:
    """The step(s) ``t`` as a float array: non-negative integers (Python or numpy, arrays too)."""
    expected = "a non-negative integer or an array of them"
    if isinstance(t, str | bytes) or t is None:
        raise fail("t", expected, t)
    arr = np.asarray(t)
    if arr.dtype.kind not in "iu" or (arr.size and arr.min() < 0):
        raise fail("t", expected, t)
    # At least 1-d: numpy evaluates a 0-d array with its scalar routines, which may differ in
    # the last bit from its array loops (seen for **), so one step gets the value of that step
    # within an array of steps.
    return np.atleast_1d(arr).astype(float)


def _out(x: np.ndarray, t: Any) -> Any:
    return float(x.reshape(-1)[0]) if np.ndim(t) == 0 else x


def _unit(name: str, x: Any) -> float:
    return as_probability(x, name)


def _positive(name: str, x: Any) -> float:
    return as_float(x, name, low=0.0, low_open=True)


def _floor_not_above(floor_name: str, floor: float, start: float) -> None:
    if floor > start:
        raise ValueError(
            f"{floor_name} must be at most start ({start:g}) for a decaying schedule, got {floor:g}"
        )


class Schedule:
    """Base class: ``schedule(t)`` gives the value at step ``t``."""

    kind: str = "schedule"

    def __call__(self, t: Any) -> Any:  # pragma: no cover - abstract
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        raise NotImplementedError

    def describe(self) -> str:  # pragma: no cover - abstract
        """The formula in words and symbols (plain text)."""
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        """The schedule's kind and parameters, for results.json."""
        return {"kind": self.kind, **asdict(self)}  # type: ignore[call-overload]


@dataclass(frozen=True)
class Constant(Schedule):
    """``x_t = value``."""

    value: float
    kind = "constant"

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _unit("value", self.value))

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        return _out(np.full_like(_t(t), self.value), t)

    def describe(self) -> str:
        """The formula as plain text."""
        return f"{self.value:g}"


@dataclass(frozen=True, kw_only=True)
class LinearDecay(Schedule):
    """``x_t = max(end, start + (end - start) t / steps)``: a straight line, then flat."""

    start: float
    end: float
    steps: int
    kind = "linear"

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _unit("start", self.start))
        object.__setattr__(self, "end", _unit("end", self.end))
        _floor_not_above("end", self.end, self.start)
        object.__setattr__(self, "steps", as_int(self.steps, "steps", minimum=1))

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        frac = np.minimum(_t(t) / self.steps, 1.0)
        return _out(self.start + (self.end - self.start) * frac, t)

    def describe(self) -> str:
        """The formula as plain text."""
        return f"linear {self.start:g} to {self.end:g} over {self.steps} episodes"


@dataclass(frozen=True, kw_only=True)
class ExponentialDecay(Schedule):
    """``x_t = max(minimum, start * rate**t)``."""

    start: float
    rate: float
    minimum: float = 0.0
    kind = "exponential"

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _unit("start", self.start))
        object.__setattr__(self, "minimum", _unit("minimum", self.minimum))
        _floor_not_above("minimum", self.minimum, self.start)
        rate = as_float(self.rate, "rate", low=0.0, high=1.0, low_open=True)
        object.__setattr__(self, "rate", rate)

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        return _out(np.maximum(self.minimum, self.start * self.rate ** _t(t)), t)

    def describe(self) -> str:
        """The formula as plain text."""
        return f"max({self.minimum:g}, {self.start:g} x {self.rate:g}^t)"


@dataclass(frozen=True, kw_only=True)
class LogarithmicDecay(Schedule):
    """``x_t = max(minimum, min(start, 1 - log10((t + 1) / ratio)))``.

    The decay of the common tabular CartPole solutions: ``start`` for the first ``ratio``
    steps, then down by 1 every time ``t + 1`` grows tenfold, never below ``minimum``.
    """

    minimum: float
    ratio: float
    start: float = 1.0
    kind = "logarithmic"

    def __post_init__(self) -> None:
        object.__setattr__(self, "minimum", _unit("minimum", self.minimum))
        object.__setattr__(self, "start", _unit("start", self.start))
        _floor_not_above("minimum", self.minimum, self.start)
        object.__setattr__(self, "ratio", _positive("ratio", self.ratio))

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        raw = 1.0 - np.log10((_t(t) + 1.0) / self.ratio)
        return _out(np.maximum(self.minimum, np.minimum(self.start, raw)), t)

    def describe(self) -> str:
        """The formula as plain text."""
        return f"max({self.minimum:g}, min({self.start:g}, 1 - log10((t+1)/{self.ratio:g})))"


@dataclass(frozen=True, kw_only=True)
class InverseTimeDecay(Schedule):
    """``x_t = max(minimum, start / (1 + t / scale)**power)``.

    With ``minimum = 0`` and ``power`` in ``(1/2, 1]`` it satisfies the Robbins--Monro
    conditions ``sum x_t = inf`` and ``sum x_t**2 < inf``.
    """

    start: float
    scale: float
    power: float = 1.0
    minimum: float = 0.0
    kind = "inverse_time"

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _unit("start", self.start))
        object.__setattr__(self, "minimum", _unit("minimum", self.minimum))
        _floor_not_above("minimum", self.minimum, self.start)
        object.__setattr__(self, "scale", _positive("scale", self.scale))
        object.__setattr__(self, "power", _positive("power", self.power))

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        return _out(
            np.maximum(self.minimum, self.start / (1.0 + _t(t) / self.scale) ** self.power), t
        )

    def describe(self) -> str:
        """The formula as plain text."""
        floor = f"max({self.minimum:g}, " if self.minimum else ""
        return f"{floor}{self.start:g} / (1 + t/{self.scale:g})^{self.power:g}" + (
            ")" if self.minimum else ""
        )


SCHEDULES: dict[str, type[Schedule]] = {
    cls.kind: cls
    for cls in (Constant, LinearDecay, ExponentialDecay, LogarithmicDecay, InverseTimeDecay)
}


def from_dict(spec: dict[str, Any]) -> Schedule:
    """Rebuild a schedule from :meth:`Schedule.to_dict`.

    Raises
    ------
    ValueError
        If ``spec`` is not a dict, its ``kind`` is unknown, or a parameter is missing, unknown
        or bad (named).
    """
    if not isinstance(spec, dict):
        raise fail("spec", "a dict with a 'kind' and the schedule's parameters", spec)
    spec = dict(spec)
    kind = spec.pop("kind", None)
    if kind not in SCHEDULES:
        raise fail("kind", f"one of {sorted(SCHEDULES)}", kind)
    cls = SCHEDULES[kind]
    names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
    for key in spec:
        if key not in names:
            raise ValueError(f"{key} is not a parameter of a {kind} schedule (those are {names})")
    required = [
        f.name
        for f in fields(cls)  # type: ignore[arg-type]
        if f.default is f.default_factory  # both MISSING
    ]
    for key in required:
        if key not in spec:
            raise ValueError(f"{key} is missing from the {kind} schedule's parameters")
    return cls(**spec)
