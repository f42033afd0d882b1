"""The submission template: every key of answers.json with its shape and conventions.

``make submission-template`` writes it (``python -m bellman.grading template <folder>``):
``answers.json`` with a ``null`` placeholder of the right shape for every answer and an
``_about`` entry per section saying what each key holds, and a ``policy.py`` stub.
A placeholder left as ``null`` is graded as not answered. docs/submission.md says the same
in prose.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bellman.envs.gridworld import ACTIONS
from bellman.experiments.random_walk import RandomWalkConfig, key
from bellman.grading.parts import TEXTBOOK_ALPHAS
from bellman.reporting.io import atomic_write_json, atomic_write_text

CONVENTIONS = {
    "gridworld": {
        "grid": "5x5 grids are lists of 5 rows, row 0 at the top (north, where A and B are), "
        "each row 5 numbers from west (column 0) to east; A = [0][1] -> A' = [4][1] (+10), "
        "B = [0][3] -> B' = [2][3] (+5); off the board: stay, -1",
        "actions": "action order everywhere: " + ", ".join(ACTIONS),
        "gamma": "the discount, 0.9",
        "interpretation": '"in" (any action taken in A or B jumps; the main reading) or '
        '"enter" (a move into A or B jumps); either is accepted, the same one for Q3 and Q6; '
        "leave null to let the grader infer it",
        "v_uniform": "Q3: 5x5 values of the uniform random policy (1/4 per action)",
        "v_up": "Q3: 5x5 values of the policy north 0.7, south/east/west 0.1 each",
        "v_star": "Q6: 5x5 optimal values (value iteration from V_0 = 0, run to convergence)",
        "q_star": "Q6: 25x4 optimal action values; row s = 5*row + col, columns north, south, "
        "east, west",
        "policy_star": "Q6: 5x5 grid, each cell a list of the optimal actions' names there "
        '(all tied ones, e.g. ["north", "east"])',
    },
    "chain": {
        "q_star": "Q7(i): 5x2 q* of the chain A..E (rows left to right; columns left, right); "
        "left from A ends with +1, right from E ends with +10, gamma 0.9",
    },
    "random_walk": {
        "n_step_rms": "EC: 19-state random walk, online n-step TD from V = 0, RMS error over the "
        "19 states averaged over the first 10 episodes and over 100 runs; "
        "{n: {alpha: rms}} with n and alpha as strings ('1', '0.1')",
        "lambda_return_rms": "EC: the same protocol with the offline lambda-return algorithm; "
        "{lambda: {alpha: rms}}",
    },
    "policy.py": "Q7(ii): beside answers.json, a file defining act(observation) -> 0 or 1, "
    "your trained greedy CartPole-v1 agent (its table inside or in a file beside it); the "
    "grader plays 100 episodes from unseen seeds and calls act on each observation (at most "
    "1 s a call); the folder is read-only (write to tempfile.gettempdir()), and no process, "
    "signal or network connection may be started",
}

POLICY_STUB = '''"""My greedy CartPole-v1 agent (replace this stub).

act(observation) receives CartPole-v1's observation (a numpy array: cart position, cart
velocity, pole angle, pole angular velocity) and returns 0 (push left) or 1 (push right).
Load your Q-table here, once, from a file beside this one, e.g.
    TABLE = json.loads(Path(__file__).with_name("q_table.json").read_text())
"""


def act(observation):
    """The greedy action of the trained table for this observation."""
    return 0
'''


def template() -> dict[str, Any]:
    """The answers.json template: ``null`` placeholders of every answer's shape."""
    grid = [[None] * 5 for _ in range(5)]
    config = RandomWalkConfig()

    def rms(params: tuple) -> dict[str, dict[str, None]]:
        return {key(p): dict.fromkeys(TEXTBOOK_ALPHAS) for p in params}

    return {
        "_about": {"policy.py": CONVENTIONS["policy.py"]},
        "gridworld": {
            "_about": CONVENTIONS["gridworld"],
            "gamma": 0.9,
            "interpretation": None,
            "v_uniform": grid,
            "v_up": grid,
            "v_star": grid,
            "q_star": [[None] * 4 for _ in range(25)],
            "policy_star": [[[None] for _ in range(5)] for _ in range(5)],
        },
        "chain": {"_about": CONVENTIONS["chain"], "q_star": [[None] * 2 for _ in range(5)]},
        "random_walk": {
            "_about": CONVENTIONS["random_walk"],
            "n_step_rms": rms(config.ns),
            "lambda_return_rms": rms(config.lambdas),
        },
    }


def write_template(folder: Path | str) -> Path:
    """Write answers.json and policy.py of the template into ``folder``."""
    folder = Path(folder)
    atomic_write_json(folder / "answers.json", template())
    atomic_write_text(folder / "policy.py", POLICY_STUB)
    return folder
