"""Which notebook made each figure: the records :func:`bellman.plots.style.save_figure` writes.

:func:`figure_records` reads ``build/figures/<name>.json`` into ``{name: notebook}``; the
results merge stores it as ``provenance.figures`` in ``results.json``, and the ``figures``
section renderer turns it into one LaTeX record per figure, from which each caption's
``\\madeby{<name>}`` says "Made by notebooks/<notebook>" with a link to the executed HTML.
"""

from __future__ import annotations

import json
from pathlib import Path

from bellman import paths


def figure_records(directory: Path | None = None) -> dict[str, str | None]:
    """``{figure name: notebook file name}`` for every figure saved under ``directory``.

    ``directory`` defaults to ``build/figures``. A figure saved outside a notebook maps to
    ``None``; a PDF without a record is an error (it was not saved by ``save_figure``).
    """
    directory = paths.FIGURES if directory is None else Path(directory)
    records: dict[str, str | None] = {}
    if not directory.is_dir():
        return records
    for pdf in sorted(directory.glob("*.pdf")):
        record = pdf.with_suffix(".json")
        if not record.is_file():
            raise ValueError(
                f"figure {pdf.name} has no record {record.name} of the notebook that made it: "
                "save figures with bellman.plots.style.save_figure"
            )
        data = json.loads(record.read_text(encoding="utf-8"))
        if data.get("figure") != pdf.stem:
            raise ValueError(f"{record} names figure {data.get('figure')!r}, not {pdf.stem!r}")
        records[pdf.stem] = data.get("notebook")
    return records
