"""The notebook runner (bellman.reporting.run_notebook) with a stand-in for Jupyter.

The fake client's first code cell saves a fragment (with the run's token, unless a fault says
otherwise); the probe is answered in two stdout chunks. A real kernel runs in test_pipeline.py.
Jupyter's modules are imported where they are used: their import takes seconds (jsonschema's IRI
checker builds its grammar), which only the worker running this ``xdist_group`` then pays.
"""

from __future__ import annotations

import contextlib
import inspect
import json
import os
import re
import shutil

import pytest

from bellman import paths
from bellman.reporting import run_notebook
from bellman.reporting.results import RUN_TOKEN_ENV

pytestmark = pytest.mark.xdist_group("jupyter")


class _HTML:
    def from_notebook_node(self, nb):
        import nbformat

        return nbformat.writes(nb), {}


def _client(root, made, fault=None):
    import nbformat.v4 as v4
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    class Client:
        code_cells_executed = 0

        def __init__(self, nb, **kwargs):
            self.resources, self.allow_errors = kwargs["resources"], kwargs["allow_errors"]
            made.append(kwargs)

        @contextlib.contextmanager
        def setup_kernel(self, env):
            if fault == "dead_start":
                raise DeadKernelError("gone")
            self.env = env
            yield

        def execute_cell(self, cell, index):
            self.code_cells_executed += 1
            if "__BELLMAN_PROBE__" in cell.source:
                if fault == "dead_probe":
                    raise DeadKernelError("gone")
                prefix = "/other/venv" if fault == "other_venv" else str(root / ".venv")
                modules = [str(root / "src/bellman/b.py"), "/site/numpy.py", str(root / "src/x.py")]
                text = "__BELLMAN_PROBE__" + json.dumps({"prefix": prefix, "modules": modules})
                cell.outputs = [v4.new_output("stream", name="stdout", text=t)
                                for t in (text[:20], text[20:] + "\n")]  # fmt: skip
                return
            if index == 2:
                errors = {
                    "fail": CellExecutionError("Traceback: 1/0", "ZeroDivisionError", ""),
                    "timeout": CellTimeoutError("late"),
                    "dead_cell": DeadKernelError("x"),
                }
                if fault in errors and not (fault == "fail" and self.allow_errors):
                    raise errors[fault]  # as nbclient: an error is raised unless allowed
                return
            frag = root / "build" / "fragments" / "nb.json"
            token = {"other_token": "else", "no_token": None}.get(fault, self.env[RUN_TOKEN_ENV])
            if fault != "no_fragment":
                frag.write_text("[1]" if fault == "bad_fragment" else json.dumps(
                    {"x": 1, **({"_run_token": token} if token else {})}))  # fmt: skip
            cell.outputs = [v4.new_output("stream", name="stdout", text=f"saved {root}/build/f\n")]
            if fault == "stderr":
                cell.outputs.append(v4.new_output("stream", name="stderr", text="careful\n"))
            if fault == "path_in_html":
                cell.metadata["note"] = str(root)  # not an output: it is not scrubbed
            cell.execution_count = 1

    return Client


@pytest.fixture
def client_options() -> list[dict]:
    """The options each run of ``run`` gave its notebook client."""
    return []


@pytest.fixture
def run(project, monkeypatch, capsys, client_options):
    import nbclient
    import nbconvert
    import nbformat
    import nbformat.v4 as v4

    (project / ".venv").mkdir()
    monkeypatch.setenv("JUPYTER_PATH", os.environ.get("JUPYTER_PATH", ""))
    monkeypatch.setattr(nbconvert, "HTMLExporter", _HTML)
    path = project / "notebooks" / "nb.ipynb"
    nb = v4.new_notebook()
    nb.cells = [v4.new_markdown_cell("# t"), v4.new_code_cell("save()"), v4.new_code_cell("plot()")]
    nbformat.write(nb, path)

    def go(fault=None, argv=None):
        monkeypatch.setattr(nbclient, "NotebookClient", _client(project, client_options, fault))
        if argv is None:
            status = run_notebook.execute(path, 60)
        else:
            status = run_notebook.main([str(path), *argv])
        return status, capsys.readouterr().err

    return go


def test_a_run_writes_the_executed_copy_html_deps_and_the_fragments_token(project, run):
    package = project / "src" / "bellman"
    for name in ("b.py", "unused.py", "__pycache__/b.cpython-312.pyc", "data/search.json"):
        (package / name).parent.mkdir(parents=True, exist_ok=True)
        (package / name).write_text("")
    assert run() == (0, "")
    out = project / "build" / "notebooks"
    token = (out / "nb.token").read_text().strip()
    assert json.loads((project / "build/fragments/nb.json").read_text())["_run_token"] == token
    assert token == run_notebook.run_token(project / "notebooks" / "nb.ipynb")
    rule, *empty = (project / "build/deps/nb.d").read_text().splitlines()
    # the modules imported, then the package's data files (not its other modules)
    inputs = ["src/bellman/b.py", "src/x.py", "src/bellman/data/search.json"]
    assert rule == "build/notebooks/nb.ipynb: " + " ".join(inputs)
    assert empty == [f"{m}:" for m in inputs]  # a deleted input stops no build
    import nbformat

    executed = nbformat.read(out / "nb.ipynb", as_version=4)
    assert [c.cell_type for c in executed.cells] == ["markdown", "code", "code"]  # probe gone
    assert executed.cells[1].outputs[0]["text"] == "saved ./build/f\n"
    assert str(project) not in (out / "nb.ipynb").read_text() + (out / "nb.html").read_text()
    assert RUN_TOKEN_ENV not in os.environ


