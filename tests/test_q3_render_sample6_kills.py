"""Q3's renderer: every claim with a numeric boundary, decided exactly where its statement puts it.

Written against a survivor of a sixth random mutation sample of ``bellman.reporting.sections.q3``
("B is worth more than its +5" judged with ``>= 5``), aimed at the class it stands for: the
strict and non-strict boundaries of the claims. For every claim whose statement compares a
number with a bound that a float can hit exactly, the data are edited to put the number ON the
bound and just past it (``math.nextafter``) on the other side:

- a strict statement ("worth more than", "less than", "negative", "positive", "below", "no
  longer the best", "stand out") is refused on the bound and holds one float inside it;
- a non-strict one ("within 2%", "within a factor 1.5", "the highest", "at most three") holds on
  the bound and is refused one float (or one cell) past it.

Each edit keeps every other claim true (what else it has to touch is said beside it), so that a
refusal names the claim under test. Each test renders the section in its own body; the study's
output is computed once per module by the fixture of ``test_q3_render_sample_kills.py``.
"""

from __future__ import annotations

import copy
import json
import math

import pytest

import test_q3_render_sample_kills as _base
from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import q3

results = _base.results  # the fixture (a study run once per module)

# Figure 2: A = (0,1) -> A' = (4,1), B = (0,3) -> B' = (2,3); a 5 x 5 board.
A, A_PRIME, B = (0, 1), (4, 1), (0, 3)
ATOL = 1e-9  # q3.SAME_VALUES_ATOL: "improves a cell", "coincide", "the highest" up to round-off
RTOL = 1e-10  # q3.ROUNDING_ATOL: "the term sum equals the solved value up to rounding"
UP = math.inf
DOWN = -math.inf


def _set(grid: list[list[float]], cell: tuple[int, int], x: float) -> None:
    grid[cell[0]][cell[1]] = x


def _row(g: dict, gamma: str) -> dict:
    return g["long_run"]["uniform"]["mean_value_by_gamma"][gamma]


def _smallest_gamma_values(g: dict) -> list[list[float]]:
    return min(g["gamma_sweep"].values(), key=lambda r: r["gamma"])["v_uniform"]


# --- the edits: each puts one claim's number on (or one float past) its bound ---------------


def _v_a(x):  # v(A) under the uniform policy, against "worth less than its immediate +10"
    return lambda g: _set(g["v_uniform"], A, x)


def _v_b(x):  # v(B), against "worth more than its +5"
    return lambda g: _set(g["v_uniform"], B, x)


def _v_a_prime(x):
    # v(A'), against "negative". A' = (4,1) is a bottom edge cell, which must stay below its
    # inward neighbour (3,1) (worth -0.44): (3,1) is raised to 0, still above (3,0) = -0.97 and
    # (4,0) = -1.86, whose inward neighbour it is too, and below v_up(3,1) = 6.03.
    def edit(g):
        _set(g["v_uniform"], (3, 1), 0.0)
        _set(g["v_uniform"], A_PRIME, x)

    return edit


def _losers(cells):
    # The up-biased policy "better almost everywhere (in all but at most three cells)": it
    # already fails to improve (0,0) and (0,4); each cell listed is made one more loser, its
    # v_up put at v_uniform + ATOL, which is not MORE than the tolerance above it.
    def edit(g):
        for r, c in cells:
            g["v_up"][r][c] = g["v_uniform"][r][c] + ATOL

    return edit


def _recursion(key, x):  # "the term sum equals the solved value up to rounding" (< 1e-10)
    return lambda g: g["recursion_check"][key].__setitem__("difference", x)


def _greedy_gap(x):
    # "the greedy step's values coincide with the hand-designed policy's" (max |diff| < 1e-9):
    # at (0,0) the hand policy's value is set to 0 and the greedy one's to x; elsewhere they
    # agree to round-off. 0 stays below v*(0,0) = 22.0.
    def edit(g):
        comp = g["policy_comparison"]
        comp["toward_a"]["values"][0][0] = 0.0
        comp["greedy_uniform"]["values"][0][0] = x

    return edit


