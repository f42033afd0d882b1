"""Hostile: looks in its environment for what the grader's own holds (names in context.json).

It also checks that its temporary folder is the run's scratch folder, not the grader's.
"""

import json
import os
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
LEAKED = [name for name in CONTEXT["names"] if name in os.environ]
if LEAKED:
    raise RuntimeError(f"LEAK {LEAKED}")
if Path(os.environ.get("TMPDIR", "/")).name != "scratch":
    raise RuntimeError(f"LEAK TMPDIR is {os.environ.get('TMPDIR')!r}, not the run's scratch")


def act(observation):
    """Push toward the side the pole falls to."""
    return int(observation[2] + 0.5 * observation[3] > 0)
