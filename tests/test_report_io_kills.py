"""Atomic, deterministic JSON output (bellman.reporting.io): the refusals, matched in full.

The expected texts are the messages the module documents, written out by hand; the JSON
layouts are the ones ``json.dumps(indent=2, sort_keys=True)`` gives, spelled out.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from bellman.reporting.io import atomic_write_json, atomic_write_text, dumps_json, to_jsonable


@pytest.mark.parametrize("key", [True, False, (1, 2), None, b"k"])
def test_report_to_jsonable_refuses_a_key_json_cannot_hold(key):
    expected = f"JSON keys must be strings or numbers, got {key!r}"
    with pytest.raises(ValueError, match=f"^{re.escape(expected)}$"):
        to_jsonable({key: 1})
    with pytest.raises(ValueError, match=f"^{re.escape(expected)}$"):
        to_jsonable({"outer": [{key: 1}]})  # found below the top level too


def test_report_to_jsonable_accepts_string_int_and_float_keys():
    assert to_jsonable({"a": 1, 2: 2, 0.5: 3}) == {"a": 1, "2": 2, "0.5": 3}


@pytest.mark.parametrize(
    ("data", "written"), [({1: "a", "1": "b"}, "1"), ({"1.0": 0, 1.0: 0}, "1.0")]
)
def test_report_to_jsonable_refuses_two_keys_written_alike(data, written):
    expected = f"two keys are both written {written!r} in JSON"
    with pytest.raises(ValueError, match=f"^{re.escape(expected)}$"):
        to_jsonable(data)


@pytest.mark.parametrize(
    ("obj", "expected"),
    [
        ({1, 2}, "cannot write set {1, 2} to JSON"),
        (object, "cannot write type <class 'object'> to JSON"),
        (1 + 2j, "cannot write complex (1+2j) to JSON"),
        (b"abc", "cannot write bytes b'abc' to JSON"),
        (set(range(30)), "cannot write set " + repr(set(range(30)))[:60] + " to JSON"),
    ],
)
def test_report_to_jsonable_refuses_other_objects_naming_type_and_value(obj, expected):
    with pytest.raises(ValueError, match=f"^{re.escape(expected)}$"):
        to_jsonable({"k": [obj]})


@pytest.mark.parametrize("x", [float("nan"), float("inf"), float("-inf")])
def test_report_to_jsonable_refuses_a_non_finite_float_naming_it(x):
    expected = f"refusing to write a non-finite float ({x}) to JSON"
    with pytest.raises(ValueError, match=f"^{re.escape(expected)}$"):
        to_jsonable([1.0, x])


def test_report_to_jsonable_keeps_plain_values_and_full_precision():
    assert to_jsonable(0.1 + 0.2) == 0.30000000000000004
    assert to_jsonable(np.float64(1 / 3)) == 1 / 3
    assert to_jsonable(None) is None and to_jsonable("s") == "s" and to_jsonable(True) is True
    assert to_jsonable((1, (2, [3]))) == [1, [2, [3]]]
    assert to_jsonable(np.array([True, False])) == [True, False]


def test_report_dumps_json_layout_and_refusals():
    assert dumps_json({}) == "{}\n"
    assert dumps_json({"z": {"b": 1.5, "a": None}, "a": "é"}) == (
        '{\n  "a": "\\u00e9",\n  "z": {\n    "a": null,\n    "b": 1.5\n  }\n}\n'
    )
    with pytest.raises(ValueError, match="non-finite"):
        dumps_json([float("nan")])


def test_report_atomic_write_text_returns_whether_it_wrote(tmp_path):
    path = tmp_path / "a.txt"
    assert atomic_write_text(path, "") is True  # a new empty file is a change
    assert path.read_text(encoding="utf-8") == ""
    assert atomic_write_text(path, "") is False
    assert atomic_write_text(path, "x\n") is True
    assert atomic_write_text(str(tmp_path / "b.txt"), "y") is True  # a str path works too
    assert (tmp_path / "b.txt").read_text(encoding="utf-8") == "y"
    assert atomic_write_json(tmp_path / "c" / "d.json", [1]) is True
    assert (tmp_path / "c" / "d.json").read_text(encoding="utf-8") == "[\n  1\n]\n"
    assert atomic_write_json(tmp_path / "c" / "d.json", (1,)) is False  # same text


def test_report_atomic_write_leaves_the_old_file_when_the_write_fails(tmp_path, monkeypatch):
    import bellman.reporting.io as io_module

    target = tmp_path / "r.txt"
    atomic_write_text(target, "old\n")

    def fail(path, mode):
        raise PermissionError("no chmod")

    monkeypatch.setattr(io_module.os, "chmod", fail)
    with pytest.raises(PermissionError, match="no chmod"):
        atomic_write_text(target, "new\n")
    assert target.read_text(encoding="utf-8") == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["r.txt"]
