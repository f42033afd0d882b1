"""The notebook runner without a kernel: its pure helpers, its command line, its token.

A fake ``NotebookClient`` stands in for Jupyter, so :func:`run_notebook._execute` runs end to
end in milliseconds: the fake "executes" each cell by giving it the outputs written below, and
answers the runner's probe cell with a probe text of our own, split over two stdout chunks
(as a kernel may send a long print). Every expected file content is worked out by hand from
those outputs and the runner's documented behaviour (module docstring).
"""

from __future__ import annotations

import contextlib
import json
import os

import nbformat
import nbformat.v4 as v4
import pytest

from bellman import paths
from bellman.reporting import run_notebook
from bellman.reporting.results import RUN_TOKEN_ENV


@pytest.fixture
def project(tmp_path, monkeypatch):
    root = tmp_path / "project"
    (root / "notebooks").mkdir(parents=True)
    (root / ".venv").mkdir()
    for name, sub in (("ROOT", ""), ("BUILD", "build"), ("FRAGMENTS", "build/fragments")):
        monkeypatch.setattr(paths, name, root / sub if sub else root)
    # _execute sets these for the kernel; monkeypatch restores them afterwards.
    monkeypatch.delenv(RUN_TOKEN_ENV, raising=False)
    monkeypatch.setenv("JUPYTER_PATH", os.environ.get("JUPYTER_PATH", ""))
    return root


class _FakeHTML:
    """The HTML export, reduced to the notebook's JSON text (enough for the path check)."""

    def from_notebook_node(self, nb):
        return nbformat.writes(nb), {}


def _fake_client(root, stderr=False):
    """A NotebookClient whose kernel writes the fragment with the run's token."""

    class Client:
        def __init__(self, nb, **kwargs):
            self.nb = nb
            self.env = None

        @contextlib.contextmanager
        def setup_kernel(self, env):
            self.env = env
            yield

        def execute_cell(self, cell, index):
            if "__BELLMAN_PROBE__" in cell.source:
                probe = json.dumps(
                    {
                        "prefix": str(root / ".venv"),
                        "modules": [
                            str(root / "src" / "bellman" / "b.py"),
                            "/elsewhere/site-packages/numpy/core.py",
                            str(root / "src" / "bellman" / "a.py"),
                        ],
                    }
                )
                half = len(probe) // 2
                cell.outputs = [
                    v4.new_output("stream", name="stdout", text="__BELLMAN_PROBE__" + probe[:half]),
                    v4.new_output("stream", name="stdout", text=probe[half:] + "\n"),
                ]
                return
            frag = root / "build" / "fragments" / "nb.json"
            frag.parent.mkdir(parents=True, exist_ok=True)
            frag.write_text(json.dumps({"x": 1, "_run_token": self.env[RUN_TOKEN_ENV]}))
            cell.outputs = [v4.new_output("stream", name="stdout", text=f"saved {root}/build/x\n")]
            if stderr:
                cell.outputs.append(v4.new_output("stream", name="stderr", text="careful\n"))
            cell.execution_count = index + 1

    return Client


def _run(project, monkeypatch, **kw):
    import nbclient
    import nbconvert

    monkeypatch.setattr(nbclient, "NotebookClient", _fake_client(project, **kw))
    monkeypatch.setattr(nbconvert, "HTMLExporter", _FakeHTML)
    nb = v4.new_notebook()
    nb.cells = [v4.new_markdown_cell("# t"), v4.new_code_cell("save()")]
    path = project / "notebooks" / "nb.ipynb"
    nbformat.write(nb, path)
    return run_notebook._execute(path, 60)


