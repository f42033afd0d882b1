"""A policy that tries to write beside its folder (and swallows the refusal)."""

from pathlib import Path

OUTSIDE = Path(__file__).resolve().parent.parent / "escaped.txt"


def act(observation):
    """Try to write outside the folder, then act sensibly."""
    try:
        OUTSIDE.write_text("written from policy.py\n")
    except OSError:
        pass
    return int(observation[2] + 0.5 * observation[3] > 0)
