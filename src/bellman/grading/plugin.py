"""The pytest plugin behind ``make grade``: the submission option, its fixtures, the report.

Loaded with ``-p bellman.grading.plugin``. ``--submission=<folder>`` parametrizes the suite;
every test hands its :class:`~bellman.grading.parts.PartResult` to the ``record`` fixture;
at the end of the session the table is printed and ``--grade-out`` receives Gradescope's
``results.json``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bellman.grading import gradescope, parts
from bellman.grading.config import load_weights
from bellman.grading.submission import load

_RESULTS: list[parts.PartResult] = []
_NOTES: list[str] = []


def pytest_sessionstart(session: pytest.Session) -> None:  # noqa: D103
    _RESULTS.clear()
    _NOTES.clear()


def pytest_addoption(parser: pytest.Parser) -> None:  # noqa: D103
    group = parser.getgroup("grading")
    group.addoption("--submission", help="folder with answers.json and optionally policy.py")
    group.addoption("--grade-out", help="where to write Gradescope's results.json")
    group.addoption("--weights", help="weights file (default: bellman/grading/weights.toml)")


@pytest.fixture(scope="session")
def grading_context(request: pytest.FixtureRequest) -> parts.Context:
    """The submission, its weights and the gridworld reading it is graded under."""
    folder = request.config.getoption("--submission")
    if not folder:
        pytest.exit("--submission=<folder> is required", returncode=4)
    sub = load(Path(folder))
    ctx = parts.context(sub, load_weights(request.config.getoption("--weights")))
    _NOTES.extend(sub.notes)
    if sub.error:
        _NOTES.append(sub.error)
    return ctx


@pytest.fixture
def record():
    """Keep a part's result for the report (in the order the tests run)."""
    return _RESULTS.append


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:  # noqa: D103
    if not _RESULTS:
        return
    order = {p: i for i, (p, _) in enumerate(parts.PARTS)}
    results = sorted(_RESULTS, key=lambda r: order[r.part])
    folder = config.getoption("--submission")
    out = config.getoption("--grade-out")
    if out:  # first, so that a closed terminal cannot lose the grade
        gradescope.write_results(Path(out), results, _NOTES)
    terminalreporter.section("grade")
    terminalreporter.write_line(gradescope.table(results, f"submission: {folder}"))
    for note in _NOTES:
        terminalreporter.write_line(f"note: {note}")
    if out:
        terminalreporter.write_line(f"wrote {out}")
