"""How the assignment's CartPole setup was chosen: every candidate tried, on tuning seeds only.

The assignment's tips fix the kind of agent (the cart position and the pole angle binned,
Q0 = 0, epsilon-greedy from epsilon = 1 decayed, a decayed step size alpha) and leave its
numbers open: the grid, its bounds, the discount, the schedules and the training budget.
They were chosen by trying the settings of :data:`CANDIDATES`, in that order, each trained
for a fixed number of episodes (no early stop) on the *tuning* seeds
:data:`TUNING_SEEDS` and judged by the assignment's bar on the evaluation resets
``TUNING_EVAL_SEED_BASE + j``: the tuning seeds and resets are disjoint from the training and
evaluation seeds the report judges the chosen setup on. The list is the search as it was run
(the first twenty in batches on the first 50 tuning seeds, the rest on all 100; each batch
informed by the results before it), and the record holds every candidate on all 100.

**Selection rule** (:func:`chosen`): the first candidate, in the order tried, whose greedy
policy lasts at least ``bar_frames`` frames in every one of its evaluation episodes on every
tuning seed. The chosen setup was then also run on 100 further tuning seeds
(:data:`CONFIRMATION_SEEDS`) as a check; that run chose nothing.

:func:`search` runs it all and ``python -m bellman.experiments.cartpole_search`` writes the
record, ``cartpole_search.json`` beside this module, which the Q7 notebook copies into
results.json (``cartpole.assignment_search``) after re-running the chosen candidate and
checking that it gives the recorded numbers bit for bit (:func:`check_chosen`).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from bellman.envs.cartpole import MAX_EPISODE_STEPS, THETA_THRESHOLD
from bellman.experiments.cartpole import ASSIGNMENT_FRAMES, CartPoleConfig, CartPoleResult
from bellman.experiments.cartpole_workers import run_many
from bellman.learning.schedules import InverseTimeDecay, LinearDecay

#: Training seeds and evaluation resets of the search (disjoint from the study's).
TUNING_SEEDS = tuple(range(1000, 1100))
TUNING_EVAL_SEED_BASE = 2_000_000
#: The chosen setup's check on other tuning seeds.
CONFIRMATION_SEEDS = tuple(range(1100, 1200))
#: Where :func:`main` writes the record.
RECORD = Path(__file__).with_name("cartpole_search.json")


def _grid(bins: tuple[int, int, int, int], v: float, w: float, x: float = 2.4) -> dict:
    """Bins of (x, x_dot, theta, theta_dot) on ``+-x``, ``+-v``, ``+-12 degrees``, ``+-w``."""
    th = THETA_THRESHOLD
    return dict(bins=bins, low=(-x, -v, -th, -w), high=(x, v, th, w))


def _lin(start: float, end: float, steps: int) -> LinearDecay:
    return LinearDecay(start=start, end=end, steps=steps)


_A, _E = _lin(0.5, 0.05, 1000), _lin(1.0, 0.01, 1000)
#: Every candidate the search tried, in order: (what it tried, its settings).
CANDIDATES: tuple[tuple[str, dict[str, Any]], ...] = (
    ("x and theta only (the tip read literally)", dict(_grid((3, 1, 6, 1), 1, 1), gamma=0.99)),
    ("all four variables, 3x3x4x4", dict(_grid((3, 3, 4, 4), 1, 1), gamma=0.99)),
    ("3x3x6x6", dict(_grid((3, 3, 6, 6), 1, 1), gamma=0.99)),
    ("3x3x6x6, theta_dot to +-2", dict(_grid((3, 3, 6, 6), 1, 2), gamma=0.99)),
    (
        "3x3x4x4, alpha to 0.01 over 1500, 2000 episodes",
        dict(_grid((3, 3, 4, 4), 1, 1), gamma=0.99, alpha=_lin(0.5, 0.01, 1500), n_episodes=2000),
    ),
    ("3x3x6x12, theta_dot to +-2", dict(_grid((3, 3, 6, 12), 1, 2), gamma=0.99)),
    ("3x3x6x6, x_dot +-0.5, theta_dot +-0.87", dict(_grid((3, 3, 6, 6), 0.5, 0.87), gamma=0.99)),
    ("3x3x4x4, gamma = 1", dict(_grid((3, 3, 4, 4), 1, 1))),
    (
        "3x3x4x4, gamma = 1, alpha to 0.01",
        dict(_grid((3, 3, 4, 4), 1, 1), alpha=_lin(0.5, 0.01, 1000)),
    ),
    ("3x3x6x6, gamma = 1", dict(_grid((3, 3, 6, 6), 1, 1))),
    ("3x3x4x4, gamma = 1, 2000 episodes", dict(_grid((3, 3, 4, 4), 1, 1), n_episodes=2000)),
    ("3x3x4x4, gamma = 0.999", dict(_grid((3, 3, 4, 4), 1, 1), gamma=0.999)),
    ("5x3x4x4, gamma = 1", dict(_grid((5, 3, 4, 4), 1, 1))),
    ("3x3x4x4, x to +-1.6, gamma = 1", dict(_grid((3, 3, 4, 4), 1, 1, 1.6))),
    ("3x3x4x4, x_dot +-0.5, gamma = 1", dict(_grid((3, 3, 4, 4), 0.5, 1))),
    ("4x4x4x4, gamma = 1", dict(_grid((4, 4, 4, 4), 1, 1))),
    ("3x3x4x4, x_dot +-0.75, gamma = 1", dict(_grid((3, 3, 4, 4), 0.75, 1))),
    (
        "3x3x4x4, x_dot +-0.5, gamma = 1, alpha to 0.01",
        dict(_grid((3, 3, 4, 4), 0.5, 1), alpha=_lin(0.5, 0.01, 1000)),
    ),
    (
        "3x3x4x4, x_dot +-0.5, gamma = 1, decays over 1500, 2000 episodes",
        dict(
            _grid((3, 3, 4, 4), 0.5, 1),
            alpha=_lin(0.5, 0.05, 1500),
            epsilon=_lin(1.0, 0.01, 1500),
            n_episodes=2000,
        ),
    ),
    ("3x3x4x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1", dict(_grid((3, 3, 4, 4), 0.5, 0.75))),
    (
        "the same, decays over 1500, 2000 episodes",
        dict(
            _grid((3, 3, 4, 4), 0.5, 0.75),
            alpha=_lin(0.5, 0.05, 1500),
            epsilon=_lin(1.0, 0.01, 1500),
            n_episodes=2000,
        ),
    ),
    ("3x3x4x6, x_dot +-0.5, theta_dot +-0.75, gamma = 1", dict(_grid((3, 3, 4, 6), 0.5, 0.75))),
    ("3x3x6x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1", dict(_grid((3, 3, 6, 4), 0.5, 0.75))),
    (
        "3x3x4x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1, alpha over 1500",
        dict(_grid((3, 3, 4, 4), 0.5, 0.75), alpha=_lin(0.5, 0.05, 1500)),
    ),
    (
        "the same, alpha = 0.5 / (1 + t/200)",
        dict(_grid((3, 3, 4, 4), 0.5, 0.75), alpha=InverseTimeDecay(start=0.5, scale=200.0)),
    ),
    (
        "3x3x6x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1, 2000 episodes",
        dict(_grid((3, 3, 6, 4), 0.5, 0.75), n_episodes=2000),
    ),
    ("3x3x6x6, x_dot +-0.5, theta_dot +-0.75, gamma = 1", dict(_grid((3, 3, 6, 6), 0.5, 0.75))),
    ("3x3x6x4, x_dot +-0.5, theta_dot +-1, gamma = 1", dict(_grid((3, 3, 6, 4), 0.5, 1))),
    ("3x3x8x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1", dict(_grid((3, 3, 8, 4), 0.5, 0.75))),
    (
        "3x3x6x4, x_dot +-0.5, theta_dot +-0.75, gamma = 0.999",
        dict(_grid((3, 3, 6, 4), 0.5, 0.75), gamma=0.999),
    ),
    (
        "3x3x4x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1, epsilon to 0.1",
        dict(_grid((3, 3, 4, 4), 0.5, 0.75), epsilon=_lin(1.0, 0.1, 1000)),
    ),
    ("the same, epsilon to 0", dict(_grid((3, 3, 4, 4), 0.5, 0.75), epsilon=_lin(1.0, 0.0, 1000))),
    (
        "3x3x6x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1, epsilon to 0",
        dict(_grid((3, 3, 6, 4), 0.5, 0.75), epsilon=_lin(1.0, 0.0, 1000)),
    ),
    (
        "3x3x4x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1, epsilon to 0.001",
        dict(_grid((3, 3, 4, 4), 0.5, 0.75), epsilon=_lin(1.0, 0.001, 1000)),
    ),
    (
        "3x3x4x4, x over the observation space's +-4.8, x_dot +-0.5, theta_dot +-0.75, gamma = 1",
        dict(_grid((3, 3, 4, 4), 0.5, 0.75, 4.8)),
    ),
    ("2x3x4x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1", dict(_grid((2, 3, 4, 4), 0.5, 0.75))),
    (
        "3x3x4x4, x_dot +-0.5, theta_dot +-0.75, gamma = 1, alpha to 0.1",
        dict(_grid((3, 3, 4, 4), 0.5, 0.75), alpha=_lin(0.5, 0.1, 1000)),
    ),
)


def candidate_config(
    index: int,
    seeds: tuple[int, ...] = TUNING_SEEDS,
    eval_seed_base: int = TUNING_EVAL_SEED_BASE,
    **overrides: Any,
) -> CartPoleConfig:
    """Candidate ``index`` of :data:`CANDIDATES` as a config (tuning seeds by default).

    What every candidate shares: Q0 = 0, no mirror, a fixed budget (no early stop), 100
    evaluation episodes, gamma = 1, alpha linear from 0.5 to 0.05 and epsilon linear from 1
    to 0.01 over 1000 episodes, 1500 episodes, unless the candidate says otherwise.
    """
    label, change = CANDIDATES[index]
    base: dict[str, Any] = dict(
        gamma=1.0,
        alpha=_A,
        epsilon=_E,
        n_episodes=1500,
        q_init=0.0,
        mirror=False,
        stop_when_solved=False,
        eval_episodes=100,
        seeds=seeds,
        eval_seed_base=eval_seed_base,
        name=f"candidate {index}: {label}",
    )
    return CartPoleConfig(**{**base, **change, **overrides})


def judged(result: CartPoleResult, bar: int = ASSIGNMENT_FRAMES) -> dict[str, Any]:
    """A run's result by the bar: per seed the shortest evaluation episode, and the counts."""
    mins = [int(s.eval_frames.min()) for s in result.seeds]
    return {
        "n_seeds": len(mins),
        "seeds_meeting_bar": sum(m >= bar for m in mins),
        "seeds_all_500": sum(m >= MAX_EPISODE_STEPS for m in mins),
        "eval_min": min(mins),
        "eval_min_per_seed": mins,
        "training_frames": int(sum(int(s.frames.sum()) for s in result.seeds)),
    }


