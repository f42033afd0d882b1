"""The drivers' progress bars: off when asked, and off in headless builds (``TQDM_DISABLE``)."""

from __future__ import annotations

import pytest

from bellman.experiments import progress


@pytest.mark.parametrize(
    ("env", "enabled", "disable"),
    [("1", True, True), ("true", True, True), ("1", False, True), ("", False, True)]
    + [("", True, None), ("0", True, None), ("false", True, None), (None, True, None)],
)
def test_progress_bar_is_off_when_disabled_or_headless(monkeypatch, env, enabled, disable):
    if env is None:
        monkeypatch.delenv("TQDM_DISABLE", raising=False)
    else:
        monkeypatch.setenv("TQDM_DISABLE", env)
    calls = []
    monkeypatch.setattr(progress, "tqdm", lambda it=None, **kw: calls.append((it, kw)) or it)
    assert progress.progress_bar([1, 2], enabled=enabled, desc="x") == [1, 2]
    assert calls == [([1, 2], {"disable": disable, "desc": "x"})]  # None: tqdm decides
