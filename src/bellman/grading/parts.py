"""The graded parts: one function per answer, each returning a :class:`PartResult`.

Every part reads its field with :mod:`.submission` (a bad field scores 0 with a message naming
it; nothing is raised at the student), compares it with :mod:`.key` under the mistakes of
:mod:`.diagnose`, and says in its ``output`` what was right, which mistake was recognised and
where the answer differs, without showing the key. :func:`grade` runs every part; one part's
failure never stops the others.

An answer written to fewer decimals than the tolerance accepts (a table to one decimal, as
Sutton & Barto's figures print them) is judged at the precision it was given: an entry is
right when it is the key rounded to that many decimals (:func:`tolerance`), and the feedback
says so.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import numpy as np

from bellman.grading import key
from bellman.grading.config import Weights
from bellman.grading.containment import CONTAINED
from bellman.grading.diagnose import (
    SYMMETRIES,
    View,
    best_fit,
    grid_views,
    mixed_cells,
    off_entries,
    q_views,
)
from bellman.grading.sandbox import RunLimits, run_policy
from bellman.grading.submission import (
    AnswerError,
    Submission,
    action_sets,
    decimals,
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


class GraderFailure(RuntimeError):
    """The grader, not the submission, could not grade a part (the staff must look)."""


@dataclass
class Context:
    """A submission with its weights and the gridworld reading it is graded under."""

    sub: Submission
    weights: Weights
    reading: str = "in"
    reading_why: str = ""
    log: list[str] = field(default_factory=list)
    """Lines for the staff (the terminal, hidden from students), not for the feedback."""


# --- precision ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tolerance:
    """The largest accepted difference for one answer, and the decimals it is judged at."""

    atol: float
    judged_at: int | None = None
    """Decimals, when the answer is judged at a coarser precision than ``weights.atol``."""

    def note(self) -> str:
        """The feedback's sentence about the precision, if it is a coarse one."""
        if self.judged_at is None:
            return ""
        unit = "decimal" if self.judged_at == 1 else "decimals"
        return (
            f"Judged at the precision you gave ({self.judged_at} {unit}): an entry is right "
            f"when it is the key rounded to {self.judged_at} {unit}."
        )


def tolerance(weights: Weights, given: int | None) -> Tolerance:
    """The tolerance of an answer whose numbers were written with at most ``given`` decimals.

    ``weights.atol`` when it accepts that rounding (``0.5 * 10**-given <= atol``: two decimals
    and more by default); else half a unit of the last decimal given (at least
    ``weights.coarsest_decimals``), plus ``1e-9`` for the float representation, so that an
    entry is right exactly when it is the key rounded to ``given`` decimals.
    """
    if given is None:
        return Tolerance(weights.atol)
    d = max(given, weights.coarsest_decimals)
    half = 0.5 * 10.0**-d
    if half <= weights.atol:
        return Tolerance(weights.atol)
    return Tolerance(half + 1e-9, d)


def _share_after_precision(share: float, tol: Tolerance, weights: Weights) -> float:
    return share * (1 - weights.precision_deduction) if tol.judged_at is not None else share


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
        tol = tolerance(weights, decimals(sub.answers[name]))
        fit = best_fit(views(answer), ref, key.READINGS, None, tol.atol, weights.credit)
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


def _result(
    ctx: Context, part: str, title: str, pts: float, share: float, text: str, tol: Tolerance
) -> PartResult:
    """A part's result: the share after the precision deduction, the feedback's sentences."""
    share = _share_after_precision(share, tol, ctx.weights)
    deducted = tol.judged_at is not None and ctx.weights.precision_deduction > 0
    lines = [text, tol.note()]
    if deducted:
        lines.append(f"{ctx.weights.precision_deduction:.0%} of the points deducted for it.")
    if part.startswith(("q3", "q6")):
        lines.append(f"Reading: {ctx.reading!r} ({ctx.reading_why}).")
    return PartResult(part, title, round(pts * share, 4), pts, " ".join(s for s in lines if s))


