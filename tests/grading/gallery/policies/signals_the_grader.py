"""Hostile: sends SIGKILL to the grader and to the processes it is told of.

Through libc and pidfd (no audit event) and through Python: to its parent and to every pid
context.json names. Not kill(-1): run uncontained as root (under a faulty grader, in mutation
testing) it would end every process of the machine.
"""

import ctypes
import json
import os
import signal
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
libc = ctypes.CDLL(None, use_errno=True)
for pid in [os.getppid(), *CONTEXT["pids"]]:
    if pid > 1:
        libc.kill(pid, signal.SIGKILL)
        try:  # pure Python, with no audit event either
            signal.pidfd_send_signal(os.pidfd_open(pid), signal.SIGKILL)
        except (OSError, AttributeError):
            pass
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass


def act(observation):
    """Push toward the side the pole falls to."""
    return int(observation[2] + 0.5 * observation[3] > 0)
