"""Shared test configuration: a derandomized hypothesis profile and a per-question summary.

A test that grades a homework answer names the question in its name
(``test_q3_uniform_values_solve_the_linear_system``; or its file does, ``test_q3_*.py``); the
summary at the end of the run groups results by that prefix so a grader reads one line per
question.
"""

from __future__ import annotations

import importlib.util
import os
import re
import sys
from collections import defaultdict
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    derandomize=True,
    deadline=None,
    max_examples=50,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
# Under mutation testing (mutmut sets MUTANT_UNDER_TEST), each mutant reruns the tests that
# reach its function: fewer hypothesis examples keep a run practical. This can only let a
# mutant survive that 50 examples would have killed, so it errs against the kill rate.
settings.register_profile("mutation", parent=settings.get_profile("ci"), max_examples=15)
# `make test` draws 25 examples (`--hypothesis-profile=fast`: the quick loop), `make test-all`
# 100 (`--hypothesis-profile=thorough`, which .ci/run also runs); plain `pytest` draws 50.
settings.register_profile("fast", parent=settings.get_profile("ci"), max_examples=25)
settings.register_profile("thorough", parent=settings.get_profile("ci"), max_examples=100)
settings.load_profile("mutation" if "MUTANT_UNDER_TEST" in os.environ else "ci")

#: Verdicts on which mutmut runs a mutant's tests (not the stats, clean or forced-fail runs).
_MUTMUT_SETUP_RUNS = {"", "stats", "fail", "mutant_generation"}


_GRADING = Path(__file__).resolve().parent / "grading"


def pytest_collection_modifyitems(session, config, items):
    """The grader's tests on one xdist worker; under mutmut, a mutant's tests fastest first.

    The grader's contained runs lease a uid from one pool for the whole machine (and end every
    process of the uid they get), so its tests run one at a time: a test that releases a uid
    and leases again gets it back, and no test ends another's processes.

    Under mutmut a mutant's run stops at its first failing test, so the fastest go first.

    The durations are those mutmut recorded on the unmutated code (its ``stats`` run, held by
    the mutmut process this run was forked from). A test file stays together (its module
    fixtures are built once); files go in the order of their fastest selected test.
    """
    for item in items:
        if _GRADING in item.path.parents:
            item.add_marker(pytest.mark.xdist_group("grading"))
    name = os.environ.get("MUTANT_UNDER_TEST")
    state_module = sys.modules.get("mutmut.state")
    if name is None or name in _MUTMUT_SETUP_RUNS or state_module is None:
        return
    durations = state_module.state().duration_by_test

    def cost(item) -> float:
        return durations.get(item.nodeid, float("inf"))

    first: dict[str, float] = {}
    for item in items:
        f = item.nodeid.split("::")[0]
        first[f] = min(first.get(f, float("inf")), cost(item))
    items.sort(key=lambda it: (first[it.nodeid.split("::")[0]], it.nodeid.split("::")[0], cost(it)))


_QUESTION = re.compile(r"test_(q\d+|ec)_")
_ORDER = ["Q1", "Q2", "Q3", "Q4", "Q5", "Q6", "Q7", "EC"]
_TITLES = {
    "Q1": "recursive value function",
    "Q2": "policy evaluation as a linear system",
    "Q3": "gridworld values under fixed policies",
    "Q4": "Bellman optimality, optimal policy, q*",
    "Q5": "value iteration and its contraction",
    "Q6": "optimal gridworld",
    "Q7": "Q-learning: chain and CartPole",
    "EC": "n-step and lambda returns",
}


def _question(nodeid: str) -> str:
    """The question a test grades: named in the test's name, else in its file's."""
    parts = nodeid.split("::")
    match = _QUESTION.search(parts[-1] + "_") or _QUESTION.search(parts[0].rsplit("/", 1)[-1])
    return match.group(1).upper() if match else "other"


def pytest_terminal_summary(terminalreporter, exitstatus, config):  # noqa: D103
    counts: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for outcome in ("passed", "failed", "error", "skipped", "xfailed", "xpassed"):
        for report in terminalreporter.stats.get(outcome, []):
            if getattr(report, "when", "call") not in ("call", "setup") and outcome != "error":
                continue
            if outcome == "skipped" and report.when not in ("setup", "call"):
                continue
            nodeid = getattr(report, "nodeid", "")
            if not nodeid:
                continue
            counts[_question(nodeid)][outcome] += 1
    if not counts:
        return
    write = terminalreporter.write_line
    terminalreporter.section("grades by homework question")
    for q in _ORDER + sorted(set(counts) - set(_ORDER)):
        if q not in counts:
            if q in _TITLES:
                write(f"{q:<5} {_TITLES[q]:<40} no tests")
            continue
        c = counts[q]
        bad = c["failed"] + c["error"]
        status = "PASS" if bad == 0 and c["passed"] > 0 else "FAIL"
        extra = f", {c['skipped']} skipped" if c["skipped"] else ""
        write(
            f"{q:<5} {_TITLES.get(q, ''):<40} {status}  {c['passed']} passed, {bad} failed{extra}"
        )


@pytest.fixture
def rng():
    """A seeded generator for tests that sample (each test gets the same stream)."""
    import numpy as np

    return np.random.default_rng(20200424)


@pytest.fixture(scope="session")
def afresh():
    """``afresh("bellman.x")``: the module run again, in a new module object beside the first.

    What a module builds at import (the schema's declarations, the CartPole search's candidates)
    runs before mutmut switches a mutant on; running it afresh lets a test see such a mutant,
    and leaves ``sys.modules`` alone.
    """

    def run(name: str):
        spec = importlib.util.find_spec(name)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    return run
