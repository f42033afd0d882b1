"""The notebook runner, survivors of a fifth random mutation sample: what a rerun removes first.

The module docstring: every run must write its own fragment, so the runner first removes the
notebook's previous executed copy (make's witness, first), its token file and its fragment,
before the kernel runs a cell. Checked by comparing two routes: the files a first run WRITES
(executed copy, ``.token``, fragment, wherever the runner puts them) against the files still
there when the kernel of a second run executes its first cell. The fake client of
``test_report_run_notebook_sample_kills.py`` stands in for Jupyter; each test runs
``_execute`` itself.
"""

from __future__ import annotations

import pathlib

import nbclient
import nbconvert
import nbformat
import nbformat.v4 as v4

from bellman.reporting import run_notebook
from test_report_run_notebook_sample_kills import _fake_client, _FakeHTML, project  # noqa: F401


def _notebook(project):  # noqa: F811
    nb = v4.new_notebook()
    nb.cells = [v4.new_markdown_cell("# t"), v4.new_code_cell("save()")]
    path = project / "notebooks" / "nb.ipynb"
    nbformat.write(nb, path)
    return path


def _observing(root, seen):
    """The fake client, noting which files exist when the kernel executes its first cell."""
    base = _fake_client(root)

    class Client(base):
        def execute_cell(self, cell, index):
            if "at_first_cell" not in seen:
                seen["at_first_cell"] = {p for p in root.rglob("*") if p.is_file()}
            return super().execute_cell(cell, index)

    return Client


def test_a_rerun_removes_the_earlier_runs_copy_token_and_fragment_before_any_cell(
    project,  # noqa: F811
    monkeypatch,
):
    monkeypatch.setattr(nbconvert, "HTMLExporter", _FakeHTML)
    path = _notebook(project)
    monkeypatch.setattr(nbclient, "NotebookClient", _fake_client(project))
    before = {p for p in project.rglob("*") if p.is_file()}
    assert run_notebook._execute(path, 60) == 0
    written = {p for p in project.rglob("*") if p.is_file()} - before
    # The first run's own files, by their documented names (module docstring).
    copy = next(p for p in written if p.name == "nb.ipynb")
    token = next(p for p in written if p.name == "nb.token")
    fragment = next(p for p in written if p.name == "nb.json")
    assert copy.parent == token.parent  # build/notebooks holds both
    assert copy != path  # the source notebook is never rewritten
    seen: dict = {}
    monkeypatch.setattr(nbclient, "NotebookClient", _observing(project, seen))
    assert run_notebook._execute(path, 60) == 0
    left = seen["at_first_cell"]
    assert {copy, token, fragment} & left == set()
    assert path in left  # the source stays
    # and stale_outputs names exactly those three, the witness (the executed copy) first
    assert run_notebook.stale_outputs("nb") == [copy, token, fragment]


def test_the_witness_is_removed_first(project, monkeypatch):  # noqa: F811
    # An interruption after the first removal must leave the notebook out of date for make:
    # the executed copy goes before the token and the fragment.
    monkeypatch.setattr(nbconvert, "HTMLExporter", _FakeHTML)
    monkeypatch.setattr(nbclient, "NotebookClient", _fake_client(project))
    path = _notebook(project)
    assert run_notebook._execute(path, 60) == 0
    removed = []
    unlink = pathlib.Path.unlink

    def recording(self, missing_ok=False):
        removed.append(self.relative_to(project).as_posix())
        return unlink(self, missing_ok=missing_ok)

    monkeypatch.setattr(pathlib.Path, "unlink", recording)
    assert run_notebook._execute(path, 60) == 0
    # (the paths of the module docstring: build/notebooks/<stem>.ipynb and .token, and the
    # fragment build/fragments/<stem>.json)
    assert removed[:3] == [
        "build/notebooks/nb.ipynb",
        "build/notebooks/nb.token",
        "build/fragments/nb.json",
    ]
