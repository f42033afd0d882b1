"""The report's claims log (bellman.reporting.claims), checked against hand-written records.

Every expected string and record below is written out by hand from the rule the module
documents (a refusal names the claim, its statement and its numbers; the record is sorted JSON
with a one-space indent; NaN and infinities become their names); none is copied from a build.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from bellman.reporting.claims import ClaimError, Claims, _numbers_text, _plain


def test_report_claims_plain_copies_numbers_arrays_and_nested_structures():
    out = _plain(
        {
            1: np.array([1.5, np.nan, np.inf, -np.inf]),
            "t": (np.int64(3), np.float32(0.5), True, np.bool_(False)),
            "s": "text",
            "n": None,
        }
    )
    assert out == {
        "1": [1.5, "nan", "inf", "-inf"],
        "t": [3, 0.5, True, False],
        "s": "text",
        "n": None,
    }
    # bools stay bools (True is an int in Python, but the record says true, not 1)
    assert [type(v) for v in out["t"]] == [int, float, bool, bool]
    assert type(out["1"][0]) is float
    assert _plain(np.array([[1, 2], [3, 4]])) == [[1, 2], [3, 4]]
    assert _plain(float("nan")) == "nan" and _plain(np.float64(-np.inf)) == "-inf"
    assert type(_plain(np.int32(7))) is int and _plain(np.int32(7)) == 7
    assert type(_plain(np.bool_(True))) is bool
    assert json.dumps(_plain([True, 1])) == "[true, 1]"


def test_report_claims_numbers_text_lists_each_number_as_json():
    assert _numbers_text({}) == "none"
    assert _numbers_text({"a": 1}) == "a = 1"
    assert _numbers_text({"a": 1, "b": np.array([1.5, np.nan]), "c": True}) == (
        'a = 1, b = [1.5, "nan"], c = true'
    )


def test_report_claims_require_holds_and_is_logged():
    c = Claims("q3")
    assert (
        c.require("mean_falls", "the mean falls", np.bool_(True), first=2, last=np.int64(1)) is None
    )
    assert c.decisions == [
        {
            "name": "mean_falls",
            "kind": "require",
            "statement": "the mean falls",
            "holds": True,
            "numbers": {"first": 2, "last": 1},
        }
    ]
    assert type(c.decisions[0]["holds"]) is bool


def test_report_claims_require_refuses_naming_claim_statement_and_numbers():
    c = Claims("ec")
    expected = (
        "claim ec:best_n is contradicted by the data: the report says 'n = 4 is best', "
        'but best = 2, rms = [0.5, "inf"]'
    )
    with pytest.raises(ClaimError, match=f"^{re.escape(expected)}$"):
        c.require("best_n", "n = 4 is best", False, best=2, rms=[0.5, float("inf")])
    # the refused claim is in the log too, as not holding
    assert c.decisions == [
        {
            "name": "best_n",
            "kind": "require",
            "statement": "n = 4 is best",
            "holds": False,
            "numbers": {"best": 2, "rms": [0.5, "inf"]},
        }
    ]
    without = "claim ec:x is contradicted by the data: the report says 's', but none"
    with pytest.raises(ClaimError, match=f"^{re.escape(without)}$"):
        Claims("ec").require("x", "s", np.bool_(False))
    assert issubclass(ClaimError, ValueError)


@pytest.mark.parametrize("holds", [1, 0, None, "yes", 1.0, np.array([True])])
def test_report_claims_holds_must_be_a_bool(holds):
    for name, call in (
        ("n", lambda c: c.require("n", "s", holds)),
        ("n", lambda c: c.choose("n", holds, "a", "b")),
        ("Name", lambda c: c.word("Name", holds, "a", "b")),
    ):
        c = Claims("q6")
        with pytest.raises(TypeError) as err:
            call(c)
        assert str(err.value) == f"claim q6:{name}: holds must be a bool, got {holds!r}"
        assert c.decisions == []  # nothing is logged for a refused predicate


def test_report_claims_choose_returns_the_true_words_and_logs_both():
    c = Claims("glance")
    assert c.choose("trend", np.bool_(True), "falls", "rises", a=1.0) == "falls"
    assert c.choose("sign", False, "positive", "negative") == "negative"
    assert c.decisions == [
        {
            "name": "trend",
            "kind": "choose",
            "statement": "falls | rises -> falls",
            "holds": True,
            "numbers": {"a": 1.0},
        },
        {
            "name": "sign",
            "kind": "choose",
            "statement": "positive | negative -> negative",
            "holds": False,
            "numbers": {},
        },
    ]


def test_report_claims_word_defines_the_chosen_words_as_a_macro():
    c = Claims("scale")
    assert (
        c.word("ScaleTrend", True, "falls", "rises", k=3) == "\\newcommand{\\ScaleTrend}{falls}\n"
    )
    assert c.word("ScaleSign", False, "above", "below") == "\\newcommand{\\ScaleSign}{below}\n"
    assert [d["name"] for d in c.decisions] == ["ScaleTrend", "ScaleSign"]
    assert c.decisions[0]["numbers"] == {"k": 3}
    assert c.decisions[1]["statement"] == "above | below -> below"


def test_report_claims_a_claim_decided_twice_is_refused():
    c = Claims("q3")
    c.require("a", "s", True)
    with pytest.raises(ValueError, match=r"^claim q3:a is decided twice$"):
        c.choose("a", True, "x", "y")
    with pytest.raises(ValueError, match=r"^claim q3:a is decided twice$"):
        c.require("a", "s", True)
    c.choose("b", True, "x", "y")
    assert [d["name"] for d in c.decisions] == ["a", "b"]


def test_report_claims_record_is_sorted_json_with_a_one_space_indent():
    c = Claims("q6")
    assert c.record() == '{\n "claims": [],\n "section": "q6"\n}'
    c.choose("z", True, "y", "n", b=2, a=np.nan)
    assert c.record() == (
        "{\n"
        ' "claims": [\n'
        "  {\n"
        '   "holds": true,\n'
        '   "kind": "choose",\n'
        '   "name": "z",\n'
        '   "numbers": {\n'
        '    "a": "nan",\n'
        '    "b": 2\n'
        "   },\n"
        '   "statement": "y | n -> y"\n'
        "  }\n"
        " ],\n"
        ' "section": "q6"\n'
        "}"
    )


def test_report_claims_each_log_starts_empty():
    a, b = Claims("q3"), Claims("q3")
    a.require("x", "s", True)
    assert b.decisions == []
