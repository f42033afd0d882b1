"""Q7: when the drivers' progress bars draw, seen on the text a bar writes to its stream.

:func:`bellman.experiments.progress.progress_bar` is tqdm's bar, off unless ``enabled`` and
``TQDM_DISABLE`` is unset (or one of ``""``, ``"0"``, ``"false"``, ``"False"``); when it is
on, the decision is tqdm's own (a bar draws on a terminal, not on a plain file). The tests
watch what is written: a stream that claims to be a terminal receives the bar's text exactly
when the bar is on (mutation testing found that checking ``bar.disable`` under pytest's
captured, non-terminal stderr cannot tell "off" from "tqdm's decision").
"""

from __future__ import annotations

import io

import pytest

from bellman.experiments.progress import progress_bar


class _Terminal(io.StringIO):
    """A text stream that says it is a terminal, so tqdm draws on it when allowed to."""

    def isatty(self) -> bool:
        return True


def _drawn(monkeypatch, env: str | None, enabled: bool, stream: io.StringIO) -> str:
    if env is None:
        monkeypatch.delenv("TQDM_DISABLE", raising=False)
    else:
        monkeypatch.setenv("TQDM_DISABLE", env)
    with progress_bar(range(3), enabled=enabled, file=stream, desc="sweep") as bar:
        assert list(bar) == [0, 1, 2]
    return stream.getvalue()


@pytest.mark.parametrize("env", [None, "", "0", "false", "False"])
def test_q7_progress_bar_draws_when_enabled_and_not_headless(monkeypatch, env):
    text = _drawn(monkeypatch, env, True, _Terminal())
    # The keyword arguments reach tqdm: the description and the count are on the bar.
    assert "sweep" in text and "3/3" in text


@pytest.mark.parametrize("env", ["1", "true", "True", "yes"])
def test_q7_progress_bar_is_silent_when_headless(monkeypatch, env):
    assert _drawn(monkeypatch, env, True, _Terminal()) == ""


@pytest.mark.parametrize("env", [None, "0"])
def test_q7_progress_bar_is_silent_when_not_enabled(monkeypatch, env):
    assert _drawn(monkeypatch, env, False, _Terminal()) == ""


def test_q7_progress_bar_leaves_the_decision_to_tqdm_when_enabled(monkeypatch):
    # Enabled and not headless, tqdm decides, and it does not draw on a stream that is not a
    # terminal (a forced "on" would draw here).
    assert _drawn(monkeypatch, None, True, io.StringIO()) == ""


def test_q7_progress_bar_without_an_iterable_counts_updates(monkeypatch):
    monkeypatch.delenv("TQDM_DISABLE", raising=False)
    stream = _Terminal()
    with progress_bar(enabled=True, total=2, file=stream) as bar:
        bar.update(2)
    assert "2/2" in stream.getvalue()
