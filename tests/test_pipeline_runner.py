"""The notebook runner's errors name the notebook and the cell; stale fragments are refused.

Each case executes a two- or three-cell notebook in a scratch project (a real kernel, so a
few seconds each): a cell that times out, a kernel that dies, a notebook that saves no
fragment (while one from an earlier run is present), and one that writes its fragment by
hand instead of through ``save_fragment`` (so without this run's token).
"""

from __future__ import annotations

import json

import nbformat
import pytest

from bellman import paths
from bellman.reporting import run_notebook

SAVE = "from bellman.reporting.results import save_fragment\nsave_fragment('{stem}', {{'x': 1}})"


@pytest.fixture
def project(tmp_path, monkeypatch):
    root = tmp_path / "project"
    (root / "notebooks").mkdir(parents=True)
    (root / ".venv").symlink_to(paths.ROOT / ".venv")
    for name, sub in (("ROOT", ""), ("BUILD", "build"), ("FRAGMENTS", "build/fragments")):
        monkeypatch.setattr(paths, name, root / sub if sub else root)
    monkeypatch.setenv("BELLMAN_ROOT", str(root))
    return root


def _notebook(root, stem, cells):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("# title")] + [
        nbformat.v4.new_code_cell(c.format(stem=stem)) for c in cells
    ]
    path = root / "notebooks" / f"{stem}.ipynb"
    nbformat.write(nb, path)
    return path


def test_pipeline_runner_timeout_names_notebook_and_cell(project, capsys):
    path = _notebook(project, "slow", ["x = 1", "import time\ntime.sleep(30)", SAVE])
    assert run_notebook.execute(path, timeout=2) == 1
    err = capsys.readouterr().err
    assert "notebooks/slow.ipynb timed out" in err
    assert "cell In [2] (cell 3 of 4 in the file; first line: 'import time')" in err


def test_pipeline_runner_dead_kernel_names_notebook_and_cell(project, capsys):
    path = _notebook(project, "dies", ["import os", "os._exit(1)", SAVE])
    assert run_notebook.execute(path, timeout=60) == 1
    err = capsys.readouterr().err
    assert "notebooks/dies.ipynb: the kernel died in cell In [2]" in err
    assert "cell 3 of 4" in err


def test_pipeline_runner_failing_cell_is_numbered_as_jupyter_shows_it(project, capsys):
    path = _notebook(project, "fails", ["a = 1", "", "raise ValueError('boom')", SAVE])
    assert run_notebook.execute(path, timeout=60) == 1
    err = capsys.readouterr().err
    # The empty cell is not executed, so Jupyter shows the failing cell as In [2].
    assert "notebooks/fails.ipynb failed in cell In [2] (cell 4 of 5" in err


def test_pipeline_runner_refuses_a_stale_or_handwritten_fragment(project, capsys):
    frag = paths.FRAGMENTS / "nosave.json"
    frag.parent.mkdir(parents=True)
    frag.write_text(json.dumps({"x": 1, "_run_token": "earlier"}))
    path = _notebook(project, "nosave", ["x = 1"])
    assert run_notebook.execute(path, timeout=60) == 1
    assert "saved no fragment" in capsys.readouterr().err
    assert not frag.exists(), "the earlier run's fragment must not survive"
    hand = (
        "import json, pathlib\n"
        "p = pathlib.Path('{root}/build/fragments/hand.json')\n"
        "p.parent.mkdir(parents=True, exist_ok=True)\n"
        "p.write_text(json.dumps({{'x': 1}}))"
    )
    path = _notebook(project, "hand", [hand.replace("{root}", str(project))])
    assert run_notebook.execute(path, timeout=60) == 1
    assert "was not written by this run" in capsys.readouterr().err
    # The good case: saved through save_fragment, with this run's token, recorded.
    path = _notebook(project, "good", [SAVE])
    assert run_notebook.execute(path, timeout=60) == 0
    token = (paths.BUILD / "notebooks" / "good.token").read_text().strip()
    assert json.loads((paths.FRAGMENTS / "good.json").read_text())["_run_token"] == token
