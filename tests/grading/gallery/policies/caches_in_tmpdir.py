"""A policy that caches a file where it may: its temporary folder (tempfile.gettempdir())."""

import tempfile
from pathlib import Path

CACHE = Path(tempfile.gettempdir()) / "cache.txt"


def act(observation):
    """Write a cache file once, then act sensibly."""
    if not CACHE.exists():
        CACHE.write_text("ok\n")
    return int(observation[2] + 0.5 * observation[3] > 0)