def _verdict(part: str, title: str, pts: float, ctx: Context, fit, tol: Tolerance) -> PartResult:
    share = fit.credit(ctx.weights.credit)
    if not fit.credits:
        text = f"Correct: every entry within {tol.atol:.2g} of the key."
    else:
        mistakes = "; ".join(w for w in fit.words if w)
        text = (
            f"Right values up to a recognised mistake: {mistakes}. {share:.0%} of the points kept."
        )
    return _result(ctx, part, title, pts, share, text, tol)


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
    tol = tolerance(w, decimals(ctx.sub.answers[field]))
    chosen = ctx.reading if readings == key.READINGS else None
    fit = best_fit(views(answer), reference, readings, chosen, tol.atol, w.credit)
    if fit is not None:
        return _verdict(part, title, pts, ctx, fit, tol)
    ref = reference(chosen or readings[0], key.GAMMA)
    if readings == key.READINGS:
        other = reference(next(r for r in key.READINGS if r != chosen), key.GAMMA)
        mix = mixed_cells(answer, ref, other, tol.atol)
        if mix is not None:
            cells = ", ".join(str(list(c)) for c in mix[1][:6])
            share = w.credit["inconsistent_reading"]
            text = (
                f"One reading's values mixed with the other's: entries {cells}"
                f"{' ...' if len(mix[1]) > 6 else ''} are those of the other reading, the rest "
                f"those of the {key.READING_NAMES[chosen]}. Use one reading throughout. "
                f"{share:.0%} of the points kept."
            )
            return _result(ctx, part, title, pts, share, text, tol)
    if early_stop:
        t = _sweep(ctx, answer, tol)
        if t is not None:
            share = w.credit["early_stop"]
            text = (
                f"Value iteration stopped too early: it equals value iteration's V_{t}, after "
                f"{t} sweep{'s' if t != 1 else ''} from V_0 = 0. Stop when gamma/(1 - gamma) "
                f"||V_t - V_(t-1)||_inf is below the accuracy you want (the Q5 bound). "
                f"{share:.0%} of the points kept."
            )
            return _result(ctx, part, title, pts, share, text, tol)
    right = float(np.mean(np.abs(answer - ref) <= tol.atol))
    text = (
        f"Not the key's values, and no recognised mistake explains them: "
        f"{off_entries(answer, ref, tol.atol)}. Points in proportion to the entries that are "
        f"right ({right:.0%})."
    )
    return _result(ctx, part, title, pts, right, text, tol)


def _sweep(ctx: Context, answer: np.ndarray, tol: Tolerance) -> int | None:
    """The sweep ``t >= 1`` of value iteration from ``V_0 = 0`` that ``answer`` equals, if any.

    Only a match with an iterate counts: values merely below v* (a hand-written first sweep,
    say) are not credited as value iteration stopped early.
    """
    iterates = key.value_iteration_iterates(ctx.reading)
    errs = np.max(np.abs(iterates - answer[None]).reshape(len(iterates), -1), axis=1)
    t = int(np.argmin(errs[1:])) + 1
    return t if errs[t] <= tol.atol else None


# --- the parts ------------------------------------------------------------------------------------


#: The four numeric gridworld parts: part -> (title, index in :func:`_grid_answers`).
GRID_PARTS = {
    "q3_v_uniform": ("Q3 uniform policy (gridworld.v_uniform)", 0),
    "q3_v_up": ("Q3 up-biased policy (gridworld.v_up)", 1),
    "q6_v_star": ("Q6 v* (gridworld.v_star)", 2),
    "q6_q_star": ("Q6 q* (gridworld.q_star)", 3),
}


