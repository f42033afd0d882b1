"""Where the project's files live: the one module that knows the layout.

Nothing else in the project builds a path relative to the working directory. The root is
the folder holding ``pyproject.toml`` above this package (the package is installed in
editable mode from ``src/``); ``BELLMAN_ROOT`` overrides it.
"""

from __future__ import annotations

import os
from pathlib import Path


def find_root(here: Path | None = None) -> Path:
    """The project root: ``BELLMAN_ROOT`` if set, else the nearest folder above ``here``.

    ``here`` defaults to this module's file; the root holds ``pyproject.toml`` (a file) and
    ``src/bellman`` (a folder).
    """
    env = os.environ.get("BELLMAN_ROOT")
    if env:
        return Path(env).resolve()
    here = Path(__file__ if here is None else here).resolve()
    for parent in here.parents:
        if (parent / "pyproject.toml").is_file() and (parent / "src" / "bellman").is_dir():
            return parent
    raise RuntimeError(
        f"cannot find the project root above {here}; install the package in editable mode "
        "(pip install -e .) or set BELLMAN_ROOT"
    )


ROOT: Path = find_root()
BUILD: Path = ROOT / "build"
FRAGMENTS: Path = BUILD / "fragments"  # one JSON per notebook, merged into results.json
FIGURES: Path = BUILD / "figures"  # PDF figures included by the report
GENERATED: Path = BUILD / "generated"  # LaTeX macros and tables generated from results.json
RESULTS: Path = BUILD / "results.json"
NOTEBOOKS: Path = ROOT / "notebooks"
REPORT: Path = ROOT / "report"
