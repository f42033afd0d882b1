"""The graded parts: one function per answer, each returning a :class:`PartResult`.

Every part reads its field with :mod:`.submission` (a bad field scores 0 with a message naming
it; nothing is raised at the student), compares it with :mod:`.key` under the mistakes of
:mod:`.diagnose`, and says in its ``output`` what was right, which mistake was recognised and
how far the answer is from the key. :func:`grade` runs every part; one part's failure never
stops the others.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from bellman.grading import key
from bellman.grading.config import Weights
from bellman.grading.diagnose import (
    SYMMETRIES,
    View,
    best_fit,
    grid_views,
    mixed_cells,
    off_entries,
    q_views,
)
from bellman.grading.sandbox import run_policy
from bellman.grading.submission import (
    AnswerError,
    Submission,
    action_sets,
    numbers,
    reading,
    rms_table,
)

GRID = "rows north to south (row 0 at the top), columns west to east"
Q_AXES = "row s = 5*row + col, columns north, south, east, west"
CHAIN_AXES = "rows A..E (left to right), columns left, right"
GRID_HINTS = {(25,): "expected 5 rows of 5 (a 5x5 grid, row 0 at the top); reshape it to 5x5"}
Q_HINTS = {
    (5, 5, 4): "expected 25x4 (row s = 5*row + col); reshape the 5x5x4 array to 25x4",
    (4, 25): "expected 25x4 (states as rows, actions as columns); transpose it",
    (100,): "expected 25x4 (row s = 5*row + col); reshape it to 25x4",
}
CHAIN_HINTS = {(2, 5): "expected 5x2 (states as rows, actions as columns); transpose it"}


@dataclass(frozen=True)
class PartResult:
    """One graded part, as a Gradescope test."""

    part: str
    name: str
    score: float
    max_score: float
    output: str


@dataclass
class Context:
    """A submission with its weights and the gridworld reading it is graded under."""

    sub: Submission
    weights: Weights
    reading: str = "in"
    reading_why: str = ""


# --- the gridworld reading ---------------------------------------------------------------------


def _grid_answers() -> list[tuple[str, Callable[[Any, str], np.ndarray], Callable, Callable]]:
    """(field, parser, views, reference) of the gridworld answers with values, Q3 first."""
    return [
        (
            "gridworld.v_uniform",
            lambda v, n: numbers(v, n, (5, 5), GRID, GRID_HINTS),
            grid_views,
            lambda r, g: key.grid_values(r, "uniform", g),
        ),
        (
            "gridworld.v_up",
            lambda v, n: numbers(v, n, (5, 5), GRID, GRID_HINTS),
            grid_views,
            lambda r, g: key.grid_values(r, "up", g),
        ),
        (
            "gridworld.v_star",
            lambda v, n: numbers(v, n, (5, 5), GRID, GRID_HINTS),
            grid_views,
            lambda r, g: key.optimal(r, g).v,
        ),
        (
            "gridworld.q_star",
            lambda v, n: numbers(v, n, (25, 4), Q_AXES, Q_HINTS),
            q_views,
            lambda r, g: key.optimal(r, g).q,
        ),
    ]


def decide_reading(sub: Submission, weights: Weights) -> tuple[str, str]:
    """The reading every gridworld answer is graded under, and why.

    Declared in ``gridworld.interpretation`` if given; otherwise the reading most of the
    gridworld answers fit (under any recognised mistake), ties going to the earliest answer
    (Q3 before Q6); the main reading when none fits.
    """
    try:
        declared = reading(sub.answers.get("gridworld.interpretation"), "gridworld.interpretation")
    except AnswerError as exc:
        declared = None
        sub.notes.append(str(exc) + "; the reading was inferred instead")
    if declared:
        return declared, "declared in gridworld.interpretation"
    votes: list[str] = []
    for name, parse, views, ref in _grid_answers():
        if not sub.has(name):
            continue
        try:
            answer = parse(sub.answers[name], name)
        except AnswerError:
            continue
        fit = best_fit(views(answer), ref, key.READINGS, None, weights.atol, weights.credit)
        if fit is not None:
            votes.append(fit.reading)
    if not votes:
        return "in", "no gridworld answer fits either reading, so the main one is used"
    counts = Counter(votes)
    best = max(counts.values())
    chosen = next(v for v in votes if counts[v] == best)
    return chosen, f"{counts[chosen]} of {len(votes)} gridworld answers fit it"


# --- generic value answers ---------------------------------------------------------------------


def _missing(ctx: Context, part: str, title: str, field: str) -> PartResult | None:
    pts = ctx.weights.points[part]
    if ctx.sub.error:
        return PartResult(part, title, 0.0, pts, f"Not graded: {ctx.sub.error}.")
    if not ctx.sub.has(field):
        why = "is null (the template's placeholder)" if field in ctx.sub.answers else "is missing"
        return PartResult(part, title, 0.0, pts, f"{field} {why} in answers.json: 0 points.")
    return None


def _verdict(part: str, title: str, pts: float, ctx: Context, fit, extra: str = "") -> PartResult:
    share = fit.credit(ctx.weights.credit)
    reading_line = f"Reading: {ctx.reading!r} ({ctx.reading_why})."
    if not fit.credits:
        text = f"Correct (largest difference from the key {fit.error:.2g})."
    else:
        mistakes = "; ".join(w for w in fit.words if w)
        text = (
            f"Right values up to a recognised mistake: {mistakes}. {share:.0%} of the points kept."
        )
    return PartResult(
        part,
        title,
        round(pts * share, 4),
        pts,
        " ".join(
            s for s in (text, extra, reading_line if part.startswith(("q3", "q6")) else "") if s
        ),
    )


def grade_values(
    ctx: Context,
    part: str,
    title: str,
    field: str,
    parse: Callable[[Any, str], np.ndarray],
    views: Callable[[np.ndarray], list[View]],
    reference: Callable[[str, float], np.ndarray],
    readings: tuple[str, ...] = key.READINGS,
    early_stop: bool = False,
) -> PartResult:
    """Grade one numeric answer against ``reference(reading, gamma)``."""
    pts = ctx.weights.points[part]
    if (res := _missing(ctx, part, title, field)) is not None:
        return res
    try:
        answer = parse(ctx.sub.answers[field], field)
    except AnswerError as exc:
        return PartResult(part, title, 0.0, pts, f"{exc}: 0 points.")
    w = ctx.weights
    chosen = ctx.reading if readings == key.READINGS else None
    fit = best_fit(views(answer), reference, readings, chosen, w.atol, w.credit)
    if fit is not None:
        return _verdict(part, title, pts, ctx, fit)
    ref = reference(chosen or readings[0], key.GAMMA)
    if readings == key.READINGS:
        other = reference(next(r for r in key.READINGS if r != chosen), key.GAMMA)
        mix = mixed_cells(answer, ref, other, w.atol)
        if mix is not None:
            cells = ", ".join(str(list(c)) for c in mix[1][:6])
            share = w.credit["inconsistent_reading"]
            return PartResult(
                part,
                title,
                round(pts * share, 4),
                pts,
                (
                    f"One reading's values mixed with the other's: entries {cells}"
                    f"{' ...' if len(mix[1]) > 6 else ''} are those of the other reading, the rest "
                    f"those of the {key.READING_NAMES[chosen]}. Use one reading throughout. "
                    f"{share:.0%} of the points kept."
                ),
            )
    if early_stop:
        res = _early_stop(ctx, part, title, pts, answer, ref)
        if res is not None:
            return res
    right = float(np.mean(np.abs(answer - ref) <= w.atol))
    return PartResult(
        part,
        title,
        round(pts * right, 4),
        pts,
        (
            f"Not the key's values, and no recognised mistake explains them: "
            f"{off_entries(answer, ref, w.atol)} (||yours - key||_inf = "
            f"{float(np.max(np.abs(answer - ref))):.4g}). Points in proportion to the entries "
            f"that are right ({right:.0%})."
        ),
    )


def _early_stop(
    ctx: Context, part: str, title: str, pts: float, answer: np.ndarray, ref: np.ndarray
) -> PartResult | None:
    """v* from value iteration stopped too early: an iterate V_t, or below v* everywhere."""
    w = ctx.weights
    gap = float(np.max(np.abs(answer - ref)))
    iterates = key.value_iteration_iterates(ctx.reading)
    errs = np.max(np.abs(iterates - answer[None]).reshape(len(iterates), -1), axis=1)
    t = int(np.argmin(errs[1:])) + 1
    share = w.credit["early_stop"]
    if errs[t] <= w.atol:
        how = f"it equals value iteration's V_{t}, after {t} sweeps from V_0 = 0"
    elif (
        np.all(answer <= ref + w.atol)
        and np.all(answer >= -w.atol)
        and gap <= 0.1 * float(np.max(np.abs(ref)))
    ):
        how = "it lies below v* in every cell, as value iteration from V_0 = 0 stopped early does"
    else:
        return None
    return PartResult(
        part,
        title,
        round(pts * share, 4),
        pts,
        (
            f"Value iteration stopped too early: {how}; it is ||V - v*||_inf = {gap:.4f} away from "
            f"v*. Stop when gamma/(1 - gamma) ||V_t - V_(t-1)||_inf is below the accuracy you want "
            f"(the Q5 bound). {share:.0%} of the points kept."
        ),
    )


# --- the parts ------------------------------------------------------------------------------------


def _values_part(part: str, title: str, index: int, early_stop: bool = False):
    def grade_part(ctx: Context) -> PartResult:
        field, parse, views, ref = _grid_answers()[index]
        return grade_values(ctx, part, title, field, parse, views, ref, early_stop=early_stop)

    return grade_part


def grade_policy_star(ctx: Context) -> PartResult:
    """The optimal actions per cell: every listed action optimal; all ties listed for full marks."""
    part, field = "q6_policy_star", "gridworld.policy_star"
    title = "Q6 optimal actions (gridworld.policy_star)"
    pts = ctx.weights.points[part]
    if (res := _missing(ctx, part, title, field)) is not None:
        return res
    try:
        sets = action_sets(ctx.sub.answers[field], field)
    except AnswerError as exc:
        return PartResult(part, title, 0.0, pts, f"{exc}: 0 points.")
    grid = np.empty((5, 5), dtype=object)
    for r in range(5):
        for c in range(5):
            grid[r, c] = sets[r][c]
    credit = ctx.weights.credit
    best = None
    for reading_ in key.READINGS:
        opt = key.optimal(reading_).actions
        for words, sym_credit, fn in SYMMETRIES:
            view = fn(grid)
            cells = [(view[r, c], opt[r][c]) for r in range(5) for c in range(5)]
            if not all(s <= o for s, o in cells):
                continue
            credits = [sym_credit] if sym_credit else []
            notes = [words] if words else []
            if reading_ != ctx.reading:
                credits.append("inconsistent_reading")
                notes.append(
                    f"these are the optimal actions of the {key.READING_NAMES[reading_]}"
                    ", not of the reading of your other gridworld answers"
                )
            left_out = [
                (r, c, o - s)
                for r, row in enumerate(opt)
                for c, o in enumerate(row)
                if (s := view[r, c]) != o
            ]
            if left_out:
                credits.append("subset_of_ties")
                some = "; ".join(
                    f"[{r}][{c}] also {', '.join(sorted(m))}" for r, c, m in left_out[:4]
                )
                notes.append(f"{len(left_out)} cells leave out tied optimal actions ({some})")
            share = math.prod(credit[k] for k in credits)
            if best is None or share > best[0]:
                best = (share, notes)
    if best is not None:
        share, notes = best
        text = "Correct." if not notes else "Every action listed is optimal; " + "; ".join(notes)
        if share < 1:
            text += f". {share:.0%} of the points kept."
        return PartResult(part, title, round(pts * share, 4), pts, text)
    opt = key.optimal(ctx.reading).actions
    wrong = [(r, c) for r in range(5) for c in range(5) if not grid[r, c] <= opt[r][c]]
    share = 1 - len(wrong) / 25
    where = ", ".join(f"[{r}][{c}]" for r, c in wrong[:6])
    return PartResult(
        part,
        title,
        round(pts * share, 4),
        pts,
        (
            f"{len(wrong)} of 25 cells list an action that is not optimal ({where}"
            f"{' ...' if len(wrong) > 6 else ''}) under the {key.READING_NAMES[ctx.reading]}. "
            f"Points in proportion to the right cells ({share:.0%})."
        ),
    )


def _chain_views(answer: np.ndarray) -> list[View]:
    swap = "the columns are (right, left); expected (left, right)"
    rev = "the rows run E..A; expected A..E (left to right)"
    return [
        View((), (), answer),
        View((swap,), ("action_order",), answer[:, ::-1]),
        View((rev,), ("flipped",), answer[::-1]),
        View((rev, swap), ("flipped", "action_order"), answer[::-1, ::-1]),
    ]


def grade_chain(ctx: Context) -> PartResult:
    """q* of the part-7 chain, against policy iteration on its model."""
    return grade_values(
        ctx,
        "q7_chain_q_star",
        "Q7 chain q* (chain.q_star)",
        "chain.q_star",
        lambda v, n: numbers(v, n, (5, 2), CHAIN_AXES, CHAIN_HINTS),
        _chain_views,
        lambda r, g: key.chain_q_star(g),
        readings=("chain",),
    )


#: The textbook's step sizes (Sutton & Barto, Figures 7.2 and 12.3): the points a submission
#: must give; any other step size of our grid it gives is graded too.
TEXTBOOK_ALPHAS = tuple(f"{a / 10:g}" for a in range(11))


def grade_rms(ctx: Context, part: str, title: str, field: str, param: str) -> PartResult:
    """An RMS-error table ``{param: {alpha: rms}}`` against our study's, within a statistical band.

    Point ``(p, alpha)`` is right when ``|yours - ours| <= k * s * sqrt(2 / R) + atol``: ``s``
    is the standard deviation over our ``R = 100`` runs of one run's error, so
    ``s * sqrt(2 / R)`` is the standard error of the difference of two independent ``R``-run
    means, ``k`` = ``rms_sigmas``. Graded: our points with RMS <= ``rms_graded_below`` (what
    the textbook's figures show), at the textbook's step sizes and at any other of ours given.
    """
    pts = ctx.weights.points[part]
    if (res := _missing(ctx, part, title, field)) is not None:
        return res
    try:
        table = rms_table(ctx.sub.answers[field], field, param)
    except AnswerError as exc:
        return PartResult(part, title, 0.0, pts, f"{exc}: 0 points.")
    w = ctx.weights
    ref = key.random_walk_rms()[field.split(".")[1]]
    band = w.rms_sigmas * ref.std * math.sqrt(2.0 / ref.n_runs) + w.atol
    right, graded, missing, worst = 0, 0, [], None
    for i, p in enumerate(ref.params):
        for j, a in enumerate(ref.alphas):
            given = table.get(p, {}).get(a)
            if ref.mean[i, j] > w.rms_graded_below or (given is None and a not in TEXTBOOK_ALPHAS):
                continue
            graded += 1
            if given is None:
                missing.append(f"{param}={p}, alpha={a}")
                continue
            dev = abs(given - ref.mean[i, j]) / band[i, j]
            if dev <= 1:
                right += 1
            elif worst is None or dev > worst[0]:
                worst = (dev, p, a, given, ref.mean[i, j], band[i, j])
    share = right / graded if graded else 0.0
    score = pts if share >= w.rms_full_share else pts * share
    parts = [
        f"{right} of {graded} graded points within the tolerance ({share:.0%}; "
        f"{w.rms_full_share:.0%} gives full marks)."
    ]
    if missing:
        parts.append(f"Missing: {'; '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}.")
    if worst is not None:
        _, p, a, given, mean, b = worst
        parts.append(
            f"Furthest off: {param}={p}, alpha={a}: yours {given:.4f}, ours {mean:.4f} +- {b:.4f}."
        )
    return PartResult(part, title, round(score, 4), pts, " ".join(parts))


def grade_cartpole(ctx: Context) -> PartResult:
    """The student's greedy agent on unseen seeds of CartPole-v1, in a limited child process."""
    part, title = "q7_cartpole", "Q7 CartPole-v1 greedy agent (policy.py)"
    w = ctx.weights
    pts = w.points[part]
    if ctx.sub.policy is None:
        return PartResult(part, title, 0.0, pts, "policy.py is missing: 0 points.")
    seeds = [w.seed_base + j for j in range(w.episodes)]
    run = run_policy(ctx.sub.folder, seeds, w.time_limit_seconds, w.memory_limit_mb)
    if run.status != "ok":
        return PartResult(part, title, 0.0, pts, f"0 points: {run.reason}.")
    frames = np.asarray(run.frames)
    good = int(np.sum(frames >= w.frames))
    share = good / w.episodes
    text = (
        f"{good} of {w.episodes} episodes on unseen seeds lasted at least {w.frames} frames "
        f"(shortest {int(frames.min())}, median {float(np.median(frames)):g}, longest "
        f"{int(frames.max())})."
    )
    if share < 1:
        text += f" Points in proportion ({share:.0%}); every episode must reach {w.frames}."
    return PartResult(part, title, round(pts * share, 4), pts, text)


#: Every part in the report's order: (weights key, grading function).
PARTS: tuple[tuple[str, Callable[[Context], PartResult]], ...] = (
    ("q3_v_uniform", _values_part("q3_v_uniform", "Q3 uniform policy (gridworld.v_uniform)", 0)),
    ("q3_v_up", _values_part("q3_v_up", "Q3 up-biased policy (gridworld.v_up)", 1)),
    ("q6_v_star", _values_part("q6_v_star", "Q6 v* (gridworld.v_star)", 2, early_stop=True)),
    ("q6_q_star", _values_part("q6_q_star", "Q6 q* (gridworld.q_star)", 3)),
    ("q6_policy_star", grade_policy_star),
    ("q7_chain_q_star", grade_chain),
    ("q7_cartpole", grade_cartpole),
    (
        "ec_n_step_rms",
        lambda ctx: grade_rms(
            ctx,
            "ec_n_step_rms",
            "EC n-step TD RMS (random_walk.n_step_rms)",
            "random_walk.n_step_rms",
            "n",
        ),
    ),
    (
        "ec_lambda_return_rms",
        lambda ctx: grade_rms(
            ctx,
            "ec_lambda_return_rms",
            "EC lambda-return RMS (random_walk.lambda_return_rms)",
            "random_walk.lambda_return_rms",
            "lambda",
        ),
    ),
)


def context(sub: Submission, weights: Weights) -> Context:
    """The submission with the reading its gridworld answers are graded under."""
    ctx = Context(sub, weights)
    if sub.error is None:
        ctx.reading, ctx.reading_why = decide_reading(sub, weights)
    return ctx


def grade(
    sub: Submission, weights: Weights, only: tuple[str, ...] | None = None
) -> list[PartResult]:
    """Grade every part (or those in ``only``) of ``sub``."""
    ctx = context(sub, weights)
    return [fn(ctx) for part, fn in PARTS if only is None or part in only]
