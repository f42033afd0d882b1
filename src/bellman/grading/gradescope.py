"""The grade in Gradescope's autograder format, and as a table for the terminal.

Gradescope reads ``results.json`` with the total ``score`` and a list of ``tests``, each with
``name``, ``score``, ``max_score``, ``output`` and ``visibility`` (Gradescope, "Autograder
Specifications", https://gradescope-autograders.readthedocs.io/en/latest/specs/). Here every
score is capped to ``[0, max_score]``, the outputs are plain text (``output_format``), with
paths reduced to their last component and control characters removed, and truncated. The file
is written with sorted keys and no timing, so grading one folder twice gives the same bytes.
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from bellman.grading.parts import PartResult
from bellman.reporting.io import atomic_write_json

#: Longest output of one part, and of the notes on the whole submission.
MAX_OUTPUT = 2000
MAX_NOTES = 4000
#: An absolute path of two components or more (a host path in a message).
PATH = re.compile(r"(?<![\w.~-])(?:/[^\s/'\"()\[\]{}<>:;,|]+){2,}/?")
CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


def clean(text: str, limit: int = MAX_OUTPUT) -> str:
    """``text`` as feedback: host paths cut to their last part, no control characters, short."""
    text = PATH.sub(lambda m: m.group(0).rstrip("/").rsplit("/", 1)[-1], str(text))
    text = CONTROL.sub(" ", text)
    if len(text) > limit:
        text = text[: limit - 16].rstrip() + " ... (truncated)"
    return text


def capped(result: PartResult) -> PartResult:
    """``result`` with its score in ``[0, max_score]`` (NaN counts as 0) and clean output."""
    score = round(float(result.score), 4) if result.score == result.score else 0.0
    score = min(max(score, 0.0), float(result.max_score))
    return replace(result, score=score, output=clean(result.output))


def results_json(results: Sequence[PartResult], notes: Sequence[str] = ()) -> dict[str, Any]:
    """Gradescope's ``results.json`` content for these parts."""
    final = [capped(r) for r in results]
    out: dict[str, Any] = {
        "score": round(sum(r.score for r in final), 4),
        "output_format": "text",
        "test_output_format": "text",
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": [
            {
                "name": r.name,
                "score": r.score,
                "max_score": r.max_score,
                "output": r.output,
                "output_format": "text",
                "visibility": "visible",
            }
            for r in final
        ],
    }
    if notes:
        out["output"] = clean("\n".join(notes), MAX_NOTES)
    return out


def write_results(path: Path, results: Sequence[PartResult], notes: Sequence[str] = ()) -> None:
    """Write ``results.json`` atomically (deterministic bytes)."""
    atomic_write_json(Path(path), results_json(results, notes))


def table(results: Sequence[PartResult], title: str = "") -> str:
    """A plain-text table: one row per part with its points and its feedback, wrapped."""
    final = [capped(r) for r in results]
    width = max(len("part"), len("total"), *(len(r.name) for r in final))  # heads fit too
    head = f"{'part':<{width}}  {'points':>13}  feedback"
    rows = []
    for r in final:
        pts = f"{r.score:g} / {r.max_score:g}"
        wrapped = textwrap.wrap(r.output, 70) or [""]
        rows.append(f"{r.name:<{width}}  {pts:>13}  {wrapped[0]}")
        rows += [f"{'':<{width}}  {'':>13}  {w}" for w in wrapped[1:]]
    total = sum(r.score for r in final)
    most = sum(r.max_score for r in final)
    foot = f"{'total':<{width}}  {f'{total:g} / {most:g}':>13}"
    rule = "-" * max(len(line) for line in (head, *rows, foot))  # as wide as the widest line
    return "\n".join([*([title] if title else []), head, rule, *rows, rule, foot])