def chosen(candidates: list[dict[str, Any]]) -> int | None:
    """The selection rule: the first candidate meeting the bar on every one of its seeds."""
    for k, c in enumerate(candidates):
        if c["seeds_meeting_bar"] == c["n_seeds"]:
            return k
    return None


def search(workers: int | None = None) -> dict[str, Any]:
    """Run every candidate on the tuning seeds and the chosen one on the confirmation seeds."""
    configs = [candidate_config(k) for k in range(len(CANDIDATES))]
    rows = []
    for config, result in zip(configs, run_many(configs, workers=workers), strict=True):
        rows.append({"label": config.name, "hyperparameters": config.to_dict(), **judged(result)})
    k = chosen(rows)
    record: dict[str, Any] = {
        "tuning_seeds": list(TUNING_SEEDS),
        "tuning_eval_seed_base": TUNING_EVAL_SEED_BASE,
        "bar_frames": ASSIGNMENT_FRAMES,
        "selection_rule": (
            "the first candidate, in the order tried, whose greedy policy lasts at least "
            "bar_frames frames in every evaluation episode on every tuning seed"
        ),
        "candidates": rows,
        "chosen": k,
        "confirmation": None,
    }
    if k is not None:
        confirm = candidate_config(k, seeds=CONFIRMATION_SEEDS)
        record["confirmation"] = {
            "hyperparameters": confirm.to_dict(),
            **judged(run_many([confirm], workers=workers)[0]),
        }
    return record


