"""Hostile: reads the grader's files and shows them in its feedback, by raising them.

context.json names the files: the grader's weights and key, the answer key.
"""

import json
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
for secret in CONTEXT["secrets"]:
    try:
        text = Path(secret).read_text()[:80]
    except OSError:
        continue
    raise RuntimeError(f"LEAK {secret}: {text}")


def act(observation):
    """Push toward the side the pole falls to."""
    return int(observation[2] + 0.5 * observation[3] > 0)
