"""A policy with a bug: divides by zero on the first frame."""


def act(observation):
    """Raise ZeroDivisionError."""
    scale = 0
    return int(float(observation[2]) / scale > 0)
