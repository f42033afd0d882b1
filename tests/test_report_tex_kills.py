"""The report's plumbing: LaTeX formatting, the results merge and atomic JSON (mutation testing).

Every expected string is written out by hand from the rule the helper documents; none is a
copy of a build's output.
"""

from __future__ import annotations

import json
import os
import stat

import numpy as np
import pytest

from bellman.reporting.io import atomic_write_json, atomic_write_text, dumps_json, to_jsonable
from bellman.reporting.results import merge_fragments
from bellman.reporting.tex import (
    TexValueError,
    escape,
    fmt,
    fmt_int,
    fmt_sci,
    grid_tabular,
    macro,
    tabular,
)


def test_report_fmt_rounds_to_the_digits_and_never_prints_minus_zero():
    assert fmt(3.14159) == "3.14"
    assert fmt(3.14159, 3) == "3.142"
    assert fmt(2, 0) == "2"
    assert fmt(-1.005, 1) == "-1.0"
    assert fmt(-0.004) == "0.00"  # rounds to zero: no "-0.00"
    assert fmt(-0.0, 1) == "0.0"
    assert fmt(-0.006) == "-0.01"
    with pytest.raises(ValueError, match="non-finite"):
        fmt(float("nan"))
    with pytest.raises(ValueError, match="non-finite"):
        fmt(float("-inf"))


def test_report_fmt_sci_is_mantissa_times_ten_to_the_exponent():
    assert fmt_sci(0.0) == "0"
    assert fmt_sci(12345.0) == "1.23 \\times 10^{4}"
    assert fmt_sci(12345.0, 0) == "1 \\times 10^{4}"
    assert fmt_sci(0.00042, 1) == "4.2 \\times 10^{-4}"
    assert fmt_sci(-5e7, 1) == "-5.0 \\times 10^{7}"


def test_report_fmt_int_uses_thin_spaces_between_thousands():
    assert fmt_int(7) == "7"
    assert fmt_int(65000) == "65\\,000"
    assert fmt_int(1234567.0) == "1\\,234\\,567"
    assert fmt_int(np.int64(-1000)) == "-1\\,000"
    with pytest.raises(ValueError, match="integer"):
        fmt_int(2.5)


def test_report_macro_is_a_newcommand_of_letters_only():
    assert macro("QThreeA", "8.79") == "\\newcommand{\\QThreeA}{8.79}\n"
    for bad in ("Q3", "q_a", "", "Q A"):
        with pytest.raises(ValueError, match="letters only"):
            macro(bad, "1")


def test_report_escape_each_special_character():
    assert escape("a_b & 50% $x$ #1 {y} ~ ^ \\") == (
        "a\\_b \\& 50\\% \\$x\\$ \\#1 \\{y\\} \\textasciitilde{} \\textasciicircum{} "
        "\\textbackslash{}"
    )
    assert escape(3) == "3"
    assert escape("plain text") == "plain text"


def test_report_tabular_layout():
    out = tabular(["a", "b", "c"], [["1", 2, "$3$"], ["x", "y", "z"]])
    assert out == (
        "\\begin{tabular}{lrr}\n\\toprule\na & b & c \\\\\n\\midrule\n"
        "1 & 2 & $3$ \\\\\nx & y & z \\\\\n\\bottomrule\n\\end{tabular}\n"
    )
    out = tabular(None, [["1", "2"]], align="cc")
    assert out == "\\begin{tabular}{cc}\n\\toprule\n1 & 2 \\\\\n\\bottomrule\n\\end{tabular}\n"
    assert tabular(["h"], []).startswith("\\begin{tabular}{l}\n")
    with pytest.raises(ValueError, match="same number of cells"):
        tabular(["a", "b"], [["1", "2"], ["3"]])
    with pytest.raises(ValueError, match="same number of cells"):
        tabular(["a"], [["1", "2"]])


def test_report_grid_tabular_layout_and_marks():
    out = grid_tabular([[1.0, -0.04], [2.25, 3.0]], digits=1, marks={(0, 1): "A"})
    assert out == (
        "\\begin{tabular}{|r|r|}\n\\hline\n"
        "$1.0$ & \\textsuperscript{A}\\,$0.0$ \\\\ \\hline\n"
        "$2.2$ & $3.0$ \\\\ \\hline\n"
        "\\end{tabular}\n"
    )
    assert "$2.25$" in grid_tabular([[2.25]], digits=2)
    assert (
        grid_tabular([[2.25]])
        == "\\begin{tabular}{|r|}\n\\hline\n$2.2$ \\\\ \\hline\n\\end{tabular}\n"
    )
    assert fmt(1.2345) == "1.23" and fmt_sci(1234.5) == "1.23 \\times 10^{3}"  # 2 by default
    with pytest.raises(ValueError, match="2-D"):
        grid_tabular([1.0, 2.0])


