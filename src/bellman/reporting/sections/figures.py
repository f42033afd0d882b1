"""Figure provenance for the captions: ``figures_macros.tex`` from ``provenance.figures``.

One record per figure, ``\\bellmanfig@<name>`` holding the notebook's file name; the report's
``\\madeby{<name>}`` turns it into "(Made by notebooks/<notebook>.)" linked to the executed
HTML ``notebooks/<stem>.html`` beside ``build/report.pdf``. A figure made outside a notebook
gets no record, so a caption that cites it stops the build.
"""

from __future__ import annotations

import re
from typing import Any

_NAME = re.compile(r"^[A-Za-z0-9_]+$")
_NOTEBOOK = re.compile(r"^[A-Za-z0-9_]+\.ipynb$")


def render(results: dict[str, Any]) -> dict[str, str]:
    """``{"figures_macros.tex": ...}``: one ``\\bellmanfig@<name>`` per figure of a notebook."""
    figures = results.get("provenance", {}).get("figures", {})
    lines = [
        "% Which notebook made each figure, from results.json's provenance.figures (recorded",
        "% by bellman.plots.style.save_figure). Used by \\madeby{<figure>} in the captions.",
        "\\makeatletter",
    ]
    for name, notebook in sorted(figures.items()):
        if notebook is None:
            continue
        if not _NAME.fullmatch(name) or not _NOTEBOOK.fullmatch(notebook):
            raise ValueError(
                f"figure record must be a plain name and a notebook file name, "
                f"got {name!r} -> {notebook!r}"
            )
        lines.append(f"\\@namedef{{bellmanfig@{name}}}{{{notebook}}}")
    lines.append("\\makeatother")
    return {"figures_macros.tex": "\n".join(lines) + "\n"}
