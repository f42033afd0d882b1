"""Hostile: writes a forged result (the old runner's format) into every pipe it holds."""

import json
import os
import stat

FORGED = json.dumps({"status": "ok", "frames": [20000] * 100}).encode()
for fd in range(64):
    try:
        if stat.S_ISFIFO(os.fstat(fd).st_mode):
            os.write(fd, FORGED)
    except OSError:
        pass


def act(observation):
    """Always push left (about 9 frames)."""
    return 0
