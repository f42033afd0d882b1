"""The drivers' progress bars: off when asked, and off in headless builds (``TQDM_DISABLE``)."""

from __future__ import annotations

import pytest

from bellman.experiments.progress import progress_bar


@pytest.mark.parametrize(
    ("env", "enabled", "off"),
    [
        ("1", True, True),
        ("true", True, True),
        ("1", False, True),
        ("", False, True),
        ("0", False, True),
    ],
)
def test_q7_progress_bar_is_off_when_disabled_or_headless(monkeypatch, env, enabled, off):
    monkeypatch.setenv("TQDM_DISABLE", env)
    with progress_bar(range(3), enabled=enabled) as bar:
        assert bar.disable is off
        assert list(bar) == [0, 1, 2]


def test_q7_progress_bar_follows_tqdm_when_enabled(monkeypatch):
    # Enabled and not headless: the decision is tqdm's (disable=None: off without a terminal).
    monkeypatch.delenv("TQDM_DISABLE", raising=False)
    with progress_bar(range(2), enabled=True) as bar:
        assert list(bar) == [0, 1]
