"""A results file for every input; batches that nothing stops; the command line and make."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from bellman.grading import parts, session
from bellman.grading.config import PARTS, WEIGHTS
from bellman.paths import ROOT

#: Runs ``python -m ...`` with pytest and hypothesis unimportable: the grader needs neither.
NO_DEV = (
    "import runpy, sys\n"
    "for m in ('pytest', '_pytest', 'hypothesis'):\n"
    "    sys.modules[m] = None\n"
    "sys.argv = sys.argv[2:]\n"
    "runpy.run_module(sys.argv[0], run_name='__main__', alter_sys=True)\n"
)


def tree_digest(folder: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(folder.rglob("*")):
        h.update(str(p.relative_to(folder)).encode())
        if p.is_file() and not p.is_symlink():
            h.update(p.read_bytes())
    return h.hexdigest()


def hostile(tmp_path: Path, case: str) -> Path:
    folder = tmp_path / "sub"
    folder.mkdir()
    answers = folder / "answers.json"
    if case == "deep nesting":
        answers.write_text('{"chain": {"q_star": ' + "[" * 200_000 + "]" * 200_000 + "}}")
    elif case == "10**400":
        answers.write_text('{"chain": {"q_star": [[1' + "0" * 400 + ", 1]" + ", [1, 1]" * 4 + "]}}")
    elif case == "huge file":
        answers.write_bytes(b'{"x": "' + b"0" * (6 << 20) + b'"}')
    elif case == "link to /dev/zero":
        os.symlink("/dev/zero", answers)
        os.symlink("/dev/zero", folder / "policy.py")
    elif case == "fifo":
        answers.write_text("{}")
        os.mkfifo(folder / "policy.py")
    elif case == "folder as answers":
        answers.mkdir()
    elif case == "missing folder":
        folder.rmdir()
    return folder


@pytest.mark.parametrize(
    ("case", "phrase"),
    [
        ("deep nesting", "nests lists or objects too deeply"),
        ("10**400", "chain.q_star[0][0] is too large for a floating-point number"),
        ("huge file", "answers.json is larger than 5 MB"),
        ("link to /dev/zero", "answers.json is a symbolic link: not copied"),
        ("fifo", "policy.py is a FIFO: not copied"),
        ("folder as answers", "answers.json is not a regular file"),
        ("missing folder", "the submission folder 'sub' does not exist"),
    ],
)
def test_every_input_gets_a_results_file_saying_what_went_wrong(tmp_path, case, phrase):
    folder = hostile(tmp_path, case)
    out = tmp_path / "grade" / "results.json"
    out.parent.mkdir()
    out.write_text('{"score": 80}')  # a previous student's
    lines = []
    assert session.grade_folder(folder, out, echo=lines.append) == 0
    data = json.loads(out.read_text())
    assert len(data["tests"]) == len(PARTS) and 0 <= data["score"] < 80
    shown = json.dumps(data)
    assert phrase in shown, shown[:2000]
    assert str(tmp_path) not in shown  # no host path
    assert lines[0].splitlines()[0] == "submission: sub" and lines[-1] == f"wrote {out}"
    notes = data.get("output", "").split("\n")
    assert [f"note: {n}" for n in notes if n] == [x for x in lines if x.startswith("note: ")]


def test_a_grader_failure_is_reported_and_the_other_parts_still_graded(
    tmp_path, monkeypatch, answers
):
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(answers))

    def broken(ctx):
        raise KeyError("a bug")

    table = [(p, broken if p == "q6_q_star" else f) for p, f in parts.PARTS]
    monkeypatch.setattr(parts, "PARTS", tuple(table))
    out = tmp_path / "results.json"
    lines = []
    assert session.grade_folder(folder, out, echo=lines.append) == 1
    tests = {t["name"]: t for t in json.loads(out.read_text())["tests"]}
    assert tests["q6_q_star"]["score"] == 0
    assert (
        "the grader failed on this part; please tell the course staff"
        in tests["q6_q_star"]["output"]
    )
    assert tests["Q6 v* (gridworld.v_star)"]["score"] == 10
    assert "GRADER FAILURE: q6_q_star: KeyError('a bug')" in lines


def test_a_batch_grades_every_folder_whatever_it_holds_in_a_safe_table(tmp_path, answers):
    root = tmp_path / "submissions"
    names = ["=HYPERLINK(1)", "`touch pwned`", "+1", "deep", "honest", "@sum", "-2"]
    for name in names:
        (root / name).mkdir(parents=True)
    (root / "honest" / "answers.json").write_text(json.dumps(answers))
    (root / "deep" / "answers.json").write_text("[" * 100_000)
    os.symlink("/etc", root / "a link")  # not a folder of its own: skipped
    (root / ".hidden").mkdir()  # a hidden folder (.git, say): skipped
    before = tree_digest(root)
    out = tmp_path / "grade"
    assert session.grade_all(root, out, echo=lambda s: None) == 0
    assert tree_digest(root) == before
    raw = (out / "scores.csv").read_bytes()
    assert raw.endswith(b"\n") and b"\r" not in raw  # Unix line ends, as the files written
    rows = list(csv.reader(raw.decode().splitlines()))
    assert rows[0] == ["submission", "score", "max_score", "note"]
    assert [r[0] for r in rows[1:]] == [
        "'+1",
        "'-2",
        "'=HYPERLINK(1)",
        "'@sum",
        "`touch pwned`",
        "deep",
        "honest",
    ]
    scores = {r[0]: float(r[1]) for r in rows[1:]}
    assert scores["honest"] == 50 and scores["deep"] == 0
    for name in names:
        assert (
            json.loads((out / name / "results.json").read_text())["score"]
            == scores[session.safe_cell(name)]
        )
    assert not (Path.cwd() / "pwned").exists()


def test_a_batch_uses_the_weights_given_and_notes_a_grader_failure(tmp_path, answers, monkeypatch):
    weights = tmp_path / "w.toml"
    weights.write_text(WEIGHTS.read_text().replace("q7_chain_q_star = 5", "q7_chain_q_star = 9"))
    root = tmp_path / "subs"
    for name in ("a", "b"):
        (root / name).mkdir(parents=True)
        (root / name / "answers.json").write_text(json.dumps({"chain": answers["chain"]}))
    real = session.grade_folder

    def failing_on_b(folder, *args):  # b: as if the grader had failed on it
        return real(folder, *args) + (folder.name == "b")

    monkeypatch.setattr(session, "grade_folder", failing_on_b)
    assert session.grade_all(root, tmp_path / "out", weights, echo=lambda s: None) == 1
    rows = (tmp_path / "out" / "scores.csv").read_text().splitlines()
    assert rows[1:] == ["a,9.0,84.0,", "b,9.0,84.0,grader failed"]

    def raising_on_a(folder, *args):  # a: as if the grader had crashed on it
        if folder.name == "a":
            raise OSError("disk full")
        return real(folder, *args)

    monkeypatch.setattr(session, "grade_folder", raising_on_a)
    assert session.grade_all(root, tmp_path / "out", weights, echo=lambda s: None) == 1
    rows = (tmp_path / "out" / "scores.csv").read_text().splitlines()
    assert rows[1:] == ["a,,84.0,grader failed: OSError", "b,9.0,84.0,"]


def test_a_failure_deciding_the_reading_still_grades_every_part(tmp_path, monkeypatch, answers):
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(answers))
    monkeypatch.setattr(parts, "context", lambda sub, w: 1 / 0)
    lines = []
    assert session.grade_folder(folder, tmp_path / "r.json", echo=lines.append) == 1
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["score"] == 50  # graded under the main reading
    assert "GRADER FAILURE: deciding the reading: ZeroDivisionError('division by zero')" in lines


def test_a_folder_too_large_is_copied_in_part_and_says_so(tmp_path):
    weights = tmp_path / "w.toml"
    weights.write_text(WEIGHTS.read_text().replace("folder_mb = 64", "folder_mb = 1"))
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "answers.json").write_text("{}")
    (folder / "weights.bin").write_bytes(bytes(2 << 20))
    assert session.grade_folder(folder, tmp_path / "r.json", weights, echo=lambda s: None) == 0
    note = json.loads((tmp_path / "r.json").read_text())["output"]
    assert "the folder was copied only in part: its files hold more than 1 MB" in note


def test_the_copy_keeps_the_eight_levels_of_folders_the_docs_allow_and_no_more(tmp_path):
    folder = tmp_path / "sub"
    levels = [f"d{i}" for i in range(1, 10)]
    (folder / Path(*levels)).mkdir(parents=True)
    assert session.grade_folder(folder, tmp_path / "r.json", echo=lambda s: None) == 0
    notes = json.loads((tmp_path / "r.json").read_text())["output"].split("\n")
    deep = [n for n in notes if "nested deeper" in n]
    assert len(deep) == 1 and deep[0].startswith("/".join(levels) + "/ ")  # the ninth only


def test_an_output_that_is_a_folder_is_refused_with_its_path(tmp_path):
    out = tmp_path / "results.json"
    out.mkdir()
    with pytest.raises(IsADirectoryError, match=re.escape(str(out))):
        session.grade_folder(tmp_path / "sub", out, echo=lambda s: None)
    (tmp_path / "out" / "scores.csv").mkdir(parents=True)
    with pytest.raises(IsADirectoryError, match="scores.csv"):
        session.grade_all(tmp_path, tmp_path / "out", echo=lambda s: None)
    assert out.is_dir() and (tmp_path / "out" / "scores.csv").is_dir()


def test_an_empty_batch_is_an_error_that_says_so(tmp_path):
    lines = []
    assert session.grade_all(tmp_path, tmp_path / "out", echo=lines.append) == 2
    assert len(lines) == 1 and "holds no submission folders" in lines[0]


@pytest.mark.slow
def test_the_command_line_grades_without_pytest_and_gives_the_same_bytes_twice(tmp_path, answers):
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(answers))
    out = tmp_path / "results.json"
    cmd = [
        sys.executable,
        "-c",
        NO_DEV,
        "-m",
        "bellman.grading",
        "grade",
        str(folder),
        "--out",
        str(out),
    ]
    first = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stdout + first.stderr
    assert "50 / 80" in first.stdout
    data = out.read_bytes()
    assert subprocess.run(cmd, capture_output=True, timeout=600).returncode == 0
    assert out.read_bytes() == data


@pytest.mark.slow
def test_make_grade_takes_a_folder_name_with_backticks_as_a_name(tmp_path, answers):
    folder = tmp_path / "a `touch pwned` b"
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(answers))
    proc = subprocess.run(
        ["make", "-s", "grade", f"SUBMISSION={folder}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert not (ROOT / "pwned").exists() and not Path("pwned").exists()
    assert "50 / 80" in proc.stdout and WEIGHTS.is_file()
