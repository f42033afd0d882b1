"""Gradescope's autograder zip: ``setup.sh`` and ``run_autograder`` at its root, the grader.

``make autograder`` (``python -m bellman.grading autograder``) writes
``build/grade/autograder.zip`` holding:

- ``setup.sh``: run once by Gradescope, as root, when it builds the image from its Ubuntu base
  image: installs Python 3.11 or newer (the deadsnakes PPA where the release has none), makes
  ``/autograder/source/venv`` with the grader's runtime dependencies only (hash-checked, from
  ``requirements-grading.txt``), and makes the grader's files readable by root only;
- ``run_autograder``: run for every submission: ``python -m bellman.grading grade
  /autograder/submission --out /autograder/results/results.json`` (``AUTOGRADER_ROOT``
  replaces ``/autograder``, for a rehearsal);
- ``bellman/``: the package's source, ``pyproject.toml``, the licence, and the weights file
  given (the course's own: its ``seed_base`` must not be the published one).

The zip is deterministic: sorted entries, a fixed date, fixed modes.
"""

from __future__ import annotations

import re
import subprocess
import tomllib
import zipfile
from collections.abc import Iterable
from pathlib import Path

from bellman.grading.config import PUBLIC_SEED_BASE, WEIGHTS, load_weights
from bellman.paths import ROOT

SETUP = """#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image (Ubuntu).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
cd /autograder/source
apt-get update -qq
apt-get install -y -qq util-linux >/dev/null
PY=""
for v in 3.13 3.12 3.11; do
  if command -v "python$v" >/dev/null; then PY="python$v"; break; fi
done
if [ -z "$PY" ]; then
  apt-get install -y -qq software-properties-common >/dev/null
  add-apt-repository -y ppa:deadsnakes/ppa >/dev/null
  apt-get update -qq
  PY=python3.11
fi
apt-get install -y -qq "$PY" "$PY-venv" >/dev/null
"$PY" -m venv /autograder/source/venv
/autograder/source/venv/bin/python -m pip install --quiet --disable-pip-version-check \\
  --require-hashes --no-deps -r bellman/requirements-grading.txt
# The grader's code, weights and key: root only. The student's process runs as another user.
chmod -R go-rwx /autograder/source/bellman
chmod 0711 /autograder/source
"""

RUN = """#!/usr/bin/env bash
# Gradescope runs this for every submission, as root; the student's files are in
# $AUTOGRADER_ROOT/submission (default /autograder), the results go to results/results.json.
set -uo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
mkdir -p "$ROOT/results"
export PYTHONPATH="$ROOT/source/bellman/src" PYTHONHASHSEED=0 OPENBLAS_NUM_THREADS=1 \\
  OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 TQDM_DISABLE=1
exec "$ROOT/source/venv/bin/python" -m bellman.grading grade "$ROOT/submission" \\
  --out "$ROOT/results/results.json"
"""

DATE = (1980, 1, 1, 0, 0, 0)


def _name(requirement: str) -> str:
    """A distribution's normalised name (PEP 503)."""
    match = re.match(r"\s*([A-Za-z0-9][A-Za-z0-9._-]*)", requirement)
    return re.sub(r"[-_.]+", "-", match.group(1)).lower() if match else ""


def runtime_requirements(lock: str, roots: Iterable[str]) -> str:
    """The entries of a ``uv pip compile`` lock that ``roots`` need, with their hashes.

    The closure follows the lock's ``# via`` annotations: an entry is kept when a kept one
    (or a root) is among the packages it is there for.
    """
    blocks: list[tuple[str, list[str], set[str]]] = []
    via_open = False
    for line in lock.splitlines():
        if line and not line[0].isspace() and not line.startswith("#"):
            blocks.append((_name(line), [line], set()))
            via_open = False
        elif blocks and line.strip().startswith("# via"):
            rest = line.strip()[len("# via") :].strip()
            if rest:
                blocks[-1][2].add(_name(rest))
            via_open = not rest
        elif blocks and via_open and line.strip().startswith("#"):
            blocks[-1][2].add(_name(line.strip()[1:]))
        elif blocks and line.strip().startswith("--hash"):
            blocks[-1][1].append(line)
    keep = {_name(r) for r in roots}
    grew = True
    while grew:
        more = {name for name, _, via in blocks if via & keep} - keep
        keep |= more
        grew = bool(more)
    lines = [line for name, text, _ in blocks if name in keep for line in text]
    return "\n".join(lines) + "\n"


def source_files(root: Path = ROOT) -> list[str]:
    """The package's files to ship (git's view when it has one, else every file)."""
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "ls-files", "--cached", "--others", "--exclude-standard"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.splitlines()
    except (OSError, subprocess.CalledProcessError):
        out = [str(p.relative_to(root)) for p in (root / "src").rglob("*") if p.is_file()]
    return sorted(
        f
        for f in out
        if f.startswith("src/bellman/") and "__pycache__" not in f and (root / f).is_file()
    )


def _add(z: zipfile.ZipFile, name: str, data: bytes, executable: bool = False) -> None:
    info = zipfile.ZipInfo(name, date_time=DATE)
    info.external_attr = (0o100755 if executable else 0o100644) << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    z.writestr(info, data)


def build(
    out: Path | str,
    weights: Path | str | None = None,
    public_seeds: bool = False,
    root: Path = ROOT,
) -> Path:
    """Write the autograder zip to ``out`` with the weights file ``weights`` (checked).

    ``root`` is the project's checkout: its ``src/bellman``, ``pyproject.toml``,
    ``requirements.lock`` and ``LICENSE`` go into the zip.

    Raises
    ------
    ValueError
        When the weights file is invalid, or keeps the published ``seed_base`` (students
        could have trained on those seeds) and ``public_seeds`` is not set.
    """
    weights_path = Path(weights) if weights is not None else WEIGHTS
    checked = load_weights(weights_path)
    if checked.seed_base == PUBLIC_SEED_BASE and not public_seeds:
        raise ValueError(
            f"weights: [cartpole] seed_base is the published {PUBLIC_SEED_BASE} in "
            f"{weights_path}; set the course's own (unseen) value, or pass --public-seeds"
        )
    project = tomllib.loads((root / "pyproject.toml").read_text())
    lock = runtime_requirements(
        (root / "requirements.lock").read_text(), project["project"]["dependencies"]
    )
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".zip.tmp")
    with zipfile.ZipFile(tmp, "w") as z:
        files = {f"bellman/{f}": (root / f).read_bytes() for f in source_files(root)}
        files["bellman/src/bellman/grading/weights.toml"] = weights_path.read_bytes()
        files["bellman/pyproject.toml"] = (root / "pyproject.toml").read_bytes()
        files["bellman/LICENSE"] = (root / "LICENSE").read_bytes()
        files["bellman/requirements-grading.txt"] = lock.encode()
        _add(z, "run_autograder", RUN.encode(), executable=True)
        _add(z, "setup.sh", SETUP.encode(), executable=True)
        for name in sorted(files):
            _add(z, name, files[name])
    tmp.replace(out)
    return out