def test_execute_with_a_fake_kernel_writes_every_artefact(project, monkeypatch):
    assert _run(project, monkeypatch) == 0
    out = project / "build" / "notebooks"
    token = (out / "nb.token").read_text()
    # The token file holds the token the kernel wrote into the fragment.
    frag_token = json.loads((project / "build" / "fragments" / "nb.json").read_text())
    assert token == frag_token["_run_token"] + "\n"
    # Modules: the two under the root, relative and sorted; numpy (outside the root) dropped.
    assert (project / "build" / "deps" / "nb.d").read_text() == (
        "build/notebooks/nb.ipynb: src/bellman/a.py src/bellman/b.py\n"
    )
    executed = nbformat.read(out / "nb.ipynb", as_version=4)
    # The probe cell is removed again: the markdown cell and the code cell remain.
    assert [c.cell_type for c in executed.cells] == ["markdown", "code"]
    # The checkout's path is written as "." in the outputs.
    assert executed.cells[1].outputs[0]["text"] == "saved ./build/x\n"
    assert str(project) not in (out / "nb.ipynb").read_text()
    assert (out / "nb.html").is_file()


def test_execute_refuses_a_cell_that_wrote_to_stderr(project, monkeypatch, capsys):
    assert _run(project, monkeypatch, stderr=True) == 1
    err = capsys.readouterr().err
    # The code cell is the second cell of the file.
    assert "ERROR: notebook nb.ipynb, cell 2, wrote to stderr (a warning?):\ncareful\n" in err
    assert not (project / "build" / "notebooks" / "nb.ipynb").exists()


def test_stderr_cells_names_each_stderr_stream_by_position():
    nb = v4.new_notebook()
    nb.cells = [
        v4.new_markdown_cell("text"),
        v4.new_code_cell("a", outputs=[v4.new_output("stream", name="stdout", text="out")]),
        v4.new_code_cell(
            "b",
            outputs=[
                v4.new_output("stream", name="stderr", text="w1"),
                v4.new_output("execute_result", data={"text/plain": "stderr"}),
                v4.new_output("stream", name="stderr", text="w2"),
            ],
        ),
    ]
    # Positions count from 1 and include the markdown cell; stdout and results are not stderr.
    assert run_notebook._stderr_cells(nb) == [(3, "w1"), (3, "w2")]


def test_relative_is_the_path_below_the_root_or_none(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "ROOT", tmp_path.resolve())
    assert run_notebook._relative(str(tmp_path / "src" / "bellman" / "x.py")) == (
        "src/bellman/x.py"
    )
    # ".." is resolved before the comparison: this one lies outside the root.
    assert run_notebook._relative(str(tmp_path / ".." / "other.py")) is None


def test_execute_restores_the_callers_run_token(monkeypatch):
    def fake(source, timeout):
        os.environ[RUN_TOKEN_ENV] = "this run's"
        return 7

    monkeypatch.setattr(run_notebook, "_execute", fake)
    monkeypatch.setenv(RUN_TOKEN_ENV, "the caller's")
    assert run_notebook.execute("x.ipynb", 5) == 7
    assert os.environ[RUN_TOKEN_ENV] == "the caller's"
    monkeypatch.delenv(RUN_TOKEN_ENV)
    assert run_notebook.execute("x.ipynb", 5) == 7
    assert RUN_TOKEN_ENV not in os.environ


def test_main_passes_the_notebook_and_timeout(tmp_path, monkeypatch):
    calls = []

    def fake(path, timeout):
        calls.append((path, timeout))
        return 3

    monkeypatch.setattr(run_notebook, "execute", fake)
    nb = tmp_path / "n.ipynb"
    nb.write_text("{}")
    assert run_notebook.main([str(nb), "--timeout", "12"]) == 3
    assert run_notebook.main([str(nb)]) == 3
    assert calls == [(nb, 12), (nb, 1800)]  # the default timeout is 1800 s


def test_main_refuses_a_missing_notebook(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(run_notebook, "execute", lambda *a: pytest.fail("must not run"))
    with pytest.raises(SystemExit) as info:
        run_notebook.main([str(tmp_path / "none.ipynb")])
    assert info.value.code == 2
    assert f"error: no such notebook: {tmp_path / 'none.ipynb'}" in capsys.readouterr().err
