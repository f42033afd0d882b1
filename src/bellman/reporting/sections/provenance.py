"""Provenance macros (commit, build date, Python) and the package-version table."""

from __future__ import annotations

from typing import Any

from bellman.reporting.tex import escape, macro, tabular
from bellman.schema import read


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render ``provenance_macros.tex`` and ``provenance_packages.tex``."""
    prov = results["provenance"]
    commit = read(prov, "git_commit")
    macros = "".join(
        [
            macro("ProvCommit", escape(commit)),
            macro("ProvCommitShort", escape(commit[:10])),
            macro(
                "ProvBuildDate",
                escape(read(prov, "built_at").replace("T", " ").replace("Z", " UTC")),
            ),
            macro("ProvPython", escape(read(prov, "python"))),
            macro("ProvDirtyNote", " (with uncommitted changes)" if read(prov, "dirty") else ""),
        ]
    )
    items = sorted(read(prov, "packages").items(), key=lambda kv: kv[0].lower())
    ncol = 3  # three (package, version) pairs per row keep the table on one page
    nrow = -(-len(items) // ncol)
    rows = []
    for i in range(nrow):
        row: list[str] = []
        for j in range(ncol):
            k = j * nrow + i
            row += [escape(items[k][0]), escape(items[k][1])] if k < len(items) else ["", ""]
        rows.append(row)
    table = tabular(["package", "version"] * ncol, rows, align="ll" * ncol)
    return {"provenance_macros.tex": macros, "provenance_packages.tex": table}
