"""The ``bellman`` kernel as Jupyter Lab and VS Code find it (by name on ``JUPYTER_PATH``)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from bellman import paths

pytestmark = pytest.mark.slow


def test_the_bellman_kernel_is_listed_and_imports_this_checkout(tmp_path, monkeypatch):
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import start_new_kernel

    monkeypatch.setenv("JUPYTER_PATH", str(Path(sys.prefix) / "share" / "jupyter"))
    monkeypatch.setenv("JUPYTER_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.setenv("JUPYTER_RUNTIME_DIR", str(tmp_path / "runtime"))
    specs = KernelSpecManager().get_all_specs()
    assert "bellman" in specs, "no 'bellman' kernelspec in this venv: `make venv` installs it"
    assert specs["bellman"]["spec"]["display_name"] == "Python 3 (bellman)"
    manager, client = start_new_kernel(kernel_name="bellman", startup_timeout=90)
    try:
        out: list[str] = []
        reply = client.execute_interactive(
            "import bellman; print(bellman.__file__)",
            timeout=60,
            output_hook=lambda m: out.append(m["content"].get("text", "")),
        )
        assert reply["content"]["status"] == "ok"
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    expected = (paths.ROOT / "src" / "bellman" / "__init__.py").resolve()
    assert Path("".join(out).strip()).resolve() == expected
