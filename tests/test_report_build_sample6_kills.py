"""The report build: survivors of a sixth random mutation sample of ``bellman.reporting.build``.

``build_tex`` makes every missing folder above ``generated/`` (not only the last one), and
``section_renderers`` named with the default package's own name discovers the sections exactly
as the default does: same modules, same order, and the same refusal of a module without a
callable ``render``. Runs on the scratch ``build/`` of ``test_report_build_kills.py``; each test
calls the code itself.
"""

from __future__ import annotations

import importlib
import json
import sys

from bellman import paths
from bellman.reporting import build, sections
from helpers import raises_exactly
from test_report_build_kills import tree  # noqa: F401  (the fixture)


def test_build_tex_makes_every_missing_folder_above_generated(tree, monkeypatch):  # noqa: F811
    # generated/ relocated two levels below folders that do not exist yet: the build makes
    # them (mkdir with parents), then writes the section's file and the manifest naming it.
    out = tree / "out" / "tex" / "generated"
    monkeypatch.setattr(paths, "GENERATED", out)
    monkeypatch.setattr(build, "section_renderers", lambda package=None: {"s": _one})
    paths.RESULTS.write_text("{}")
    assert not (tree / "out").exists()
    assert build.build_tex() == [out / "s.tex"]
    assert (out / "s.tex").read_text(encoding="utf-8") == "one\n"
    assert json.loads((out / "manifest.json").read_text(encoding="utf-8")) == {"s.tex": "s"}
    # only generated/ itself is left in its new parent (the temporary folder was renamed)
    assert [p.name for p in (tree / "out" / "tex").iterdir()] == ["generated"]


def _one(results):
    return {"s.tex": "one\n"}


def _fresh(monkeypatch, names):
    for name in names:
        monkeypatch.delitem(sys.modules, f"bellman.reporting.sections.{name}", raising=False)


def test_section_renderers_by_the_default_name_is_the_default(tmp_path, monkeypatch):
    # The sections package's folder replaced by a scratch one: two sections in name order ...
    (tmp_path / "s6_b.py").write_text("def render(results):\n    return {'b.tex': 'B'}\n")
    (tmp_path / "s6_a.py").write_text("def render(results):\n    return {'a.tex': 'A'}\n")
    monkeypatch.setattr(sections, "__path__", [str(tmp_path)])
    names = ["s6_a", "s6_b", "s6_c"]
    _fresh(monkeypatch, names)
    found = build.section_renderers("bellman.reporting.sections")
    assert list(found) == ["s6_a", "s6_b"]
    assert found == build.section_renderers()
    assert found["s6_b"]({}) == {"b.tex": "B"}
    # ... and a module whose render is no function is refused by name (a TypeError from
    # sections.renderers), under the package's name as under the default.
    (tmp_path / "s6_c.py").write_text("render = 'not a function'\n")
    importlib.invalidate_caches()  # a new file in a folder already listed by the import system
    message = "bellman.reporting.sections.s6_c must define render(results) -> dict[str, str]"
    raises_exactly(message, build.section_renderers, "bellman.reporting.sections", exc=TypeError)
    raises_exactly(message, build.section_renderers, exc=TypeError)
    # without any render at all: the same refusal, not an AttributeError
    (tmp_path / "s6_c.py").write_text("X = 1\n")
    sys.modules.pop("bellman.reporting.sections.s6_c")
    importlib.invalidate_caches()
    raises_exactly(message, build.section_renderers, "bellman.reporting.sections", exc=TypeError)
    for name in names:
        sys.modules.pop(f"bellman.reporting.sections.{name}", None)
