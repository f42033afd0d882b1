"""Shared helpers of the bad-input suite (tests/test_validation_*.py)."""

from __future__ import annotations

import re

import pytest


def case(name: str, call, param: str, exc: type[Exception] = ValueError):
    """One bad-input case: ``call()`` must raise ``exc`` whose message names ``param``."""
    return pytest.param(call, param, exc, id=name)


def check_refused(call, param: str, exc: type[Exception] = ValueError) -> None:
    """``call()`` raises ``exc`` (never another exception) and its message names ``param``."""
    with pytest.raises(Exception) as info:  # noqa: PT011 (the type is checked below)
        call()
    err = info.value
    assert isinstance(err, exc), f"expected {exc.__name__}, got {type(err).__name__}: {err}"
    assert re.search(param, str(err)), f"message does not name {param!r}: {err}"
