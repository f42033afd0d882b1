"""The provenance section: the macros are the record, escaped; the table lists every package."""

from __future__ import annotations

import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from bellman.reporting.results import ResultsError, view
from bellman.reporting.sections import provenance

_RECORD = {
    "git_commit": "0123456789abcdef0123456789abcdef01234567",
    "dirty": False,
    "python": "3.11.7",
    "packages": {"numpy": "2.1.0", "my_pkg": "1.0"},
    "built_at": "2026-12-15T20:00:00Z",
}


def _macros(tex: str) -> dict[str, str]:
    return dict(re.findall(r"\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}\n", tex))


def _render(**changes):
    return provenance.render(view({"provenance": {**_RECORD, **changes}}, "r.json"))


@pytest.mark.parametrize("dirty", [False, True])
def test_the_macros_are_the_commit_date_python_and_cleanliness(dirty):
    tex = _render(dirty=dirty)["provenance_macros.tex"]
    assert re.sub(r"\\newcommand\{\\[A-Za-z]+\}\{.*\}\n", "", tex) == ""  # and nothing else
    m = _macros(tex)
    assert m["ProvCommit"] == _RECORD["git_commit"] and m["ProvCommitShort"] == "0123456789"
    assert m["ProvBuildDate"] == "2026-12-15 20:00:00 UTC" and m["ProvPython"] == "3.11.7"
    assert (m["ProvDirtyNote"] != "") == dirty


_names = st.text("abcXYZ_", min_size=1, max_size=6)


@given(st.dictionaries(_names, st.text("0123456789.", min_size=1, max_size=5), max_size=10))
def test_the_table_holds_every_package_once_sorted_down_the_columns(packages):
    table = _render(packages=packages)["provenance_packages.tex"]
    rows = [ln[: -len(" \\\\")].split(" & ") for ln in table.splitlines()[4:-2]]
    assert all(len(r) == 6 for r in rows)
    by_column = [(r[2 * j], r[2 * j + 1]) for j in range(3) for r in rows if r[2 * j]]
    unescaped = [(k.replace("\\_", "_"), v) for k, v in by_column]
    assert unescaped == sorted(packages.items(), key=lambda kv: kv[0].lower())


def test_a_dirty_flag_that_is_not_a_bool_is_refused_by_key():
    with pytest.raises(ResultsError, match=r"r\.json: key 'provenance\.dirty' must be a boolean"):
        _render(dirty="no")
