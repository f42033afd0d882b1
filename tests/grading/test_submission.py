"""Reading answers.json: every failure a message naming the field, never a traceback."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bellman.grading import parts
from bellman.grading.submission import (
    AnswerError,
    Given,
    action_sets,
    decimals,
    load,
    numbers,
    parse_json,
    reading,
    rms_table,
)


def folder_with(tmp_path, text: str | bytes, name: str = "s"):
    folder = tmp_path / name
    folder.mkdir()
    path = folder / "answers.json"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return folder


@given(x=st.floats(-1e6, 1e6, allow_nan=False), digits=st.integers(0, 8))
def test_a_number_remembers_the_decimals_it_was_written_with(x, digits):
    text = f"{x:.{digits}f}"
    value = parse_json(f"[{text}]")[0]
    assert isinstance(value, Given) and value == float(text)
    assert value.decimals == digits
    assert decimals([[value, Given.parse("1")], {"a": Given.parse("2.5")}]) == max(digits, 1)


def test_numbers_read_in_exponent_form_and_huge_integers_never_raise():
    assert Given.parse("2.5e1").decimals == 0 and Given.parse("25e-3").decimals == 3
    assert parse_json("1" + "0" * 400) == float("inf")
    assert decimals([float("nan"), "x", None]) is None


@pytest.mark.parametrize(
    ("text", "phrase"),
    [
        ("[" * 100_000 + "]" * 100_000, "nests lists or objects too deeply"),
        ('{"a": 1', "is not valid JSON: Expecting ',' delimiter at line 1, column 8"),
        ("[1, 2]", "must hold a JSON object {...}, got a list of 2"),
        (b"\xff\xfe{}", "is not UTF-8 text"),
    ],
)
def test_an_unreadable_answers_file_is_a_submission_error(tmp_path, text, phrase):
    sub = load(folder_with(tmp_path, text))
    assert sub.error is not None and phrase in sub.error and sub.answers == {}


def test_a_reader_failure_other_than_bad_json_names_its_kind(monkeypatch):
    def out_of_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(json, "loads", out_of_memory)
    with pytest.raises(AnswerError, match=r"answers.json could not be read.*MemoryError"):
        parse_json("{}")


def test_answers_json_is_read_with_a_size_cap_and_never_through_a_link(tmp_path):
    big = folder_with(tmp_path, b'{"a": "' + b"x" * 2048 + b'"}')
    assert "larger than" in load(big, max_bytes=1024).error
    at_cap = folder_with(tmp_path, b'{"a": "' + b"x" * (1024 - 9) + b'"}', "at_cap")
    assert load(at_cap, max_bytes=1024).error is None  # exactly the cap is allowed
    assert "larger than" in load(at_cap, max_bytes=1023).error
    linked = tmp_path / "l"
    linked.mkdir()
    os.symlink("/dev/zero", linked / "answers.json")
    assert "cannot be read" in load(linked).error
    assert "does not exist" in load(tmp_path / "absent").error
    assert str(tmp_path) not in load(tmp_path / "absent").error  # no host path
    bom = folder_with(tmp_path, b'\xef\xbb\xbf{"chain": {"q_star": null}}', "bom")
    assert load(bom).error is None and "chain.q_star" in load(bom).answers


def test_flat_dotted_keys_read_as_the_nested_ones(tmp_path):
    nested = {"gridworld": {"v_up": [[0.0] * 5] * 5}, "chain": {"q_star": [[0.0] * 2] * 5}}
    flat = {
        "gridworld.v_up": nested["gridworld"]["v_up"],
        "chain.q_star": nested["chain"]["q_star"],
    }
    a = load(folder_with(tmp_path, json.dumps(nested), "n"))
    b = load(folder_with(tmp_path, json.dumps({**flat, "colour": "blue"}), "f"))
    assert a.answers == b.answers
    assert b.notes == ["key 'colour' is not graded and was ignored"]


@pytest.mark.parametrize(
    ("data", "hint"),
    [
        ({"v_star": []}, "'v_star' is not graded and was ignored (did you mean gridworld.v_star?)"),
        ({"gridworld": {"v_str": []}}, "(did you mean gridworld.v_star?)"),
        ({"gridworld.q_sar": []}, "(did you mean gridworld.q_star?)"),
        ({"chain": [1, 2]}, "chain must be an object {...} holding its answers, got a list of 2"),
        ({"interpretaton": "in"}, "(did you mean gridworld.interpretation?)"),
    ],
)
def test_a_misplaced_or_misspelt_key_gets_a_hint(tmp_path, data, hint):
    notes = load(folder_with(tmp_path, json.dumps(data))).notes
    assert len(notes) == 1 and hint in notes[0]


def test_results_json_keys_that_are_not_typos_are_read_silently(tmp_path):
    data = {"gridworld": {"v_star_enter": [], "gamma": 0.9, "trajectories": []}}
    assert load(folder_with(tmp_path, json.dumps(data))).notes == []


@pytest.mark.parametrize(
    ("value", "phrase"),
    [
        (None, "x is null (the template's placeholder): not answered"),
        ([[1.0] * 5] * 4, "x has 4 entries; expected 5"),
        ([[1.0] * 5] * 4 + [[1.0] * 4], "x[4] has 4 entries; expected 5"),
        ([[1.0] * 5] * 4 + [[1.0, True, 1.0, 1.0, 1.0]], "x[4][1] is the boolean true"),
        ([[1.0] * 5] * 4 + [[1.0, float("inf"), 1.0, 1.0, 1.0]], "x[4][1] is too large"),
        (
            [[1.0] * 5] * 4 + [[1.0, None, 1.0, 1.0, 1.0]],
            "x[4][1] is null; expected a number (the template's placeholder: not answered)",
        ),
        ({"a": 1}, "x is an object {...}; expected a list of 5"),
        (list(range(25)), "x has shape 25; expected 5 rows of 5"),
    ],
)
def test_a_bad_grid_gets_a_message_naming_the_entry(value, phrase):
    with pytest.raises(AnswerError, match="x") as info:
        numbers(value, "x", (5, 5), parts.GRID, parts.GRID_HINTS)
    assert phrase in str(info.value)


@pytest.mark.parametrize(
    ("shape", "hints", "expected"),
    [*((s, parts.Q_HINTS, (25, 4)) for s in parts.Q_HINTS), ((2, 5), parts.CHAIN_HINTS, (5, 2))],
)
def test_a_table_of_a_known_wrong_shape_is_named_by_its_shape_with_the_hint(shape, hints, expected):
    with pytest.raises(AnswerError) as info:
        numbers(np.zeros(shape).tolist(), "q", expected, "states by actions", hints)
    assert f"q has shape {'x'.join(map(str, shape))}; {hints[shape]}" in str(info.value)


@pytest.mark.parametrize(
    ("value", "phrase"),
    [
        (None, "is null"),
        ([["north"]] * 4, "p is a list of 4; expected 5 rows"),
        ([[["north"]] * 5] * 4 + [[["north"]] * 4], "p[4] is a list of 4; expected 5 cells"),
        ([[["north"]] * 5] * 4 + [[[]] + [["north"]] * 4], "p[4][0] is a list of 0"),
        (
            [[["north"]] * 5] * 4 + [[["up", "sideways"]] + [["N"]] * 4],
            "p[4][0] holds the string 'sideways'; expected an action name "
            "(north, south, east, west)",
        ),
        ([[["north"]] * 5] * 4 + [[[None]] + [["N"]] * 4], "p[4][0] holds null"),
    ],
)
def test_q6_a_bad_policy_star_names_the_cell(value, phrase):
    with pytest.raises(AnswerError, match="p") as info:
        action_sets(value, "p")
    assert phrase in str(info.value)


def test_q6_action_names_are_read_in_any_case_and_with_synonyms():
    grid = action_sets([[["Up", " RIGHT "]] + ["w"] * 4] * 5, "p")
    assert grid[0][0] == frozenset({"north", "east"}) and grid[4][4] == frozenset({"west"})


@pytest.mark.parametrize(
    ("value", "phrase"),
    [
        (None, "r is null (the template's placeholder): not answered"),
        ([1], "r is a list of 1; expected an object {n: {alpha: rms}}"),
        ({"x": {"0.1": 0.3}}, "r key 'x' is not a number; expected n"),
        ({"1": {"y": 0.3}}, "r['1'] key 'y' is not a number; expected alpha"),
        ({"inf": {"0.1": 0.3}}, "r key 'inf' is not finite"),
        ({"1": []}, "r['1'] is a list of 0; expected an object {alpha: rms}"),
        ({"1": {"0.1": "0.3"}}, "r['1']['0.1'] is the string '0.3'; expected a number"),
        ({"1": {"0.1": True}}, "r['1']['0.1'] is the boolean true; expected a number"),
        ({"1": {"0.1": float("nan")}}, "r['1']['0.1'] is nan; expected a finite number"),
    ],
)
def test_ec_a_bad_rms_table_names_the_entry(value, phrase):
    with pytest.raises(AnswerError, match="r") as info:
        rms_table(value, "r", "n")
    assert phrase in str(info.value)


def test_ec_rms_keys_are_normalised_as_the_key_writes_them():
    assert rms_table({"1.0": {"0.10": 0.5}}, "r", "n") == {"1": {"0.1": 0.5}}


def test_q3_a_reading_is_read_by_its_synonyms_and_a_wrong_one_is_an_error():
    assert [reading(v, "i") for v in ("IN", "alternate", " into", None)] == [
        "in",
        "enter",
        "enter",
        None,
    ]
    with pytest.raises(AnswerError, match='i is the string .sideways.; expected "in"'):
        reading("sideways", "i")
    with pytest.raises(AnswerError, match="i is the string 'x{29}';"):
        reading("x" * 29, "i")  # shown up to 29 characters
    with pytest.raises(AnswerError, match="i is a string;"):
        reading("x" * 30, "i")  # a longer one is not echoed
