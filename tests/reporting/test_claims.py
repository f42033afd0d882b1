"""Claims: a sentence lives once, in the prose, under its name; renderers decide it by name."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bellman.reporting.claims import ClaimError, Claims, prose_claims, unmatched


def test_a_required_claim_that_holds_is_logged_with_its_numbers():
    c = Claims("q3")
    c.require("q3-mean-falls", np.bool_(True), first=2, last=np.float64(1.5))
    (d,) = json.loads(c.record())["claims"]
    assert (d["name"], d["kind"], d["holds"], d["numbers"]) == (
        "q3-mean-falls",
        "require",
        True,
        {"first": 2, "last": 1.5},
    )


def test_a_contradicted_claim_stops_with_its_name_and_numbers():
    c = Claims("q3")
    with pytest.raises(ClaimError, match=r"q3:q3-mean-falls.*first = 2.*last = 3") as err:
        c.require("q3-mean-falls", False, first=2, last=3)
    assert (err.value.claim, err.value.section) == ("q3-mean-falls", "q3")


@pytest.mark.parametrize("holds", [1, None, 0.0, np.array([True])])
def test_a_claim_must_be_decided_by_a_bool(holds):
    with pytest.raises(TypeError, match="holds must be a bool"):
        Claims("q3").require("q3-mean-falls", holds)


@pytest.mark.parametrize("name", ["mean_falls", "Q3-mean", "q3", "q3--x", "q3-mean falls"])
def test_a_claim_name_is_hyphenated_lower_case_words(name):
    with pytest.raises(ValueError, match="claim's name"):
        Claims("q3").require(name, True)


def test_a_claim_is_decided_once():
    c = Claims("q3")
    c.require("q3-a-b", True)
    with pytest.raises(ValueError, match="decided twice"):
        c.require("q3-a-b", True)


@pytest.mark.parametrize("holds", [True, False])
def test_a_word_is_the_true_choice_as_a_macro(holds):
    c = Claims("ec")
    text = c.word("ECTrend", holds, "falls", "rises", first=1)
    assert text == "\\newcommand{\\ECTrend}{" + ("falls" if holds else "rises") + "}\n"
    assert json.loads(c.record())["claims"][0]["holds"] is holds


def test_prose_claims_reads_names_and_sentences_with_nested_braces_and_skips_comments():
    tex = (
        "Text \\claim{q3-worst-corner}{The worst cell is \\emph{a corner}, at $\\{1\\}$} more.\n"
        "% \\claim{q3-commented-out}{not prose}\n"
        "\\claim{ec-rms-falls}{the error falls\n across lines}"
    )
    assert prose_claims(tex) == {
        "q3-worst-corner": "The worst cell is \\emph{a corner}, at $\\{1\\}$",
        "ec-rms-falls": "the error falls across lines",
    }


@pytest.mark.parametrize(
    ("tex", "phrase"),
    [
        ("\\claim{Bad_Name}{x}", "not a claim name"),
        ("\\claim{q3-a-b}{x} \\claim{q3-a-b}{y}", "twice"),
        ("\\claim{q3-a-b}{open {brace}", "braces do not close"),
    ],
)
def test_prose_claims_refuses_malformed_prose(tex, phrase):
    with pytest.raises(ValueError, match=phrase):
        prose_claims(tex)


def test_unmatched_finds_claims_missing_on_either_side():
    c = Claims("q3")
    c.require("q3-in-prose", True)
    c.require("q3-not-in-prose", True)
    c.word("QThreeUsed", True, "a", "b")
    c.word("QThreeUnused", True, "a", "b")
    c.choose("q3-inner", True, "a", "b", into="QThreeTable")
    tex = "\\claim{q3-in-prose}{x} \\QThreeUsed{} \\QThreeUnusedToo \\QThreeTable"
    tex += " \\claim{q3-x-y}{z}"
    undecided, unnamed = unmatched(c.decisions, tex)
    assert undecided == ["q3-x-y"]
    assert unnamed == ["QThreeUnused", "q3-not-in-prose"]
