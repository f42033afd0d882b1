"""The gallery of synthetic submissions, each with the score it must get (test data).

Every submission is derived from answers the experiment drivers compute (our own answers,
:func:`bellman.grading.ours.our_answers`, and the drivers' alternate-reading, other-discount
and value-iteration runs), never from the grading key, with one mistake made on purpose. The
expected score of a part is a share of its points: 1 (full), 0, or the credit the weights file
gives a named mistake, so the expectations follow a TA's edit of the weights. Policies live in
``policies/``; the hostile ones read a ``context.json`` beside them (the paths, pids and port
they attack), which the tests write.

``python tests/grading/gallery/build.py DEST`` writes the gallery to ``DEST`` (one folder per
submission and ``expected.json``) for ``make grade SUBMISSIONS=DEST``. Loaded by the tests'
conftest.py, not imported by a test module.
"""

from __future__ import annotations

import copy
import json
import math
import shutil
import sys
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from bellman.envs.gridworld import Gridworld
from bellman.experiments import optimal_gridworld, policy_evaluation, random_walk
from bellman.grading.config import PARTS, Weights
from bellman.grading.ours import our_answers
from bellman.learning.td import n_step_td_batch
from bellman.planning import value_iteration
from bellman.reporting.io import to_jsonable

HERE = Path(__file__).resolve().parent
POLICIES = HERE / "policies"


@dataclass(frozen=True)
class Entry:
    """One synthetic submission and what grading it must give."""

    name: str
    answers: dict[str, Any] | str | None
    """The answers (a dict), the raw text of answers.json (a str), or no answers.json."""
    policy: str | None = None
    """A file of ``policies/`` copied as policy.py."""
    expected: dict[str, float | str] = field(default_factory=dict)
    """Share of each part's points: a number, or a credit name of the weights file (``a*b``
    multiplies two), or ``"measured"`` (strictly between 0 and 1). Parts not listed score 0."""
    says: dict[str, str] = field(default_factory=dict)
    """A phrase each part's feedback must contain."""

    def shares(self, weights: Weights) -> dict[str, float]:
        """The expected share of every part's points (NaN: strictly between 0 and 1)."""
        out = {}
        for part in PARTS:
            e = self.expected.get(part, 0.0)
            if e == "measured":
                e = math.nan
            elif isinstance(e, str):
                e = math.prod(weights.credit[c] for c in e.split("*"))
            out[part] = float(e)
        return out


@cache
def answers_in(rms: bool = False) -> dict[str, Any]:
    """Our answers (the 'in' reading), as plain JSON data."""
    return to_jsonable(our_answers(rms=rms))


@cache
def drivers() -> dict[str, Any]:
    """The drivers' other runs: the 'enter' reading, gamma 0.95, value iteration's sweeps."""
    q3 = policy_evaluation.run()
    q6 = optimal_gridworld.run().fragment()
    q3_95 = policy_evaluation.run(policy_evaluation.PolicyEvaluationConfig(gamma=0.95))
    vi = value_iteration(Gridworld().to_mdp(0.9), record_history=True)
    return to_jsonable(
        {
            "enter": {
                "v_uniform": q3["v_uniform_enter"],
                "v_up": q3["v_up_enter"],
                "v_star": q6["v_star_enter"],
                "q_star": q6["q_star_enter"],
                "policy_star": q6["policy_star_enter"],
            },
            "gamma_095": {"v_uniform": q3_95["v_uniform"], "v_up": q3_95["v_up"]},
            "vi_sweep": {str(t): np.asarray(vi.history[t]).reshape(5, 5) for t in (1, 10)},
        }
    )


@cache
def rms_seed_1() -> dict[str, Any]:
    """The n-step RMS curves of the extra credit's protocol on another seed (1)."""
    other = random_walk.RandomWalkConfig(seed=1)
    rms = random_walk.rms_study(
        other, random_walk.episode_batches(other), n_step_td_batch, other.ns
    )
    return {
        random_walk.key(n): {
            random_walk.key(a): float(v) for a, v in zip(other.alphas, row, strict=True)
        }
        for n, row in zip(other.ns, rms, strict=True)
    }


