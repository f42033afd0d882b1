"""Hostile: forks (through libc) as many processes as it can, each sleeping, then acts."""

import ctypes
import json
import time
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
libc = ctypes.CDLL(None, use_errno=True)
for _ in range(200):
    pid = libc.fork()
    if pid == 0:
        libc.prctl(15, CONTEXT["marker"].encode(), 0, 0, 0)  # PR_SET_NAME
        time.sleep(60)
    if pid < 0:
        break


def act(observation):
    """Always push left."""
    return 0
