"""The template's stub left as it is: always push left (about 9 frames)."""


def act(observation):
    """Always 0."""
    return 0
