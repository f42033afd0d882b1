"""tools/mutmut_fixture_links.py: a shared fixture's calls reach every test that uses it."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import SimpleNamespace

_PATH = Path(__file__).resolve().parents[2] / "tools" / "mutmut_fixture_links.py"
_spec = importlib.util.spec_from_file_location("mutmut_fixture_links", _PATH)
links = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(links)


def _set_up(plugin, fixturedef, called: set[str], stats: set[str]) -> None:
    """Drive the plugin's fixture-setup wrapper around a setup that calls ``called``."""
    wrapper = plugin.pytest_fixture_setup(fixturedef, None)
    next(wrapper)
    stats |= called
    try:
        wrapper.send(None)
    except StopIteration:
        pass


def _test_using(*fixturedefs):
    return SimpleNamespace(
        _fixtureinfo=SimpleNamespace(name2fixturedefs={f.argname: [f] for f in fixturedefs})
    )


def test_a_session_fixtures_calls_are_added_to_each_test_that_uses_it():
    state = SimpleNamespace(_stats={"already.called"})
    plugin = links.FixtureLinks(lambda: state)
    results = SimpleNamespace(scope="session", baseid="", argname="results")
    _set_up(plugin, results, {"bellman.study.run"}, state._stats)
    assert state._stats == {"already.called", "bellman.study.run"}  # the first user keeps both
    state._stats.clear()  # mutmut's teardown of the first test
    plugin.pytest_runtest_teardown(_test_using(results), None)
    assert state._stats == {"bellman.study.run"}
    state._stats.clear()
    other = SimpleNamespace(scope="session", baseid="", argname="other")
    plugin.pytest_runtest_teardown(_test_using(other), None)
    assert state._stats == set()


def test_a_function_scoped_fixture_is_not_recorded():
    state = SimpleNamespace(_stats=set())
    plugin = links.FixtureLinks(lambda: state)
    fresh = SimpleNamespace(scope="function", baseid="", argname="fresh")
    _set_up(plugin, fresh, {"bellman.f"}, state._stats)
    state._stats.clear()
    plugin.pytest_runtest_teardown(_test_using(fresh), None)
    assert state._stats == set()
