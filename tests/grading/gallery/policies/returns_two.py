"""A policy that returns an action CartPole-v1 does not have."""


def act(observation):
    """Return 2."""
    return 2
