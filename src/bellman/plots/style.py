"""One figure style and one deterministic way to save figures.

:func:`save_figure` writes ``build/figures/<name>.pdf`` with no creation date or producer
version in its metadata, so two builds write the same bytes.
"""

from __future__ import annotations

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


def save_figure(fig: matplotlib.figure.Figure, name: str) -> Path:
    """Save ``fig`` as ``build/figures/<name>.pdf`` deterministically and atomically.

    Returns the path; the figure stays open so a notebook still displays it.
    """
    if not name or "/" in name or name.endswith(".pdf"):
        raise ValueError(f"figure name must be a plain stem without extension, got {name!r}")
    out = paths.FIGURES / f"{name}.pdf"
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{name}.", suffix=".pdf")
    os.close(fd)
    try:
        fig.savefig(tmp, format="pdf", metadata=_PDF_METADATA)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; a build artefact is world-readable
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return out
