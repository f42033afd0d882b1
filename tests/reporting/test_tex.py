"""Numbers into LaTeX (bellman.reporting.tex): every text parses back to its number."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from bellman.learning.schedules import (
    Constant,
    ExponentialDecay,
    InverseTimeDecay,
    LinearDecay,
    LogarithmicDecay,
)
from bellman.reporting.claims import Claims
from bellman.reporting.tex import (
    TexValueError,
    escape,
    fmt,
    fmt_int,
    fmt_param,
    fmt_sci,
    grid_tabular,
    macro,
    macro_sites,
    schedule_tex,
    tabular,
)

_reals = st.floats(-1e9, 1e9, allow_nan=False)


@given(_reals, st.integers(0, 6))
def test_fmt_parses_back_within_half_a_unit_of_its_last_digit(x, digits):
    text = fmt(x, digits)
    assert re.fullmatch(r"-?\d+" + (rf"\.\d{{{digits}}}" if digits else ""), text)
    assert abs(float(text) - x) <= 0.5 * 10**-digits * (1 + 1e-9) + abs(x) * 1e-15
    assert not re.fullmatch(r"-0(\.0*)?", text)  # never a minus zero


@given(_reals.filter(lambda x: x != 0), st.integers(0, 4))
def test_fmt_sci_is_a_mantissa_times_a_power_of_ten(x, digits):
    m = re.fullmatch(r"(-?\d(?:\.\d+)?) \\times 10\^\{(-?\d+)\}", fmt_sci(x, digits))
    assert m
    assert 1 <= abs(float(m.group(1))) < 10 or float(m.group(1)) in (10.0, -10.0)
    np.testing.assert_allclose(float(m.group(1)) * 10.0 ** int(m.group(2)), x, rtol=10**-digits)
    assert fmt_sci(0.0) == "0"


@given(st.integers(-(10**9), 10**9))
def test_fmt_int_groups_thousands_with_thin_spaces(n):
    text = fmt_int(n)
    assert int(text.replace("\\,", "")) == n
    assert all(len(g) == 3 for g in text.lstrip("-").split("\\,")[1:])
    assert fmt_int(float(n)) == text and fmt_int(np.int64(n)) == text


@pytest.mark.parametrize("bad", [True, None, "1", float("nan"), float("inf"), np.bool_(False)])
def test_numbers_refuse_what_is_not_a_finite_number_and_carry_it(bad):
    for f in (fmt, fmt_sci, fmt_int):
        with pytest.raises(TexValueError, match="cannot typeset") as err:
            f(bad)
        assert err.value.value is bad or (bad != bad and err.value.value != err.value.value)
    with pytest.raises(TexValueError, match="expected an integer value, got 2.5"):
        fmt_int(2.5)
    with pytest.raises(TexValueError, match="as an integer"):  # says what it expected
        fmt_int("1")


def test_macro_is_a_newcommand_with_a_letters_only_name():
    assert macro("QThreeGamma", "0.9") == "\\newcommand{\\QThreeGamma}{0.9}\n"
    for bad in ("Q3", "a_b", "", 5):
        with pytest.raises(ValueError, match="letters only"):
            macro(bad, "x")
    with pytest.raises(TexValueError, match="must be LaTeX text"):
        macro("Name", 0.9)


def test_macro_sites_record_the_line_each_macro_is_made_on():
    with macro_sites() as sites:
        for name in ("FamA", "FamB"):
            macro(name, "x")
        macro("Other", "y")
    assert sites["FamA"] == sites["FamB"] != sites["Other"]
    assert sites["Other"].startswith("test_tex.py:")
    macro("Outside", "z")
    assert "Outside" not in sites


def test_a_word_macro_is_sited_where_the_renderer_asks_for_it():
    c = Claims("q3")
    with macro_sites() as sites:
        for name in ("WordA", "WordB"):
            c.word(name, True, "yes", "no")
        c.word("WordOther", False, "yes", "no")
    assert sites["WordA"] == sites["WordB"] != sites["WordOther"]
    assert all(site.startswith("test_tex.py:") for site in sites.values())


_ESCAPED = re.compile(r"\\(?:textbackslash|textasciitilde|textasciicircum)\{\}|\\[&%$#_{}]")


@given(st.text(max_size=30))
@example("\\&%$#_{}~^ and text")  # every special character, once
def test_escape_leaves_no_special_character_unescaped(text):
    out = escape(text)
    assert not set("\\&%$#_{}~^") & set(_ESCAPED.sub("", out))
    assert len(_ESCAPED.sub("x", out)) == len(text)  # one escape per character


def test_escape_refuses_none_and_bools():
    for bad in (None, True):
        with pytest.raises(TexValueError, match="cannot typeset"):
            escape(bad)


def _cells(table: str) -> list[list[str]]:
    body = [ln for ln in table.splitlines() if "\\\\" in ln]
    return [[c.strip() for c in ln.split("\\\\")[0].split("&")] for ln in body]


def test_tabular_cells_are_the_cells_given_under_the_header():
    rows = [["a", "$1$"], ("b", 2)]
    table = tabular(["k", "v"], rows)
    assert table.startswith("\\begin{tabular}{lr}")
    assert _cells(table) == [["k", "v"], ["a", "$1$"], ["b", "2"]]
    assert _cells(tabular(None, [], align="ll")) == []
    with pytest.raises(ValueError, match="same number of cells"):
        tabular(["k"], [["a", "b"]])
    with pytest.raises(TexValueError, match="rows must be a list of rows"):
        tabular(None, "ab")


@given(
    st.lists(st.lists(_reals, min_size=3, max_size=3), min_size=1, max_size=4),
    st.sampled_from([None, 0, 3]),
)
def test_grid_tabular_cells_parse_back_to_the_grid(grid, digits):
    passed = {} if digits is None else {"digits": digits}
    table = grid_tabular(grid, marks={(0, 1): "A"}, **passed)
    shown = 1 if digits is None else digits  # one decimal by default, as in Figure 2
    cells = _cells(table)
    assert len(cells) == len(grid)
    for r, row in enumerate(cells):
        for c, cell in enumerate(row):
            number = re.search(r"\$(-?[\d.]+)\$", cell).group(1)
            assert number == fmt(grid[r][c], shown)
            assert cell.startswith("\\textsuperscript{A}") == ((r, c) == (0, 1))


def test_grid_tabular_refuses_what_is_no_grid_of_numbers():
    with pytest.raises(ValueError, match="must be 2-D, got shape"):
        grid_tabular([1.0, 2.0])
    with pytest.raises(TexValueError, match="must hold numbers"):
        grid_tabular([["a"]])


def evaluate(tex: str, t: float) -> float:
    """A schedule's LaTeX formula (from :func:`schedule_tex`) evaluated at episode ``t``."""
    py = tex.replace(r"\bigl(", "(").replace(r"\bigr)", ")")
    py = py.replace(r"\max", "max").replace(r"\min", "min").replace(r"\cdot", "*")
    py = re.sub(r"\\log_\{10\}\\tfrac\{([^{}]*)\}\{([^{}]*)\}", r"log10((\1)/(\2))", py)
    py = re.sub(r"\^\{([^{}]*)\}", r"**(\1)", py.replace(r"\,", "*").replace(r"\ ", " "))
    return eval(py, {"max": max, "min": min, "log10": math.log10, "t": t})  # noqa: S307


