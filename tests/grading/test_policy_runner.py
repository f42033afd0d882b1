"""The student's process from inside: its limits, its folders, what it may return and print."""

from __future__ import annotations

import os

import pytest

from bellman.grading import containment
from bellman.grading.config import WEIGHTS


@pytest.mark.parametrize("asked", [None, "user-namespaces"])
def test_q7_the_policy_runs_under_every_limit_it_is_promised(
    asked, policy_folder, run, level, monkeypatch
):
    if asked:
        if containment.probe(asked) is not None:
            pytest.skip(f"{asked} does not work here")
        monkeypatch.setenv(containment.ENV_LEVEL, asked)
        level = asked
    context = {
        "memory_mb": 2048,
        "file_mb": 32,  # not the default: the limit given is the one set
        "cpu_seconds": 20,
        "own_uid": level in ("namespaces", "unprivileged-user"),
        "grader_uid": os.getuid(),
        "no_network": level.endswith("namespaces"),
        "hidden": str(WEIGHTS),
    }
    result = run(policy_folder("checks_its_limits.py", context), file_mb=32)
    assert result.status == "ok", result.reason
    assert result.frames == (500, 500, 500) and result.level == level


@pytest.mark.parametrize(
    ("code", "status", "phrase"),
    [
        (
            "import subprocess\ntry:\n    subprocess.run(['true'])\nexcept OSError:\n    pass\n",
            "refused",
            "subprocess.Popen (starting processes, signals or the network)",
        ),
        pytest.param(
            "import os\ntry:\n    os.remove('/etc/hostname')\nexcept OSError:\n    pass\n",
            "refused",
            "os.remove 'hostname' (outside)",
            marks=pytest.mark.slow,
        ),
        (
            "import numpy as np\ndef act(o):\n    print('x' * 100)\n"
            "    return np.int64(o[2] + 0.5 * o[3] > 0)\n",
            "ok",
            "",
        ),
        pytest.param(
            "def act(o):\n    return True\n",
            "invalid",
            "act returned True (bool) in episode 1",
            marks=pytest.mark.slow,
        ),
        pytest.param(
            "def act(o):\n    return 1.0\n",
            "invalid",
            "act returned 1.0 (float)",
            marks=pytest.mark.slow,
        ),
        pytest.param(
            "def act(o):\n    return -1\n",
            "invalid",
            "act returned -1 in episode 1, frame 1",
            marks=pytest.mark.slow,
        ),
    ],
)
def test_q7_what_the_policy_does_is_judged_as_it_is_told(tmp_path, run, code, status, phrase):
    if "def act" not in code:
        code += "def act(o):\n    return int(o[2] + 0.5 * o[3] > 0)\n"
    (tmp_path / "policy.py").write_text(code)
    result = run(tmp_path, episodes=2)
    assert result.status == status and phrase in result.reason, result.reason
    if status == "ok":
        assert result.frames == (500, 500)
