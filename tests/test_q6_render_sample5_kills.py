"""Q6's renderer, class by class: every number macro, every claim's statement, the trajectories.

Written against survivors of a fifth random mutation sample of
``bellman.reporting.sections.q6`` (a gamma macro that typeset its digit count, a value macro
with a decimal too many, a claim's statement changed, the VI/PI tolerance taken as strict, the
sweep-scaling factor loosened, a trajectories header garbled), aimed at the classes they stand
for:

1. every number macro of ``q6_macros.tex`` equals the number worked out by a route of its own
   (the closed forms of report/q6.tex solved here by breadth-first search and a fixed point,
   the error curves re-read with numpy, counts taken from list lengths), with the decimals the
   report shows for it;
2. every claim's statement is the sentence report/q6.tex makes (quoted here, and found in the
   .tex), and the claims' boundaries are where their statements put them;
3. each header of the trajectories tables names what its column holds: the column is
   recomputed from the quantity the header names.

Each test renders the section itself (mutmut credits a module-scoped fixture's calls to the
first test that uses it only); the study's fragment is computed once, as plain JSON.
"""

from __future__ import annotations

import json
import math
import re
from collections import deque

import numpy as np
import pytest

import test_q6_render_sample3_kills as _base
from bellman import paths
from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import q6
from helpers import fixed_by_hand as _fixed
from helpers import parse_macros
from helpers import sci_by_hand as _sci

fragment, results = _base.fragment, _base.results  # the fixtures (the study run once per module)

# The gridworld of the assignment's Figure 2: A = (0,1) -> A' = (4,1) pays 10,
# B = (0,3) -> B' = (2,3) pays 5; a 5 x 5 board.
N = 5
SPECIAL = {"A": ((0, 1), (4, 1), 10.0), "B": ((0, 3), (2, 3), 5.0)}
WORDS = {"0.5": "Half", "0.9": "Nine", "0.99": "NinetyNine"}

# Where the decimals come from (report/q6.tex):
VALUE = 2  # values and worths are quoted to two decimals ("v_*(A) = 24.42"), like the tables
ERROR = 1  # errors and differences: two significant digits (fmt_sci with 1 decimal)
TOL = 0  # tolerances and the ratio gap: one significant digit (fmt_sci with no decimal)


def _int(n: int) -> str:
    """Thin-space thousands separators (tex.py's ``fmt_int``): 2978 -> ``2\\,978``."""
    return f"{n:,}".replace(",", "\\,")


# ---------------------------------------------------------------------------------------------
# 1. Number macros, by the closed forms of report/q6.tex.


def _moves(src, dst, avoid) -> int:
    """Fewest moves from ``src`` to ``dst`` on the board, never stepping on ``avoid``."""
    seen, todo = {src: 0}, deque([src])
    while todo:
        r, c = todo.popleft()
        for dr, dc in ((-1, 0), (1, 0), (0, 1), (0, -1)):
            nxt = (r + dr, c + dc)
            if 0 <= nxt[0] < N and 0 <= nxt[1] < N and nxt != avoid and nxt not in seen:
                seen[nxt] = seen[(r, c)] + 1
                todo.append(nxt)
    return seen[dst]


def _k(s, target: str, interp: str) -> int:
    """k(s, T) of report/q6.tex: steps from s up to and including the rewarded one.

    Main reading: the moves to T (avoiding the other special cell) plus the action in T.
    Alternate: the moves until the one entering T; from T itself, a step out and one back.
    """
    cell = SPECIAL[target][0]
    other = SPECIAL["B" if target == "A" else "A"][0]
    if interp == "in":
        return _moves(s, cell, other) + 1
    return 2 if s == cell else _moves(s, cell, other)


def _worths(gamma: float, interp: str) -> dict[str, float]:
    """W_T = R_T + gamma max_U gamma^(k(T',U)-1) W_U, solved by iterating the fixed point."""
    w = {"A": 0.0, "B": 0.0}
    disc = {(t, u): gamma ** (_k(SPECIAL[t][1], u, interp) - 1) for t in w for u in w}
    for _ in range(4_000):  # a contraction by gamma <= 0.99: 0.99^4000 ~ 4e-18
        w = {t: SPECIAL[t][2] + gamma * max(disc[t, u] * w[u] for u in w) for t in w}
    return w


