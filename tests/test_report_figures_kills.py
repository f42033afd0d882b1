"""Which notebook made each figure: the records read back and the caption macros, in full.

The records are written by hand here (the format ``save_figure`` documents: ``{"figure": <stem>,
"notebook": <file>}`` beside ``<stem>.pdf``); the expected LaTeX is written out by hand.
"""

from __future__ import annotations

import json
import re

import pytest

from bellman import paths
from bellman.reporting.figures import figure_records
from bellman.reporting.sections import figures as figures_section


def _figure(folder, stem, record):
    (folder / f"{stem}.pdf").write_bytes(b"%PDF-1.4\n")
    if record is not None:
        (folder / f"{stem}.json").write_text(json.dumps(record), encoding="utf-8")


def test_report_figure_records_reads_every_pdf_and_only_pdfs(tmp_path, monkeypatch):
    _figure(tmp_path, "b_plot", {"figure": "b_plot", "notebook": "q6.ipynb"})
    _figure(tmp_path, "a_plot", {"figure": "a_plot", "notebook": "q3.ipynb"})
    _figure(tmp_path, "loose", {"figure": "loose"})  # no notebook recorded: None
    (tmp_path / "notes.json").write_text('{"figure": "notes"}')  # a record without a PDF
    (tmp_path / "c.png").write_bytes(b"png")
    records = figure_records(tmp_path)
    assert records == {"a_plot": "q3.ipynb", "b_plot": "q6.ipynb", "loose": None}
    assert list(records) == ["a_plot", "b_plot", "loose"]  # sorted by file name
    assert figure_records(str(tmp_path)) == records
    monkeypatch.setattr(paths, "FIGURES", tmp_path)
    assert figure_records() == records  # build/figures by default
    assert figure_records(tmp_path / "absent") == {}
    monkeypatch.setattr(paths, "FIGURES", tmp_path / "absent")
    assert figure_records() == {}


def test_report_figure_records_refuses_a_pdf_without_its_record(tmp_path):
    _figure(tmp_path, "ok", {"figure": "ok", "notebook": "q3.ipynb"})
    _figure(tmp_path, "stray", None)
    message = (
        "figure stray.pdf has no record stray.json of the notebook that made it: "
        "save figures with bellman.plots.style.save_figure"
    )
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        figure_records(tmp_path)


@pytest.mark.parametrize(("record", "named"), [({"figure": "other"}, "'other'"), ({}, "None")])
def test_report_figure_records_refuses_a_record_of_another_figure(tmp_path, record, named):
    _figure(tmp_path, "mine", record)
    message = f"{tmp_path / 'mine.json'} names figure {named}, not 'mine'"
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        figure_records(tmp_path)


def test_report_figures_section_in_full():
    records = {"q6_bound": "q6_optimal.ipynb", "Q3_values2": "q3_eval.ipynb", "loose": None}
    out = figures_section.render({"provenance": {"figures": records}})
    assert out == {
        "figures_macros.tex": (
            "% Which notebook made each figure, from results.json's provenance.figures "
            "(recorded\n"
            "% by bellman.plots.style.save_figure). Used by \\madeby{<figure>} in the captions.\n"
            "\\makeatletter\n"
            "\\@namedef{bellmanfig@Q3_values2}{q3_eval.ipynb}\n"
            "\\@namedef{bellmanfig@q6_bound}{q6_optimal.ipynb}\n"
            "\\makeatother\n"
        )
    }


def test_report_figures_section_without_figures_is_empty_between_the_guards():
    empty = (
        "% Which notebook made each figure, from results.json's provenance.figures (recorded\n"
        "% by bellman.plots.style.save_figure). Used by \\madeby{<figure>} in the captions.\n"
        "\\makeatletter\n\\makeatother\n"
    )
    assert figures_section.render({})["figures_macros.tex"] == empty
    assert figures_section.render({"provenance": {}})["figures_macros.tex"] == empty
    # a figure made outside a notebook gets no record, whatever its name
    assert figures_section.render({"provenance": {"figures": {"a b": None}}}) == {
        "figures_macros.tex": empty
    }


@pytest.mark.parametrize(
    ("name", "notebook"),
    [
        ("a b", "x.ipynb"),
        ("a-b", "x.ipynb"),
        ("", "x.ipynb"),
        ("a\nb", "x.ipynb"),
        ("ab\n", "x.ipynb"),  # "$" alone would let a final newline through
        ("a", "x.ipynb\n"),
        ("a", "x.py"),
        ("a", "x.ipynbx"),
        ("a", "x-y.ipynb"),
        ("a", ".ipynb"),
        ("a", "dir/x.ipynb"),
        ("a", "xipynb"),
    ],
)
def test_report_figures_section_refuses_a_record_that_is_not_plain(name, notebook):
    message = (
        f"figure record must be a plain name and a notebook file name, got {name!r} -> {notebook!r}"
    )
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        figures_section.render({"provenance": {"figures": {name: notebook}}})
