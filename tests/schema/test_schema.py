"""The results schema: reads, the whole-file check, and the generated answer-key page."""

from __future__ import annotations

import copy
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bellman import paths, schema
from bellman.reporting.results import MissingResultError, ResultsError, view
from bellman.schema.__main__ import main
from bellman.schema.doc import section_markdown


def _sample(entry: schema.Entry, dim_len: int = 2):
    """A value matching a declaration: every named axis of length max(minimum, dim_len)."""
    if entry.kind == "object":
        return {}
    if entry.kind == "records":
        return []
    leaf = {"float": 0.5, "int": 3, "bool": True, "str": "x"}[entry.kind]
    value = leaf
    for d in reversed(entry.shape):
        n = d if isinstance(d, int) else max(getattr(d, "minimum", 0), dim_len)
        value = [copy.deepcopy(value) for _ in range(n)]
    return value


@pytest.fixture
def contract_only() -> dict:
    """Results holding every contract key and nothing else."""
    results: dict = {}
    for key in schema.contract_keys():
        *head, last = key.split(".")
        node = results
        for part in head:
            node = node.setdefault(part, {})
        node[last] = _sample(schema.declaration(key))
    return results


def test_the_contract_alone_matches_the_schema(contract_only):
    schema.check(contract_only)


def _node(results: dict, key: str):
    for part in key.split("."):
        results = results[part]
    return results


@pytest.mark.parametrize("key", schema.contract_keys())
def test_a_missing_contract_key_is_refused_by_name(contract_only, key):
    head, _, last = key.rpartition(".")
    del (_node(contract_only, head) if head else contract_only)[last]
    with pytest.raises(schema.SchemaError, match=f"contract key '{key}' is missing"):
        schema.check(contract_only)


def test_an_undeclared_key_is_refused_by_name(contract_only):
    contract_only["gridworld"]["v_sideways"] = 1.0
    with pytest.raises(schema.SchemaError, match=r"gridworld\.v_sideways: not declared"):
        schema.check(contract_only)


def _fixed_length(key: str) -> bool:
    shape = schema.declaration(key).shape
    return bool(shape) and (isinstance(shape[0], int) or getattr(shape[0], "minimum", 0) > 0)


@pytest.mark.parametrize("key", [k for k in schema.contract_keys() if _fixed_length(k)])
def test_a_contract_array_with_a_row_short_is_refused_by_name(contract_only, key):
    _node(contract_only, key).pop()
    with pytest.raises(schema.SchemaError, match=rf"{key}: must be .* entries"):
        schema.check(contract_only)


def test_a_named_dimension_is_one_length_among_the_keys_of_an_object(contract_only):
    contract_only["cartpole"]["greedy_eval_frames"].pop()  # one evaluation fewer than seeds
    with pytest.raises(schema.SchemaError, match="greedy_eval_frames.*but seeds is"):
        schema.check(contract_only)
    contract_only["cartpole"]["greedy_eval_frames"].append([1] * 100)
    schema.check(contract_only)


def test_a_dimension_below_its_minimum_is_refused(contract_only):
    minimum = schema.declaration("cartpole.seeds").shape[0].minimum
    assert minimum > 0
    for key in ("seeds", "greedy_eval_frames", "frames_per_episode"):
        del contract_only["cartpole"][key][minimum - 1 :]
    with pytest.raises(schema.SchemaError, match=f"fewer than {minimum} seeds"):
        schema.check(contract_only)


@pytest.mark.parametrize("bad", [True, math.nan, "1.0", None])
def test_read_refuses_a_value_of_the_wrong_kind_naming_file_and_key(contract_only, bad):
    contract_only["gridworld"]["v_star"][2][4] = bad
    with pytest.raises(ResultsError, match=r"r\.json: key 'gridworld\.v_star' must be a \(5, 5\)"):
        schema.read(view(contract_only, "r.json")["gridworld"], "v_star")


def test_read_returns_the_declared_value_from_any_part_of_the_results(contract_only):
    g = contract_only["gridworld"]
    g["v_star"] = np.arange(25.0).reshape(5, 5).tolist()
    g["vi_errors_by_gamma"] = {"0.9": [3.0, 2.0, 1.0]}
    results = view(contract_only, "r.json")
    v = schema.read(results, "gridworld.v_star")
    np.testing.assert_array_equal(v, np.arange(25.0).reshape(5, 5))
    np.testing.assert_array_equal(schema.read(results["gridworld"], "v_star.3"), v[3])
    np.testing.assert_array_equal(
        schema.read(results["gridworld"], ("vi_errors_by_gamma", "0.9")), [3.0, 2.0, 1.0]
    )
    assert schema.read(results, "gridworld.gamma") == 0.5
    assert schema.read(results, "cartpole.seeds").dtype.kind == "i"
    g["trajectories"] = [{"start": [0, 1]}, {"start": [2, 3]}]  # a record by its place
    np.testing.assert_array_equal(schema.read(results, "gridworld.trajectories.1.start"), [2, 3])
    by_text = schema.declaration("gridworld.trajectories.1.start")  # the place given as text
    assert by_text == schema.declaration(("gridworld", "trajectories", 1, "start"))


def test_an_index_past_a_leafs_axes_is_below_the_leaf():
    assert schema.declaration(("gridworld", "v_star", 1, 2)).key == "gridworld.v_star"
    for key in (("gridworld", "v_star", 1, 2, 0), ("gridworld", "gamma", 0)):
        with pytest.raises(schema.SchemaError, match=f"below the leaf gridworld.{key[1]}"):
            schema.declaration(key)