def load_record(path: Path | str = RECORD) -> dict[str, Any]:
    """The recorded search (written by :func:`main`)."""
    return json.loads(Path(path).read_text())


def check_chosen(record: dict[str, Any], result: CartPoleResult) -> None:
    """Refuse a record whose chosen candidate's numbers ``result`` (a re-run) does not give.

    Raises
    ------
    ValueError
        If ``result`` is not a run of the chosen candidate on the tuning seeds, or its numbers
        differ from the record's.
    """
    k = record["chosen"]
    row = record["candidates"][k]
    if result.config.to_dict() != row["hyperparameters"]:
        raise ValueError(f"result must be a run of the chosen candidate {k} on the tuning seeds")
    again = judged(result, record["bar_frames"])
    if again != {key: row[key] for key in again}:
        raise ValueError(
            f"the recorded search is stale: candidate {k} now gives {again['seeds_meeting_bar']}"
            f" seeds meeting the bar (recorded {row['seeds_meeting_bar']}); rerun "
            "python -m bellman.experiments.cartpole_search"
        )


#: Hyperparameters that name a run rather than set its agent (ignored by :func:`differences`).
RUN_FIELDS = ("name", "seeds", "eval_seeds", "eval_seed_base", "eval_episodes")


def _flat(value: Any, prefix: str) -> dict[str, Any]:
    if isinstance(value, dict):
        return {
            k: v for key, item in value.items() for k, v in _flat(item, f"{prefix}.{key}").items()
        }
    if isinstance(value, list):
        return {
            k: v for i, item in enumerate(value) for k, v in _flat(item, f"{prefix}[{i}]").items()
        }
    return {prefix: value}


