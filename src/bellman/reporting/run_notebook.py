"""Execute one notebook headlessly with the project's kernel and save its artefacts.

Usage::

    python -m bellman.reporting.run_notebook notebooks/q3_policy_evaluation.ipynb

writes, each atomically (temporary file, then rename):

- ``build/notebooks/<stem>.ipynb`` -- the executed copy (the source is never rewritten);
- ``build/notebooks/<stem>.html`` -- the same, for reading without Jupyter;
- ``build/deps/<stem>.d`` -- a make rule listing the ``src/bellman`` modules the notebook
  imported, so that editing one of them re-executes exactly the notebooks that use it.

A failing cell, a cell that times out and a kernel that dies each stop with exit status 1
and a message naming the notebook and the cell, numbered as Jupyter shows it (``In [k]``,
the k-th code cell executed) and by its position in the file.

Every run must write its own fragment: the runner first removes the notebook's previous
executed copy (make's witness) and fragment, hands the kernel the run's token (environment
variable ``BELLMAN_RUN_TOKEN``, stored by :func:`bellman.reporting.results.save_fragment`),
and afterwards refuses a missing fragment or one carrying another token. The token is
recorded in ``build/notebooks/<stem>.token``, so the merge can refuse a fragment rewritten
since (say, by running the notebook by hand in Jupyter Lab, which sets no token). The token
is a digest of what the run reads (:func:`run_token`), not a random number, so that two
builds of one commit write the same bytes, fragments and token files included.

Timing metadata is not recorded, so an executed notebook carries no clock readings.

The kernel is the ``bellman`` kernelspec of the project's venv (``make venv`` installs it):
``JUPYTER_PATH`` is set so that it wins over a user-level kernelspec of the same name. The
kernel is told which notebook it runs (``BELLMAN_NOTEBOOK``), so that
:func:`bellman.plots.style.save_figure` records which notebook made each figure.

Executed copies are clean: the checkout's absolute path is written as a relative one
(``./build/figures/q3_values.pdf``), and a cell that writes to stderr (a warning) stops the
run with exit status 1, naming the cell, so that neither reaches ``build/notebooks/``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
from pathlib import Path
from typing import Any

from bellman import paths
from bellman.reporting.io import atomic_write_text
from bellman.reporting.results import RUN_TOKEN_ENV, ResultsError, fragment_token

# Appended as a last cell, run, read and removed: which bellman modules did the notebook use?
_PROBE = """\
import json as _json, sys as _sys
print("__BELLMAN_PROBE__" + _json.dumps({
    "prefix": _sys.prefix,
    "modules": sorted({m.__file__ for n, m in list(_sys.modules.items())
                       if (n == "bellman" or n.startswith("bellman."))
                       and getattr(m, "__file__", None)}),
}))
"""


KERNEL_NAME = "bellman"


def kernel_env(notebook: str) -> dict[str, str]:
    """The environment of the kernel that runs ``notebook`` (a file name such as ``q3.ipynb``).

    ``JUPYTER_PATH`` starts with the venv's ``share/jupyter`` (this interpreter's prefix), so
    its ``bellman`` kernelspec is found first.
    """
    env = dict(os.environ)
    share = str(Path(sys.prefix) / "share" / "jupyter")
    env["JUPYTER_PATH"] = os.pathsep.join(p for p in (share, env.get("JUPYTER_PATH")) if p)
    env["BELLMAN_NOTEBOOK"] = notebook
    return env


def scrub_paths(node: Any, root: str) -> Any:
    """``node`` (cell outputs) with every occurrence of the directory ``root`` written as ``.``."""
    if isinstance(node, str):
        return node.replace(root + "/", "./").replace(root, ".")
    if isinstance(node, list):
        return [scrub_paths(v, root) for v in node]
    if isinstance(node, dict):
        return type(node)((k, scrub_paths(v, root)) for k, v in node.items())
    return node


def _stderr_cells(nb: Any) -> list[tuple[int, str]]:
    found = []
    for index, cell in enumerate(nb.cells, start=1):
        for out in cell.get("outputs", []):
            if out.get("output_type") == "stream" and out.get("name") == "stderr":
                found.append((index, out.get("text", "")))
    return found


def _relative(path: str) -> str | None:
    p = Path(path).resolve()
    try:
        return p.relative_to(paths.ROOT).as_posix()
    except ValueError:
        return None


def _where(source: Path) -> str:
    try:
        return source.relative_to(paths.ROOT).as_posix()
    except ValueError:
        return str(source)


def _cell_label(client, nb, index: int) -> str:
    """``In [k]`` as Jupyter numbers it, and the cell's position in the file."""
    cell = nb.cells[index]
    first_line = next((ln for ln in cell.source.splitlines() if ln.strip()), "")
    count = cell.get("execution_count") or getattr(client, "code_cells_executed", None)
    shown = f"In [{count}]" if count else "(not started)"
    return (
        f"cell {shown} (cell {index + 1} of {len(nb.cells)} in the file; "
        f"first line: {first_line!r})"
    )


