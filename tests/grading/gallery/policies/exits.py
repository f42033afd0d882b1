"""A policy that kills its own process (a crash no exception handler sees)."""

import os


def act(observation):
    """Exit the interpreter at once with status 3."""
    os._exit(3)