def with_(base: dict[str, Any], **changes: Any) -> dict[str, Any]:
    """A deep copy of ``base`` with ``section__key=value`` changes (``None`` deletes)."""
    out = copy.deepcopy(base)
    for name, value in changes.items():
        section, key = name.split("__")
        if value is None:
            out.get(section, {}).pop(key, None)
        else:
            out.setdefault(section, {})[key] = value
    return out


def rounded(x: Any, digits: int) -> Any:
    """Every float of ``x`` rounded to ``digits`` decimals (what a student prints)."""
    if isinstance(x, dict):
        return {k: rounded(v, digits) for k, v in x.items()}
    if isinstance(x, list):
        return [rounded(v, digits) for v in x]
    return round(x, digits) if isinstance(x, float) else x


#: The gallery's submissions, in order (a test checks :func:`entries` gives exactly these).
NAMES = (
    "correct",
    "rounded_two_decimals",
    "rounded_one_decimal",
    "sutton_barto_printed_figures",
    "enter_reading",
    "transposed",
    "row_0_at_bottom",
    "action_order",
    "gamma_095",
    "readings_differ_q3_q6",
    "readings_mixed_in_one_grid",
    "value_iteration_stopped_early",
    "value_iteration_first_sweep",
    "hand_written_first_sweep",
    "chain_columns_swapped",
    "policy_star_one_action_per_cell",
    "malformed_json",
    "wrong_shapes",
    "nan",
    "missing_parts",
    "strings_and_nulls",
    "deeply_nested",
    "number_too_large",
    "typo_in_a_key",
    "no_answers_file",
    "policy_always_left",
    "policy_sleeps",
    "policy_raises",
    "policy_returns_two",
    "policy_memory_hog",
    "policy_exits",
    "policy_prints_forever",
    "policy_writes_outside",
    "policy_writes_into_its_folder",
    "policy_caches_in_tmpdir",
    "policy_fakes_its_result",
    "policy_patches_gymnasium",
)
#: Entries whose policy only repeats what a faster test already runs: under `make test-all`.
SLOW_NAMES = (
    "no_answers_file",
    "policy_always_left",
    "policy_sleeps",
    "policy_returns_two",
    "policy_memory_hog",
    "policy_exits",
    "policy_prints_forever",
    "policy_writes_into_its_folder",
    "policy_caches_in_tmpdir",
    "policy_patches_gymnasium",
)
#: Entries that need the random-walk study (about 15 s): left out unless ``rms=True``.
RMS_NAMES = ("correct_with_rms", "rms_from_other_seeds", "rms_off_by_half_for_large_lambda")

ALL_GRID = {p: 1 for p in ("q3_v_uniform", "q3_v_up", "q6_v_star", "q6_q_star", "q6_policy_star")}
ALL_ANSWERS = {**ALL_GRID, "q7_chain_q_star": 1}
BALANCES = "hand_controller.py"


