"""``python -m bellman.grading``: each command reaches its function with its arguments."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bellman.grading import __main__ as cli
from bellman.grading import autograder, ours, session
from bellman.grading.config import WEIGHTS
from bellman.paths import BUILD


@pytest.fixture
def weights_file(tmp_path):
    """The weights with Q7(i) worth 7, to see that the file given is the one used."""
    path = tmp_path / "w.toml"
    path.write_text(WEIGHTS.read_text().replace("q7_chain_q_star = 5", "q7_chain_q_star = 7"))
    return path


def test_grade_and_grade_all_use_the_folder_the_output_and_the_weights(
    tmp_path, weights_file, answers, capsys
):
    sub = tmp_path / "subs" / "alice"
    sub.mkdir(parents=True)
    (sub / "answers.json").write_text(json.dumps({"chain": answers["chain"]}))
    out = tmp_path / "one" / "results.json"
    assert cli.main(["grade", str(sub), "--out", str(out), "--weights", str(weights_file)]) == 0
    assert json.loads(out.read_text())["score"] == 7
    assert "submission: alice" in capsys.readouterr().out
    args = ["grade-all", str(tmp_path / "subs"), "--out-dir", str(tmp_path / "all")]
    assert cli.main([*args, "--weights", str(weights_file)]) == 0
    scores = tmp_path / "all" / "scores.csv"
    table = scores.read_text().splitlines()
    assert table[1] == "alice,7.0,82.0,"
    printed = capsys.readouterr().out.splitlines()  # the table, then where it went
    start = printed.index(table[0])
    assert printed[start:] == [*table, f"wrote {scores}"]
    assert json.loads((tmp_path / "all" / "alice" / "results.json").read_text())["score"] == 7


def test_template_ours_and_autograder_reach_their_builders(tmp_path, monkeypatch, capsys):
    assert cli.main(["template", str(tmp_path / "t")]) == 0
    assert (tmp_path / "t" / "answers.json").is_file() and (tmp_path / "t" / "policy.py").is_file()
    assert "wrote the submission template to" in capsys.readouterr().out
    calls = []
    monkeypatch.setattr(ours, "write_ours", lambda folder: calls.append(("ours", folder)) or folder)
    monkeypatch.setattr(
        autograder,
        "build",
        lambda out, w, public_seeds: calls.append((out, w, public_seeds)) or out,
    )
    assert cli.main(["ours", str(tmp_path / "o")]) == 0
    zargs = ["autograder", "--out", str(tmp_path / "z.zip"), "--weights", "w.toml"]
    assert cli.main([*zargs, "--public-seeds"]) == 0
    assert cli.main(zargs) == 0
    assert calls == [
        ("ours", tmp_path / "o"),
        (tmp_path / "z.zip", Path("w.toml"), True),
        (tmp_path / "z.zip", Path("w.toml"), False),
    ]
    out = capsys.readouterr().out
    assert (
        f"wrote our submission to {tmp_path / 'o'}" in out and f"wrote {tmp_path / 'z.zip'}" in out
    )


def test_without_out_the_outputs_go_where_the_readme_says(tmp_path, monkeypatch):
    """build/grade/results.json, build/grade/ and build/grade/autograder.zip."""
    calls = []
    monkeypatch.setattr(session, "grade_folder", lambda f, out, w: calls.append(out) or 0)
    monkeypatch.setattr(session, "grade_all", lambda f, out, w: calls.append(out) or 0)
    monkeypatch.setattr(autograder, "build", lambda out, w, public_seeds: calls.append(out) or out)
    for argv in (["grade", "s"], ["grade-all", "s"], ["autograder"]):
        assert cli.main(argv) == 0
    grade = BUILD / "grade"
    assert calls == [grade / "results.json", grade, grade / "autograder.zip"]


def test_a_command_is_required_and_each_one_says_what_it_does(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main([])
    assert info.value.code == 2
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    text = capsys.readouterr().out
    assert "python -m bellman.grading" in text  # how to run it, in its usage line
    for phrase in (
        "grade one submission folder",
        "grade every submission folder in a directory",
        "write the submission template",
        "write our own answers as a submission",
        "build Gradescope's autograder zip",
    ):
        assert phrase in text
