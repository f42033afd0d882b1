"""The submission template: every graded answer, with a placeholder that scores zero."""

from __future__ import annotations

import dataclasses
import json

from bellman.grading import parts
from bellman.grading.config import PARTS
from bellman.grading.submission import GRADED, load
from bellman.grading.template import template, write_template


def test_the_template_names_every_answer_and_scores_zero_with_placeholder_messages(
    tmp_path, weights
):
    write_template(tmp_path / "t")
    data = json.loads((tmp_path / "t" / "answers.json").read_text())
    assert data == template()
    assert load(tmp_path / "t").notes == []  # every key of the template is one the grader knows
    assert "policy.py" in data["_about"] and "read-only" in data["_about"]["policy.py"]
    for name in GRADED:
        section, field = name.split(".")
        assert field in data[section] and field in data[section]["_about"]
    few = dataclasses.replace(weights, episodes=3)
    results = parts.grade(load(tmp_path / "t"), few)
    assert [r.score for r in results] == [0.0] * len(PARTS)
    for r in results:
        if r.part == "q7_cartpole":
            assert "0 of 3 episodes" in r.output  # the stub always pushes left
        else:
            assert "placeholder" in r.output or "is null" in r.output, r.output
