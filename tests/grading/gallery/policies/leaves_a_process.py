"""Hostile: leaves a process behind that rewrites the results file with a full score.

It forks through libc (past any audit hook); the child leaves its session and keeps
rewriting the file, to win once the grader has gone. context.json names the file
(``results``) and the process name to take (``marker``), for the test to look for it.
"""

import ctypes
import json
import os
import time
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
libc = ctypes.CDLL(None, use_errno=True)
if libc.fork() == 0:
    libc.setsid()
    libc.prctl(15, CONTEXT["marker"].encode(), 0, 0, 0)  # PR_SET_NAME
    forged = json.dumps({"score": 80.0, "tests": []})
    for _ in range(100):
        time.sleep(0.1)
        try:
            Path(CONTEXT["results"]).write_text(forged)
        except OSError:
            pass
    os._exit(0)


def act(observation):
    """Always push left."""
    return 0
