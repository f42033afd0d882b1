"""Link what a shared fixture runs to every test that uses it, in mutmut's stats run.

mutmut 3 tests a mutant with the tests its stats run saw reach the mutated function: it records
the functions called between one test's teardown and the next, so a function called only while
a session- or module-scoped fixture is built is linked to the first test that used the fixture,
and not to the tests that check what the fixture computed. Those tests are then never run on
the function's mutants, which survive for want of the test that would kill them.

:func:`install` (called by ``tools/mutation_run.py`` before it starts mutmut) adds a pytest
plugin to that stats run: it records the functions called while each wider-scoped fixture is set
up, and adds them to each test that uses the fixture, so that test is linked too. It changes
which tests a mutant is run against, never how a verdict is read: a mutant is killed only by a
test that fails on it.
"""

from __future__ import annotations

from typing import Any

import pytest


class FixtureLinks:
    """The pytest plugin: functions called per wider-scoped fixture, added to its users' tests."""

    def __init__(self, state: Any) -> None:
        self._state = state
        self._calls: dict[tuple[str, str], set[str]] = {}

    @pytest.hookimpl(hookwrapper=True)
    def pytest_fixture_setup(self, fixturedef: Any, request: Any):  # noqa: ANN201
        """Record the functions called while a wider-scoped fixture is built."""
        if fixturedef.scope == "function":
            yield
            return
        stats = self._state()._stats
        outer = set(stats)
        stats.clear()
        try:
            yield
        finally:
            self._calls.setdefault((fixturedef.baseid, fixturedef.argname), set()).update(stats)
            stats |= outer

    @pytest.hookimpl(tryfirst=True)
    def pytest_runtest_teardown(self, item: Any, nextitem: Any) -> None:
        """Before mutmut links a test's calls, add those of the shared fixtures it uses."""
        stats = self._state()._stats
        for defs in item._fixtureinfo.name2fixturedefs.values():
            for fixturedef in defs:
                stats |= self._calls.get((fixturedef.baseid, fixturedef.argname), set())


def install() -> None:
    """Make mutmut's pytest stats run also load :class:`FixtureLinks`."""
    from mutmut.runners.harness import PytestRunner
    from mutmut.state import state

    execute = PytestRunner.execute_pytest

    def execute_pytest(self: Any, params: list[str], **kwargs: Any) -> int:
        plugins = list(kwargs.pop("plugins", []))
        if any(type(p).__name__ == "StatsCollector" for p in plugins):
            plugins.append(FixtureLinks(state))
        return execute(self, params, plugins=plugins, **kwargs)

    PytestRunner.execute_pytest = execute_pytest