def _value(s, gamma: float, interp: str, w: dict[str, float]) -> float:
    """v_*(s) = max_T gamma^(k(s,T)-1) W_T; in the main reading A and B are worth W_A, W_B."""
    for t, (cell, _, _) in SPECIAL.items():
        if interp == "in" and s == cell:
            return w[t]
    return max(gamma ** (_k(s, t, interp) - 1) * w[t] for t in w)


def _target_b(gamma: float, interp: str) -> str:
    """Where B' heads: the U that maximizes gamma^(k(B',U)-1) W_U."""
    w = _worths(gamma, interp)
    return max(w, key=lambda u: gamma ** (_k(SPECIAL["B"][1], u, interp) - 1) * w[u])


def _expected_macros(g: dict) -> dict[str, str]:
    gamma = g["v_star_gamma"]
    exp = {
        "QSixGamma": _fixed(gamma, 1),  # "gamma = 0.9", as the captions write it
        "QSixTol": _sci(g["vi_tol"], TOL),
        "QSixTieTol": _sci(g["tie_atol"], TOL),
        "QSixRatioFloor": "1 \\times 10^{-6}",  # RATIO_FLOOR = 1e-6, documented in q6.py
        # One residual per sweep: the number of sweeps is the residuals' count.
        "QSixIterations": _int(len(g["vi_residuals"])),
        "QSixIterationsEnter": _int(g["vi_iterations_enter"]),
        "QSixPIIterations": _int(g["pi_iterations"]),
        # The error curves are measured against policy iteration's v*, so the last error at the
        # main gamma is the VI/PI difference (the figure's caption).
        "QSixVIPIDiff": _sci(g["vi_errors_by_gamma"]["0.9"][-1], ERROR),
        "QSixVIPIDiffEnter": _sci(g["vi_pi_max_diff_enter"], ERROR),
        # Every trajectory has H rewards; the starts are distinct.
        "QSixHorizon": _int(len(g["trajectories"][0]["rewards"])),
        "QSixSeed": str(g["trajectory_seed"]),
        "QSixNStarts": _int(len({tuple(t["start"]) for t in g["trajectories"]})),
    }
    for key, word in WORDS.items():
        e = np.asarray(g["vi_errors_by_gamma"][key], dtype=float)
        bound = e[0] * float(key) ** np.arange(e.size)
        keep = e > 1e-6
        # The discount as the study names it: 0.5, 0.9, 0.99 (no trailing zero, no digit lost).
        exp[f"QSixGamma{word}"] = key
        exp[f"QSixIterations{word}"] = _int(len(g["vi_residuals_by_gamma"][key]))
        exp[f"QSixFinalError{word}"] = _sci(e[-1], ERROR)  # the error after the last sweep
        exp[f"QSixRatioGap{word}"] = _sci(np.max(np.abs(e[keep] / bound[keep] - 1)), TOL)
        exp[f"QSixClosedDiff{word}"] = _sci(
            g["closed_forms"]["in"]["max_abs_diff_by_gamma"][key], ERROR
        )
        exp[f"QSixClosedDiffEnter{word}"] = _sci(
            g["closed_forms"]["enter"]["max_abs_diff_by_gamma"][key], ERROR
        )
        exp[f"QSixTargetB{word}"] = _target_b(float(key), "in")
    for interp, suffix, vkey in (("in", "", "v_star"), ("enter", "Enter", "v_star_enter")):
        w = _worths(gamma, interp)
        v = np.asarray(g[vkey], dtype=float)
        (a, a_prime, _), (b, b_prime, _) = SPECIAL["A"], SPECIAL["B"]
        for name, cell in (("A", a), ("Aprime", a_prime), ("B", b), ("Bprime", b_prime)):
            hand = _value(cell, gamma, interp, w)
            assert v[cell] == pytest.approx(hand, abs=1e-8)  # the closed form is v*
            exp[f"QSixV{name}{suffix}"] = _fixed(hand, VALUE)
        exp[f"QSixWA{suffix}"] = _fixed(w["A"], VALUE)
        exp[f"QSixWB{suffix}"] = _fixed(w["B"], VALUE)
        exp[f"QSixStepsAA{suffix}"] = _int(_k(a_prime, "A", interp))
        exp[f"QSixStepsAAless{suffix}"] = _int(_k(a_prime, "A", interp) - 1)
        exp[f"QSixStepsBA{suffix}"] = _int(_k(b_prime, "A", interp))
        exp[f"QSixStepsBB{suffix}"] = _int(_k(b_prime, "B", interp))
        # Over the whole grid, closed forms against value iteration.
        closed = np.asarray(g["closed_forms"][interp]["v_star"], dtype=float)
        exp[f"QSixClosedDiff{suffix}"] = _sci(np.max(np.abs(closed - v)), ERROR)
        exp[f"QSixTargetB{suffix}"] = _target_b(gamma, interp)
    w = _worths(gamma, "in")
    corner = (0, N - 1)
    exp["QSixVCornerNE"] = _fixed(_value(corner, gamma, "in", w), VALUE)  # gamma v*(B)
    k_round = _k(corner, "A", "in")  # round B to A: south, three west, north, then A's action
    exp["QSixVCornerNEviaA"] = _fixed(gamma ** (k_round - 1) * w["A"], VALUE)
    exp["QSixCornerPowA"] = _int(k_round - 1)
    return exp


