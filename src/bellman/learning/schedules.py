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

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np


def _t(t: Any) -> np.ndarray:
    t = np.asarray(t)
    if not np.issubdtype(t.dtype, np.integer) or np.any(t < 0):
        raise ValueError(f"a schedule's step t must be a non-negative integer, got {t}")
    return t.astype(float)


def _out(x: np.ndarray) -> Any:
    return float(x) if x.ndim == 0 else x


def _unit(name: str, x: float) -> float:
    x = float(x)
    if not (math.isfinite(x) and 0.0 <= x <= 1.0):
        raise ValueError(f"{name} must lie in [0, 1], got {x}")
    return x


def _positive(name: str, x: float) -> float:
    x = float(x)
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{name} must be a positive number, got {x}")
    return x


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
        return _out(np.full_like(_t(t), self.value))

    def describe(self) -> str:
        """The formula as plain text."""
        return f"{self.value:g}"


@dataclass(frozen=True)
class LinearDecay(Schedule):
    """``x_t = max(end, start + (end - start) t / steps)``: a straight line, then flat."""

    start: float
    end: float
    steps: int
    kind = "linear"

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _unit("start", self.start))
        object.__setattr__(self, "end", _unit("end", self.end))
        if isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 1:
            raise ValueError(f"steps must be a positive integer, got {self.steps!r}")

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        frac = np.minimum(_t(t) / self.steps, 1.0)
        return _out(self.start + (self.end - self.start) * frac)

    def describe(self) -> str:
        """The formula as plain text."""
        return f"linear {self.start:g} to {self.end:g} over {self.steps} episodes"


@dataclass(frozen=True)
class ExponentialDecay(Schedule):
    """``x_t = max(minimum, start * rate**t)``."""

    start: float
    rate: float
    minimum: float = 0.0
    kind = "exponential"

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _unit("start", self.start))
        object.__setattr__(self, "minimum", _unit("minimum", self.minimum))
        rate = float(self.rate)
        if not 0.0 < rate <= 1.0:
            raise ValueError(f"rate must lie in (0, 1], got {self.rate}")
        object.__setattr__(self, "rate", rate)

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        return _out(np.maximum(self.minimum, self.start * self.rate ** _t(t)))

    def describe(self) -> str:
        """The formula as plain text."""
        return f"max({self.minimum:g}, {self.start:g} x {self.rate:g}^t)"


@dataclass(frozen=True)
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
        object.__setattr__(self, "ratio", _positive("ratio", self.ratio))

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        raw = 1.0 - np.log10((_t(t) + 1.0) / self.ratio)
        return _out(np.maximum(self.minimum, np.minimum(self.start, raw)))

    def describe(self) -> str:
        """The formula as plain text."""
        return f"max({self.minimum:g}, min({self.start:g}, 1 - log10((t+1)/{self.ratio:g})))"


@dataclass(frozen=True)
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
        object.__setattr__(self, "scale", _positive("scale", self.scale))
        object.__setattr__(self, "power", _positive("power", self.power))

    def __call__(self, t: Any) -> Any:
        """The value at step ``t`` (a float, or an array for an array of steps)."""
        return _out(np.maximum(self.minimum, self.start / (1.0 + _t(t) / self.scale) ** self.power))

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
    """Rebuild a schedule from :meth:`Schedule.to_dict`; unknown kinds are refused by name."""
    spec = dict(spec)
    kind = spec.pop("kind", None)
    if kind not in SCHEDULES:
        raise ValueError(f"unknown schedule kind {kind!r}; known kinds are {sorted(SCHEDULES)}")
    return SCHEDULES[kind](**spec)
