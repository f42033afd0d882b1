"""Which notebook made each figure (bellman.reporting.figures) and how figures are saved."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from bellman import paths  # noqa: E402
from bellman.plots.style import save_figure  # noqa: E402
from bellman.reporting.figures import figure_records  # noqa: E402


def _save(name: str):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    try:
        return save_figure(fig, name)
    finally:
        plt.close(fig)


@pytest.mark.parametrize(
    ("env", "notebook"),
    [
        ({"BELLMAN_NOTEBOOK": "q3.ipynb"}, "q3.ipynb"),  # the runner says which
        ({"JPY_SESSION_NAME": "/home/u/notebooks/ec.ipynb"}, "ec.ipynb"),  # Jupyter's server
        ({}, None),  # outside a notebook
    ],
)
def test_each_figure_records_the_notebook_that_saved_it(project, monkeypatch, env, notebook):
    for var in ("BELLMAN_NOTEBOOK", "JPY_SESSION_NAME"):
        monkeypatch.delenv(var, raising=False)
    for var, value in env.items():
        monkeypatch.setenv(var, value)
    pdf = _save("demo")
    assert pdf == paths.FIGURES / "demo.pdf"
    assert json.loads(pdf.with_suffix(".json").read_text()) == {
        "figure": "demo",
        "notebook": notebook,
    }
    assert figure_records() == {"demo": notebook}


def test_a_figure_saved_twice_is_the_same_bytes(project):
    first = _save("same").read_bytes()
    assert _save("same").read_bytes() == first
    assert b"CreationDate" not in first
    with pytest.raises(ValueError, match="figure name must be a plain stem"):
        _save("x.pdf")


def test_a_pdf_without_its_record_or_with_another_figures_is_refused(tmp_path):
    (tmp_path / "stray.pdf").write_bytes(b"%PDF-1.4\n")
    with pytest.raises(
        ValueError,
        match=r"figure stray\.pdf has no record stray\.json.*bellman\.plots\.style\.save_figure",
    ):
        figure_records(tmp_path)
    (tmp_path / "stray.json").write_text('{"figure": "other", "notebook": null}')
    with pytest.raises(ValueError, match="names figure 'other', not 'stray'"):
        figure_records(tmp_path)
    assert figure_records(tmp_path / "none") == {}
