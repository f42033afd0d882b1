"""The figures section: one record per figure a notebook made, for the captions' "Made by"."""

from __future__ import annotations

import re

import pytest

from bellman.reporting.sections import figures
from bellman.reporting.tex import strip_comments


def test_one_record_per_figure_made_by_a_notebook_and_none_for_others():
    records = {"q6_bound": "q6_optimal_gridworld.ipynb", "q3_a": "q3.ipynb", "loose": None}
    tex = figures.render({"provenance": {"figures": records}})["figures_macros.tex"]
    found = dict(re.findall(r"\\@namedef\{bellmanfig@(\w+)\}\{([\w.]+)\}", tex))
    assert found == {k: v for k, v in records.items() if v}
    assert tex.index("\\makeatletter") < tex.index("bellmanfig@q3_a") < tex.index("\\makeatother")


@pytest.mark.parametrize("record", [{"a b": "x.ipynb"}, {"a": "x.py"}, {"a": "../x.ipynb"}])
def test_a_record_that_is_not_a_plain_name_and_notebook_is_refused(record):
    with pytest.raises(ValueError, match="figure record must be a plain name and a notebook"):
        figures.render({"provenance": {"figures": record}})


@pytest.mark.parametrize("results", [{}, {"provenance": {}}])
def test_results_without_figure_records_give_an_empty_record_file(results):
    tex = figures.render(results)["figures_macros.tex"]
    assert "\\makeatletter" in tex and "\\makeatother" in tex
    assert "bellmanfig@" not in tex


def test_the_record_file_is_only_comments_and_definitions():
    records = {"q3_a": "q3.ipynb"}
    tex = figures.render({"provenance": {"figures": records}})["figures_macros.tex"]
    lines = [ln.strip() for ln in strip_comments(tex).splitlines() if ln.strip()]
    assert lines and all(ln.startswith("\\") for ln in lines), lines  # no stray text typeset
