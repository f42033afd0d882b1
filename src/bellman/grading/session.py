"""Grading a folder into a results file, and a directory of folders into ``scores.csv``.

:func:`grade_folder` removes the previous results file first, copies the submission
(:mod:`.folder`: read-only, links and special files refused, size capped), reads it, grades
every part (each in its own ``try``: a part the grader itself fails on says so, the others are
graded), and only then, once the policy's processes are gone, writes the results. Whatever the
submission holds, a results file is written; the exit status is non-zero only when the grader
failed. :func:`grade_all` does that for every sub-folder, each in its own copy, whatever one
of them holds, and writes ``scores.csv`` with every cell safe to open in a spreadsheet.
"""

from __future__ import annotations

import csv
import io
import json
import os
import sys
import tempfile
import traceback
from collections.abc import Callable
from pathlib import Path

from bellman.grading import gradescope, parts
from bellman.grading.config import Weights, load_weights
from bellman.grading.folder import copy_folder
from bellman.grading.submission import load

#: A cell beginning with one of these is a formula to a spreadsheet.
FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def safe_cell(value: object) -> str:
    """``value`` as a CSV cell no spreadsheet evaluates (a leading ``'`` before a formula)."""
    text = str(value)
    return "'" + text if text.startswith(FORMULA_START) else text


def grade_parts(sub, weights: Weights) -> tuple[list[parts.PartResult], list[str], list[str]]:
    """Every part of ``sub``, the grader's failures and its lines for the staff.

    A part the grader fails on scores 0, says so, and is listed among the failures.
    """
    failures: list[str] = []
    try:
        ctx = parts.context(sub, weights)
    except Exception as exc:  # noqa: BLE001 (a grader bug: grade every part as failed)
        failures.append(f"deciding the reading: {exc!r}")
        ctx = parts.Context(sub, weights)
    results = []
    for key, grade in parts.PARTS:
        try:
            results.append(grade(ctx))
        except Exception as exc:  # noqa: BLE001 (a grader bug must not cost the other parts)
            failures.append(f"{key}: {exc!r}")
            traceback.print_exc(file=sys.stderr)
            results.append(
                parts.PartResult(
                    key,
                    key,
                    0.0,
                    weights.points[key],
                    "Not graded: the grader failed on this part; please tell the course staff.",
                )
            )
    return results, failures, ctx.log


def _remove(out: Path) -> None:
    if out.is_symlink() or out.is_file():
        out.unlink()
    elif out.exists():
        raise IsADirectoryError(f"{out} is a folder, not a results file")


def grade_folder(
    folder: Path | str,
    out: Path | str,
    weights_path: Path | str | None = None,
    echo: Callable[[str], None] = print,
) -> int:
    """Grade ``folder`` into ``out`` (Gradescope's results.json); 0 unless the grader failed."""
    folder, out = Path(folder), Path(out)
    _remove(out)
    weights = load_weights(weights_path)
    notes: list[str] = []
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "submission"
        if folder.is_dir():
            made = copy_folder(folder, copy, int(weights.folder_mb * 2**20))
            notes += made.refused[:20]
            if made.incomplete:
                notes.append(f"the folder was copied only in part: {made.incomplete}")
            sub = load(copy, int(weights.answers_mb * 2**20))
        else:
            sub = load(folder)
        results, failures, log = grade_parts(sub, weights)
        notes += sub.notes + ([sub.error] if sub.error else [])
    # Written only now: every process of the policy's run has been killed.
    out.parent.mkdir(parents=True, exist_ok=True)
    gradescope.write_results(out, results, notes)
    echo(gradescope.table(results, f"submission: {folder.name}"))
    for note in notes:
        echo(f"note: {gradescope.clean(note)}")
    for line in log:
        echo(f"staff: {line}")
    for failure in failures:
        echo(f"GRADER FAILURE: {failure}")
    echo(f"wrote {out}")
    return 1 if failures else 0


def grade_all(
    folder: Path | str,
    out_dir: Path | str,
    weights_path: Path | str | None = None,
    echo: Callable[[str], None] = print,
) -> int:
    """Grade every sub-folder of ``folder``; 0 unless the grader failed on one of them.

    Each goes to ``<out_dir>/<name>/results.json``, the table to ``<out_dir>/scores.csv``.
    """
    folder, out_dir = Path(folder), Path(out_dir)
    scores = out_dir / "scores.csv"
    _remove(scores)
    weights = load_weights(weights_path)
    names = sorted(
        e.name
        for e in os.scandir(folder)
        if e.is_dir(follow_symlinks=False) and not e.name.startswith(".")
    )
    if not names:
        echo(f"ERROR: {folder} holds no submission folders")
        return 2
    rows, failed = [], False
    for name in names:
        out = out_dir / name / "results.json"
        try:
            code = grade_folder(folder / name, out, weights_path, echo)
            data = json.loads(out.read_text())
            rows.append((name, data["score"], weights.total, "" if code == 0 else "grader failed"))
            failed |= code != 0
        except Exception as exc:  # noqa: BLE001 (one folder never stops the batch)
            traceback.print_exc(file=sys.stderr)
            rows.append((name, "", weights.total, f"grader failed: {type(exc).__name__}"))
            failed = True
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(["submission", "score", "max_score", "note"])
    writer.writerows([safe_cell(c) for c in row] for row in rows)
    out_dir.mkdir(parents=True, exist_ok=True)
    scores.write_text(text.getvalue())
    echo(text.getvalue().rstrip("\n"))
    echo(f"wrote {scores}")
    return 1 if failed else 0