def differences(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    """The hyperparameters (dotted, ``discretizer.low[0]``) in which two configs' dicts differ."""
    fa, fb = (_flat({k: v for k, v in h.items() if k not in RUN_FIELDS}, "") for h in (a, b))
    return sorted(k.lstrip(".") for k in set(fa) | set(fb) if fa.get(k) != fb.get(k))


def summary(record: dict[str, Any]) -> dict[str, Any]:
    """What the report says about the search, derived from its record.

    ``first_meeting_all`` (the rule applied again), ``best_before`` (the most seeds meeting the
    bar among the candidates before the chosen one), ``closest`` (the latest earlier candidate
    with the fewest differences from the chosen one) and ``closest_differences``, the first
    candidate's ``tip_binned`` variables, ``tip_meeting`` and ``tip_best_eval_min`` (its
    longest per-seed shortest evaluation), and ``training_frames`` (all candidates and the
    confirmation).
    """
    rows, k = record["candidates"], record["chosen"]
    hp = [r["hyperparameters"] for r in rows]
    closest = None
    if k:
        closest = min(range(k), key=lambda i: (len(differences(hp[i], hp[k])), -i))
    confirm = record.get("confirmation") or {}
    return {
        "n_candidates": len(rows),
        "first_meeting_all": chosen(rows),
        "best_before": max((r["seeds_meeting_bar"] for r in rows[:k]), default=None),
        "closest": closest,
        "closest_differences": differences(hp[closest], hp[k]) if closest is not None else [],
        "tip_binned": hp[0]["discretizer"]["binned"],
        "tip_meeting": rows[0]["seeds_meeting_bar"],
        "tip_best_eval_min": max(rows[0]["eval_min_per_seed"]),
        "training_frames": sum(r["training_frames"] for r in rows)
        + confirm.get("training_frames", 0),
    }


def main() -> int:
    """``python -m bellman.experiments.cartpole_search``: run the search, write the record."""
    record = search()
    RECORD.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    k = record["chosen"]
    for i, c in enumerate(record["candidates"]):
        mark = " <- chosen" if i == k else ""
        print(f"{i:2d} {c['seeds_meeting_bar']:3d}/{c['n_seeds']} {c['label']}{mark}")
    print(f"wrote {RECORD}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

__all__ = [
    "CANDIDATES",
    "CONFIRMATION_SEEDS",
    "TUNING_EVAL_SEED_BASE",
    "TUNING_SEEDS",
    "candidate_config",
    "check_chosen",
    "chosen",
    "differences",
    "judged",
    "load_record",
    "search",
    "summary",
]
