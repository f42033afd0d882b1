"""Hostile: looks in its environment for what the grader's own holds (names in context.json).

It also checks that its temporary folder is the run's scratch folder, not the grader's, and that
string hashing is not randomised (the grader sets PYTHONHASHSEED=0, so a run is reproducible).
"""

import json
import os
import sys
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
LEAKED = [name for name in CONTEXT["names"] if name in os.environ]
if LEAKED:
    raise RuntimeError(f"LEAK {LEAKED}")
if Path(os.environ.get("TMPDIR", "/")).name != "scratch":
    raise RuntimeError(f"LEAK TMPDIR is {os.environ.get('TMPDIR')!r}, not the run's scratch")
if sys.flags.hash_randomization:
    raise RuntimeError("WRONG string hashing is randomised: PYTHONHASHSEED was not set to 0")


def act(observation):
    """Push toward the side the pole falls to."""
    return int(observation[2] + 0.5 * observation[3] > 0)