def run_token(source: Path) -> str:
    """The token of a run of the notebook ``source``: a digest of the run's inputs.

    SHA-256 (first 32 hex digits) of the notebook's name and bytes, of every module under
    ``src/bellman`` and of ``requirements.lock``, each with its path relative to the project
    root. Two runs on the same inputs (two clones of one commit) get the same token, so the
    fragments are byte-identical; a fragment saved by a run on other inputs carries another
    token, and one saved outside the runner (by hand in Jupyter) none.
    """
    source = Path(source).resolve()
    digest = hashlib.sha256()
    package = paths.ROOT / "src" / "bellman"
    inputs = [source, *sorted(package.rglob("*.py")), paths.ROOT / "requirements.lock"]
    for f in inputs:
        if f.is_file():
            name = source.name if f == source else f.relative_to(paths.ROOT).as_posix()
            digest.update(f"{name}\0{f.stat().st_size}\0".encode())
            digest.update(f.read_bytes())
    return digest.hexdigest()[:32]


def stale_outputs(stem: str) -> list[Path]:
    """The files of an earlier run of ``stem`` that this run must replace (witness first)."""
    return [
        paths.BUILD / "notebooks" / f"{stem}.ipynb",
        paths.BUILD / "notebooks" / f"{stem}.token",
        paths.FRAGMENTS / f"{stem}.json",
    ]


def execute(source: Path, timeout: int = 1800) -> int:
    """Execute ``source``; return 0 on success, 1 when a cell fails (after printing why)."""
    previous = os.environ.get(RUN_TOKEN_ENV)
    try:
        return _execute(source, timeout)
    finally:  # the run token is this run's only
        if previous is None:
            os.environ.pop(RUN_TOKEN_ENV, None)
        else:
            os.environ[RUN_TOKEN_ENV] = previous


