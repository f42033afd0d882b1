"""Gradescope's zip: its layout, its bytes, its dependencies, and a rehearsal end to end."""

from __future__ import annotations

import json
import os
import re
import shlex
import stat
import subprocess
import sys
import tomllib
import zipfile
from importlib import metadata

import pytest
from packaging.requirements import Requirement

from bellman.grading.autograder import build, runtime_requirements
from bellman.grading.config import PUBLIC_SEED_BASE, WEIGHTS
from bellman.paths import ROOT


@pytest.fixture(scope="module")
def checkout():
    """The project's checkout: the nearest folder up from the package's root with the lock.

    The package's root itself, except under mutation testing, whose copy has no lock.
    """
    return next(p for p in (ROOT, *ROOT.parents) if (p / "requirements.lock").is_file())


@pytest.fixture(scope="module")
def course_weights(tmp_path_factory):
    path = tmp_path_factory.mktemp("course") / "weights.toml"
    path.write_text(
        WEIGHTS.read_text().replace(f"seed_base = {PUBLIC_SEED_BASE:_}", "seed_base = 4242")
    )
    return path


@pytest.fixture(scope="module")
def zipped(tmp_path_factory, course_weights, checkout):
    out = tmp_path_factory.mktemp("zip") / "build" / "grade" / "autograder.zip"  # folders made
    return build(out, course_weights, root=checkout)


def test_the_zip_has_gradescopes_two_scripts_at_its_root_and_the_course_weights(
    zipped, course_weights
):
    with zipfile.ZipFile(zipped) as z:
        names = z.namelist()
        assert names[:2] == ["run_autograder", "setup.sh"]
        for script in names[:2]:
            mode = z.getinfo(script).external_attr >> 16
            assert mode & stat.S_IXUSR and z.read(script).startswith(b"#!/usr/bin/env bash")
        weights = z.read("bellman/src/bellman/grading/weights.toml")
        assert weights == course_weights.read_bytes()
        assert "bellman/src/bellman/grading/policy_runner.py" in names
        for name in ("pyproject.toml", "LICENSE", "requirements.lock"):
            shipped = "requirements-grading.txt" if name == "requirements.lock" else name
            assert f"bellman/{shipped}" in names
        assert not [
            n
            for n in names
            if "__pycache__" in n or n.startswith(("bellman/tests", "bellman/build"))
        ]
        assert b'/venv/bin/python" -m bellman.grading grade' in z.read("run_autograder")


def test_the_lock_is_followed_by_its_via_lines_with_names_normalised():
    lock = (
        "Alpha_Pkg==1.0 \\\n    --hash=sha256:aa\n    # via bellman (pyproject.toml)\n"
        "beta==2.0 ; sys_platform == 'linux' \\\n    --hash=sha256:bb\n    # via\n"
        "    #   alpha-pkg\n    #   pytest\n"
        "Dev_Tool==0.1 \\\n    --hash=sha256:ee\n    # via pytest\n"
        "gamma.lib==3.0 \\\n    --hash=sha256:cc\n    # via beta\n"
        "pytest==8.0 \\\n    --hash=sha256:dd\n    # via bellman (pyproject.toml)\n"
    )
    text = runtime_requirements(lock, ["alpha.pkg>=1"])
    assert text.splitlines() == [
        "Alpha_Pkg==1.0 \\",
        "    --hash=sha256:aa",
        "beta==2.0 ; sys_platform == 'linux' \\",
        "    --hash=sha256:bb",
        "gamma.lib==3.0 \\",
        "    --hash=sha256:cc",
    ]


def test_the_zip_is_the_same_bytes_every_time(zipped, course_weights, checkout, tmp_path):
    again = build(tmp_path / "again.zip", course_weights, root=checkout)
    assert again.read_bytes() == zipped.read_bytes()


def test_the_published_seeds_are_refused(tmp_path, checkout):
    with pytest.raises(ValueError, match="seed_base is the published"):
        build(tmp_path / "a.zip", root=checkout)
    assert build(tmp_path / "a.zip", public_seeds=True, root=checkout).is_file()


def test_the_zip_installs_the_runtime_dependencies_and_nothing_of_development(checkout):
    """The runtime dependencies' closure (by this venv's metadata), none of development's."""
    project = tomllib.loads((checkout / "pyproject.toml").read_text())["project"]
    lock = (checkout / "requirements.lock").read_text()
    text = runtime_requirements(lock, project["dependencies"])
    listed = {re.sub(r"[-_.]+", "-", m).lower() for m in re.findall(r"^([\w.-]+)==", text, re.M)}
    assert all(line.startswith("    --hash=sha256:") or "==" in line for line in text.splitlines())
    needed, todo = set(), [Requirement(r) for r in project["dependencies"]]
    while todo:
        req = todo.pop()
        name = re.sub(r"[-_.]+", "-", req.name).lower()
        if name in needed or (req.marker and not req.marker.evaluate({"extra": ""})):
            continue
        needed.add(name)
        todo += [Requirement(r) for r in metadata.requires(req.name) or []]
    assert needed <= listed
    assert not {"pytest", "hypothesis", "jupyterlab", "mutmut", "ruff"} & listed


@pytest.mark.slow
def test_a_rehearsal_in_a_simulated_gradescope_root_grades_end_to_end(zipped, tmp_path, answers):
    """The zip unpacked where Gradescope puts it, run as Gradescope runs it.

    Its venv stands for setup.sh's: this one, with pytest and hypothesis unimportable.
    """
    root = tmp_path / "autograder"
    with zipfile.ZipFile(zipped) as z:
        z.extractall(root / "source")
    python = root / "source" / "venv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    blocker = (
        "import runpy, sys\n"
        "for m in ('pytest', '_pytest', 'hypothesis'):\n    sys.modules[m] = None\n"
        "sys.argv = sys.argv[2:]\n"
        "runpy.run_module(sys.argv[0], run_name='__main__', alter_sys=True)\n"
    )
    python.write_text(f'#!/bin/sh\nexec {sys.executable} -c {shlex.quote(blocker)} "$@"\n')
    python.chmod(0o755)
    submission = root / "submission"
    submission.mkdir()
    (submission / "answers.json").write_text(json.dumps(answers))
    (submission / "policy.py").write_text("def act(o):\n    return int(o[2] + 0.5 * o[3] > 0)\n")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "BELLMAN"))}
    proc = subprocess.run(
        ["bash", str(root / "source" / "run_autograder")],
        env=env | {"AUTOGRADER_ROOT": str(root)},
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads((root / "results" / "results.json").read_text())
    assert data["score"] == 70, data  # every answer but the random walks', and the agent
    assert "staff: policy.py ran as" in proc.stdout  # the containment, for the staff only
    assert "ran as" not in json.dumps(data)
    cartpole = next(t for t in data["tests"] if t["name"].startswith("Q7 CartPole"))
    assert cartpole["score"] == 20 and "(shortest 500" in cartpole["output"]