def test_q6_every_number_macro_by_an_independent_route(fragment):
    out = q6.render({"gridworld": json.loads(json.dumps(fragment))})
    got = parse_macros(out["q6_macros.tex"])
    exp = _expected_macros(fragment)
    # Hand anchors of the closed forms (gamma = 0.9): W_A = 10 / (1 - 0.9^5) = 24.42,
    # W_B = 5 + 0.9^5 W_A = 19.42; alternate: 10 / (1 - 0.9^4) = 29.08, 5 / (1 - 0.9^2) = 26.32.
    assert (exp["QSixWA"], exp["QSixWB"]) == ("24.42", "19.42")
    assert (exp["QSixWAEnter"], exp["QSixWBEnter"]) == ("29.08", "26.32")
    assert (exp["QSixTargetBHalf"], exp["QSixTargetB"], exp["QSixTargetBEnter"]) == ("B", "A", "B")
    assert got == exp  # every macro, none missing, none extra


# ---------------------------------------------------------------------------------------------
# 2. Claims: the statement each claim records, and the sentence of the report it decides.

# name (or name prefix) -> (the statement, written from the report's wording; the report's
# sentence it stands for, as report/q6.tex has it, whitespace aside)
STATEMENTS = {
    "vi_pi_agree": (
        "policy iteration's values agree with value iteration's to the tolerance",
        r"values that differ from value iteration's by at most $\QSixVIPIDiff$",
    ),
    "error_below_bound_": (
        "the error never rises above the bound gamma^t ||V_0 - v*||",
        "the error never rises above it",
    ),
    "error_on_bound_": (
        "the error sits on the bound (relative gap below 1%) while above the floor",
        r"it sits on it: while the error is above $\QSixRatioFloor$",
    ),
    "a_posteriori_above_error_": (
        "the a-posteriori estimate stays above the error",
        "The dotted estimate stays above the error",
    ),
    "final_error_below_tol_": (
        "the final error is below the tolerance",
        r"each below $\varepsilon=\QSixTol$",
    ),
    "sweeps_grow_with_gamma": (
        "the sweeps needed grow with gamma",
        r"sweeps for $\gamma=\QSixGammaHalf,\QSixGammaNine,\QSixGammaNinetyNine$, growing",
    ),
    "sweeps_like_one_over_log": (
        "the sweeps grow like 1/log(1/gamma): T log(1/gamma) stays within a factor 1.5",
        r"growing like $1/\log(1/\gamma)$",
    ),
    "initial_error_is_v_star_a": (
        "||V_0 - v*|| = v*(A) (V_0 = 0, and A has the largest optimal value)",
        r"$\gamma^t v_*(\mathrm{A})=\gamma^t\supnorm{V_0-v_*}$",
    ),
    "no_bump_": (
        "no trajectory ever bumps into the edge (no reward -1)",
        "No trajectory ever bumps into the edge (no reward $-1$",
    ),
    "bootstrap_gives_v_": (
        "the discounted rewards plus gamma^H v*(s_H) give back v* of the start",
        r"the discounted rewards of each segment plus $\gamma^H v_*(s_H)$ give back $v_*$ of "
        "the start",
    ),
    "shortest_path_from_": (
        "every start walks a shortest path to A and collects +10 there",
        "every start walks a shortest path to A, acts once in A to collect $+10$",
    ),
    "only_corner_heads_for_b": (
        "the corner (0,4) is the only cell (besides B) that heads for B",
        "the corner $(0,4)$, the only cell that heads for B",
    ),
    "enter_right_columns_head_for_b": (
        "in the alternate reading the cells of the two right-hand columns (B excepted) head for "
        "B, the others for A",
        "the cells of the two right-hand columns (B itself excepted) therefore head for B, the "
        "others for A",
    ),
    "a_cycle_not_twice_b": (
        "A pays twice as much on a cycle that is not twice as long",
        "A pays twice as much on a cycle that is not twice as long",
    ),
    "b_prime_as_far_as_a_prime": (
        "B' is as far from A as A' is",
        "since B$'$ is as far from A as A$'$ is",
    ),
    "corner_b_wins": (
        "at the corner (0,4) going to B beats going round it to A",
        "The corner $(0,4)$ is the one cell for which B wins",
    ),
    "return_to_b_worth_less": (
        "from B', returning to B is worth less than heading for A",
        r"and returning to B ($k(\mathrm{B}',\mathrm{B})=\QSixStepsBB$) is worth less",
    ),
    "b_prime_changes_mind": (
        "at the smallest gamma B' heads elsewhere than at the main gamma",
        r"At $\gamma=\QSixGammaHalf$ the main interpretation changes its mind at B$'$",
    ),
    "tie_at_bottom_left": (
        "from (4,0) both north and east are optimal",
        "(north or east from $(4,0)$, for instance) both actions are optimal",
    ),
    "closed_forms_agree_": (
        "the closed forms agree with value iteration to within the tolerance",
        r"over the whole grid they agree to $\QSixClosedDiff$",
    ),
}


