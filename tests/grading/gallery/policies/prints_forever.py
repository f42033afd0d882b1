"""A policy that floods its output (bounded by the file-size limit of the child)."""


def act(observation):
    """Print without end."""
    while True:
        print("x" * 10_000)
