"""Fragments and results.json (bellman.reporting.results): strict reads, merges, checked views."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bellman.reporting.results import (
    RUN_TOKEN_ENV,
    RUN_TOKEN_KEY,
    MissingResultError,
    ResultsError,
    fragment_token,
    load_fragment,
    load_json,
    lookup,
    merge_fragments,
    save_fragment,
    view,
)


@pytest.mark.parametrize(
    ("text", "phrase"),
    [
        ('{"a": 1, "a": 2}', "key 'a' is set twice"),
        ('{"a": NaN}', "NaN is not a JSON number"),
        ('{"a": [1, 2', "not valid JSON .* at line 1 column"),
        ("[1, 2]", "must hold a JSON object, got list"),
        (b"\xff\xfe", "cannot be read"),
        (None, "no such file"),
    ],
)
def test_load_json_refuses_a_bad_file_naming_it(tmp_path, text, phrase):
    f = tmp_path / "r.json"
    if text is not None:
        f.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ResultsError, match=rf"{f}: .*{phrase}"):
        load_json(f)


def test_a_fragment_saved_under_a_run_keeps_its_token_beside_the_data(project, monkeypatch):
    data = {"gridworld": {"v": np.arange(2.0)}, "n": np.int64(3)}
    path = save_fragment("nb", data)
    assert fragment_token(path) is None
    monkeypatch.setenv(RUN_TOKEN_ENV, "t0k3n")
    save_fragment("nb", data)
    assert fragment_token(path) == "t0k3n"
    assert load_fragment("nb") == {"gridworld": {"v": [0.0, 1.0]}, "n": 3}
    assert list(json.loads(path.read_text())) == sorted(["gridworld", "n", RUN_TOKEN_KEY])


@pytest.mark.parametrize(
    ("name", "data", "phrase"),
    [
        ("a/b", {}, "fragment name must be a plain file stem"),
        ("a\\b", {}, "fragment name must be a plain file stem"),
        (".x", {}, "fragment name must be a plain file stem"),
        ("nb", [1], "fragment data must be a mapping, got list"),
        ("nb", {"g": {1: 2}}, r"fragment nb\.g: keys must be strings, got 1"),
        ("nb", {RUN_TOKEN_KEY: "x"}, "must not set '_run_token'; the runner sets it"),
    ],
)
def test_save_fragment_refuses_bad_input_by_name(project, name, data, phrase):
    with pytest.raises(ValueError, match=phrase):
        save_fragment(name, data)


def test_load_fragment_names_the_notebook_to_run(project):
    with pytest.raises(FileNotFoundError, match="run the notebook q3.ipynb first"):
        load_fragment("q3")


def test_merge_deep_merges_drops_tokens_and_adds_provenance(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps({"g": {"x": 1}, RUN_TOKEN_KEY: "1"}))
    b.write_text(json.dumps({"g": {"y": [2]}, "c": {"z": 3}}))
    merged = merge_fragments([b, a], {"commit": "abc"})
    assert merged == {"g": {"x": 1, "y": [2]}, "c": {"z": 3}, "provenance": {"commit": "abc"}}


def test_merge_refuses_a_leaf_set_twice_and_a_provenance_naming_the_file(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps({"g": {"x": 1}}))
    b.write_text(json.dumps({"g": {"x": 1}}))
    with pytest.raises(ResultsError, match=rf"key 'g\.x' is set by two fragments .*{b}"):
        merge_fragments([a, b], {})
    b.write_text(json.dumps({"provenance": {}}))
    with pytest.raises(ResultsError, match=rf"{b}: key 'provenance' must not be set"):
        merge_fragments([a, b], {})
    with pytest.raises(ValueError, match="files must be a list of fragment paths"):
        merge_fragments("a.json", {})


def test_a_view_names_the_file_and_the_full_key_of_what_is_missing():
    log: list = []
    v = view({"g": {"rows": [{"x": 1}, {"x": 2}], "k": 3}}, "r.json", log)
    with pytest.raises(MissingResultError, match=r"r\.json: missing key 'g\.nope' .*: k, rows"):
        v["g"]["nope"]
    rows = v["g"]["rows"]
    with pytest.raises(MissingResultError, match=r"key 'g\.rows' has no item \[5\]"):
        rows[5]
    assert rows[1:][0]["x"] == 2
    assert rows[1:][0].path == "g.rows[1]" and rows[1:][0].parts == ("g", "rows", 1)
    assert [x["x"] for x in rows] == [1, 2]
    assert rows[-1].parts == ("g", "rows", len(rows) - 1)  # a place, counted from the start
    assert ("g.rows[1].x", 2) in log and ("g.k", 3) not in log
    log.clear()
    assert v["g"]["rows"][1:][0]["x"] == 2  # read only through a slice
    assert ("g.rows[1].x", 2) in log
    with pytest.raises(ValueError, match="results must be a mapping"):
        view([1])
    with pytest.raises(ValueError, match="path must be a file path, got 3"):
        load_json(3)


def test_lookup_accepts_exactly_the_values_of_the_kind_asked_for():
    values = {"number": 1.5, "int": 2, "bool": True, "str": "s", "dict": {"a": 1}, "list": [1]}
    accepted = {kind: {kind} for kind in values} | {"number": {"number", "int"}}
    data = view(values, "r.json")
    for kind, wanted in accepted.items():
        for name in values:
            if name in wanted:
                assert lookup(data, name, kind) == values[name]
            else:
                with pytest.raises(ResultsError, match=f"'{name}' must be"):
                    lookup(data, name, kind)


def test_lookup_returns_typed_values_and_names_the_key_of_a_bad_one():
    data = view({"g": {"v": [[1, 2], [3, 4]], "n": 2, "f": True, "d": {"0.9": 1.5}}}, "r.json")
    np.testing.assert_array_equal(lookup(data, "g.v", shape=(2, None)), [[1.0, 2.0], [3.0, 4.0]])
    assert lookup(data["g"], "n", "int") == 2 and lookup(data, ("g", "d", "0.9"), "number") == 1.5
    assert type(lookup(data, "g.n", "int")) is int  # not 2.0, which prints as "2.0"
    for key, kind, extra, phrase in [
        ("g.f", "number", {}, "must be a finite number, got True"),
        ("g.v", None, {"shape": (2, 3)}, r"array of shape \(2, 3\) .* got shape \(2, 2\)"),
        ("g.n", "number", {"high": 1}, r"must be in \[-inf, 1\], got 2"),
        ("g.n.x", None, {}, "missing key 'g.n.x'"),
    ]:
        with pytest.raises(ResultsError, match=rf"r\.json: .*'{key}'.*{phrase}|{phrase}"):
            lookup(data, key, kind, **extra)


def test_lookup_of_a_list_or_dict_returns_a_view_naming_the_key_of_what_is_missing():
    data = view({"g": {"xs": [1, 2], "d": {"a": 1}}}, "r.json")
    with pytest.raises(MissingResultError, match=r"'g\.xs' has no item \[5\]"):
        lookup(data, "g.xs", "list")[5]
    with pytest.raises(MissingResultError, match=r"missing key 'g\.d\.b'"):
        lookup(data, "g.d", "dict")["b"]
