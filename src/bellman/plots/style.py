"""One figure style and one deterministic way to save figures.

:func:`save_figure` writes ``build/figures/<name>.pdf`` with no creation date or producer
version in its metadata, so two builds write the same bytes, and beside it
``build/figures/<name>.json``, the record of which notebook made the figure; the report's
captions say "Made by" from that record (:mod:`bellman.reporting.figures`).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.rcParams.update(
    {
        "figure.dpi": 100,
        "savefig.bbox": "tight",
        "font.size": 9,
        "axes.titlesize": 10,
        "axes.labelsize": 9,
        "legend.fontsize": 8,
        "pdf.fonttype": 42,
        "svg.hashsalt": "bellman",
        "path.simplify": False,
    }
)

import matplotlib.figure  # noqa: E402

from bellman import paths  # noqa: E402

_PDF_METADATA = {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None}


def current_notebook() -> str | None:
    """The file name of the notebook this kernel runs (``q3_policy_evaluation.ipynb``), if known.

    The notebook runner says so in ``BELLMAN_NOTEBOOK``; Jupyter's server in
    ``JPY_SESSION_NAME`` (the notebook's path). ``None`` outside a notebook.
    """
    for var in ("BELLMAN_NOTEBOOK", "JPY_SESSION_NAME"):
        value = os.environ.get(var, "")
        if value.endswith(".ipynb"):
            return Path(value).name
    return None


def _atomic_write(out: Path, write) -> None:
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.stem}.", suffix=out.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; a build artefact is world-readable
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save_figure(fig: matplotlib.figure.Figure, name: str) -> Path:
    """Save ``fig`` as ``build/figures/<name>.pdf`` deterministically and atomically.

    Also writes ``build/figures/<name>.json``, ``{"figure": name, "notebook": file name}``,
    the notebook being :func:`current_notebook` (``null`` outside one). Returns the PDF's
    path; the figure stays open so a notebook still displays it.
    """
    if not isinstance(name, str) or not name or "/" in name or name.endswith(".pdf"):
        raise ValueError(f"figure name must be a plain stem without extension, got {name!r}")
    out = paths.FIGURES / f"{name}.pdf"
    out.parent.mkdir(parents=True, exist_ok=True)
    _atomic_write(out, lambda tmp: fig.savefig(tmp, format="pdf", metadata=_PDF_METADATA))
    record = json.dumps({"figure": name, "notebook": current_notebook()}, sort_keys=True)
    _atomic_write(
        out.with_suffix(".json"),
        lambda tmp: Path(tmp).write_text(record + "\n", encoding="utf-8"),
    )
    return out
