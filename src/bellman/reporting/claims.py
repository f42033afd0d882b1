"""Claims: the report's sentences about computed numbers, decided by predicates over results.json.

A sentence that states a property of numbers (a sign, an order, a count, a trend, "best",
"only", "every", "falls") is never typed as a bare fact in LaTeX. Its section renderer decides it
here, with one of two calls on a :class:`Claims` log:

- :meth:`Claims.require` -- the prose asserts the property unconditionally. When the data
  contradict it, the build stops with :class:`ClaimError`, naming the claim, its statement and
  the numbers it was judged on.
- :meth:`Claims.choose` -- the words depend on the data: the call returns the words that are
  true (``"falls"`` or ``"rises"``) and, with :meth:`Claims.word`, defines them as a macro that
  the LaTeX uses in place of a typed word.

Every decision is recorded; :meth:`Claims.record` turns the log into a JSON file that the
renderer returns beside its macros (``build/generated/claims_<section>.json``), so a reader can
see every claim of the report, whether it held and on what numbers. Tests flip a claim by
feeding a renderer a small fixture in which it is false, and check that the build refuses or
that the wording changes.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bellman.reporting.tex import macro

__all__ = ["ClaimError", "Claims"]


class ClaimError(ValueError):
    """The data contradict a sentence the report asserts."""


def _plain(value: Any) -> Any:
    """JSON-ready copy of a number, array or nested structure (NaN and inf as strings)."""
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        x = float(value)
        return x if math.isfinite(x) else repr(x)
    return value


def _numbers_text(numbers: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {json.dumps(_plain(v))}" for k, v in numbers.items()) or "none"


@dataclass
class Claims:
    """The log of one section's claims.

    Parameters
    ----------
    section
        The section's name (``"q3"``, ``"ec"``, ...), used in messages and in the record.
    """

    section: str
    decisions: list[dict[str, Any]] = field(default_factory=list)

    def _log(self, name: str, kind: str, statement: str, holds: bool, numbers: dict) -> None:
        if any(d["name"] == name for d in self.decisions):
            raise ValueError(f"claim {self.section}:{name} is decided twice")
        self.decisions.append(
            {
                "name": name,
                "kind": kind,
                "statement": statement,
                "holds": bool(holds),
                "numbers": _plain(numbers),
            }
        )

    def require(self, name: str, statement: str, holds: Any, **numbers: Any) -> None:
        """Assert a sentence the prose states unconditionally; refuse the build if it is false.

        Parameters
        ----------
        name
            A short identifier, unique within the section (``"uniform_mean_falls"``).
        statement
            The sentence as the report says it, in words.
        holds
            The predicate over results.json, already evaluated (a bool or numpy bool).
        **numbers
            The numbers the predicate was judged on; they appear in the error and the record.
        """
        if not isinstance(holds, bool | np.bool_):
            raise TypeError(f"claim {self.section}:{name}: holds must be a bool, got {holds!r}")
        self._log(name, "require", statement, bool(holds), numbers)
        if not holds:
            raise ClaimError(
                f"claim {self.section}:{name} is contradicted by the data: the report says "
                f"'{statement}', but {_numbers_text(numbers)}"
            )

    def choose(self, name: str, holds: Any, yes: str, no: str, **numbers: Any) -> str:
        """Return ``yes`` if the predicate holds, else ``no``, and record the decision."""
        if not isinstance(holds, bool | np.bool_):
            raise TypeError(f"claim {self.section}:{name}: holds must be a bool, got {holds!r}")
        words = yes if holds else no
        self._log(name, "choose", f"{yes} | {no} -> {words}", bool(holds), numbers)
        return words

    def word(self, macro_name: str, holds: Any, yes: str, no: str, **numbers: Any) -> str:
        """:meth:`choose` the words and return them as ``\\newcommand{\\macro_name}{words}``."""
        return macro(macro_name, self.choose(macro_name, holds, yes, no, **numbers))

    def record(self) -> str:
        """The log as JSON text (sorted keys), for ``claims_<section>.json``."""
        return json.dumps(
            {"section": self.section, "claims": self.decisions}, indent=1, sort_keys=True
        )
