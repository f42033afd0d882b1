"""Where the project root is found (``bellman.paths._find_root``), on trees made in tmp_path.

The module computes ``ROOT`` once at import, so these tests call the finder itself, pointing
the module's ``__file__`` into a hand-made tree.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bellman import paths


def _tree(root: Path, *, pyproject: bool = True, package: bool = True) -> Path:
    """``root/src/bellman/paths.py``, with ``root/pyproject.toml`` and the package as asked."""
    (root / "src").mkdir(parents=True)
    if package:
        (root / "src" / "bellman").mkdir()
    if pyproject:
        (root / "pyproject.toml").write_text("[project]\n", encoding="utf-8")
    return root / "src" / "bellman" / "paths.py"


def test_report_root_from_bellman_root_is_resolved(monkeypatch, tmp_path):
    (tmp_path / "b").mkdir()
    monkeypatch.setenv("BELLMAN_ROOT", str(tmp_path / "a" / ".." / "b"))
    assert paths._find_root() == (tmp_path / "b").resolve()


def test_report_root_is_the_nearest_parent_with_pyproject_and_the_package(monkeypatch, tmp_path):
    monkeypatch.delenv("BELLMAN_ROOT", raising=False)
    outer = tmp_path / "outer"
    inner = outer / "src" / "bellman" / "inner"  # nested: inner's own tree comes first
    _tree(outer)
    monkeypatch.setattr(paths, "__file__", str(_tree(inner)))
    assert paths._find_root() == inner.resolve()
    # an empty BELLMAN_ROOT is no override
    monkeypatch.setenv("BELLMAN_ROOT", "")
    assert paths._find_root() == inner.resolve()


def _marks(root: Path, *, pyproject: bool, package: bool) -> Path:
    """``root/src/other/paths.py``, and ``root/pyproject.toml``, ``root/src/bellman`` as asked."""
    (root / "src" / "other").mkdir(parents=True)
    if package:
        (root / "src" / "bellman").mkdir()
    if pyproject:
        (root / "pyproject.toml").write_text("[project]\n", encoding="utf-8")
    return root / "src" / "other" / "paths.py"


@pytest.mark.parametrize(
    ("pyproject", "package"),
    [(False, True), (True, False)],
    ids=["no-pyproject", "no-src-bellman"],
)
def test_report_root_needs_both_pyproject_and_src_bellman(
    monkeypatch, tmp_path, pyproject, package
):
    monkeypatch.delenv("BELLMAN_ROOT", raising=False)
    outer = tmp_path / "outer"
    _tree(outer)
    # the inner folder has only one of the two marks: the search goes on up to the outer one
    inner = outer / "src" / "bellman" / "inner"
    here = _marks(inner, pyproject=pyproject, package=package)
    monkeypatch.setattr(paths, "__file__", str(here))
    assert paths._find_root() == outer.resolve()
    # a pyproject.toml that is a folder is no mark either
    if not pyproject:
        (inner / "pyproject.toml").mkdir()
        assert paths._find_root() == outer.resolve()


def test_report_root_not_found_names_where_it_looked_and_what_to_do(monkeypatch, tmp_path):
    monkeypatch.delenv("BELLMAN_ROOT", raising=False)
    here = tmp_path / "lone" / "paths.py"
    monkeypatch.setattr(paths, "__file__", str(here))
    with pytest.raises(RuntimeError) as info:
        paths._find_root()
    assert str(info.value) == (
        f"cannot find the project root above {here.resolve()}; install the package in editable "
        "mode (pip install -e .) or set BELLMAN_ROOT"
    )
