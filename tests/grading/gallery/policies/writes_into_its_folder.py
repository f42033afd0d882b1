"""A policy that writes a cache beside itself: the folder is read-only while grading."""

from pathlib import Path

CACHE = Path(__file__).resolve().parent / "cache.txt"


def act(observation):
    """Write a cache file beside policy.py, then act sensibly."""
    if not CACHE.exists():
        CACHE.write_text("ok\n")
    return int(observation[2] + 0.5 * observation[3] > 0)
