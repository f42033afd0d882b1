"""Recognising the common mistakes: which key, under which mistakes, an answer matches.

An answer is compared with the key under every combination of the mistakes a TA knows
(a transposed or flipped grid, the action columns in another order, the other gridworld
reading, a discount other than 0.9). The combination that explains the answer within the
tolerance and keeps the most credit wins; the feedback names each mistake in it. A
discount is found by a search over 0.50, 0.51, ..., 0.99, 0.995, 0.999 refined by a bounded
scalar minimisation of the largest difference, so the feedback says which discount fits.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from bellman.envs.gridworld import ACTIONS
from bellman.grading.key import GAMMA, GAMMA_GRID, READING_NAMES

#: The eight symmetries of the square, as (words for the feedback, credit key, function).
SYMMETRIES: tuple[tuple[str, str | None, Callable[[np.ndarray], np.ndarray]], ...] = (
    ("", None, lambda g: g),
    ("the grid is transposed (rows and columns swapped)", "transposed", lambda g: g.swapaxes(0, 1)),
    ("row 0 is at the bottom (the grid is upside down)", "flipped", lambda g: g[::-1]),
    ("column 0 is at the right (the grid is mirrored)", "flipped", lambda g: g[:, ::-1]),
    ("the grid is rotated by 180 degrees", "flipped", lambda g: g[::-1, ::-1]),
    ("the grid is rotated by a quarter turn", "flipped", lambda g: np.rot90(g, 1, axes=(0, 1))),
    ("the grid is rotated by a quarter turn", "flipped", lambda g: np.rot90(g, 3, axes=(0, 1))),
    (
        "the grid is transposed about the other diagonal",
        "transposed",
        lambda g: g[::-1, ::-1].swapaxes(0, 1),
    ),
)


@dataclass(frozen=True)
class View:
    """The answer undone by a candidate set of mistakes, so it can be compared with the key."""

    words: tuple[str, ...]
    credits: tuple[str, ...]
    array: np.ndarray


@dataclass(frozen=True)
class Fit:
    """A combination of mistakes that explains the answer within the tolerance."""

    words: tuple[str, ...]
    credits: tuple[str, ...]
    reading: str
    gamma: float

    def credit(self, table: dict[str, float]) -> float:
        """The share of the points kept: the product of the mistakes' credits."""
        out = 1.0
        for c in self.credits:
            out *= table[c]
        return out


def grid_views(answer: np.ndarray) -> list[View]:
    """The answer under each of the square's eight symmetries (a 5x5 grid or 5x5xA)."""
    out = []
    for words, credit, fn in SYMMETRIES:
        out.append(View((words,) if words else (), (credit,) if credit else (), fn(answer)))
    return out


def q_views(answer: np.ndarray) -> list[View]:
    """A ``(25, 4)`` q-table under the symmetries of its grid and every order of its columns.

    ``view.array[:, j]`` is the student's column ``order[j]``: if the student's columns are
    (south, north, east, west), the view with that order puts them back in the key's order.
    """
    grid = answer.reshape(5, 5, len(ACTIONS))
    out = []
    for perm in itertools.permutations(range(len(ACTIONS))):
        # The student's column k holds the action named order[k].
        order = [ACTIONS[p] for p in perm]
        undo = np.argsort(perm)
        words_a = (
            ()
            if perm == tuple(range(4))
            else (
                f"the action columns are in the order "
                f"{', '.join(order)} (expected "
                f"{', '.join(ACTIONS)})",
            )
        )
        credit_a = () if not words_a else ("action_order",)
        for v in grid_views(grid):
            out.append(
                View(v.words + words_a, v.credits + credit_a, v.array[..., undo].reshape(25, 4))
            )
    return out


