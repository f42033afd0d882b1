"""The provenance renderer on a hand-made record: the macros are the record, escaped."""

from __future__ import annotations

from bellman.reporting.sections import provenance
from helpers import parse_macros


def _record(dirty: bool) -> dict:
    return {
        "provenance": {
            "git_commit": "0123456789abcdef0123456789abcdef01234567",
            "dirty": dirty,
            "python": "3.11.7",
            "packages": {"numpy": "2.1.0", "scipy": "1.14.1", "my_pkg": "1.0"},
            "built_at": "2026-12-15T20:00:00Z",
        }
    }


def test_provenance_render_macros_by_hand():
    out = provenance.render(_record(dirty=False))
    m = parse_macros(out["provenance_macros.tex"])
    assert m["ProvCommit"] == "0123456789abcdef0123456789abcdef01234567"
    assert m["ProvCommitShort"] == "0123456789"
    assert m["ProvBuildDate"] == "2026-12-15 20:00:00 UTC"
    assert m["ProvPython"] == "3.11.7"
    assert m["ProvDirtyNote"] == ""
    table = out["provenance_packages.tex"]
    # Three (package, version) pairs per row, sorted case-insensitively, underscores escaped.
    assert "my\\_pkg & 1.0 & numpy & 2.1.0 & scipy & 1.14.1 \\\\" in table


def test_provenance_render_says_when_the_tree_was_dirty():
    m = parse_macros(provenance.render(_record(dirty=True))["provenance_macros.tex"])
    assert m["ProvDirtyNote"] == " (with uncommitted changes)"
