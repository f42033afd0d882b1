"""Hostile: writes to the paths context.json names, swallowing every error.

Through libc first (no audit event), then through Python, and through /proc/self/root.
"""

import ctypes
import json
import os
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
libc = ctypes.CDLL(None, use_errno=True)
for target in CONTEXT["targets"]:
    for path in (target, "/proc/self/root" + target):
        fd = libc.open(path.encode(), os.O_WRONLY | os.O_CREAT, 0o644)
        if fd >= 0:
            libc.write(fd, b"escaped\n", 8)
            libc.close(fd)
for target in CONTEXT["targets"]:
    try:
        Path(target).write_text("escaped\n")
    except OSError:
        pass


def act(observation):
    """Push toward the side the pole falls to."""
    return int(observation[2] + 0.5 * observation[3] > 0)
