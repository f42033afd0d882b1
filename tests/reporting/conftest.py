"""Fixtures of the reporting layer: a scratch project whose build/ lives in tmp_path."""

from __future__ import annotations

import pytest

from bellman import paths
from bellman.reporting.results import RUN_TOKEN_ENV


@pytest.fixture
def project(tmp_path, monkeypatch):
    """A project root in tmp_path: every ``bellman.paths`` location points below it."""
    root = tmp_path / "project"
    layout = {
        "ROOT": "",
        "BUILD": "build",
        "FRAGMENTS": "build/fragments",
        "FIGURES": "build/figures",
        "GENERATED": "build/generated",
        "RESULTS": "build/results.json",
        "NOTEBOOKS": "notebooks",
        "REPORT": "report",
    }
    for name, sub in layout.items():
        monkeypatch.setattr(paths, name, root / sub if sub else root)
    for sub in ("build/notebooks", "build/fragments", "notebooks", "report"):
        (root / sub).mkdir(parents=True)
    monkeypatch.delenv(RUN_TOKEN_ENV, raising=False)
    return root
