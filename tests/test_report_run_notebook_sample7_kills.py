"""The notebook runner, survivors of a seventh random mutation sample: every message it prints.

A survivor changed the label of a kernel that dies at start-up, another the closing line of
the refusal of a notebook with warnings: no test read the runner's messages in full. Here each
failure :func:`run_notebook._execute` handles is provoked with a fake ``NotebookClient`` (no
kernel, milliseconds), and the test checks the exit status 1, the WHOLE of stderr, that
nothing is printed on stdout and that no executed copy (make's witness) is written.

The expected texts are spelled out from the runner's documented contract (module docstring):
a message names the notebook (relative to the checkout) and the cell, numbered as Jupyter
shows it (``In [k]``, the k-th code cell executed) and by its position in the file, with the
cell's first non-blank line. The notebook used throughout is, by hand::

    cell 1 of 3: markdown "# Title"
    cell 2 of 3: code, first line blank, then "save()  # In [1]"
    cell 3 of 3: code "plot()"                               # In [2]
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
from pathlib import Path

import nbclient
import nbconvert
import nbformat
import nbformat.v4 as v4
import pytest
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

from bellman.reporting import run_notebook
from bellman.reporting.results import RUN_TOKEN_ENV, ResultsError, load_json
from test_report_run_notebook_sample_kills import _FakeHTML, project  # noqa: F401

WHERE = "notebooks/nb.ipynb"  # the notebook, relative to the checkout
CELL2 = "cell In [1] (cell 2 of 3 in the file; first line: 'save()  # In [1]')"
CELL3 = "cell In [2] (cell 3 of 3 in the file; first line: 'plot()')"
DIED = "; out of memory, a crash in compiled code, or os._exit"


def _client(root, **how):
    """A fake NotebookClient; ``how`` says what goes wrong (nothing, by default).

    start: DeadKernelError raised by setup_kernel; fail/timeout/die: {cell index: exception}
    raised by execute_cell (after counting the cell as Jupyter does); probe_dies; prefix: the
    interpreter prefix the probe reports; fragment: "token" (this run's), "none" (no file),
    "bad" (not a JSON object), or another token string; stderr: {cell index: text}.
    """

    class Client:
        def __init__(self, nb, **kwargs):
            if "seen" in how:
                how["seen"].update(nb=nb, kwargs=kwargs)
            self.nb = nb
            self.env = None
            self.code_cells_executed = 0

        @contextlib.contextmanager
        def setup_kernel(self, env):
            if "start" in how:
                raise how["start"]
            self.env = env
            if "seen" in how:  # what the kernel is started with, and the lookup's JUPYTER_PATH
                how["seen"].update(env=dict(env), lookup=os.environ.get("JUPYTER_PATH"))
            yield

        def execute_cell(self, cell, index):
            if "__BELLMAN_PROBE__" in cell.source:
                if how.get("probe_dies"):
                    raise DeadKernelError("Kernel died")
                probe = {"prefix": how.get("prefix", str(root / ".venv")), "modules": []}
                text = "__BELLMAN_PROBE__" + json.dumps(probe) + "\n"
                cell.outputs = [v4.new_output("stream", name="stdout", text=text)]
                return
            if cell.cell_type != "code":
                return
            self.code_cells_executed += 1  # nbclient counts a cell once it is sent
            error = how.get("raise", {}).get(index)
            if error is not None:
                if not isinstance(error, CellTimeoutError):
                    cell.execution_count = self.code_cells_executed
                raise error
            cell.execution_count = self.code_cells_executed
            cell.outputs = []
            if index in how.get("stderr", {}):
                cell.outputs.append(
                    v4.new_output("stream", name="stderr", text=how["stderr"][index])
                )
            if self.code_cells_executed == 1:
                self._save(root / "build" / "fragments" / "nb.json", how.get("fragment", "token"))

        def _save(self, frag, kind):
            frag.parent.mkdir(parents=True, exist_ok=True)
            if kind == "none":
                return
            if kind == "bad":
                frag.write_text("[1, 2]\n")
                return
            token = self.env[RUN_TOKEN_ENV] if kind == "token" else kind
            frag.write_text(json.dumps({"x": 1, "_run_token": token}))

    return Client


def _run(project, monkeypatch, capsys, *, source3="plot()", **how):  # noqa: F811
    monkeypatch.setattr(nbclient, "NotebookClient", _client(project, **how))
    monkeypatch.setattr(nbconvert, "HTMLExporter", _FakeHTML)
    nb = v4.new_notebook()
    nb.cells = [
        v4.new_markdown_cell("# Title"),
        v4.new_code_cell("\n  \nsave()  # In [1]\nmore()"),
        v4.new_code_cell(source3),
    ]
    path = project / "notebooks" / "nb.ipynb"
    nbformat.write(nb, path)
    status = run_notebook._execute(path, 60)
    out, err = capsys.readouterr()
    assert out == ""
    executed = project / "build" / "notebooks" / "nb.ipynb"
    return status, err, executed.exists()


def test_a_failing_cell_is_named_and_its_traceback_shown(project, monkeypatch, capsys):  # noqa: F811
    tb = "Traceback (most recent call last):\nZeroDivisionError: division by zero"
    error = CellExecutionError(tb, "ZeroDivisionError", "division by zero")
    got = _run(project, monkeypatch, capsys, **{"raise": {2: error}})
    assert got == (1, f"\nERROR: notebook {WHERE} failed in {CELL3}:\n{tb}\n", False)


def test_a_cell_that_times_out_is_named_with_the_timeout(project, monkeypatch, capsys):  # noqa: F811
    # A timeout comes before the kernel's reply: the cell has no execution count yet, so it is
    # numbered by the client's count of code cells sent (the second one: In [2]).
    got = _run(project, monkeypatch, capsys, **{"raise": {2: CellTimeoutError("slow")}})
    expected = (
        f"\nERROR: notebook {WHERE} timed out after 60 s in {CELL3} "
        "(raise --timeout if it is just slow)\n"
    )
    assert got == (1, expected, False)


def test_a_kernel_that_dies_at_start_up(project, monkeypatch, capsys):  # noqa: F811
    got = _run(project, monkeypatch, capsys, start=DeadKernelError("no kernel_info reply"))
    expected = (
        f"\nERROR: notebook {WHERE}: the kernel died in kernel start-up "
        f"(no kernel_info reply){DIED}\n"
    )
    assert got == (1, expected, False)


def test_a_kernel_that_dies_in_a_cell_names_the_cell(project, monkeypatch, capsys):  # noqa: F811
    got = _run(project, monkeypatch, capsys, **{"raise": {1: DeadKernelError("Kernel died")}})
    expected = f"\nERROR: notebook {WHERE}: the kernel died in {CELL2} (Kernel died){DIED}\n"
    assert got == (1, expected, False)


def test_a_kernel_that_dies_in_the_probe_cell(project, monkeypatch, capsys):  # noqa: F811
    got = _run(project, monkeypatch, capsys, probe_dies=True)
    expected = (
        f"\nERROR: notebook {WHERE}: the kernel died in the runner's final probe cell "
        f"(Kernel died){DIED}\n"
    )
    assert got == (1, expected, False)


def test_a_kernel_of_another_venv_is_refused(project, monkeypatch, capsys):  # noqa: F811
    got = _run(project, monkeypatch, capsys, prefix="/elsewhere/venv")
    venv = (project / ".venv").resolve()
    expected = (
        f"ERROR: the kernel ran in /elsewhere/venv, not in the project's venv {venv}: "
        "the 'bellman' kernelspec found first is another one "
        "(see `jupyter kernelspec list`; `make venv` installs the project's)\n"
    )
    assert got == (1, expected, False)


def test_a_notebook_that_saves_no_fragment(project, monkeypatch, capsys):  # noqa: F811
    got = _run(project, monkeypatch, capsys, fragment="none")
    expected = (
        f"ERROR: notebook {WHERE} ran but saved no fragment build/fragments/nb.json: it must "
        "end with bellman.reporting.results.save_fragment('nb', ...)\n"
    )
    assert got == (1, expected, False)


def test_a_bad_fragment_is_refused_with_the_readers_reason(project, monkeypatch, capsys):  # noqa: F811
    got = _run(project, monkeypatch, capsys, fragment="bad")
    # second route: the strict reader's own complaint about the same file
    with pytest.raises(ResultsError) as info:
        load_json(project / "build" / "fragments" / "nb.json")
    assert got == (1, f"ERROR: notebook {WHERE} saved a bad fragment: {info.value}\n", False)


@pytest.mark.parametrize("token", ["stale-token", None])
def test_a_fragment_of_another_run_is_refused(project, monkeypatch, capsys, token):  # noqa: F811
    # None: a fragment without a token (written by hand, not by save_fragment)
    got = _run(project, monkeypatch, capsys, fragment=token)
    expected = (
        f"ERROR: build/fragments/nb.json was not written by this run of {WHERE} (its run token "
        f"is {token!r}): save it with bellman.reporting.results.save_fragment\n"
    )
    assert got == (1, expected, False)


def test_every_cell_with_a_warning_is_named_then_the_refusal(project, monkeypatch, capsys):  # noqa: F811
    # one line per stderr stream (cells by position in the file, from 1), then one closing line
    stderr = {1: "careful\n\n", 2: "UserWarning: slow\n"}
    got = _run(project, monkeypatch, capsys, stderr=stderr)
    expected = (
        "ERROR: notebook nb.ipynb, cell 2, wrote to stderr (a warning?):\ncareful\n"
        "ERROR: notebook nb.ipynb, cell 3, wrote to stderr (a warning?):\nUserWarning: slow\n"
        "ERROR: an executed notebook must carry no warnings; fix their cause\n"
    )
    assert got == (1, expected, False)


def test_a_copy_that_would_carry_the_checkouts_path_is_refused(project, monkeypatch, capsys):  # noqa: F811
    # Outputs are scrubbed, a cell's source is not: the HTML (checked first) would carry it.
    got = _run(project, monkeypatch, capsys, source3=f"open('{project}/data.csv')")
    assert got == (1, f"ERROR: nb.html would carry the checkout's path {project}\n", False)


def test_the_same_notebook_without_a_fault_runs(project, monkeypatch, capsys):  # noqa: F811
    # the control: the fake client and notebook above, nothing going wrong -> 0, a copy
    seen: dict = {}
    monkeypatch.setenv("JUPYTER_PATH", "/user/jupyter")
    assert _run(project, monkeypatch, capsys, seen=seen) == (0, "", True)
    # The kernel is told its notebook's file name, and the venv's share/jupyter comes first on
    # JUPYTER_PATH both in the kernel's environment and where the kernelspec is looked up
    # (this process's environment), followed by the caller's own (module docstring).
    env = seen["env"]
    assert env["BELLMAN_NOTEBOOK"] == "nb.ipynb"
    path = os.pathsep.join([str(Path(sys.prefix) / "share" / "jupyter"), "/user/jupyter"])
    assert env["JUPYTER_PATH"] == path
    assert seen["lookup"] == path
    # The client gets the notebook read from the file, the per-cell timeout given (60 s), the
    # project's kernelspec, no timing metadata (no clock readings in the copy), and stops at
    # the first failing cell (module docstring); resources are checked in sample 4's file.
    assert [c.source for c in seen["nb"].cells] == [
        "# Title",
        "\n  \nsave()  # In [1]\nmore()",
        "plot()",
    ]
    kwargs = {k: v for k, v in seen["kwargs"].items() if k != "resources"}
    assert kwargs == {
        "timeout": 60,
        "kernel_name": "bellman",
        "record_timing": False,
        "allow_errors": False,
    }
