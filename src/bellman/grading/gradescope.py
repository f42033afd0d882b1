"""The grade in Gradescope's autograder format, and as a table for the terminal.

Gradescope reads ``results.json`` with the total ``score`` and a list of ``tests``, each with
``name``, ``score``, ``max_score``, ``output`` and ``visibility`` (Gradescope, "Autograder
Specifications", https://gradescope-autograders.readthedocs.io/en/latest/specs/). The file is
written with sorted keys and no timing, so grading one folder twice gives the same bytes.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bellman.grading.parts import PartResult
from bellman.reporting.io import atomic_write_json


def results_json(results: Sequence[PartResult], notes: Sequence[str] = ()) -> dict[str, Any]:
    """Gradescope's ``results.json`` content for these parts."""
    out: dict[str, Any] = {
        "score": round(sum(r.score for r in results), 4),
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": [
            {
                "name": r.name,
                "score": r.score,
                "max_score": r.max_score,
                "output": r.output,
                "visibility": "visible",
            }
            for r in results
        ],
    }
    if notes:
        out["output"] = " ".join(notes)
    return out


def write_results(path: Path, results: Sequence[PartResult], notes: Sequence[str] = ()) -> None:
    """Write ``results.json`` atomically (deterministic bytes)."""
    atomic_write_json(Path(path), results_json(results, notes))


def table(results: Sequence[PartResult], title: str = "") -> str:
    """A plain-text table: one row per part with its points and its feedback, wrapped."""
    width = max(len(r.name) for r in results)
    lines = [title] if title else []
    lines.append(f"{'part':<{width}}  {'points':>13}  feedback")
    lines.append("-" * (width + 2 + 13 + 2 + 40))
    for r in results:
        pts = f"{r.score:g} / {r.max_score:g}"
        wrapped = textwrap.wrap(r.output, 70) or [""]
        lines.append(f"{r.name:<{width}}  {pts:>13}  {wrapped[0]}")
        lines += [f"{'':<{width}}  {'':>13}  {w}" for w in wrapped[1:]]
    total = sum(r.score for r in results)
    most = sum(r.max_score for r in results)
    lines.append("-" * (width + 2 + 13 + 2 + 40))
    lines.append(f"{'total':<{width}}  {f'{total:g} / {most:g}':>13}")
    return "\n".join(lines)
