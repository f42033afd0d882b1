"""Bad input to the results pipeline (fragments -> results.json -> generated LaTeX).

Every error names the file and the key: truncated fragments, keys set twice, missing keys,
values of the wrong type or shape, stale fragments, bad fragment names and data. Each case
must raise ValueError (ResultsError, TexValueError and MissingResultError are ValueErrors; the
last is also a KeyError) whose message names the file or the key.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from bellman import paths
from bellman.reporting import build, results
from bellman.reporting.io import to_jsonable
from bellman.reporting.results import (
    MissingResultError,
    ResultsError,
    load_json,
    lookup,
    merge_fragments,
    save_fragment,
    view,
)
from bellman.reporting.tex import escape, fmt, fmt_int, fmt_sci, grid_tabular, macro, tabular
from validation_cases import case, check_refused

RES = view(
    {
        "gridworld": {
            "gamma": 0.9,
            "flag": True,
            "label": "uniform",
            "v_star": [[1.0, 2.0], [3.0, 4.0]],
            "ragged": [[1.0], [2.0, 3.0]],
            "bools": [[True, False]],
            "count": 3,
            "terms": [{"pi": 0.25}],
        }
    },
    "build/results.json",
)


@pytest.fixture
def tree(tmp_path, monkeypatch):
    """A scratch build/ for the pipeline (paths point into tmp_path)."""
    monkeypatch.setattr(paths, "BUILD", tmp_path / "build")
    monkeypatch.setattr(paths, "FRAGMENTS", tmp_path / "build" / "fragments")
    monkeypatch.setattr(paths, "RESULTS", tmp_path / "build" / "results.json")
    monkeypatch.setattr(paths, "GENERATED", tmp_path / "build" / "generated")
    monkeypatch.delenv(results.RUN_TOKEN_ENV, raising=False)
    (tmp_path / "build" / "fragments").mkdir(parents=True)
    (tmp_path / "build" / "notebooks").mkdir(parents=True)
    return tmp_path


def _file(tmp_path, text, name="frag.json"):
    path = tmp_path / name
    path.write_text(text)
    return path


# Cases that need a file: (name, file text, what the message must name)
FILE_CASES = [
    ("truncated", '{"gridworld": {"gamma": 0.9', r"frag\.json.*(truncated|line)"),
    ("empty", "", r"frag\.json"),
    ("duplicate-top", '{"a": 1, "a": 2}', r"frag\.json.*'a'.*twice"),
    ("duplicate-nested", '{"g": {"v": 1, "v": 1}}', r"frag\.json.*'v'.*twice"),
    ("nan", '{"g": NaN}', r"frag\.json.*NaN"),
    ("infinity", '{"g": Infinity}', r"frag\.json.*Infinity"),
    ("minus-infinity", '{"g": -Infinity}', r"frag\.json.*Infinity"),
    ("list", "[1, 2]", r"frag\.json.*object"),
    ("string", '"text"', r"frag\.json.*object"),
    ("trailing-garbage", '{"a": 1} x', r"frag\.json"),
    ("single-quotes", "{'a': 1}", r"frag\.json"),
]


@pytest.mark.parametrize(("text", "param"), [pytest.param(t, p, id=n) for n, t, p in FILE_CASES])
def test_validation_pipeline_load_refuses(tmp_path, text, param):
    path = _file(tmp_path, text)
    check_refused(lambda: load_json(path), param, ResultsError)
    check_refused(lambda: merge_fragments([path], {}), param, ResultsError)


def test_validation_pipeline_load_refuses_binary_and_missing_files(tmp_path):
    path = tmp_path / "bin.json"
    path.write_bytes(b"\xff\xfe\x00garbage")
    check_refused(lambda: load_json(path), r"bin\.json", ResultsError)
    check_refused(lambda: load_json(tmp_path / "none.json"), r"none\.json", ResultsError)


CASES = [
    # lookup: presence, kind, shape, range
    case(
        "lookup-missing", lambda: lookup(RES, "gridworld.v_up"), r"results\.json.*gridworld\.v_up"
    ),
    case("lookup-missing-section", lambda: lookup(RES, "chain.q_star"), r"results\.json.*'chain'"),
    case("lookup-through-leaf", lambda: lookup(RES, "gridworld.gamma.x"), "gridworld.gamma.x"),
    case("lookup-index-outside", lambda: lookup(RES, "gridworld.terms.3"), "gridworld.terms.3"),
    case("lookup-number-bool", lambda: lookup(RES, "gridworld.flag", "number"), "gridworld.flag"),
    case("lookup-number-str", lambda: lookup(RES, "gridworld.label", "number"), "gridworld.label"),
    case(
        "lookup-number-list", lambda: lookup(RES, "gridworld.v_star", "number"), "gridworld.v_star"
    ),
    case("lookup-int-float", lambda: lookup(RES, "gridworld.gamma", "int"), "gridworld.gamma"),
    case("lookup-int-bool", lambda: lookup(RES, "gridworld.flag", "int"), "gridworld.flag"),
    case("lookup-bool-number", lambda: lookup(RES, "gridworld.count", "bool"), "gridworld.count"),
    case("lookup-bool-str", lambda: lookup({"f": "false"}, "f", "bool"), "'f'"),
    case("lookup-str-number", lambda: lookup(RES, "gridworld.gamma", "str"), "gridworld.gamma"),
    case("lookup-dict-list", lambda: lookup(RES, "gridworld.terms", "dict"), "gridworld.terms"),
    case("lookup-list-dict", lambda: lookup(RES, "gridworld", "list"), "'gridworld'"),
    case(
        "lookup-array-shape", lambda: lookup(RES, "gridworld.v_star", shape=(5, 5)), "v_star.*5, 5"
    ),
    case("lookup-array-ndim", lambda: lookup(RES, "gridworld.v_star", ndim=1), "v_star"),
    case("lookup-array-bools", lambda: lookup(RES, "gridworld.bools", "array"), "gridworld.bools"),
    case("lookup-array-ragged", lambda: lookup(RES, "gridworld.ragged", "array"), "ragged"),
    case("lookup-array-scalar", lambda: lookup(RES, "gridworld.gamma", "array"), "gridworld.gamma"),
    case("lookup-array-low", lambda: lookup(RES, "gridworld.v_star", "array", low=2.0), "v_star"),
    case("lookup-number-high", lambda: lookup(RES, "gridworld.gamma", "number", high=0.5), "gamma"),
    case("lookup-number-low", lambda: lookup(RES, "gridworld.count", "int", low=5), "count"),
    case("lookup-kind-unknown", lambda: lookup(RES, "gridworld.gamma", "float"), "kind"),
    case("lookup-key-empty", lambda: lookup(RES, ""), "key"),
    case("lookup-key-int", lambda: lookup(RES, 3), "key"),
    case(
        "lookup-origin-named",
        lambda: lookup({}, "x", origin="build/fragments/q3.json"),
        r"q3\.json",
    ),
    # the view handed to renderers: no bare KeyError
    case("view-missing", lambda: RES["gridworld"]["v_up"], r"results\.json.*gridworld\.v_up"),
    case(
        "view-missing-in-list",
        lambda: RES["gridworld"]["terms"][0]["action"],
        r"terms\[0\]\.action",
    ),
    case("view-index-outside", lambda: RES["gridworld"]["terms"][2], r"gridworld\.terms"),
    case("view-missing-is-keyerror", lambda: RES["chain"], r"'chain'", KeyError),
    # tex formatting: a bool or a string is never a number
    case("fmt-bool", lambda: fmt(True), "True"),
    case("fmt-np-bool", lambda: fmt(np.bool_(False)), "False"),
    case("fmt-str", lambda: fmt("0.5"), "0.5"),
    case("fmt-none", lambda: fmt(None), "None"),
    case("fmt-nan", lambda: fmt(float("nan")), "nan"),
    case("fmt-int-bool", lambda: fmt_int(True), "True"),
    case("fmt-int-fraction", lambda: fmt_int(1.5), "1.5"),
    case("fmt-int-str", lambda: fmt_int("3"), "3"),
    case("fmt-sci-str", lambda: fmt_sci("1e-3"), "1e-3"),
    case("fmt-sci-inf", lambda: fmt_sci(float("inf")), "inf"),
    case("macro-value-number", lambda: macro("QThreeGamma", 0.9), "QThreeGamma"),
    case("macro-name-digits", lambda: macro("Q3Gamma", "0.9"), "Q3Gamma"),
    case("escape-none", lambda: escape(None), "None"),
    case("escape-bool", lambda: escape(False), "False"),
    case("tabular-str-rows", lambda: tabular(None, "rows"), "rows"),
    case("tabular-uneven", lambda: tabular(["a", "b"], [["1"]]), "row"),
    case("jsonable-object", lambda: to_jsonable({"a": object()}), "object"),
    case("jsonable-colliding-keys", lambda: to_jsonable({1: 0, "1": 1}), "'1'"),
    case("jsonable-bool-key", lambda: to_jsonable({True: 0}), "True"),
    case("jsonable-nan", lambda: to_jsonable([1.0, float("nan")]), "non-finite"),
    case("view-not-mapping", lambda: view([1, 2]), "results"),
    case("load-json-not-path", lambda: load_json(3), "path"),
    case("merge-files-str", lambda: merge_fragments("a.json", {}), "files"),
    case("merge-provenance-list", lambda: merge_fragments([], [1]), "provenance"),
    case("grid-bools", lambda: grid_tabular([[True, False]]), "bool"),
    case("grid-1d", lambda: grid_tabular([1.0, 2.0]), "2-D"),
    case("grid-strings", lambda: grid_tabular([["1", "2"]]), "grid"),
]


@pytest.mark.parametrize(("call", "param", "exc"), CASES)
def test_validation_pipeline_refuses(call, param, exc):
    check_refused(call, param, exc)


def test_validation_pipeline_merge_refuses_a_key_of_two_fragments(tmp_path):
    a = _file(tmp_path, '{"g": {"v": 1}}', "a.json")
    b = _file(tmp_path, '{"g": {"v": 2}}', "b.json")
    check_refused(lambda: merge_fragments([a, b], {}), r"'g\.v'.*b\.json", ResultsError)
    p = _file(tmp_path, '{"provenance": {}}', "p.json")
    check_refused(lambda: merge_fragments([p], {}), r"p\.json.*'provenance'", ResultsError)


@pytest.mark.parametrize(
    ("name", "data", "param"),
    [
        ("", {}, "name"),
        ("a/b", {}, "name"),
        (".hidden", {}, "name"),
        (3, {}, "name"),
        ("frag", [1, 2], "data"),
        ("frag", {1: 2}, "keys"),
        ("frag", {"a": {2: 3}}, "keys"),
        ("frag", {"_run_token": "x"}, "_run_token"),
        ("frag", {"a": float("nan")}, "non-finite"),
    ],
)
def test_validation_pipeline_save_fragment_refuses(tree, name, data, param):
    check_refused(lambda: save_fragment(name, data), param)


def test_validation_pipeline_stale_fragments_fail_the_build(tree, monkeypatch):
    nb = paths.BUILD / "notebooks"
    # No fragment at all.
    check_refused(lambda: build.build_results(["q3"]), r"q3\.json", ResultsError)
    # A fragment written outside a run (no token), e.g. by hand in Jupyter Lab.
    save_fragment("q3", {"gridworld": {"gamma": 0.9}})
    (nb / "q3.token").write_text("abc\n")
    (nb / "q3.ipynb").write_text("{}")
    check_refused(lambda: build.build_results(["q3"]), r"q3\.json.*_run_token", ResultsError)
    assert not (nb / "q3.ipynb").exists(), "the stale notebook's witness must be removed"
    # A fragment from an earlier run (another token).
    monkeypatch.setenv(results.RUN_TOKEN_ENV, "old")
    save_fragment("q3", {"gridworld": {"gamma": 0.9}})
    check_refused(lambda: build.build_results(["q3"]), r"q3\.json.*'old'", ResultsError)
    # The run's own fragment passes, and the token does not reach results.json.
    monkeypatch.setenv(results.RUN_TOKEN_ENV, "abc")
    save_fragment("q3", {"gridworld": {"gamma": 0.9}})
    monkeypatch.setattr(build, "provenance", lambda merged: {"fixed": True})
    out = build.build_results(["q3"])
    assert json.loads(out.read_text()) == {
        "gridworld": {"gamma": 0.9},
        "provenance": {"fixed": True},
    }


def _renderer_of(fn):
    return lambda package=None: {"fake": fn}


@pytest.mark.parametrize(
    ("render", "param"),
    [
        (lambda r: {"x.tex": r["gridworld"]["v_up"]}, r"results\.json.*gridworld\.v_up"),
        (lambda r: {"x.tex": fmt(r["gridworld"]["flag"])}, r"results\.json.*gridworld\.flag"),
        (lambda r: {"x.tex": fmt(r["gridworld"]["label"])}, r"results\.json.*gridworld\.label"),
        (lambda r: {"x.tex": fmt_int(r["gridworld"]["terms"][0]["pi"])}, r"terms\[0\]\.pi"),
        (lambda r: {"x.tex": lookup(r, "gridworld.gamma", "str")}, r"results\.json.*gamma"),
        (lambda r: {"../x.tex": ""}, r"bad file name"),
        (lambda r: {"x.tex": 3}, r"x\.tex"),
    ],
)
def test_validation_pipeline_renderer_errors_name_file_and_key(tree, monkeypatch, render, param):
    paths.RESULTS.write_text(json.dumps(dict(RES)))
    (paths.GENERATED).mkdir()
    (paths.GENERATED / "old.tex").write_text("old")
    monkeypatch.setattr(build, "section_renderers", _renderer_of(render))
    check_refused(lambda: build.build_tex(), param)
    # A failing renderer leaves generated/ as it was (nothing half-replaced).
    assert [p.name for p in paths.GENERATED.iterdir()] == ["old.tex"]


def test_validation_pipeline_generated_is_replaced_whole(tree, monkeypatch):
    paths.RESULTS.write_text(json.dumps({"gridworld": {"gamma": 0.9}}))
    paths.GENERATED.mkdir()
    (paths.GENERATED / "stale.tex").write_text("stale")
    monkeypatch.setattr(
        build, "section_renderers", _renderer_of(lambda r: {"a.tex": fmt(r["gridworld"]["gamma"])})
    )
    build.build_tex()
    assert sorted(p.name for p in paths.GENERATED.iterdir()) == ["a.tex", "manifest.json"]
    assert (paths.GENERATED / "a.tex").read_text() == "0.90"
    assert not list(paths.BUILD.glob(".generated.*"))
    stamp = (paths.GENERATED / "manifest.json").stat().st_mtime_ns
    build.build_tex()  # nothing changed: nothing rewritten
    assert (paths.GENERATED / "manifest.json").stat().st_mtime_ns == stamp


def test_validation_pipeline_missing_result_is_a_key_error_and_a_value_error():
    with pytest.raises(MissingResultError) as info:
        RES["nope"]
    assert isinstance(info.value, KeyError) and isinstance(info.value, ValueError)
    assert str(info.value).startswith("build/results.json: missing key 'nope'")