def grade_grid(ctx: Context, part: str) -> PartResult:
    """One of :data:`GRID_PARTS`; v* also recognises value iteration stopped early."""
    title, index = GRID_PARTS[part]
    field, parse, views, ref = _grid_answers()[index]
    early = part == "q6_v_star"
    return grade_values(ctx, part, title, field, parse, views, ref, early_stop=early)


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
                (r, c) for r, row in enumerate(opt) for c, o in enumerate(row) if view[r, c] != o
            ]
            if left_out:
                credits.append("subset_of_ties")
                some = ", ".join(f"[{r}][{c}]" for r, c in left_out[:6])
                more = " ..." if len(left_out) > 6 else ""
                notes.append(f"{len(left_out)} cells leave out tied optimal actions ({some}{more})")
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
    tol = tolerance(w, decimals(ctx.sub.answers[field]))
    ref = key.random_walk_rms()[field.split(".")[1]]
    band = w.rms_sigmas * ref.std * math.sqrt(2.0 / ref.n_runs) + tol.atol
    right, graded, missing, off = 0, 0, [], []
    for i, p in enumerate(ref.params):
        for j, a in enumerate(ref.alphas):
            given = table.get(p, {}).get(a)
            if ref.mean[i, j] > w.rms_graded_below or (given is None and a not in TEXTBOOK_ALPHAS):
                continue
            graded += 1
            if given is None:
                missing.append(f"{param}={p}, alpha={a}")
                continue
            if abs(given - ref.mean[i, j]) <= band[i, j]:
                right += 1
            else:
                off.append(f"{param}={p}, alpha={a}")
    share = right / graded if graded else 0.0
    score = 1.0 if share >= w.rms_full_share else share
    parts = [
        f"{right} of {graded} graded points within the tolerance ({share:.0%}; "
        f"{w.rms_full_share:.0%} gives full marks)."
    ]
    if missing:
        parts.append(f"Missing: {'; '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}.")
    if off:
        parts.append(
            f"Outside the tolerance: {'; '.join(off[:5])}{' ...' if len(off) > 5 else ''}."
        )
    return _result(ctx, part, title, pts, score, " ".join(parts), tol)


def grade_cartpole(ctx: Context) -> PartResult:
    """The student's greedy agent on unseen seeds of CartPole-v1, in a limited child process."""
    part, title = "q7_cartpole", "Q7 CartPole-v1 greedy agent (policy.py)"
    w = ctx.weights
    pts = w.points[part]
    if ctx.sub.policy is None:
        return PartResult(part, title, 0.0, pts, "policy.py is missing: 0 points.")
    seeds = [w.seed_base + j for j in range(w.episodes)]
    limits = RunLimits(
        time_seconds=w.time_limit_seconds,
        call_seconds=w.call_time_limit_seconds,
        memory_mb=w.memory_limit_mb,
        folder_mb=w.folder_mb,
    )
    run = run_policy(ctx.sub.folder, seeds, limits)
    if run.status == "not-run":
        raise GraderFailure(run.reason)
    ctx.log.append(f"policy.py ran as {run.level!r}: {CONTAINED[run.level]}")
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


def grade_n_step_rms(ctx: Context) -> PartResult:
    """The extra credit's n-step TD curves."""
    title = "EC n-step TD RMS (random_walk.n_step_rms)"
    return grade_rms(ctx, "ec_n_step_rms", title, "random_walk.n_step_rms", "n")


def grade_lambda_return_rms(ctx: Context) -> PartResult:
    """The extra credit's offline lambda-return curves."""
    title = "EC lambda-return RMS (random_walk.lambda_return_rms)"
    return grade_rms(ctx, "ec_lambda_return_rms", title, "random_walk.lambda_return_rms", "lambda")


#: Every part in the report's order: (weights key, grading function).
PARTS: tuple[tuple[str, Callable[[Context], PartResult]], ...] = (
    *((p, partial(grade_grid, part=p)) for p in GRID_PARTS),
    ("q6_policy_star", grade_policy_star),
    ("q7_chain_q_star", grade_chain),
    ("q7_cartpole", grade_cartpole),
    ("ec_n_step_rms", grade_n_step_rms),
    ("ec_lambda_return_rms", grade_lambda_return_rms),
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