@pytest.mark.parametrize(
    "schedule",
    [
        Constant(0.25),
        LinearDecay(start=1.0, end=0.05, steps=300),
        ExponentialDecay(start=0.9, rate=0.995, minimum=0.01),
        LogarithmicDecay(minimum=0.1, ratio=25.0),
        InverseTimeDecay(start=1.0, scale=20.0, power=0.8),
        InverseTimeDecay(start=0.5, scale=4.0, power=1.0, minimum=0.05),
    ],
)
def test_schedule_formulas_evaluate_to_the_schedules(schedule):
    tex = schedule_tex(schedule.to_dict())
    for t in (0, 1, 24, 299, 5000):
        assert evaluate(tex, t) == pytest.approx(schedule(t), rel=1e-5, abs=1e-9)


@given(st.floats(-1e7, 1e7, allow_nan=False))
def test_fmt_param_is_exact_enough(x):
    text = fmt_param(x).replace("\\,", "")
    assert float(text) == pytest.approx(x, rel=5e-6, abs=0)
    if x == int(x) and abs(x) < 1e6:
        assert text == str(int(x))


def test_an_unknown_schedule_kind_is_named():
    with pytest.raises(ValueError, match="unknown schedule kind 'cosine'"):
        schedule_tex({"kind": "cosine"})


def test_fmt_sci_prints_a_mantissa_of_three_significant_digits_by_default():
    for x in (1.0, -2.5e-7, 123456.0, 9.87654e12):
        mant, exp = re.fullmatch(r"(-?\d\.(\d+)) \\times 10\^\{(-?\d+)\}", fmt_sci(x)).group(1, 3)
        assert len(mant.lstrip("-")) == 4  # d.dd
        assert abs(float(mant) * 10.0 ** int(exp) - x) <= 0.005 * 10.0 ** int(exp) * (1 + 1e-9)