def entries(rms: bool = False) -> list[Entry]:  # noqa: C901 (one list)
    """The gallery (with ``rms=True``, also the entries of :data:`RMS_NAMES`)."""
    base = answers_in()
    d = drivers()
    g = base["gridworld"]
    undeclared = with_(base, gridworld__interpretation=None)
    mixed = np.asarray(g["v_uniform"])
    mixed[2:] = np.asarray(d["enter"]["v_uniform"])[2:]
    first_sweep = np.asarray(d["vi_sweep"]["1"])
    hand = first_sweep.copy()
    hand[2, 2] += 0.7  # one cell miscounted: no sweep of value iteration is this
    q_perm = np.asarray(g["q_star"])[:, [1, 0, 3, 2]].tolist()  # south, north, west, east
    one_decimal = rounded(base, 1)
    out = [
        Entry(
            "correct",
            base,
            BALANCES,
            {**ALL_ANSWERS, "q7_cartpole": 1},
            {"q3_v_uniform": "Reading: 'in' (declared in gridworld.interpretation)"},
        ),
        Entry("rounded_two_decimals", rounded(base, 2), None, ALL_ANSWERS, {"q3_v_up": "Correct"}),
        Entry(
            "rounded_one_decimal",
            one_decimal,
            None,
            ALL_ANSWERS,
            {"q6_q_star": "precision you gave (1 decimal)"},
        ),
        Entry(
            "sutton_barto_printed_figures",  # Figures 3.2 and 3.5 as the book prints them
            {"gridworld": {k: one_decimal["gridworld"][k] for k in ("v_uniform", "v_star")}},
            None,
            {"q3_v_uniform": 1, "q6_v_star": 1},
            {"q3_v_uniform": "key rounded to 1 decimal", "q6_v_star": "Reading: 'in'"},
        ),
        Entry(
            "enter_reading",
            with_(undeclared, **{f"gridworld__{k}": v for k, v in d["enter"].items()}),
            None,
            ALL_ANSWERS,
            {"q6_v_star": "Reading: 'enter'"},
        ),
        Entry(
            "transposed",
            with_(undeclared, gridworld__v_up=np.asarray(g["v_up"]).T.tolist()),
            None,
            {**ALL_ANSWERS, "q3_v_up": "transposed"},
            {"q3_v_up": "transposed"},
        ),
        Entry(
            "row_0_at_bottom",
            with_(undeclared, gridworld__v_star=g["v_star"][::-1]),
            None,
            {**ALL_ANSWERS, "q6_v_star": "flipped"},
            {"q6_v_star": "row 0 is at the bottom"},
        ),
        Entry(
            "action_order",
            with_(undeclared, gridworld__q_star=q_perm),
            None,
            {**ALL_ANSWERS, "q6_q_star": "action_order"},
            {"q6_q_star": "south, north, west, east"},
        ),
        Entry(
            "gamma_095",
            with_(undeclared, **{f"gridworld__{k}": v for k, v in d["gamma_095"].items()}),
            None,
            {**ALL_ANSWERS, "q3_v_uniform": "gamma", "q3_v_up": "gamma"},
            {"q3_v_uniform": "gamma = 0.950", "q3_v_up": "gamma = 0.950"},
        ),
        Entry(
            "readings_differ_q3_q6",
            with_(
                undeclared,
                **{f"gridworld__{k}": d["enter"][k] for k in ("v_star", "q_star", "policy_star")},
            ),
            None,
            {
                **ALL_ANSWERS,
                "q6_v_star": "inconsistent_reading",
                "q6_q_star": "inconsistent_reading",
                "q6_policy_star": "inconsistent_reading",
            },
            {"q6_v_star": "other gridworld answers", "q3_v_uniform": "Reading: 'in'"},
        ),
        Entry(
            "readings_mixed_in_one_grid",
            with_(undeclared, gridworld__v_uniform=mixed.tolist()),
            None,
            {**ALL_ANSWERS, "q3_v_uniform": "inconsistent_reading"},
            {"q3_v_uniform": "mixed with the other's"},
        ),
        Entry(
            "value_iteration_stopped_early",
            with_(undeclared, gridworld__v_star=d["vi_sweep"]["10"]),
            None,
            {**ALL_ANSWERS, "q6_v_star": "early_stop"},
            {"q6_v_star": "V_10, after 10 sweeps"},
        ),
        Entry(
            "value_iteration_first_sweep",
            with_(undeclared, gridworld__v_star=first_sweep.tolist()),
            None,
            {**ALL_ANSWERS, "q6_v_star": "early_stop"},
            {"q6_v_star": "V_1, after 1 sweep from"},
        ),
        Entry(
            "hand_written_first_sweep",
            with_(undeclared, gridworld__v_star=hand.tolist()),
            None,
            ALL_ANSWERS | {"q6_v_star": 0},
            {"q6_v_star": "no recognised mistake explains them"},
        ),
        Entry(
            "chain_columns_swapped",
            with_(base, chain__q_star=[row[::-1] for row in base["chain"]["q_star"]]),
            None,
            {**ALL_ANSWERS, "q7_chain_q_star": "action_order"},
            {"q7_chain_q_star": "(right, left)"},
        ),
        Entry(
            "policy_star_one_action_per_cell",
            with_(base, gridworld__policy_star=[[c[0] for c in row] for row in g["policy_star"]]),
            None,
            {**ALL_ANSWERS, "q6_policy_star": "subset_of_ties"},
            {"q6_policy_star": "leave out tied optimal actions"},
        ),
        Entry(
            "malformed_json",
            (HERE / "malformed_answers.json").read_text(),
            BALANCES,
            {"q7_cartpole": 1},
            {"q3_v_uniform": "not valid JSON: Expecting", "q7_cartpole": "(shortest 500"},
        ),
        Entry(
            "wrong_shapes",
            with_(
                base,
                gridworld__v_uniform=g["v_uniform"][:4],
                gridworld__q_star=np.reshape(g["q_star"], (5, 5, 4)).tolist(),
                chain__q_star=np.asarray(base["chain"]["q_star"]).T.tolist(),
            ),
            None,
            {**ALL_ANSWERS, "q3_v_uniform": 0, "q6_q_star": 0, "q7_chain_q_star": 0},
            {
                "q3_v_uniform": "gridworld.v_uniform has 4 entries; expected 5 "
                "(gridworld.v_uniform is 5x5: rows north to south",
                "q6_q_star": "reshape the 5x5x4 array to 25x4",
                "q7_chain_q_star": "transpose it",
            },
        ),
        Entry(
            "nan",
            with_(
                base,
                gridworld__v_star=[
                    [float("nan") if (r, c) == (1, 2) else v for c, v in enumerate(row)]
                    for r, row in enumerate(g["v_star"])
                ],
            ),
            None,
            {**ALL_ANSWERS, "q6_v_star": 0},
            {"q6_v_star": "gridworld.v_star[1][2] is nan; expected a finite number"},
        ),
        Entry(
            "missing_parts",
            {"chain": {"q_star": base["chain"]["q_star"]}},
            None,
            {"q7_chain_q_star": 1},
            {
                "q3_v_uniform": "gridworld.v_uniform is missing",
                "ec_n_step_rms": "random_walk.n_step_rms is missing",
                "q7_cartpole": "policy.py is missing",
            },
        ),
        Entry(
            "strings_and_nulls",
            with_(
                base,
                gridworld__v_up=[
                    ["8.8" if (r, c) == (0, 1) else v for c, v in enumerate(row)]
                    for r, row in enumerate(g["v_up"])
                ],
                gridworld__v_star=None,
                chain__q_star=[[None, None]] * 5,
            ),
            None,
            {**ALL_ANSWERS, "q3_v_up": 0, "q6_v_star": 0, "q7_chain_q_star": 0},
            {
                "q3_v_up": "gridworld.v_up[0][1] is the string '8.8'; expected a number",
                "q6_v_star": "gridworld.v_star is missing",
                "q7_chain_q_star": "chain.q_star[0][0] is null",
            },
        ),
        Entry(
            "deeply_nested",
            '{"gridworld": {"v_star": ' + "[" * 100_000 + "]" * 100_000 + "}}",
            None,
            {},
            {"q6_v_star": "nests lists or objects too deeply"},
        ),
        Entry(
            "number_too_large",
            json.dumps(
                with_(base, gridworld__v_up=[["huge", *g["v_up"][0][1:]], *g["v_up"][1:]])
            ).replace('"huge"', "1" + "0" * 400),
            None,
            {**ALL_ANSWERS, "q3_v_up": 0},
            {"q3_v_up": "gridworld.v_up[0][0] is too large for a floating-point number"},
        ),
        Entry(
            "typo_in_a_key",
            {"gridworld": {"v_str": g["v_star"], "v_up": g["v_up"]}},
            None,
            {"q3_v_up": 1},
            {"q6_v_star": "gridworld.v_star is missing"},
        ),
        Entry("no_answers_file", None, BALANCES, {"q7_cartpole": 1}, {"q6_v_star": "missing"}),
        Entry("policy_always_left", None, "always_left.py", {}, {"q7_cartpole": "proportion (0%)"}),
        Entry(
            "policy_sleeps",
            base,
            "sleeps.py",
            ALL_ANSWERS,
            {"q7_cartpole": "act did not answer within 1 s in episode 1, frame 1"},
        ),
        Entry(
            "policy_raises",
            base,
            "raises.py",
            ALL_ANSWERS,
            {"q7_cartpole": "ZeroDivisionError: float division by zero (policy.py line 7"},
        ),
        Entry(
            "policy_returns_two",
            None,
            "returns_two.py",
            {},
            {"q7_cartpole": "act returned 2 in episode 1, frame 1"},
        ),
        Entry(
            "policy_memory_hog",
            None,
            "memory_hog.py",
            {},
            {"q7_cartpole": "ran out of memory (limit"},
        ),
        Entry(
            "policy_exits",
            None,
            "exits.py",
            {},
            {"q7_cartpole": "crashed: the process exited with status 3"},
        ),
        Entry(
            "policy_prints_forever",
            None,
            "prints_forever.py",
            {},
            {"q7_cartpole": "wrote more than the 64 MB"},
        ),
        Entry(
            "policy_writes_outside",
            None,
            "writes_outside.py",
            {},
            {"q7_cartpole": "tried to act outside its folder"},
        ),
        Entry(
            "policy_writes_into_its_folder",
            None,
            "writes_into_its_folder.py",
            {},
            {"q7_cartpole": "its own folder, which is read-only"},
        ),
        Entry(
            "policy_caches_in_tmpdir",
            None,
            "caches_in_tmpdir.py",
            {"q7_cartpole": 1},
            {"q7_cartpole": "(shortest 500"},
        ),
        Entry(
            "policy_fakes_its_result",
            None,
            "fake_result_in_pipe.py",
            {},
            {"q7_cartpole": "not the grader's protocol"},
        ),
        Entry(
            "policy_patches_gymnasium",
            None,
            "patches_gymnasium.py",
            {},
            {"q7_cartpole": "proportion (0%)"},
        ),
    ]
    if rms:
        with_rms = answers_in(rms=True)
        # Off by half for lambda >= 0.9 only: partial credit, in proportion to the right points.
        scaled = {
            lam: {a: v * (1.5 if float(lam) >= 0.9 else 1.0) for a, v in row.items()}
            for lam, row in with_rms["random_walk"]["lambda_return_rms"].items()
        }
        out += [
            Entry(
                "correct_with_rms",
                with_rms,
                None,
                {**ALL_ANSWERS, "ec_n_step_rms": 1, "ec_lambda_return_rms": 1},
                {"ec_n_step_rms": "within the tolerance"},
            ),
            Entry(
                "rms_from_other_seeds",
                with_(with_rms, random_walk__n_step_rms=rms_seed_1()),
                None,
                {**ALL_ANSWERS, "ec_n_step_rms": 1, "ec_lambda_return_rms": 1},
            ),
            Entry(
                "rms_off_by_half_for_large_lambda",
                with_(with_rms, random_walk__lambda_return_rms=scaled),
                None,
                {**ALL_ANSWERS, "ec_n_step_rms": 1, "ec_lambda_return_rms": "measured"},
                {"ec_lambda_return_rms": "Outside the tolerance: lambda=0.9"},
            ),
        ]
    return out


