"""The notebook runner, survivors of a fourth random mutation sample: what it hands nbclient.

nbclient runs the kernel in ``resources["metadata"]["path"]`` (its documented key: the
notebook's own directory, so relative paths in a notebook mean what they mean in Jupyter),
and ``execute_cell(cell, index)`` takes the cell's position in ``nb.cells``; the probe cell
is appended last, so its index is the number of the notebook's own cells. The fake client of
``test_report_run_notebook_sample_kills.py`` records both; each test runs ``_execute`` itself.
"""

from __future__ import annotations

import nbclient
import nbconvert
import nbformat
import nbformat.v4 as v4

from bellman.reporting import run_notebook
from test_report_run_notebook_sample_kills import _fake_client, _FakeHTML, project  # noqa: F401


def _recording(root, seen):
    base = _fake_client(root)

    class Client(base):
        def __init__(self, nb, **kwargs):
            super().__init__(nb, **kwargs)
            seen["kwargs"] = kwargs

        def execute_cell(self, cell, index):
            seen.setdefault("calls", []).append(
                (cell.cell_type, "__BELLMAN_PROBE__" in cell.source, index)
            )
            return super().execute_cell(cell, index)

    return Client


def _run(project, monkeypatch):  # noqa: F811
    seen: dict = {}
    monkeypatch.setattr(nbclient, "NotebookClient", _recording(project, seen))
    monkeypatch.setattr(nbconvert, "HTMLExporter", _FakeHTML)
    nb = v4.new_notebook()
    nb.cells = [v4.new_markdown_cell("# t"), v4.new_code_cell("save()")]
    path = project / "notebooks" / "nb.ipynb"
    nbformat.write(nb, path)
    assert run_notebook._execute(path, 60) == 0
    return seen


def test_kernel_runs_in_the_notebooks_directory(project, monkeypatch):  # noqa: F811
    seen = _run(project, monkeypatch)
    assert seen["kwargs"]["resources"] == {"metadata": {"path": str(project / "notebooks")}}


def test_each_cell_executed_with_its_position_the_probe_last(project, monkeypatch):  # noqa: F811
    seen = _run(project, monkeypatch)
    # cells 0 (markdown) and 1 (code) of the file, then the probe appended as cell 2
    assert seen["calls"] == [("markdown", False, 0), ("code", False, 1), ("code", True, 2)]
