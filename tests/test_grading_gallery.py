"""Grading (issue 13): every gallery submission gets its score; our own answers full marks.

Our own answers are graded by the same parts and the suite is run through
``python -m bellman.grading`` as ``make grade`` runs it.

Expected scores are shares of the weights file's points (full, zero, or a recognised mistake's
credit), so a TA's edit of weights.toml moves the expectations with it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import pytest
from numpy.testing import assert_allclose

from bellman.grading import ours, parts
from bellman.grading.config import PARTS, load_weights
from bellman.grading.submission import load
from grading_gallery.gallery import NAMES, answers_in, entries, write

WEIGHTS = load_weights()


@pytest.fixture(scope="module")
def gallery():
    return {e.name: e for e in entries(rms=True)}


@pytest.fixture(scope="module")
def gallery_dir(tmp_path_factory, gallery):
    root = tmp_path_factory.mktemp("gallery")
    for entry in gallery.values():
        write(entry, root / entry.name)
    return root


def test_the_gallery_holds_every_named_submission(gallery):
    assert tuple(gallery) == NAMES


@pytest.mark.parametrize("name", NAMES)
def test_gallery_submission_gets_its_expected_score(name, gallery, gallery_dir):
    entry = gallery[name]
    weights = WEIGHTS
    if entry.time_limit is not None:
        weights = dataclasses.replace(weights, time_limit_seconds=entry.time_limit)
    results = {r.part: r for r in parts.grade(load(gallery_dir / entry.name), weights)}
    assert list(results) == list(PARTS)
    for part, share in entry.shares(weights).items():
        r = results[part]
        assert r.max_score == weights.points[part]
        if math.isnan(share):
            assert 0 < r.score < r.max_score, (part, r.output)
        else:
            assert_allclose(r.score, share * r.max_score, rtol=0, atol=1e-9, err_msg=r.output)
        assert "Traceback" not in r.output
    for part, phrase in entry.says.items():
        assert phrase in results[part].output, (part, results[part].output)


def test_policy_writing_outside_its_folder_leaves_nothing_behind(gallery, tmp_path):
    folder = write(gallery["policy_writes_outside"], tmp_path / "s")
    result = parts.grade(load(folder), WEIGHTS, only=("q7_cartpole",))[0]
    assert result.score == 0
    assert not (tmp_path / "escaped.txt").exists()
    assert sorted(p.name for p in folder.iterdir()) == ["policy.py"]


def test_policy_writing_inside_writes_to_a_copy_only(gallery, tmp_path):
    folder = write(gallery["policy_writes_inside"], tmp_path / "s")
    assert parts.grade(load(folder), WEIGHTS, only=("q7_cartpole",))[0].score == 20
    assert sorted(p.name for p in folder.iterdir()) == ["policy.py"]


def test_our_answers_and_our_agent_score_full_marks(tmp_path):
    """Our answers (the experiment drivers') and our CartPole agent trained for one seed."""
    folder = tmp_path / "ours"
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(answers_in(rms=True)))
    ours.write_policy(folder)
    results = parts.grade(load(folder), WEIGHTS)
    assert [r.part for r in results] == list(PARTS)
    for r in results:
        assert r.score == r.max_score, (r.name, r.output)


def test_make_grade_runs_the_suite_and_writes_gradescope_results(tmp_path):
    """`python -m bellman.grading grade` (what `make grade` runs): table and results.json."""
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(answers_in(rms=False)))
    out = tmp_path / "grade" / "results.json"
    cmd = [sys.executable, "-m", "bellman.grading", "grade", str(folder), "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    assert sorted(data) == ["score", "stdout_visibility", "tests", "visibility"]
    expected = {r.part: r for r in parts.grade(load(folder), WEIGHTS)}
    assert len(data["tests"]) == len(PARTS)
    for test, part in zip(data["tests"], PARTS, strict=True):
        assert sorted(test) == ["max_score", "name", "output", "score", "visibility"]
        assert test["name"] == expected[part].name
        assert test["score"] == expected[part].score
        assert test["max_score"] == WEIGHTS.points[part]
    answered = sum(
        WEIGHTS.points[p]
        for p in PARTS
        if p not in ("q7_cartpole", "ec_n_step_rms", "ec_lambda_return_rms")
    )
    assert data["score"] == answered
    assert f"{answered:g} / {WEIGHTS.total:g}" in proc.stdout
    first = out.read_bytes()
    assert subprocess.run(cmd, capture_output=True, timeout=600).returncode == 0
    assert out.read_bytes() == first  # deterministic


def test_grading_a_directory_of_submissions_writes_each_result_and_scores_csv(gallery, tmp_path):
    """`python -m bellman.grading grade-all` (what `make grade SUBMISSIONS=<dir>` runs)."""
    root = tmp_path / "submissions"
    for name in ("missing_parts", "malformed_json"):
        entry = dataclasses.replace(gallery[name], policy=None)  # no CartPole run: fast
        write(entry, root / name)
    out = tmp_path / "grade"
    cmd = [sys.executable, "-m", "bellman.grading", "grade-all", str(root), "--out-dir", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    chain = WEIGHTS.points["q7_chain_q_star"]
    assert (out / "scores.csv").read_text() == (
        "submission,score,max_score\n"
        f"malformed_json,0.0,{WEIGHTS.total}\n"
        f"missing_parts,{chain},{WEIGHTS.total}\n"
    )
    data = json.loads((out / "malformed_json" / "results.json").read_text())
    assert "answers.json is not valid JSON" in data["output"]