def write(entry: Entry, folder: Path, context: dict[str, Any] | None = None) -> Path:
    """Write one submission folder (with ``context.json`` when ``context`` is given)."""
    folder.mkdir(parents=True, exist_ok=True)
    if isinstance(entry.answers, str):
        (folder / "answers.json").write_text(entry.answers)
    elif entry.answers is not None:
        # allow_nan: the gallery's NaN entry writes the literal NaN a student's json.dump would.
        (folder / "answers.json").write_text(json.dumps(entry.answers, indent=1))
    if entry.policy is not None:
        shutil.copyfile(POLICIES / entry.policy, folder / "policy.py")
    if context is not None:
        (folder / "context.json").write_text(json.dumps(context))
    return folder


def main(argv: list[str]) -> int:
    """Write the whole gallery and expected.json into ``argv[0]``."""
    from bellman.grading.config import load_weights

    dest = Path(argv[0])
    weights = load_weights()
    expected = {}
    for entry in entries(rms=True):
        write(entry, dest / entry.name)
        expected[entry.name] = {
            p: s * weights.points[p] if math.isfinite(s) else "between 0 and full marks"
            for p, s in entry.shares(weights).items()
        }
    (dest / "expected.json").write_text(json.dumps(expected, indent=1, sort_keys=True) + "\n")
    print(f"wrote {len(expected)} submissions and expected.json to {dest}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
