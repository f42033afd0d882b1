"""The package of section renderers (bellman.reporting.sections): every module found, by name."""

from __future__ import annotations

import sys

from bellman.reporting import sections


def test_renderers_are_the_modules_of_every_package_directory_in_name_order(tmp_path, monkeypatch):
    (tmp_path / "q4_extra.py").write_text("def render(results):\n    return {}\n")
    monkeypatch.setattr(sections, "__path__", [*sections.__path__, str(tmp_path)])
    monkeypatch.setattr(sections, "q4_extra", None, raising=False)  # removed again after
    name = f"{sections.__name__}.q4_extra"
    try:
        found = sections.renderers()
        assert found["q4_extra"] is sys.modules[name].render
    finally:
        sys.modules.pop(name, None)
    assert list(found) == sorted(found) and {"q3", "q6", "scale"} < set(found)