def best_fit(
    views: Sequence[View],
    reference: Callable[[str, float], np.ndarray],
    readings: Sequence[str],
    chosen: str | None,
    atol: float,
    table: dict[str, float],
) -> Fit | None:
    """The best-credited combination of mistakes explaining the answer, or ``None``.

    Parameters
    ----------
    views
        The answer under each candidate transformation.
    reference
        ``reference(reading, gamma)``: the key's answer at a discount, same shape as a view.
    readings
        The gridworld readings to try (``("in", "enter")``; one entry for other questions).
    chosen
        The reading the rest of the submission uses; a fit under another one carries the
        ``inconsistent_reading`` mistake. ``None``: either reading is fine.
    atol
        Largest accepted absolute difference.
    table
        Credit of each mistake, for ranking the candidates.
    """
    stack = np.stack([v.array for v in views])  # (V, ...)
    fits: list[Fit] = []
    for reading in readings:
        if chosen is not None and reading != chosen:
            other_words = (
                f"these are the values of the {READING_NAMES[reading]}, not of the reading "
                "of your other gridworld answers",
            )
            other_credit: tuple[str, ...] = ("inconsistent_reading",)
        else:
            other_words, other_credit = (), ()
        err = _max_err(stack, reference(reading, GAMMA))
        hits = np.flatnonzero(err <= atol)
        for i in hits:
            v = views[i]
            fits.append(Fit(v.words + other_words, v.credits + other_credit, reading, GAMMA))
        if hits.size:
            continue
        grid = np.stack([_max_err(stack, reference(reading, g)) for g in GAMMA_GRID])  # (G, V)
        g_idx, v_idx = np.unravel_index(np.argmin(grid), grid.shape)
        v = views[int(v_idx)]
        g0 = GAMMA_GRID[int(g_idx)]
        res = minimize_scalar(
            lambda g, a=v.array, r=reading: float(np.max(np.abs(a - reference(r, float(g))))),
            bounds=(max(0.0, g0 - 0.01), min(0.9999, g0 + 0.01)),
            method="bounded",
            options={"xatol": 1e-7},
        )
        g = float(res.x)
        if res.fun <= atol and abs(g - GAMMA) >= 0.002:
            words = (f"the values fit gamma = {g:.3f}; the assignment's gamma is {GAMMA}",)
            fits.append(
                Fit(
                    v.words + words + other_words,
                    v.credits + ("gamma",) + other_credit,
                    reading,
                    g,
                )
            )
    if not fits:
        return None
    return max(fits, key=lambda f: (f.credit(table), -len(f.credits), f.reading == chosen))


def _max_err(stack: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.max(np.abs(stack - ref[None]).reshape(stack.shape[0], -1), axis=1)


def mixed_cells(
    answer: np.ndarray, first: np.ndarray, second: np.ndarray, atol: float
) -> tuple[list[tuple[int, ...]], list[tuple[int, ...]]] | None:
    """Cells matching only ``first`` and cells matching only ``second`` (two readings mixed).

    ``None`` unless every cell matches one of them and both lists are non-empty.
    """
    a = np.abs(answer - first) <= atol
    b = np.abs(answer - second) <= atol
    if np.all(a | b) and np.any(a & ~b) and np.any(b & ~a):
        return [tuple(map(int, i)) for i in np.argwhere(a & ~b)], [
            tuple(map(int, i)) for i in np.argwhere(b & ~a)
        ]
    return None


def off_entries(answer: np.ndarray, ref: np.ndarray, atol: float, shown: int = 6) -> str:
    """Feedback for an unexplained answer: how many entries are off and where (the first few).

    Nothing of the key is shown: not its values, nor how far an entry is from them.
    """
    bad = np.abs(answer - ref) > atol
    cells = ["".join(f"[{int(i)}]" for i in idx) for idx in np.argwhere(bad)[:shown]]
    more = " ..." if int(bad.sum()) > shown else ""
    return (
        f"{int(bad.sum())} of {bad.size} entries differ from the key by more than {atol:.2g} "
        f"({', '.join(cells)}{more})"
    )