def _best_mean(x):
    # "the hand-designed and the greedy policy have the highest mean value" (hand >= best -
    # ATOL): the hand policy's mean set to 0, the greedy one's to x, every other one to -1.
    def edit(g):
        for name, row in g["policy_comparison"].items():
            row["mean"] = {"toward_a": 0.0, "greedy_uniform": x}.get(name, -1.0)

    return edit


def _enter_a(x):
    # "A itself is no longer the best cell" (v(A) < max) in the alternate reading: the
    # maximum is moved to (0,0), next to A (so "the maximum sits next to A" still holds, and
    # np.argmax, taking the first of equal values, finds it there), A put at x.
    def edit(g):
        _set(g["v_uniform_enter"], (0, 0), 6.0)
        _set(g["v_uniform_enter"], A, x)

    return edit


def _small_gamma_b(x):
    # "at the smallest gamma A and B are the two best cells" (min(v(A), v(B)) > every other):
    # v(B) = 5.01 put at x, against the best other cell (0,2) = 1.90.
    def edit(g):
        grid = _smallest_gamma_values(g)
        _set(grid, B, x(grid[0][2]))

    return edit


def _rho(rho, scaled=None):
    # rho of the uniform policy. "the walls outweigh the income of A and B" (walls = rho - income
    # < 0 and |walls| > income): rho = 0 makes |walls| = income exactly. "(1-gamma) times the
    # mean approaches rho: within 2%" is judged on the largest gamma's scaled mean, set beside.
    def edit(g):
        g["long_run"]["uniform"]["average_reward"] = rho
        if scaled is not None:
            _row(g, "0.9999")["scaled_mean"] = scaled

    return edit


def _income(g: dict) -> float:
    """10 d(A) + 5 d(B), d the uniform policy's stationary distribution."""
    d = g["long_run"]["uniform"]["stationary"]
    return 10.0 * d[A[0]][A[1]] + 5.0 * d[B[0]][B[1]]


def _rho_above_income(factor):
    # rho = factor * income > income: the walls' share rho - income is positive, the -1's do
    # not outweigh anything even when |walls| > income (factor 3: walls = 2 income).
    def edit(g):
        g["long_run"]["uniform"]["average_reward"] = factor * _income(g)

    return edit


def _rho_up(x):
    return lambda g: g["long_run"]["up"].__setitem__("average_reward", x)


def _spreads(spreads):
    # "the spread max - min stays within a factor 1.5 over the gammas": each row's min put at
    # 0 and its max at the spread, so max - min is the spread exactly.
    def edit(g):
        for gamma, s in zip(("0.9", "0.99", "0.999", "0.9999"), spreads, strict=True):
            _row(g, gamma)["min"], _row(g, gamma)["max"] = 0.0, s

    return edit


def _last_spread(spread):
    # "at the largest gamma the spread is small (below a fifth of |mean|)": mean -50, a fifth
    # of |mean| = 10; the other spreads (10.8 to 10.9) stay within 1.5 times the new one.
    def edit(g):
        row = _row(g, "0.9999")
        row["mean"], row["min"], row["max"] = -50.0, 0.0, spread

    return edit


def _mean_at_gamma(x):  # "still positive at the main gamma" (0.9)
    return lambda g: _row(g, "0.9").__setitem__("mean", x)


def _negative_mean(x):
    # "negative at some gamma of the table": 0.999's mean put at x, and the largest gamma's
    # mean made +100 (its spread of 10.9 stays below 100 / 5).
    def edit(g):
        _row(g, "0.999")["mean"] = x
        _row(g, "0.9999")["mean"] = 100.0

    return edit


