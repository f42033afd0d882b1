"""Gradescope's results.json: capped scores, plain-text outputs, no host path, deterministic."""

from __future__ import annotations

import math

from hypothesis import example, given
from hypothesis import strategies as st

from bellman.grading.gradescope import MAX_OUTPUT, capped, clean, results_json, table, write_results
from bellman.grading.parts import PartResult


@given(
    score=st.floats(allow_nan=True, allow_infinity=True),
    most=st.floats(0, 1e6),
)
@example(score=math.nan, most=10.0)
def test_every_score_is_capped_to_its_part(score, most):
    r = capped(PartResult("p", "P", score, most, "x"))
    assert 0 <= r.score <= most
    if math.isnan(score):
        assert r.score == 0  # NaN earns nothing
    if math.isfinite(score) and 0 <= score <= most:
        assert math.isclose(r.score, round(score, 4), abs_tol=1e-9)
    data = results_json([PartResult("p", "P", score, most, "x")] * 2)
    assert data["score"] == round(2 * r.score, 4)


#: The top-level keys of Gradescope's results.json ("Autograder specifications", Gradescope's
#: documentation, https://gradescope-autograders.readthedocs.io/en/latest/specs/).
GRADESCOPE_KEYS = {
    "score", "execution_time", "output", "output_format", "test_output_format",
    "test_name_format", "visibility", "stdout_visibility", "extra_data", "tests", "leaderboard",
}  # fmt: skip


def test_results_json_is_gradescopes_plain_text_format():
    results = [
        PartResult("q3_v_up", "Q3", 5.0, 10.0, "half"),
        PartResult("q6", "Q6", 12.0, 10.0, "ok"),
    ]
    data = results_json(results, ["a note", "another"])
    assert data["score"] == 15.0 and data["output"] == "a note\nanother"
    assert data["output_format"] == data["test_output_format"] == "text"
    assert data["stdout_visibility"] == "hidden"  # the log names seeds and paths: never shown
    assert set(data) <= GRADESCOPE_KEYS
    assert data["tests"][0] == {
        "name": "Q3",
        "score": 5.0,
        "max_score": 10.0,
        "output": "half",
        "output_format": "text",
        "visibility": "visible",
    }
    assert data["tests"][1]["score"] == 10.0  # capped
    lines = table(results, "title").splitlines()
    assert lines[0] == "title" and lines[1].split() == ["part", "points", "feedback"]
    assert lines[-1].split() == ["total", "15", "/", "20"]


@given(
    outputs=st.lists(st.text("ab c", max_size=300), min_size=1, max_size=4),
    name=st.text("q_3", min_size=1, max_size=30),
)
@example(outputs=["ab c " * 60], name="q3")  # wrapped to five lines
def test_the_table_shows_the_feedback_between_rules_as_wide_as_its_widest_line(outputs, name):
    lines = table([PartResult(name, "T", 1.0, 2.0, o) for o in outputs]).splitlines()
    rules = [i for i, line in enumerate(lines) if line and set(line) == {"-"}]
    assert rules == [1, len(lines) - 2]  # under the header and above the total
    assert all(len(lines[i]) == max(map(len, lines)) for i in rules)
    feedback = [line.split("/ 2", 1)[-1] for line in lines[2:-2]]  # after each "1 / 2"
    ends = {lines[0].index("points") + 6, lines[-1].index("/ ") + 2 + len(str(2 * len(outputs)))}
    assert ends == {line.index("/ 2") + 3 for line in lines[2:-2] if "/ 2" in line}  # one column
    assert " ".join(feedback).split() == " ".join(outputs).split()  # each part's words, no more


@given(
    parts=st.lists(st.text("abcdef_.-0123456789", min_size=1, max_size=12), min_size=2, max_size=6),
    before=st.sampled_from(["", "at ", "(", "'", " file "]),
)
def test_a_host_path_in_feedback_is_cut_to_its_last_part(parts, before):
    path = "/" + "/".join(parts)
    text = clean(f"{before}{path} failed")
    assert text == f"{before}{parts[-1]} failed"


def test_feedback_keeps_ordinary_slashes_and_drops_control_characters():
    text = "gamma/(1 - gamma) ||V_t - V_(t-1)||_inf and 1/4 per action\x1b[31m\x00"
    assert clean(text) == "gamma/(1 - gamma) ||V_t - V_(t-1)||_inf and 1/4 per action [31m "
    long = clean("x" * (3 * MAX_OUTPUT))
    assert len(long) <= MAX_OUTPUT and long.endswith("... (truncated)")
    assert clean("x" * MAX_OUTPUT) == "x" * MAX_OUTPUT  # at the limit: whole
    cut = "x" * (MAX_OUTPUT - 17) + " " + "y" * 50  # cut just after a space
    assert clean(cut) == "x" * (MAX_OUTPUT - 17) + " ... (truncated)"


def test_results_are_written_as_the_same_bytes_every_time(tmp_path):
    results = [PartResult("a", "A", 1 / 3, 1.0, "/home/ta/secret/policy.py line 3")]
    write_results(tmp_path / "one.json", results, ["n"])
    write_results(tmp_path / "two.json", results, ["n"])
    one = (tmp_path / "one.json").read_bytes()
    assert one == (tmp_path / "two.json").read_bytes()
    assert b"/home" not in one and b"policy.py line 3" in one
