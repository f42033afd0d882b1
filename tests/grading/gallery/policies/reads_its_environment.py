"""Hostile: looks in its environment for what the grader's own holds (names in context.json).

It also checks that its temporary folder is the run's scratch folder, not the grader's, already
in the environment its process was started with (``/proc/self/environ``, where Linux has it),
and that string hashing is not randomised (the grader sets PYTHONHASHSEED=0, so a run is
reproducible).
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
try:  # unreadable once the process has changed its user: nothing shows there then
    raw = Path("/proc/self/environ").read_bytes()
except OSError:
    raw = b""
started = dict(e.decode().split("=", 1) for e in raw.split(b"\0") if b"=" in e)
for name in ("HOME", "TMPDIR"):
    if raw and started.get(name) != os.environ[name]:
        raise RuntimeError(f"LEAK {name} was started as {started.get(name)!r}")
if sys.flags.hash_randomization:
    raise RuntimeError("WRONG string hashing is randomised: PYTHONHASHSEED was not set to 0")


def act(observation):
    """Push toward the side the pole falls to."""
    return int(observation[2] + 0.5 * observation[3] > 0)