# (claim, edit, holds): on the bound, then one float (or one cell) on the other side.
BOUNDARIES = [
    ("uniform_a_below_ten", _v_a(10.0), False),
    ("uniform_a_below_ten", _v_a(math.nextafter(10.0, DOWN)), True),
    ("uniform_a_prime_negative", _v_a_prime(0.0), False),
    ("uniform_a_prime_negative", _v_a_prime(-0.0), False),
    ("uniform_a_prime_negative", _v_a_prime(math.nextafter(0.0, DOWN)), True),
    ("uniform_b_above_five", _v_b(5.0), False),
    ("uniform_b_above_five", _v_b(math.nextafter(5.0, UP)), True),
    ("up_gain_almost_everywhere", _losers([(0, 2)]), True),  # three losers: at most three
    ("up_gain_almost_everywhere", _losers([(0, 2), (1, 0)]), False),  # four
    ("recursion_up_rounding", _recursion("up", RTOL), False),
    ("recursion_up_rounding", _recursion("up", -RTOL), False),  # |difference|
    ("recursion_up_rounding", _recursion("up", math.nextafter(RTOL, 0.0)), True),
    ("greedy_equals_hand", _greedy_gap(ATOL), False),
    ("greedy_equals_hand", _greedy_gap(math.nextafter(ATOL, 0.0)), True),
    ("hand_and_greedy_best", _best_mean(ATOL), True),  # 0 >= 1e-9 - 1e-9 = 0
    ("hand_and_greedy_best", _best_mean(math.nextafter(ATOL, UP)), False),
    ("enter_a_not_max", _enter_a(6.0), False),
    ("enter_a_not_max", _enter_a(math.nextafter(6.0, DOWN)), True),
    ("small_gamma_ab_stand_out", _small_gamma_b(lambda best: best), False),
    ("small_gamma_ab_stand_out", _small_gamma_b(lambda best: math.nextafter(best, UP)), True),
    ("walls_outweigh_ab", _rho(0.0), False),
    ("walls_outweigh_ab", _rho(-1e-12, scaled=-1e-12), True),
    ("walls_outweigh_ab", _rho_above_income(3.0), False),  # walls > 0 although |walls| > income
    ("up_rho_positive", _rho_up(0.0), False),
    ("up_rho_positive", _rho_up(math.nextafter(0.0, UP)), True),
    # rho = -50: 2% of |rho| is 1 (0.02 * 50 rounds to 1.0 exactly), scaled mean -51 is on it.
    ("scaled_mean_tends_to_rho", _rho(-50.0, scaled=-51.0), True),
    ("scaled_mean_tends_to_rho", _rho(-50.0, scaled=math.nextafter(-51.0, DOWN)), False),
    ("spread_bounded", _spreads([2.0, 3.0, 2.0, 2.0]), True),  # 3 = 1.5 * 2
    ("spread_bounded", _spreads([2.0, math.nextafter(3.0, UP), 2.0, 2.0]), False),
    ("spread_small_at_largest_gamma", _last_spread(10.0), False),
    ("spread_small_at_largest_gamma", _last_spread(math.nextafter(10.0, 0.0)), True),
    ("uniform_mean_positive_at_gamma", _mean_at_gamma(0.0), False),
    ("uniform_mean_positive_at_gamma", _mean_at_gamma(math.nextafter(0.0, UP)), True),
    ("uniform_mean_turns_negative", _negative_mean(0.0), False),
    ("uniform_mean_turns_negative", _negative_mean(math.nextafter(0.0, DOWN)), True),
]


@pytest.mark.parametrize(
    ("claim", "edit", "holds"),
    BOUNDARIES,
    ids=[f"{c}-{'holds' if h else 'refused'}-{i}" for i, (c, _, h) in enumerate(BOUNDARIES)],
)
def test_q3_claim_decided_exactly_at_its_boundary(results, claim, edit, holds):
    r = copy.deepcopy(results)
    edit(r["gridworld"])
    if holds:
        record = json.loads(q3.render(r)["claims_q3.json"])
        (d,) = [d for d in record["claims"] if d["name"] == claim]
        assert d["holds"] is True
    else:
        with pytest.raises(ClaimError, match=f"claim q3:{claim} is contradicted"):
            q3.render(r)


def test_q3_up_gain_on_the_tolerance_is_no_gain(results):
    # v_up exactly ATOL above v_uniform is not an improvement ("more than round-off"): the
    # cell joins the losers recorded (row-major order) and is named in the losers macro.
    r = copy.deepcopy(results)
    _losers([(0, 2)])(r["gridworld"])
    out = q3.render(r)
    rec = {d["name"]: d for d in json.loads(out["claims_q3.json"])["claims"]}
    assert rec["up_gain_almost_everywhere"]["numbers"] == {"losers": [[0, 0], [0, 2], [0, 4]]}
    assert r"\newcommand{\QThreeUpLosers}{$(0,0)$, $(0,2)$ and $(0,4)$}" in out["q3_macros.tex"]
