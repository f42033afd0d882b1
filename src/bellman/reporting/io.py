"""Atomic, deterministic file output shared by every artefact writer."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


def to_jsonable(obj: Any) -> Any:
    """Convert numpy arrays and scalars (recursively) to plain JSON types, full-precision floats."""
    if isinstance(obj, dict):
        out = {}
        for k, v in obj.items():
            if not isinstance(k, str | int | float) or isinstance(k, bool):
                raise ValueError(f"JSON keys must be strings or numbers, got {k!r}")
            if str(k) in out:
                raise ValueError(f"two keys are both written {str(k)!r} in JSON")
            out[str(k)] = to_jsonable(v)
        return out
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        obj = float(obj)  # and checked as a Python float below
    if isinstance(obj, float) and not np.isfinite(obj):
        raise ValueError(f"refusing to write a non-finite float ({obj}) to JSON")
    if obj is not None and not isinstance(obj, str | int | float):
        raise ValueError(f"cannot write {type(obj).__name__} {obj!r:.60} to JSON")
    return obj


def atomic_write_text(path: Path, text: str) -> bool:
    """Write ``text`` to ``path`` through a temporary file and a rename.

    A crash or interruption leaves either the old file or the new one, never half of one.
    The file is rewritten only when its content changes, so ``make`` sees no change where
    there is none. Returns whether the file was (re)written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return False
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; a build artefact is world-readable
        os.replace(tmp, path)
        return True
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def dumps_json(data: Any) -> str:
    """Serialize to JSON deterministically (sorted keys, two-space indent, trailing newline)."""
    return json.dumps(to_jsonable(data), indent=2, sort_keys=True, allow_nan=False) + "\n"


def atomic_write_json(path: Path, data: Any) -> bool:
    """Write ``data`` as deterministic JSON, atomically; return whether the file changed."""
    return atomic_write_text(path, dumps_json(data))
