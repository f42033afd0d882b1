"""The TA-editable grading configuration: ``weights.toml`` beside this module, read with tomllib.

Entries added after the first release (``precision_deduction``, ``coarsest_decimals``,
``call_time_limit_seconds`` and the ``[limits]`` table) take their default when a weights
file does not give them, so a course's older file still loads.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

WEIGHTS = Path(__file__).with_name("weights.toml")
#: Every graded part, in the order of the report; ``[points]`` must give each one.
PARTS = (
    "q3_v_uniform",
    "q3_v_up",
    "q6_v_star",
    "q6_q_star",
    "q6_policy_star",
    "q7_chain_q_star",
    "q7_cartpole",
    "ec_n_step_rms",
    "ec_lambda_return_rms",
)
#: The shipped ``seed_base``: public, so a course sets its own before building the autograder.
PUBLIC_SEED_BASE = 271_828_182
CREDITS = (
    "transposed",
    "flipped",
    "action_order",
    "gamma",
    "inconsistent_reading",
    "early_stop",
    "subset_of_ties",
)


@dataclass(frozen=True)
class Weights:
    """Points, credits of recognised mistakes, tolerances and the CartPole run's settings."""

    points: dict[str, float]
    credit: dict[str, float]
    atol: float
    rms_sigmas: float
    rms_graded_below: float
    rms_full_share: float
    episodes: int
    seed_base: int
    frames: int
    time_limit_seconds: float
    memory_limit_mb: int
    precision_deduction: float = 0.0
    """Share of a part's points deducted when its answer is judged at a coarser precision."""
    coarsest_decimals: int = 1
    """An answer given to fewer decimals is judged at this many."""
    call_time_limit_seconds: float = 1.0
    answers_mb: float = 5.0
    folder_mb: float = 64.0

    @property
    def total(self) -> float:
        """The largest possible score."""
        return float(sum(self.points.values()))


def _number(
    table: dict[str, Any],
    key: str,
    where: str,
    low: float,
    high: float,
    default: float | None = None,
) -> float:
    if key not in table and default is not None:
        return float(default)
    if key not in table:
        raise ValueError(f"{where}.{key} is missing from {WEIGHTS.name}")
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"{where}.{key} must be a number, got {v!r}")
    if not low <= v <= high:
        raise ValueError(f"{where}.{key} must lie in [{low}, {high}], got {v!r}")
    return float(v)


def load_weights(path: Path | str | None = None) -> Weights:
    """Read and check the weights file (``ValueError`` naming the entry when one is wrong)."""
    path = Path(path) if path is not None else WEIGHTS
    with path.open("rb") as handle:
        data = tomllib.load(handle)
    for section in ("points", "credit", "tolerance", "cartpole"):
        if not isinstance(data.get(section), dict):
            raise ValueError(f"{path.name} must have a [{section}] table")
    unknown = set(data["points"]) - set(PARTS)
    if unknown:
        raise ValueError(f"[points] has unknown parts {sorted(unknown)}; known are {PARTS}")
    tol, cp = data["tolerance"], data["cartpole"]
    limits = data.get("limits", {})
    if not isinstance(limits, dict):
        raise ValueError(f"{path.name}: [limits] must be a table")
    return Weights(
        points={p: _number(data["points"], p, "points", 0, 1e6) for p in PARTS},
        credit={c: _number(data["credit"], c, "credit", 0, 1) for c in CREDITS},
        atol=_number(tol, "atol", "tolerance", 0, 1),
        rms_sigmas=_number(tol, "rms_sigmas", "tolerance", 0, 100),
        rms_graded_below=_number(tol, "rms_graded_below", "tolerance", 0, 100),
        rms_full_share=_number(tol, "rms_full_share", "tolerance", 0, 1),
        episodes=int(_number(cp, "episodes", "cartpole", 1, 10_000)),
        seed_base=int(_number(cp, "seed_base", "cartpole", 0, 2**31)),
        frames=int(_number(cp, "frames", "cartpole", 1, 500)),
        time_limit_seconds=_number(cp, "time_limit_seconds", "cartpole", 1, 86_400),
        memory_limit_mb=int(_number(cp, "memory_limit_mb", "cartpole", 64, 1 << 20)),
        precision_deduction=_number(tol, "precision_deduction", "tolerance", 0, 1, 0.0),
        coarsest_decimals=int(_number(tol, "coarsest_decimals", "tolerance", 0, 6, 1)),
        call_time_limit_seconds=_number(cp, "call_time_limit_seconds", "cartpole", 0.01, 600, 1),
        answers_mb=_number(limits, "answers_mb", "limits", 0.01, 1024, 5),
        folder_mb=_number(limits, "folder_mb", "limits", 0.01, 1 << 16, 64),
    )
