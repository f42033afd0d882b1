"""Our own answers as a submission: answers.json from the package's studies, policy.py exported.

:func:`write_ours` writes the folder ``make test`` grades (it must score full marks) and
``make grade SUBMISSION=build/grade/ours`` shows. The answers come from the same experiment
drivers the notebooks run (:mod:`bellman.experiments`), not from the grading key; the CartPole
agent is trained with :func:`bellman.experiments.cartpole.train` for one seed and exported as
a ``policy.py`` that reads its table from ``policy_table.json`` beside it.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from bellman.envs.cartpole import CartPoleDiscretizer
from bellman.envs.chain import chain_mdp
from bellman.experiments import cartpole, optimal_gridworld, policy_evaluation, random_walk
from bellman.planning import value_iteration
from bellman.reporting.io import atomic_write_json, atomic_write_text

#: The training seed of the exported agent (the grader's seeds lie far from it).
POLICY_SEED = 0


def our_answers(rms: bool = True) -> dict[str, Any]:
    """The answer-key entries a submission holds, computed by the experiment drivers."""
    q3 = policy_evaluation.run()
    q6 = optimal_gridworld.run().fragment()
    chain = value_iteration(chain_mdp(5, 1.0, 10.0, 0.9), tol=1e-12)
    out: dict[str, Any] = {
        "gridworld": {
            "gamma": q3["gamma"],
            "interpretation": "in",
            "v_uniform": q3["v_uniform"],
            "v_up": q3["v_up"],
            "v_star": q6["v_star"],
            "q_star": q6["q_star"],
            "policy_star": q6["policy_star"],
        },
        "chain": {"q_star": chain.q[:5]},
    }
    if rms:
        walk = random_walk.run().to_dict()
        out["random_walk"] = {k: walk[k] for k in ("n_step_rms", "lambda_return_rms")}
    return out


POLICY_TEMPLATE = '''"""A greedy CartPole-v1 agent (tabular Q-learning) exported by bellman.grading.

The discretizer's interior bin edges and the Q-table are in policy_table.json beside this
file; the state is the row-major index of the bin of each binned variable, and the action
the greedy one (ties to action 0), as in bellman.experiments.cartpole.evaluate.
"""

import bisect
import json
from pathlib import Path

_TABLE = json.loads(Path(__file__).with_name("policy_table.json").read_text())
_PLAN = [(p["variable"], p["edges"], p["stride"]) for p in _TABLE["plan"]]
_Q = _TABLE["q"]


def act(observation):
    """0 (push left) or 1 (push right) for a CartPole-v1 observation."""
    state = 0
    for i, edges, stride in _PLAN:
        state += bisect.bisect_right(edges, float(observation[i])) * stride
    left, right = _Q[state]
    return 0 if left >= right else 1
'''


def policy_table(q: np.ndarray, disc: CartPoleDiscretizer) -> dict[str, Any]:
    """The table ``policy.py`` reads: per binned variable its edges and stride, and ``q``."""
    strides = [int(np.prod(disc.bins[i + 1 :])) for i in range(len(disc.bins))]
    plan = [
        {"variable": i, "edges": disc.edges[i].tolist(), "stride": strides[i]}
        for i in range(len(disc.bins))
        if disc.bins[i] > 1
    ]
    return {"bins": list(disc.bins), "plan": plan, "q": np.asarray(q).tolist()}


def write_policy(folder: Path, seed: int = POLICY_SEED) -> None:
    """Train our configuration for one seed (stopping once solved) and export its greedy agent."""
    config = cartpole.ours_config(seeds=(seed,), stop_when_solved=True, eval_episodes=0)
    trained = cartpole.train(config, seed)
    atomic_write_json(folder / "policy_table.json", policy_table(trained.q, config.discretizer()))
    atomic_write_text(folder / "policy.py", POLICY_TEMPLATE)


def write_ours(folder: Path | str, rms: bool = True, policy: bool = True) -> Path:
    """Write our submission (answers.json, and policy.py with its table) into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_json(folder / "answers.json", our_answers(rms=rms))
    if policy:
        write_policy(folder)
    return folder


def main(argv: list[str] | None = None) -> int:
    """``python -m bellman.grading.ours DEST``: write our submission."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dest", type=Path)
    args = parser.parse_args(argv)
    print(f"wrote our submission to {write_ours(args.dest)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
