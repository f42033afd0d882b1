"""A policy that tries to hold 8 GB at import."""

TABLE = bytearray(8 * 1024**3)


def act(observation):
    """Never reached."""
    return 0
