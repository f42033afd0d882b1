"""The provenance renderer on a hand-made record: the macros are the record, escaped."""

from __future__ import annotations

import pytest

from bellman.reporting.results import ResultsError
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


def test_provenance_render_package_table_in_full():
    """Five packages, three pairs per row: two rows, filled down the columns.

    Sorted case-insensitively: ``a_b`` < ``AZ`` < ``m`` < ``Numpy`` < ``zlib`` ('_' sorts
    before 'z', though after 'Z'). With nrow = ceil(5 / 3) = 2, column j of row i holds item
    2 j + i: row 0 has items 0, 2, 4; row 1 has items 1, 3 and an empty pair.
    """
    record = _record(dirty=False)
    record["provenance"]["packages"] = {
        "zlib": "1.3",
        "Numpy": "2.1",
        "m": "0.1",
        "AZ": "9",
        "a_b": "1_0",
    }
    table = provenance.render(record)["provenance_packages.tex"]
    assert table == (
        "\\begin{tabular}{llllll}\n\\toprule\n"
        "package & version & package & version & package & version \\\\\n\\midrule\n"
        "a\\_b & 1\\_0 & m & 0.1 & zlib & 1.3 \\\\\n"
        "AZ & 9 & Numpy & 2.1 &  &  \\\\\n"
        "\\bottomrule\n\\end{tabular}\n"
    )


def test_provenance_render_refuses_a_dirty_flag_that_is_not_a_bool():
    record = _record(dirty=False)
    record["provenance"]["dirty"] = "no"
    with pytest.raises(ResultsError, match="provenance.dirty"):
        provenance.render(record)