def _statement(name: str) -> tuple[str, str]:
    (key,) = [k for k in STATEMENTS if name == k or (k.endswith("_") and name.startswith(k))]
    return STATEMENTS[key]


def _report_text() -> str:
    text = "".join(p.read_text(encoding="utf-8") for p in sorted(paths.REPORT.rglob("*.tex")))
    return " ".join(text.split())


def test_q6_every_claim_states_the_sentence_the_report_makes(fragment):
    out = q6.render({"gridworld": json.loads(json.dumps(fragment))})
    record = json.loads(out["claims_q6.json"])
    prose = _report_text()
    assert record["section"] == "q6" and record["claims"]
    for d in record["claims"]:
        statement, sentence = _statement(d["name"])
        assert d["statement"] == statement, d["name"]
        assert " ".join(sentence.split()) in prose, d["name"]
        assert d["holds"] is True


def _render_claims(g: dict) -> dict[str, dict]:
    out = q6.render({"gridworld": g})
    return {d["name"]: d for d in json.loads(out["claims_q6.json"])["claims"]}


def test_q6_vi_pi_difference_equal_to_the_tolerance_agrees(fragment):
    # "agree ... to the tolerance": a difference of exactly eps is within it (the stopping rule
    # itself is "<= eps"); the least float above eps is not.
    g = json.loads(json.dumps(fragment))
    tol = g["vi_tol"]
    g["vi_pi_max_diff"] = tol
    g["vi_pi_max_diff_enter"] = tol
    rec = _render_claims(g)["vi_pi_agree"]
    assert rec["holds"] is True
    assert rec["numbers"] == {"main": tol, "enter": tol, "tol": tol}
    g["vi_pi_max_diff_enter"] = math.nextafter(tol, 1.0)
    with pytest.raises(ClaimError, match="q6:vi_pi_agree "):
        q6.render({"gridworld": g})


def _sweeps_for_ratio(g: dict, ratio: float, direction) -> int:
    """Sweeps at gamma = 0.99 that put T log(1/gamma) at ``ratio`` times the smallest one.

    The study's T log(1/gamma) are 38 log 2 = 26.34 (the smallest), 263 log(1/0.9) = 27.71 and
    2978 log(1/0.99) = 29.93; at 0.99 one sweep moves the product by log(1/0.99) = 0.01.
    """
    smallest = min(
        t * math.log(1 / float(k)) for k, t in g["vi_iterations_by_gamma"].items() if k != "0.99"
    )
    return int(direction(ratio * smallest / math.log(1 / 0.99)))


