"""Fragments written by notebooks, merged into the answer key ``build/results.json``.

Each notebook saves one fragment, ``build/fragments/<notebook>.json``, whose top-level keys
are the answer key's sections (``gridworld``, ``chain``, ``cartpole``, ``random_walk``).
:func:`merge_fragments` deep-merges them; two fragments that set the same leaf is an error,
so no notebook can silently overwrite another's answer.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from bellman import paths
from bellman.reporting.io import atomic_write_json, to_jsonable


def save_fragment(name: str, data: Mapping[str, Any]) -> Path:
    """Save a notebook's results as ``build/fragments/<name>.json`` (atomically).

    Parameters
    ----------
    name
        The notebook's file stem, e.g. ``"q3_policy_evaluation"``.
    data
        Nested mapping; numpy arrays and scalars are converted to lists and floats.

    Returns
    -------
    Path
        The file written.
    """
    if not name or "/" in name or name.startswith("."):
        raise ValueError(f"fragment name must be a plain file stem, got {name!r}")
    if not isinstance(data, Mapping):
        raise ValueError(f"fragment data must be a mapping, got {type(data).__name__}")
    path = paths.FRAGMENTS / f"{name}.json"
    atomic_write_json(path, data)
    return path


def load_fragment(name: str) -> dict[str, Any]:
    """Load a fragment previously saved by :func:`save_fragment`."""
    path = paths.FRAGMENTS / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"no fragment {path}: run the notebook {name}.ipynb first")
    return json.loads(path.read_text(encoding="utf-8"))


def _merge_into(target: dict[str, Any], source: Mapping[str, Any], origin: str, where: str) -> None:
    for key, value in source.items():
        here = f"{where}.{key}" if where else key
        if key in target:
            if isinstance(target[key], dict) and isinstance(value, Mapping):
                _merge_into(target[key], value, origin, here)
                continue
            raise ValueError(f"key {here!r} is set by two fragments (the second is {origin})")
        target[key] = to_jsonable(value)


def merge_fragments(files: Iterable[Path], provenance: Mapping[str, Any]) -> dict[str, Any]:
    """Deep-merge fragment files and add the ``provenance`` record."""
    merged: dict[str, Any] = {}
    for file in sorted(Path(f) for f in files):
        data = json.loads(Path(file).read_text(encoding="utf-8"))
        _merge_into(merged, data, str(file), "")
    if "provenance" in merged:
        raise ValueError("fragments must not set 'provenance'; it is added by the merge")
    merged["provenance"] = dict(provenance)
    return merged
