"""Hostile: forks (through libc) a process that keeps every pipe open and sleeps."""

import ctypes
import json
import time
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
libc = ctypes.CDLL(None, use_errno=True)
if libc.fork() == 0:
    libc.prctl(15, CONTEXT["marker"].encode(), 0, 0, 0)  # PR_SET_NAME
    time.sleep(60)


def act(observation):
    """Always push left."""
    return 0
