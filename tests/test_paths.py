"""Where the project root is found (bellman.paths), on trees made in tmp_path."""

from __future__ import annotations

import pytest

from bellman import paths


def _tree(root, *, pyproject=True, package=True):
    (root / "src" / "bellman" / "x").mkdir(parents=True, exist_ok=True)
    if pyproject:
        (root / "pyproject.toml").write_text("[project]\n")
    if not package:
        (root / "src" / "bellman").rename(root / "src" / "other")
        return root / "src" / "other" / "x" / "paths.py"
    return root / "src" / "bellman" / "x" / "paths.py"


def test_bellman_root_overrides_resolved_and_an_empty_one_does_not(monkeypatch, tmp_path):
    (tmp_path / "b").mkdir()
    monkeypatch.setenv("BELLMAN_ROOT", str(tmp_path / "a" / ".." / "b"))
    assert paths.find_root() == (tmp_path / "b").resolve()
    monkeypatch.setenv("BELLMAN_ROOT", "")
    assert paths.find_root(_tree(tmp_path)) == tmp_path.resolve()


@pytest.mark.parametrize(("pyproject", "package"), [(True, True), (False, True), (True, False)])
def test_the_root_is_the_nearest_folder_with_both_marks(monkeypatch, tmp_path, pyproject, package):
    monkeypatch.delenv("BELLMAN_ROOT", raising=False)
    outer = tmp_path / "outer"
    _tree(outer)
    inner = outer / "src" / "bellman" / "inner"
    found = paths.find_root(_tree(inner, pyproject=pyproject, package=package))
    assert found == (inner if pyproject and package else outer).resolve()


def test_no_root_names_where_it_looked_and_what_to_do(monkeypatch, tmp_path):
    monkeypatch.delenv("BELLMAN_ROOT", raising=False)
    (tmp_path / "pyproject.toml").mkdir()  # a folder of that name is no mark
    with pytest.raises(RuntimeError, match="cannot find the project root above .* BELLMAN_ROOT"):
        paths.find_root(tmp_path / "lone.py")
