"""The grading suite: one test per graded part, parametrized by the submission.

Run by ``python -m bellman.grading grade <folder>`` (``make grade``) as
``pytest -p bellman.grading.plugin <this file> --submission=<folder>``. A test passes when
its part earns full marks; its failure message is the feedback. The points and the feedback
of every part, passed or not, go to Gradescope's ``results.json``.
"""

from __future__ import annotations

import pytest

from bellman.grading.parts import PARTS, PartResult


@pytest.mark.parametrize("part", PARTS, ids=[name for name, _ in PARTS])
def test_part(part, grading_context, record):  # noqa: D103
    key, grade = part
    try:
        result = grade(grading_context)
    except Exception as exc:
        # A bug of the grader's, not the student's: record the part as ungraded, then fail loudly.
        points = grading_context.weights.points[key]
        record(
            PartResult(
                key,
                key,
                0.0,
                points,
                f"Not graded: the grader failed ({exc!r}); please tell the course staff.",
            )
        )
        raise
    record(result)
    assert result.score >= result.max_score, (
        f"{result.name}: {result.score:g} / {result.max_score:g}: {result.output}"
    )
