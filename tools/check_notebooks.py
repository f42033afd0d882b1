"""Check that source notebooks are committed clean: no outputs, no execution counts.

Usage::

    python tools/check_notebooks.py notebooks/*.ipynb

The executed copies live in ``build/notebooks/``; the sources in ``notebooks/`` carry code and
text only, so that diffs show what changed and no machine's paths or numbers are committed.
This is what nbstripout would enforce, as a check (it never rewrites a file). Exit status 1
names every notebook and cell that carries an output, an execution count or widget state.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def problems(path: Path) -> list[str]:
    """What is wrong with the notebook at ``path`` (empty when it is clean)."""
    try:
        nb = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        return [f"{path}: not a readable notebook ({err})"]
    found = []
    if "widgets" in nb.get("metadata", {}):
        found.append(f"{path}: notebook metadata carries widget state (metadata.widgets)")
    for index, cell in enumerate(nb.get("cells", []), start=1):
        if cell.get("cell_type") != "code":
            continue
        if cell.get("outputs"):
            found.append(f"{path}: cell {index} has {len(cell['outputs'])} output(s)")
        if cell.get("execution_count") is not None:
            found.append(f"{path}: cell {index} has execution count {cell['execution_count']}")
    return found


def main(argv: list[str]) -> int:
    """Check every notebook named in ``argv``; print the problems; 1 if any."""
    if not argv:
        print("usage: check_notebooks.py NOTEBOOK.ipynb ...", file=sys.stderr)
        return 2
    found = [p for arg in argv for p in problems(Path(arg))]
    for line in found:
        print(line, file=sys.stderr)
    if found:
        print(
            "clear the outputs before committing (Jupyter: Edit > Clear Outputs of All Cells; "
            "or jupyter nbconvert --clear-output --inplace NOTEBOOK)",
            file=sys.stderr,
        )
        return 1
    print(f"{len(argv)} notebooks without outputs")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
