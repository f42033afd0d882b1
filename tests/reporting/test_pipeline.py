"""The whole pipeline through the real Makefile, on a tiny fake project (slow: real kernels).

Two notebooks (each touches a marker, waits at most 10 s for the test to let it go, saves a
fragment), a renderer of its own (``TEX_SECTIONS``), no schema, a one-page report slowed by a
busy loop. Builds from scratch, interrupted (SIGINT to the group) or not, write the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import time

import pytest

from bellman import paths
from bellman.reporting import run_notebook

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(shutil.which("latexmk") is None, reason="needs latexmk"),
]

_CELLS = [
    "import os, pathlib, time\n"
    "pathlib.Path(os.environ['FAKE_MARKERS'], '{stem}').touch()\n"
    "release = pathlib.Path(os.environ['FAKE_RELEASE'])\n"
    "deadline = time.monotonic() + 10\n"
    "while not release.exists() and time.monotonic() < deadline:\n"
    "    time.sleep(0.05)",
    "from bellman.reporting.results import save_fragment\n"
    "save_fragment('{stem}', {{'fake': {{'{stem}': {value}}}}})",
]
_RENDERER = """
from bellman.reporting.results import lookup
from bellman.reporting.tex import fmt, macro


def render(results):
    a = lookup(results, "fake.nb_a", "number")
    b = lookup(results, "fake.nb_b", shape=(3,))
    return {"fake_macros.tex": macro("FakeA", fmt(a, 2)) + macro("FakeB", fmt(b.sum(), 1))}