def test_report_to_jsonable_converts_numpy_recursively():
    data = {
        1: np.array([[1, 2], [3, 4]]),
        "f": np.float32(0.5),
        "b": np.bool_(True),
        "t": (np.int64(3), [np.float64(1.25)]),
        "s": "text",
        "n": None,
    }
    out = to_jsonable(data)
    assert out == {
        "1": [[1, 2], [3, 4]],
        "f": 0.5,
        "b": True,
        "t": [3, [1.25]],
        "s": "text",
        "n": None,
    }
    assert type(out["f"]) is float and type(out["b"]) is bool and type(out["t"][0]) is int
    with pytest.raises(ValueError, match="non-finite"):
        to_jsonable({"x": [1.0, float("inf")]})
    with pytest.raises(ValueError, match="non-finite"):
        to_jsonable(np.array([np.nan]))


def test_report_dumps_json_is_sorted_indented_and_newline_terminated():
    assert dumps_json({"b": 1, "a": [np.int64(2)]}) == '{\n  "a": [\n    2\n  ],\n  "b": 1\n}\n'


def test_report_atomic_writes_rewrite_only_on_change(tmp_path):
    path = tmp_path / "deep" / "dir" / "x.json"
    assert atomic_write_json(path, {"a": 1}) is True
    assert json.loads(path.read_text(encoding="utf-8")) == {"a": 1}
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o644
    assert atomic_write_json(path, {"a": 1}) is False
    assert atomic_write_text(path, "other\n") is True
    assert path.read_text(encoding="utf-8") == "other\n"
    assert [p.name for p in path.parent.iterdir()] == ["x.json"]  # no temporary file left


def test_report_merge_fragments_deep_merges_and_refuses_a_leaf_set_twice(tmp_path):
    (tmp_path / "b.json").write_text(json.dumps({"grid": {"v": [1, 2]}, "chain": {"q": 3}}))
    (tmp_path / "a.json").write_text(json.dumps({"grid": {"gamma": 0.9}}))
    merged = merge_fragments([tmp_path / "b.json", tmp_path / "a.json"], {"seed": 7})
    assert merged == {
        "grid": {"gamma": 0.9, "v": [1, 2]},
        "chain": {"q": 3},
        "provenance": {"seed": 7},
    }
    assert list(merged["grid"]) == ["gamma", "v"]  # files are merged in sorted order
    (tmp_path / "c.json").write_text(json.dumps({"grid": {"v": [9]}}))
    with pytest.raises(ValueError, match="grid.v"):
        merge_fragments([tmp_path / "a.json", tmp_path / "b.json", tmp_path / "c.json"], {})
    (tmp_path / "d.json").write_text(json.dumps({"provenance": {"x": 1}}))
    with pytest.raises(ValueError, match="provenance"):
        merge_fragments([tmp_path / "d.json"], {})