@pytest.mark.parametrize(
    ("fault", "phrase"),
    [
        (
            "fail",
            r"notebook notebooks/nb\.ipynb failed in cell In \[3\] \(cell 3 of 3 .*'plot\(\)'",
        ),
        ("timeout", r"timed out after 60 s in cell In \[3\]"),
        ("dead_start", "the kernel died in kernel start-up"),
        ("dead_cell", r"the kernel died in cell In \[3\]"),
        ("dead_probe", "the kernel died in the runner's final probe cell"),
        ("other_venv", "the kernel ran in /other/venv, not in the project's venv"),
        ("no_fragment", r"saved no fragment build/fragments/nb\.json"),
        ("bad_fragment", "saved a bad fragment: .*must hold a JSON object"),
        ("other_token", "was not written by this run .*'else'"),
        ("no_token", "was not written by this run .*None"),
        ("stderr", r"cell 2, wrote to stderr \(a warning\?\):\ncareful"),
        ("path_in_html", "would carry the checkout's path"),
    ],
)
def test_a_faulty_run_is_refused_naming_the_cause_and_leaves_no_witness(
    project, run, fault, phrase
):
    status, err = run(fault)
    assert status == 1
    assert re.search(phrase, err), err
    assert not (project / "build" / "notebooks" / "nb.ipynb").exists()


def test_main_gives_every_cell_the_runners_timeout_unless_told_another(run, client_options):
    default = inspect.signature(run_notebook.execute).parameters["timeout"].default
    assert run(argv=[])[0] == 0 and run(argv=["--timeout", "7"])[0] == 0
    assert [o["timeout"] for o in client_options] == [default, 7]


def test_a_rerun_first_removes_the_earlier_runs_files(project, run):
    assert run()[0] == 0
    earlier = run_notebook.stale_outputs("nb")
    assert earlier[0] == project / "build" / "notebooks" / "nb.ipynb"  # make's witness first
    assert run("dead_start")[0] == 1
    assert not any(f.exists() for f in earlier)


def test_the_run_token_is_a_digest_of_the_notebook_and_the_package(project, monkeypatch):
    nb = project / "notebooks" / "a.ipynb"
    nb.write_text("{}")
    module = project / "src" / "bellman" / "m.py"
    module.parent.mkdir(parents=True)
    module.write_text("x = 1\n")
    token = run_notebook.run_token(nb)
    assert len(token) == 32 and token == run_notebook.run_token(nb)
    tokens = {token}
    for change in (lambda: module.write_text("x = 2\n"), lambda: nb.write_text("{ }"),
                   lambda: (project / "requirements.lock").write_text("a==1\n"),
                   lambda: module.rename(module.with_name("n.py"))):  # fmt: skip
        change()
        tokens.add(run_notebook.run_token(nb))
    assert len(tokens) == 5
    last = run_notebook.run_token(nb)
    (module.parent / "data.json").write_text("[]")  # not a module
    assert run_notebook.run_token(nb) == last
    clone = shutil.copytree(project, project.parent / "clone")  # another checkout of the same
    monkeypatch.setattr(paths, "ROOT", clone)
    assert run_notebook.run_token(clone / "notebooks" / "a.ipynb") == last


def test_kernel_env_puts_the_venvs_kernels_first_and_names_the_notebook(monkeypatch):
    monkeypatch.setenv("JUPYTER_PATH", "/user/jupyter")
    env = run_notebook.kernel_env("q3.ipynb")
    first, rest = env["JUPYTER_PATH"].split(os.pathsep)
    assert first.endswith(os.path.join("share", "jupyter")) and rest == "/user/jupyter"
    assert env["BELLMAN_NOTEBOOK"] == "q3.ipynb"


def test_scrub_paths_writes_the_root_as_dot_and_main_refuses_a_missing_notebook(tmp_path, capsys):
    node = {"a": ["/r/x/y", "at /r"], "b": ("/rx",)}
    assert run_notebook.scrub_paths(node, "/r") == {"a": ["./x/y", "at ."], "b": ("/rx",)}
    with pytest.raises(SystemExit):
        run_notebook.main([str(tmp_path / "none.ipynb")])
    assert "no such notebook" in capsys.readouterr().err
