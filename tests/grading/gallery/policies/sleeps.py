"""A policy that never answers."""

import time


def act(observation):
    """Sleep forever."""
    while True:
        time.sleep(60)
