"""Claims: the report's sentences about computed numbers, decided by predicates over results.json.

A sentence that states a property of numbers (a sign, an order, a count, a trend, "best",
"only", "every", "falls") is written once, in the prose, under its claim's name::

    \\claim{q3-uniform-worst-corner}{The worst cell is a corner}

(``report/main.tex`` defines ``\\claim`` to typeset its second argument). The section renderer
decides it by that name, with one of two calls on a :class:`Claims` log:

- :meth:`Claims.require` -- the prose asserts the property unconditionally. When the data
  contradict it, the build stops with :class:`ClaimError`, naming the claim and the numbers it
  was judged on; the build adds the sentence, read from the prose.
- :meth:`Claims.word` -- the words depend on the data: the call returns the words that are
  true (``"falls"`` or ``"rises"``) as a macro, ``\\newcommand{\\Name}{words}``, that the prose
  uses in place of a typed word; :meth:`Claims.choose` returns the words only, for a renderer
  that puts them inside another macro (``into=`` names it).

The build (:func:`bellman.reporting.build.build_tex`) matches the decisions against the prose:
a ``\\claim{name}`` that no renderer decides, or a decision that the prose does not name (a
required claim without its ``\\claim``, a word whose macro the prose never uses), stops it.
Every decision is recorded; :meth:`Claims.record` turns the log into the JSON file that the
renderer returns beside its macros (``build/generated/claims_<section>.json``), so a reader can
see every claim of the report, whether it held and on what numbers.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bellman.reporting.tex import macro

__all__ = ["ClaimError", "Claims", "prose_claims"]

#: A claim's name: lower-case words joined by hyphens, starting with the section
#: (``q3-uniform-worst-corner``); a word's name is its macro's (``QThreeTrendWords``).
CLAIM_NAME = re.compile(r"[a-z][a-z0-9]*(?:-[a-z0-9]+)+")
MACRO_NAME = re.compile(r"[A-Za-z]+")


class ClaimError(ValueError):
    """The data contradict a sentence the report asserts.

    ``claim`` is the claim's name and ``section`` the renderer that decided it.
    """

    def __init__(self, message: str, claim: str = "", section: str = "") -> None:
        super().__init__(message)
        self.claim = claim
        self.section = section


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


def _check_holds(section: str, name: str, holds: Any) -> bool:
    if not isinstance(holds, bool | np.bool_):
        raise TypeError(f"claim {section}:{name}: holds must be a bool, got {holds!r}")
    return bool(holds)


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

    def _log(self, name: str, kind: str, holds: bool, numbers: dict, **extra: Any) -> None:
        if any(d["name"] == name for d in self.decisions):
            raise ValueError(f"claim {self.section}:{name} is decided twice")
        self.decisions.append(
            {"name": name, "kind": kind, "holds": holds, "numbers": _plain(numbers), **extra}
        )

    def require(self, name: str, holds: Any, /, **numbers: Any) -> None:
        """Decide the prose's ``\\claim{name}{...}``; refuse the build if the data contradict it.

        Parameters
        ----------
        name
            The claim's name as the prose writes it: the section, then hyphenated words
            (``"q3-uniform-worst-corner"``).
        holds
            The predicate over results.json, already evaluated (a bool or numpy bool).
        **numbers
            The numbers the predicate was judged on; they appear in the error and the record.
        """
        if not CLAIM_NAME.fullmatch(name):
            raise ValueError(
                f"claim {self.section}:{name}: a claim's name is lower-case hyphenated "
                "words starting with its section, e.g. 'q3-uniform-worst-corner'"
            )
        ok = _check_holds(self.section, name, holds)
        self._log(name, "require", ok, numbers)
        if not ok:
            raise ClaimError(
                f"claim {self.section}:{name} is contradicted by the data: "
                f"{_numbers_text(numbers)}",
                claim=name,
                section=self.section,
            )

    def choose(
        self, name: str, holds: Any, yes: str, no: str, *, into: str | None = None, **numbers: Any
    ) -> str:
        """Return ``yes`` if the predicate holds, else ``no``, and record the decision.

        ``into`` names the macro the words go into, when it is not ``name`` itself: the prose
        names the decision by using that macro.
        """
        ok = _check_holds(self.section, name, holds)
        words = yes if ok else no
        extra = {"into": into} if into is not None else {}
        self._log(name, "choose", ok, numbers, statement=f"{yes} | {no} -> {words}", **extra)
        return words

    def word(self, macro_name: str, holds: Any, yes: str, no: str, **numbers: Any) -> str:
        """:meth:`choose` the words and return them as ``\\newcommand{\\macro_name}{words}``."""
        return macro(macro_name, self.choose(macro_name, holds, yes, no, **numbers))

    def record(self) -> str:
        """The log as JSON text (sorted keys), for ``claims_<section>.json``."""
        return json.dumps(
            {"section": self.section, "claims": self.decisions}, indent=1, sort_keys=True
        )


_CLAIM_OPEN = re.compile(r"\\claim\{([^{}]*)\}\{")
_COMMENT = re.compile(r"(?<!\\)%.*")


def prose_claims(tex: str) -> dict[str, str]:
    """Every ``\\claim{name}{sentence}`` of a LaTeX text: name -> sentence (comments ignored).

    Raises
    ------
    ValueError
        When a name is not a claim name, appears twice, or its sentence's braces do not close.
    """
    text = "\n".join(_COMMENT.sub("", line) for line in tex.splitlines())
    found: dict[str, str] = {}
    for m in _CLAIM_OPEN.finditer(text):
        name = m.group(1).strip()
        if not CLAIM_NAME.fullmatch(name):
            raise ValueError(f"\\claim{{{name}}}: not a claim name (e.g. q3-uniform-worst-corner)")
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0) if text[i - 1] != "\\" else 0
            i += 1
        if depth:
            raise ValueError(f"\\claim{{{name}}}: its sentence's braces do not close")
        if name in found:
            raise ValueError(f"\\claim{{{name}}} appears twice in the prose")
        found[name] = " ".join(text[m.end() : i - 1].split())
    return found


def unmatched(decisions: list[dict[str, Any]], tex: str) -> tuple[list[str], list[str]]:
    """The prose claims no renderer decided, and the decisions the prose does not name.

    ``decisions`` are the entries of every section's log; ``tex`` is
    the whole report's LaTeX. A required claim is named by ``\\claim{name}``; a word by a use
    of its macro (``\\Name`` not followed by a letter) or by ``\\claim{name}``.
    """
    claims = prose_claims(tex)
    decided = {d["name"] for d in decisions}
    undecided = sorted(n for n in claims if n not in decided)
    unnamed = []
    for d in decisions:
        if d["name"] in claims:
            continue
        used = d.get("into", d["name"]) if d["kind"] == "choose" else None
        if used and re.search(r"\\" + re.escape(used) + r"(?![A-Za-z])", tex):
            continue
        unnamed.append(d["name"])
    return undecided, sorted(unnamed)