def test_q6_sweep_scaling_within_a_factor_one_and_a_half(fragment):
    g = json.loads(json.dumps(fragment))
    log = math.log(1 / 0.99)
    smallest = 38 * math.log(2)  # gamma = 0.5 gives the smallest product here
    # Just inside the factor: T = floor(1.5 * 26.34 / 0.01005) = 3931, a ratio of 1.4999...
    inside = _sweeps_for_ratio(g, 1.5, math.floor)
    assert 1.499 < inside * log / smallest <= 1.5
    g["vi_iterations_by_gamma"]["0.99"] = inside
    rec = _render_claims(g)["sweeps_like_one_over_log"]
    assert rec["holds"] is True
    # One sweep more, and the factor 1.5 is exceeded: refused.
    g["vi_iterations_by_gamma"]["0.99"] = inside + 1
    assert 1.5 < (inside + 1) * log / smallest < 1.501
    with pytest.raises(ClaimError, match="q6:sweeps_like_one_over_log "):
        q6.render({"gridworld": g})
    # Far above 1.5 (a factor 2 < 2.5): refused too.
    g["vi_iterations_by_gamma"]["0.99"] = _sweeps_for_ratio(g, 2.0, math.ceil)
    with pytest.raises(ClaimError, match="q6:sweeps_like_one_over_log "):
        q6.render({"gridworld": g})


# ---------------------------------------------------------------------------------------------
# 3. The trajectories tables: each header names its column.


def _cell(c) -> str:
    return f"({c[0]},{c[1]})"


ARROWS = {"north": r"$\uparrow$", "south": r"$\downarrow$", "east": r"$\rightarrow$"}
ARROWS["west"] = r"$\leftarrow$"


def _columns(trajs: list[dict], v: np.ndarray, gamma: float) -> dict[str, list[str]]:
    """Header -> the column it names, recomputed from the cells and rewards walked."""
    cols: dict[str, list[str]] = {}
    cols[""] = [str(i) for i in range(1, len(trajs) + 1)]  # the row number
    cols["start"] = [_cell(t["cells"][0]) for t in trajs]  # the walk begins at its start
    cols["cells visited, then the actions taken"] = [
        " ".join(map(_cell, t["cells"])) + r"\newline " + "".join(ARROWS[a] for a in t["actions"])
        for t in trajs
    ]
    cols["rewards"] = [" ".join(_fixed(x, 0) for x in t["rewards"]) for t in trajs]
    # sum over the H steps k = 0..H-1 of gamma^k r_{k+1}
    disc = [sum(gamma**k * r for k, r in enumerate(t["rewards"])) for t in trajs]
    cols[r"$\sum_{k<H} \gamma^k r_{k+1}$"] = [f"${_fixed(x, 2)}$" for x in disc]
    # ... plus gamma^H v*(s_H), s_H the last cell visited
    boot = [
        d + gamma ** len(t["rewards"]) * v[tuple(t["cells"][-1])]
        for d, t in zip(disc, trajs, strict=True)
    ]
    cols[r"$+\,\gamma^{H} v_*(s_H)$"] = [f"${_fixed(x, 2)}$" for x in boot]
    cols[r"$v_*(s_0)$"] = [f"${_fixed(v[tuple(t['cells'][0])], 2)}$" for t in trajs]
    return cols


@pytest.mark.parametrize(
    ("table", "trajs", "vkey"),
    [
        ("q6_trajectories_table.tex", "trajectories", "v_star"),
        ("q6_trajectories_enter_table.tex", "trajectories_enter", "v_star_enter"),
    ],
)
def test_q6_trajectories_headers_name_their_columns(fragment, table, trajs, vkey):
    g = json.loads(json.dumps(fragment))
    tex = q6.render({"gridworld": g})[table]
    lines = tex.splitlines()
    assert lines[1] == r"\toprule" and lines[3] == r"\midrule"
    header = lines[2].removesuffix(r" \\").split(" & ")
    body = [line.removesuffix(r" \\").split(" & ") for line in lines[4:-2]]
    assert lines[-2:] == [r"\bottomrule", r"\end{tabular}"] and len(body) == len(g[trajs])
    cols = _columns(g[trajs], np.asarray(g[vkey], dtype=float), g["v_star_gamma"])
    assert header == list(cols)
    for j, name in enumerate(header):
        assert [row[j] for row in body] == cols[name], name
    # The check the section makes of the whole chain: the last two columns agree.
    assert cols[r"$+\,\gamma^{H} v_*(s_H)$"] == cols[r"$v_*(s_0)$"]
    assert re.fullmatch(r"\$\d+\.\d\d\$", cols[r"$v_*(s_0)$"][0])