"""
_MAIN_TEX = r"""\documentclass{article}
\begin{document}
\input{generated/fake_macros}
A is $\FakeA$, B sums to $\FakeB$.
\count255=0
\loop\advance\count255 by 1 \ifnum\count255<2000000 \repeat
\end{document}
"""


@pytest.fixture
def fake(tmp_path):
    root = tmp_path / "project"
    (root / "report" / "sections").mkdir(parents=True)
    for name in ("Makefile", "requirements.lock", "pyproject.toml"):
        shutil.copy(paths.ROOT / name, root / name)
        os.utime(root / name, (0, 0))  # older than the venv: make leaves the venv alone
    (root / ".venv").symlink_to(paths.ROOT / ".venv")
    runner = root / "src" / "bellman" / "reporting" / "run_notebook.py"
    runner.parent.mkdir(parents=True)
    shutil.copy(paths.ROOT / "src" / "bellman" / "reporting" / "run_notebook.py", runner)
    os.utime(runner, (0, 0))
    (root / "notebooks").mkdir()
    import nbformat  # here, not at the top: its import takes seconds, and these tests are slow

    for stem, value in (("nb_a", "1.25"), ("nb_b", "[1.0, 2.0, 3.5]")):
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell(c.format(stem=stem, value=value)) for c in _CELLS]
        nbformat.write(nb, root / "notebooks" / f"{stem}.ipynb")
    (root / "fake_sections").mkdir()
    (root / "fake_sections" / "__init__.py").write_text("")
    (root / "fake_sections" / "fake.py").write_text(_RENDERER)
    (root / "report" / "main.tex").write_text(_MAIN_TEX)
    (root / "markers").mkdir()
    return root


def _env(root):
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MAKELEVEL")}
    env.update(BELLMAN_ROOT=str(root), PYTHONPATH=str(root), FAKE_MARKERS=str(root / "markers"),
               FAKE_RELEASE=str(root / "release"), TEX_SECTIONS="fake_sections",
               RESULTS_SCHEMA="", JOBS="2")  # fmt: skip
    return env


def _make(root, *, hold=False, interrupt_when=None):
    """``make report``; with ``interrupt_when``, SIGINT to the group once it holds."""
    release = root / "release"
    release.unlink(missing_ok=True) if hold else release.touch()
    default_sigint = lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)  # noqa: E731 (as a tty)
    proc = subprocess.Popen(["make", "report"], cwd=root, env=_env(root), text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True, preexec_fn=default_sigint)  # fmt: skip
    if interrupt_when is not None:
        deadline = time.monotonic() + 120
        while not interrupt_when() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None and interrupt_when(), "the build was not caught running"
        os.killpg(proc.pid, signal.SIGINT)
    out, _ = proc.communicate(timeout=300)
    return proc.returncode, out


def _build_files(root):
    build = root / "build"
    return {p.relative_to(build).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(build.rglob("*")) if p.is_file()}  # fmt: skip


def test_a_build_from_scratch_writes_the_same_bytes_interrupted_or_not(fake):
    status, out = _make(fake)
    assert status == 0, out
    reference = _build_files(fake)
    assert {"results.json", "report.pdf", "fragments/nb_a.json", "notebooks/nb_a.token",
            "generated/fake_macros.tex"} <= set(reference)  # fmt: skip
    moved = fake.rename(fake.with_name("moved-elsewhere"))  # no file may hold the checkout's path
    shutil.rmtree(moved / "build")
    assert _make(moved)[0] == 0 and _build_files(moved) == reference
    moved.rename(fake)
    for where, hold, caught in (
        ("notebooks", True, lambda: any((fake / "markers").iterdir())),
        ("latex", False, (fake / "build" / "latex.new" / "main.log").exists),
    ):
        shutil.rmtree(fake / "build")
        for marker in (fake / "markers").iterdir():
            marker.unlink()
        status, out = _make(fake, hold=hold, interrupt_when=caught)
        assert status != 0 and not (fake / "build" / "report.pdf").exists(), where
        status, out = _make(fake)
        assert status == 0, out
        assert _build_files(fake) == reference, where
    times = {p: p.stat().st_mtime_ns for p in (fake / "build").rglob("*") if p.is_file()}
    assert _make(fake)[0] == 0
    assert {p: p.stat().st_mtime_ns for p in (fake / "build").rglob("*") if p.is_file()} == times


def test_a_fragment_rewritten_by_hand_is_refused_and_its_notebook_run_again(fake):
    assert _make(fake)[0] == 0
    reference = _build_files(fake)
    fragment = fake / "build" / "fragments" / "nb_a.json"
    fragment.write_text(json.dumps({"fake": {"nb_a": 9.0}}))  # as a run in Jupyter would
    (fake / "build" / ".commit").touch()  # results.json out of date
    status, out = _make(fake)
    assert status != 0 and "was not written by that run" in out
    assert not (fake / "build" / "notebooks" / "nb_a.ipynb").exists()
    status, out = _make(fake)
    assert status == 0, out
    assert _build_files(fake) == reference


def test_the_runner_with_a_real_kernel_numbers_cells_as_jupyter_and_checks_tokens(
    project, monkeypatch, capsys
):
    (project / ".venv").symlink_to(paths.find_root() / ".venv")  # paths.ROOT is the project's
    monkeypatch.setenv("BELLMAN_ROOT", str(project))
    save = (
        "from bellman.reporting.results import save_fragment\nsave_fragment('{stem}', {{'x': 1}})"
    )
    where = f"{project}/build/fragments/{{stem}}.json"
    hand = f"import pathlib\npathlib.Path('{where}').write_text('{{{{}}}}')"

    def notebook(stem, cells):
        import nbformat

        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_markdown_cell("# t")]
        nb.cells += [nbformat.v4.new_code_cell(c.format(stem=stem)) for c in cells]
        nbformat.write(nb, project / "notebooks" / f"{stem}.ipynb")
        return project / "notebooks" / f"{stem}.ipynb"

    assert run_notebook.execute(notebook("fails", ["a = 1", "", "1 / 0", save]), 60) == 1
    assert "failed in cell In [2] (cell 4 of 5" in capsys.readouterr().err  # "" is not run
    assert run_notebook.execute(notebook("hand", [hand]), 60) == 1
    assert "was not written by this run" in capsys.readouterr().err
    good = notebook("good", [save])
    assert run_notebook.execute(good, 60) == 0
    token = (project / "build" / "notebooks" / "good.token").read_text().strip()
    assert token == run_notebook.run_token(good)
    assert json.loads((project / "build/fragments/good.json").read_text())["_run_token"] == token