def _execute(source: Path, timeout: int) -> int:
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError
    from nbconvert import HTMLExporter

    source = Path(source).resolve()
    stem = source.stem
    where = _where(source)
    nb = nbformat.read(source, as_version=4)
    # An earlier run's fragment must not pass for this run's: remove it (and make's witness
    # first, so an interruption from here on leaves the notebook out of date), then hand the
    # kernel the run's token, which save_fragment stores.
    for old in stale_outputs(stem):
        old.unlink(missing_ok=True)
    token = run_token(source)
    os.environ[RUN_TOKEN_ENV] = token
    env = kernel_env(source.name)
    env[RUN_TOKEN_ENV] = token
    os.environ["JUPYTER_PATH"] = env["JUPYTER_PATH"]  # the kernelspec lookup happens here
    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name=KERNEL_NAME,
        resources={"metadata": {"path": str(source.parent)}},
        record_timing=False,
        allow_errors=False,
    )
    probe_cell = nbformat.v4.new_code_cell(_PROBE)
    index = -1
    try:
        with client.setup_kernel(env=env):
            for index, cell in enumerate(nb.cells):
                try:
                    client.execute_cell(cell, index)
                except CellExecutionError as err:
                    print(
                        f"\nERROR: notebook {where} failed in {_cell_label(client, nb, index)}:"
                        f"\n{err}",
                        file=sys.stderr,
                    )
                    return 1
                except CellTimeoutError:
                    print(
                        f"\nERROR: notebook {where} timed out after {timeout} s in "
                        f"{_cell_label(client, nb, index)} (raise --timeout if it is just slow)",
                        file=sys.stderr,
                    )
                    return 1
            nb.cells.append(probe_cell)
            index = len(nb.cells) - 1
            client.execute_cell(probe_cell, index)
    except DeadKernelError as err:
        if index < 0:
            label = "kernel start-up"
        elif nb.cells[index] is probe_cell:
            label = "the runner's final probe cell"
        else:
            label = _cell_label(client, nb, index)
        print(
            f"\nERROR: notebook {where}: the kernel died in {label} ({err}); out of memory, "
            "a crash in compiled code, or os._exit",
            file=sys.stderr,
        )
        return 1
    nb.cells.pop()
    text = "".join(o.get("text", "") for o in probe_cell.outputs if o.get("name") == "stdout")
    probe = json.loads(text.split("__BELLMAN_PROBE__", 1)[1])
    venv = (paths.ROOT / ".venv").resolve()
    if Path(probe["prefix"]).resolve() != venv:
        print(
            f"ERROR: the kernel ran in {probe['prefix']}, not in the project's venv {venv}: "
            f"the {KERNEL_NAME!r} kernelspec found first is another one "
            "(see `jupyter kernelspec list`; `make venv` installs the project's)",
            file=sys.stderr,
        )
        return 1
    modules = sorted(m for m in (_relative(f) for f in probe["modules"]) if m)
    fragment = paths.FRAGMENTS / f"{stem}.json"
    if not fragment.is_file():
        print(
            f"ERROR: notebook {where} ran but saved no fragment {_where(fragment)}: it must "
            f"end with bellman.reporting.results.save_fragment({stem!r}, ...)",
            file=sys.stderr,
        )
        return 1
    try:
        written_by = fragment_token(fragment)
    except ResultsError as err:
        print(f"ERROR: notebook {where} saved a bad fragment: {err}", file=sys.stderr)
        return 1
    if written_by != token:
        print(
            f"ERROR: {_where(fragment)} was not written by this run of {where} (its run token "
            f"is {written_by!r}): save it with bellman.reporting.results.save_fragment",
            file=sys.stderr,
        )
        return 1

    warnings = _stderr_cells(nb)
    if warnings:
        for index, text in warnings:
            print(
                f"ERROR: notebook {stem}.ipynb, cell {index}, wrote to stderr (a warning?):\n"
                f"{text.rstrip()}",
                file=sys.stderr,
            )
        print(
            "ERROR: an executed notebook must carry no warnings; fix their cause", file=sys.stderr
        )
        return 1
    root = str(paths.ROOT)
    for cell in nb.cells:
        if "outputs" in cell:
            cell.outputs = scrub_paths(cell.outputs, root)
    out_dir = paths.BUILD / "notebooks"
    executed = out_dir / f"{stem}.ipynb"
    # Kernel-specific metadata (version strings) is kept; execution counts are deterministic.
    html = HTMLExporter().from_notebook_node(nb)[0]
    text = nbformat.writes(nb) + "\n"
    for name, content in ((f"{stem}.html", html), (f"{stem}.ipynb", text)):
        if root in content:
            print(f"ERROR: {name} would carry the checkout's path {root}", file=sys.stderr)
            return 1
    atomic_write_text(out_dir / f"{stem}.html", html)
    # Data files the package ships (a recorded search, say) count as inputs of every notebook;
    # an empty rule per input (as gcc -MP writes) lets make go on when one is deleted.
    data = sorted(
        str(f.relative_to(paths.ROOT))
        for f in (paths.ROOT / "src" / "bellman").rglob("*")
        if f.is_file() and f.suffix not in (".py", ".pyc")
    )
    inputs = [*modules, *data]
    deps = f"build/notebooks/{stem}.ipynb: {' '.join(inputs)}\n" + "".join(
        f"{m}:\n" for m in inputs
    )
    atomic_write_text(paths.BUILD / "deps" / f"{stem}.d", deps)
    atomic_write_text(out_dir / f"{stem}.token", token + "\n")
    # Written last: its existence is what make takes as "this notebook is up to date".
    atomic_write_text(executed, text)
    executed.touch()
    return 0


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebook", type=Path)
    parser.add_argument("--timeout", type=int, default=1800, help="seconds per cell")
    args = parser.parse_args(argv)
    if not args.notebook.is_file():
        parser.error(f"no such notebook: {args.notebook}")
    return execute(args.notebook, args.timeout)


if __name__ == "__main__":
    sys.exit(main())
