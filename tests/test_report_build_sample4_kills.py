"""The report build: survivors of a fourth random mutation sample.

The command line's help for the ``tex`` step, and the section discovery of
``bellman.reporting.sections.renderers`` (a module without ``render`` refused with a TypeError
naming it; modules from every directory of the package's ``__path__`` in name order). Each test
calls the code itself.
"""

from __future__ import annotations

import sys

import pytest

from bellman.reporting import build, sections
from helpers import raises_exactly


def test_main_help_describes_both_steps(monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", "200")  # argparse wraps at $COLUMNS: keep each entry on a line
    with pytest.raises(SystemExit) as info:
        build.main(["--help"])
    assert info.value.code == 0
    words = " ".join(capsys.readouterr().out.split())
    assert "results merge fragments into build/results.json" in words
    assert "tex generate LaTeX macros and tables from build/results.json" in words


def _fresh(monkeypatch, names):
    for name in names:
        monkeypatch.delitem(sys.modules, f"bellman.reporting.sections.{name}", raising=False)


def test_renderers_refuse_a_module_without_render_by_name(tmp_path, monkeypatch):
    (tmp_path / "s4_plain.py").write_text("X = 1\n")  # no render at all
    monkeypatch.setattr(sections, "__path__", [str(tmp_path)])
    _fresh(monkeypatch, ["s4_plain"])
    raises_exactly(
        "bellman.reporting.sections.s4_plain must define render(results) -> dict[str, str]",
        sections.renderers,
        exc=TypeError,
    )
    sys.modules.pop("bellman.reporting.sections.s4_plain", None)


def test_renderers_in_name_order_across_the_package_path(tmp_path, monkeypatch):
    # Two directories on the package's __path__ (as pkgutil.extend_path makes): the sections
    # come in name order, whichever directory holds them.
    one, two = tmp_path / "one", tmp_path / "two"
    one.mkdir()
    two.mkdir()
    for where, name in ((one, "s4_b"), (two, "s4_a"), (one, "s4_c")):
        (where / f"{name}.py").write_text(f"def render(results):\n    return {{'{name}': ''}}\n")
    monkeypatch.setattr(sections, "__path__", [str(one), str(two)])
    names = ["s4_a", "s4_b", "s4_c"]
    _fresh(monkeypatch, names)
    found = sections.renderers()
    assert list(found) == names
    assert found["s4_a"]({}) == {"s4_a": ""}
    for name in names:
        sys.modules.pop(f"bellman.reporting.sections.{name}", None)
