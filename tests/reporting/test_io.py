"""Deterministic, atomic output (bellman.reporting.io)."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bellman.reporting.io import atomic_write_json, atomic_write_text, dumps_json, to_jsonable

_leaves = st.one_of(
    st.none(), st.booleans(), st.integers(-(10**12), 10**12), st.floats(allow_nan=False,
    allow_infinity=False), st.text(max_size=5),
)  # fmt: skip
_trees = st.recursive(
    _leaves,
    lambda kids: (
        st.lists(kids, max_size=3) | st.dictionaries(st.text(max_size=4), kids, max_size=3)
    ),
    max_leaves=12,
)


@given(_trees)
def test_dumps_json_round_trips_in_full_precision_with_sorted_keys(tree):
    text = dumps_json(tree)
    assert text.endswith("\n")
    assert json.loads(text) == tree
    assert dumps_json(json.loads(text)) == text  # sorted and indented: one text per value


def test_to_jsonable_turns_numpy_into_plain_values():
    data = {"a": np.arange(3.0), 2: np.int64(7), "b": [np.bool_(True), (np.float32(0.5),)]}
    out = to_jsonable(data)
    assert out == {"a": [0.0, 1.0, 2.0], "2": 7, "b": [True, [0.5]]} and type(out["2"]) is int


@pytest.mark.parametrize(
    ("bad", "phrase"),
    [
        ({"x": float("nan")}, "non-finite float"),
        ({"x": np.array([1.0, np.inf])}, "non-finite float"),
        ({(1, 2): 0}, "keys must be strings or numbers"),
        ({1: 0, "1": 0}, "two keys are both written '1'"),
        ({"x": object()}, "cannot write object"),
    ],
)
def test_to_jsonable_refuses_what_json_cannot_hold(bad, phrase):
    with pytest.raises(ValueError, match=phrase):
        to_jsonable(bad)


@pytest.mark.parametrize("bad", [np.float64("nan"), np.float32("inf"), np.float64("-inf")])
def test_a_non_finite_numpy_scalar_is_refused(bad):
    with pytest.raises(ValueError, match=r"(?i)non-finite"):
        dumps_json({"x": [1.0, bad]})  # JSON has no NaN nor Infinity
    with pytest.raises(ValueError, match=r"(?i)non-finite"):
        to_jsonable({"x": bad})  # refused where it is converted, not only when written


def test_atomic_write_rewrites_only_on_change_and_keeps_the_mtime(tmp_path):
    target = tmp_path / "sub" / "f.json"
    assert atomic_write_json(target, {"b": 1, "a": 2})
    os.utime(target, (1, 1))
    assert not atomic_write_json(target, {"a": 2, "b": 1})
    assert target.stat().st_mtime == 1
    assert atomic_write_text(target, "new\n")
    assert target.read_text() == "new\n"
    assert oct(target.stat().st_mode & 0o777) == "0o644"
    assert [p.name for p in target.parent.iterdir()] == ["f.json"]  # no temporary left


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "f.txt"
    target.write_text("old")

    def fail(*args):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        atomic_write_text(target, "new")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]