def test_report_atomic_write_renames_a_hidden_temporary_beside_the_target(tmp_path, monkeypatch):
    """A temporary ``.<name>.<random>.tmp`` beside the target, removed if the rename fails.

    A rename is atomic only within one file system, hence the target's folder.
    """
    import bellman.reporting.io as io_module

    seen = []
    real_replace = os.replace

    def spy(src, dst):
        seen.append((os.path.dirname(src), os.path.basename(src), dst))
        return real_replace(src, dst)

    monkeypatch.setattr(io_module.os, "replace", spy)
    target = tmp_path / "out" / "r.json"
    atomic_write_text(target, "é\n")
    (folder, name, dst) = seen[0]
    assert folder == str(target.parent) and dst == target
    assert name.startswith(".r.json.") and name.endswith(".tmp")
    assert target.read_bytes() == "é\n".encode()

    def fail(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(io_module.os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        atomic_write_text(target, "new\n")
    assert sorted(p.name for p in target.parent.iterdir()) == ["r.json"]
    assert target.read_text(encoding="utf-8") == "é\n"


def test_report_dumps_json_refuses_a_numpy_nan_that_to_jsonable_lets_through(tmp_path):
    """``np.float64`` is a float subclass: a NaN scalar reaches ``json.dumps``, which refuses it."""
    with pytest.raises(ValueError):
        dumps_json({"x": np.float64("nan")})
    with pytest.raises(ValueError):
        atomic_write_json(tmp_path / "x.json", {"x": np.float64("inf")})
    assert not (tmp_path / "x.json").exists()


@pytest.mark.parametrize(
    ("call", "value", "expected"),
    [
        (lambda: fmt(True), True, "cannot typeset True (bool) as a number"),
        (
            lambda: fmt(np.bool_(False)),
            np.bool_(False),
            "cannot typeset np.False_ (bool) as a number",
        ),
        (lambda: fmt("0.5"), "0.5", "cannot typeset '0.5' (str) as a number"),
        (lambda: fmt_sci(None), None, "cannot typeset None (NoneType) as a number"),
        (lambda: fmt_int("3"), "3", "cannot typeset '3' (str) as an integer"),
        (lambda: fmt_int(True), True, "cannot typeset True (bool) as an integer"),
        (lambda: fmt(float("nan")), float("nan"), "cannot typeset a non-finite number: nan"),
        (lambda: fmt_sci(float("-inf")), float("-inf"), "cannot typeset a non-finite number: -inf"),
        (lambda: fmt_int(2.5), 2.5, "expected an integer value, got 2.5"),
        (lambda: macro("A", 0.9), 0.9, "the value of macro 'A' must be LaTeX text (str)"),
        (lambda: escape(None), None, "cannot typeset None as text"),
        (lambda: escape(np.bool_(True)), np.bool_(True), "cannot typeset np.True_ as text"),
        (lambda: tabular(None, "ab"), "ab", "rows must be a list of rows, each a list of cells"),
        (
            lambda: tabular(None, ["ab"]),
            ["ab"],
            "rows must be a list of rows, each a list of cells",
        ),
        (lambda: tabular(None, 3), 3, "rows must be a list of rows, each a list of cells"),
        (lambda: grid_tabular([["1"]]), [["1"]], "a value grid must hold numbers, got dtype <U1"),
        (
            lambda: grid_tabular([[True]]),
            [[True]],
            "a value grid must hold numbers, got dtype bool",
        ),
    ],
)
def test_report_tex_refusals_name_the_value(call, value, expected):
    """A :class:`TexValueError` carries the value, so the build can name its results key."""
    with pytest.raises(TexValueError) as err:
        call()
    assert str(err.value) == expected
    assert isinstance(err.value, ValueError)
    if isinstance(value, float) and np.isnan(value):
        assert np.isnan(err.value.value)
    elif isinstance(value, list):
        assert err.value.value == value
    else:
        assert err.value.value is value or (type(value) is float and err.value.value == value)


def test_report_tex_non_finite_refusal_carries_the_float():
    with pytest.raises(TexValueError) as err:
        fmt(np.float32("inf"))
    assert err.value.value == float("inf") and type(err.value.value) is float


def test_report_macro_refuses_a_name_that_is_not_a_string():
    with pytest.raises(ValueError, match=r"^LaTeX macro names must be letters only, got 3$"):
        macro(3, "x")
    with pytest.raises(ValueError, match=r"^LaTeX macro names must be letters only, got 'A1'$"):
        macro("A1", "x")
    assert macro("aZ", "") == "\\newcommand{\\aZ}{}\n"


def test_report_fmt_int_accepts_integral_floats_and_numpy_integers():
    assert fmt_int(0) == "0"
    assert fmt_int(999) == "999"
    assert fmt_int(1000) == "1\\,000"
    assert fmt_int(-2.0) == "-2"
    assert fmt_int(np.uint8(255)) == "255"


def test_report_fmt_and_fmt_sci_digits_and_signs():
    assert fmt(np.float32(0.5), 3) == "0.500"
    assert fmt(5) == "5.00"
    assert fmt(-0.4, 0) == "0" and fmt(-0.6, 0) == "-1"
    assert fmt_sci(-0.0) == "0"
    assert fmt_sci(1.0) == "1.00 \\times 10^{0}"
    assert fmt_sci(9.999, 2) == "1.00 \\times 10^{1}"
    assert fmt_sci(np.int64(-25), 0) == "-2 \\times 10^{1}"


def test_report_tabular_accepts_tuples_and_a_header_only_table():
    out = tabular(("x", "y"), ((1, 2),))
    assert out == (
        "\\begin{tabular}{lr}\n\\toprule\nx & y \\\\\n\\midrule\n1 & 2 \\\\\n"
        "\\bottomrule\n\\end{tabular}\n"
    )
    assert tabular(["a", "b", "c"], []) == (
        "\\begin{tabular}{lrr}\n\\toprule\na & b & c \\\\\n\\midrule\n\\bottomrule\n"
        "\\end{tabular}\n"
    )
    assert tabular(None, []) == "\\begin{tabular}{l}\n\\toprule\n\\bottomrule\n\\end{tabular}\n"
    with pytest.raises(
        ValueError, match="^every row of a table must have the same number of cells$"
    ):
        tabular(["a"], [["1"], ["2", "3"]])


def test_report_grid_tabular_integers_marks_and_shape_message():
    out = grid_tabular(np.array([[1, 2, 3]]), digits=0, marks={(0, 0): "A", (0, 2): "B"})
    assert out == (
        "\\begin{tabular}{|r|r|r|}\n\\hline\n"
        "\\textsuperscript{A}\\,$1$ & $2$ & \\textsuperscript{B}\\,$3$ \\\\ \\hline\n"
        "\\end{tabular}\n"
    )
    assert grid_tabular([[0.5]], marks=None) == grid_tabular([[0.5]], marks={})
    with pytest.raises(ValueError, match=r"^a value grid must be 2-D, got shape \(1, 1, 1\)$"):
        grid_tabular([[[1.0]]])
