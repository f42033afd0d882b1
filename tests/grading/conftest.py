"""Shared fixtures of the grading tests: the weights, the gallery, running a policy.

The gallery (``gallery/build.py``, test data with a command line of its own) is loaded here
by path; test modules reach it through the fixtures below and ``gallery_name`` (every
gallery submission's name, as a parameter).
"""

from __future__ import annotations

import importlib.util
import os
import secrets
import sys
from pathlib import Path

import pytest

from bellman.grading import containment
from bellman.grading.config import load_weights
from bellman.grading.sandbox import RunLimits, run_policy

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("grading_gallery", HERE / "gallery" / "build.py")
gallery_module = importlib.util.module_from_spec(_spec)
sys.modules["grading_gallery"] = gallery_module
_spec.loader.exec_module(gallery_module)


def pytest_generate_tests(metafunc):  # noqa: D103
    if "gallery_name" in metafunc.fixturenames:
        slow = set(gallery_module.SLOW_NAMES)
        names = [
            pytest.param(n, marks=pytest.mark.slow) if n in slow else n
            for n in gallery_module.NAMES
        ]
        metafunc.parametrize("gallery_name", names)


@pytest.fixture(scope="session")
def weights():
    return load_weights()


@pytest.fixture(scope="session")
def gallery():
    """The gallery module: ``entries()``, ``write()``, ``answers_in()``, ``drivers()``..."""
    return gallery_module


@pytest.fixture(scope="session")
def entries():
    """Every gallery submission (without the random-walk ones), by name."""
    return {e.name: e for e in gallery_module.entries()}


@pytest.fixture(scope="session")
def answers():
    """Our answers, as plain JSON data (without the random-walk curves)."""
    return gallery_module.answers_in()


@pytest.fixture(scope="session")
def level():
    """The containment level this machine gives a student's process."""
    return containment.choose()[0]


@pytest.fixture
def namespaces(level):
    """Skip unless the student's process runs in namespaces here (root or user namespaces)."""
    if level not in ("namespaces", "user-namespaces"):
        pytest.skip(f"the operating system contains the policy only as {level!r} here")
    return level


@pytest.fixture
def policy_folder(tmp_path):
    """``make(policy, context=None)``: a folder with ``policies/<policy>`` as policy.py."""

    def make(policy: str, context: dict | None = None) -> Path:
        entry = gallery_module.Entry(policy.removesuffix(".py"), None, policy)
        return gallery_module.write(entry, tmp_path / "submission", context)

    return make


@pytest.fixture
def run():
    """``run(folder, episodes=3, **limits)``: :func:`run_policy` on a few seeds, quickly."""

    def go(folder: Path, episodes: int = 3, **limits):
        settings = dict(time_seconds=20, call_seconds=1, memory_mb=2048) | limits
        return run_policy(folder, list(range(episodes)), RunLimits(**settings))

    return go


@pytest.fixture
def marker():
    """A fresh process name (at most 15 characters, Linux's limit) for a hostile process."""
    return "bg-" + secrets.token_hex(5)


@pytest.fixture
def alive():
    """``alive(name)``: the pids of live processes named ``name`` (Linux ``/proc``)."""

    def find(name: str) -> list[int]:
        out = []
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                comm = Path(f"/proc/{pid}/comm").read_text().strip()
                state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
            except OSError:
                continue
            if comm == name and state not in "ZX":
                out.append(int(pid))
        return out

    return find
