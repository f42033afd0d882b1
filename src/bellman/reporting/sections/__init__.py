"""One renderer per report section: ``render(results) -> {filename: latex}``.

Every module in this package must define ``render(results: dict) -> dict[str, str]``; the
returned files are written under ``build/generated/`` and ``\\input`` by ``report/``.
Modules are discovered automatically, so adding a section needs no registry edit.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from typing import Any

Renderer = Callable[[dict[str, Any]], dict[str, str]]


def renderers() -> dict[str, Renderer]:
    """All section renderers of this package, by module name, in a stable order."""
    found: dict[str, Renderer] = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{__name__}.{info.name}")
        render = getattr(module, "render", None)
        if not callable(render):
            raise TypeError(f"{module.__name__} must define render(results) -> dict[str, str]")
        found[info.name] = render
    return found