@pytest.mark.parametrize(
    ("edit", "phrase"),
    [
        (lambda r: r.update(gridworld=[]), r"gridworld: must be an object"),
        (lambda r: r["gridworld"].update(trajectories=[{"start": [0, 1]}, {"end": 1}]),
         r"gridworld\.trajectories\[1\]\.end: not declared"),
        (lambda r: r["gridworld"]["v_star"][1].__setitem__(0, "x"),  # a nested item, by place
         r"gridworld\.v_star: .*\[1\]\[0\] is 'x'"),
    ],
)  # fmt: skip
def test_a_misplaced_value_is_refused_by_where_it_is(contract_only, edit, phrase):
    edit(contract_only)
    with pytest.raises(schema.SchemaError, match=phrase):
        schema.check(contract_only)


def test_read_names_a_missing_or_undeclared_key(contract_only):
    results = view(contract_only, "r.json")
    with pytest.raises(MissingResultError, match=r"r\.json: missing key 'gridworld\.v_nowhere'"):
        schema.read(results["gridworld"], "v_nowhere")
    contract_only["gridworld"]["v_nowhere"] = 1.0
    with pytest.raises(schema.SchemaError, match="'gridworld.v_nowhere' is not declared"):
        schema.read(view(contract_only, "r.json"), "gridworld.v_nowhere")


def test_a_contract_key_must_be_a_plain_key_and_graded_keys_are_contract_keys():
    with pytest.raises(ValueError, match="plain dotted key"):
        schema.Entry("gridworld.v_<x>", "float", contract=True)
    with pytest.raises(ValueError, match="contract key too"):
        schema.Entry("gridworld.v_x", "float", graded=True)
    assert set(schema.graded_keys()) <= set(schema.contract_keys())


@pytest.mark.parametrize(
    ("key", "parts"),
    [("a", ["a"]), ("a.b[].c", ["a", "b", "[]", "c"]), ("a[].b[]", ["a", "[]", "b", "[]"])],
)
def test_a_key_splits_into_its_names_with_each_list_of_records_marked(key, parts):
    assert schema.segments(key) == parts
    with pytest.raises(ValueError, match="empty segment"):
        schema.segments(key + "..x")


def test_the_doc_command_prints_the_answer_key_page(capsys):
    page = (paths.ROOT / "docs" / "answer-key.md").read_text(encoding="utf-8")
    assert main(["doc"]) == 0
    assert capsys.readouterr().out == page, "run: python -m bellman.schema doc > docs/answer-key.md"


@pytest.fixture(scope="module")
def declared_afresh(afresh) -> list[schema.Section]:
    """Each section's declaration run again, in new module objects beside the imported ones."""
    return [afresh(f"bellman.schema.{name}").SECTION for name in schema.SECTIONS]


def test_the_answer_key_page_documents_each_section_as_declared(declared_afresh):
    page = (paths.ROOT / "docs" / "answer-key.md").read_text(encoding="utf-8")
    for section in declared_afresh:
        assert section_markdown(section) in page, section.name


def _cli(*args: str) -> subprocess.CompletedProcess:
    """``main`` of ``python -m bellman.schema`` in a new interpreter: the schema declared afresh."""
    env = {**os.environ, "PYTHONPATH": str(Path(schema.__file__).parents[2])}
    code = "import sys\nfrom bellman.schema.__main__ import main\nsys.exit(main(sys.argv[1:]))"
    cmd = [sys.executable, "-c", code, *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)


def test_the_answer_key_page_is_generated_from_the_schema():
    page = (paths.ROOT / "docs" / "answer-key.md").read_text(encoding="utf-8")
    for key in schema.contract_keys():
        assert f"`{key}`" in page
    # What the command prints from a schema declared in a new process: the declarations run
    # at import, so a process that imported the schema before a change cannot see it.
    printed = _cli("doc")
    assert printed.returncode == 0, printed.stderr
    assert printed.stdout == page, "run: python -m bellman.schema doc > docs/answer-key.md"


def test_the_command_line_checks_a_results_file_and_names_what_is_missing(
    contract_only, tmp_path, capsys
):
    good, bad = tmp_path / "good.json", tmp_path / "bad.json"
    good.write_text(json.dumps(contract_only))
    del contract_only["gridworld"]
    bad.write_text(json.dumps(contract_only))
    assert main(["check", str(good)]) == 0
    assert f"{good} matches the results schema" in capsys.readouterr().out
    assert main(["check", str(bad)]) == 1 and "'gridworld." in capsys.readouterr().err


def test_the_command_line_without_a_command_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exit_:
        main([])
    assert exit_.value.code == 2 and "command" in capsys.readouterr().err


def test_read_names_the_row_of_an_array_that_is_short(contract_only):
    contract_only["gridworld"]["v_star"][3].pop()
    with pytest.raises(ResultsError, match=r"gridworld\.v_star'.*\[3\] has 4 entries"):
        schema.read(view(contract_only, "r.json"), "gridworld.v_star")


def test_read_refuses_a_list_place_that_is_not_a_plain_number(contract_only):
    contract_only["gridworld"]["trajectories"] = [{"start": [0, 1]}, {"start": [2, 3]}]
    results = view(contract_only, "r.json")
    for place in ("-1", "x", "2"):
        with pytest.raises(MissingResultError, match=rf"missing key .*trajectories.*{place}"):
            schema.read(results, f"gridworld.trajectories.{place}.start")


def test_a_list_read_names_its_file_and_key_for_an_item_out_of_range(contract_only):
    contract_only["gridworld"]["trajectories"] = [{"start": [0, 1]}]
    trajectories = schema.read(view(contract_only, "r.json"), "gridworld.trajectories")
    with pytest.raises(MissingResultError, match=r"r\.json: key 'gridworld\.trajectories' has no"):
        trajectories[1]
