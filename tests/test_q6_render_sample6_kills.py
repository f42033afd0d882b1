"""Q6's renderer: every claim's recorded numbers, every table's columns, both v* grids' marks.

Written against survivors of a sixth random mutation sample of
``bellman.reporting.sections.q6`` (a shortest-path claim recording ``shortest=None``, the
cycle claim recording ``a_cycle=None``, the closed-forms header "heads for" in capitals, the
alternate v* grid printed without its A/A'/B/B' marks), aimed at the classes they stand for:

1. every claim of ``claims_q6.json`` records the numbers it was judged on, each worked out here
   by a route of its own (breadth-first step counts, the closed forms of report/q6.tex solved by
   a fixed point, the error curves re-read with plain loops), and no claim is missing or extra;
2. every table's header names what its column holds: the closed-forms table and the q* table
   are rebuilt column by column from the closed forms and the gridworld's rules;
3. both v* grids (main and alternate reading) hold the closed-form values to one decimal and
   carry the marks A, A', B, B' on exactly the four cells of Figure 2.

Each test renders the section itself (mutmut credits a module-scoped fixture's calls to the
first test that uses it only); the study's fragment is computed once, as plain JSON, by the
fixture of test_q6_render_sample3_kills.py, and the closed-form helpers of
test_q6_render_sample5_kills.py are reused, not copied.
"""

from __future__ import annotations

import json
import math
import re

import pytest

import test_q6_render_sample5_kills as _s5
from bellman.reporting.sections import q6
from helpers import figure2_step as _step

fragment = _s5.fragment  # the fixture (the study run once per module)
N, SPECIAL, WORDS = _s5.N, _s5.SPECIAL, _s5.WORDS
_k, _worths, _value, _fixed = _s5._k, _s5._worths, _s5._value, _s5._fixed

A, A_PRIME = SPECIAL["A"][0], SPECIAL["A"][1]
B, B_PRIME = SPECIAL["B"][0], SPECIAL["B"][1]
CORNER = (0, N - 1)
ACTIONS = ("north", "south", "east", "west")
MOVES = {"north": (-1, 0), "south": (1, 0), "east": (0, 1), "west": (0, -1)}


def _render(g: dict) -> dict[str, str]:
    return q6.render({"gridworld": json.loads(json.dumps(g))})


def _target(t: str, gamma: float, interp: str) -> str:
    """Where T' heads: the U maximizing gamma^(k(T',U)-1) W_U (report/q6.tex)."""
    w = _worths(gamma, interp)
    return max(w, key=lambda u: gamma ** (_k(SPECIAL[t][1], u, interp) - 1) * w[u])


def _heads_for_b(gamma: float, interp: str) -> list[list[int]]:
    """Cells (B excepted) worth more via B than via A, in row-major order."""
    w = _worths(gamma, interp)
    cells = []
    for r in range(N):
        for c in range(N):
            s = (r, c)
            if s == B:
                continue
            via = {t: gamma ** (_k(s, t, interp) - 1) * w[t] for t in w}
            if s == A and interp == "in":
                via["A"] = w["A"]  # A's action pays at once
            if via["B"] > via["A"] + 1e-9:
                cells.append([r, c])
    return cells


# ---------------------------------------------------------------------------------------------
# 1. Every claim's recorded numbers.


def _curve_numbers(g: dict, key: str) -> dict[str, dict]:
    """The four error-curve claims at one gamma, by plain loops over the lists."""
    gamma = float(key)
    e = [float(x) for x in g["vi_errors_by_gamma"][key]]
    res = [float(x) for x in g["vi_residuals_by_gamma"][key]]
    bound = [e[0] * gamma**t for t in range(len(e))]
    # The bound gamma^t e_0; the ratio e_t / bound_t while e_t is above 1e-6; the estimate
    # gamma / (1 - gamma) * residual_t against the error after that sweep, e_{t+1}.
    excess = max(x - b for x, b in zip(e, bound, strict=True))
    gap = max(abs(x / b - 1) for x, b in zip(e, bound, strict=True) if x > 1e-6)
    worst = min(gamma / (1 - gamma) * r - e[t + 1] for t, r in enumerate(res))
    word = WORDS[key]
    tol = g["vi_tol"]
    return {
        f"error_below_bound_{word}": {
            "gamma": gamma,
            "worst_excess": pytest.approx(excess, abs=1e-13),
        },
        f"error_on_bound_{word}": {"gamma": gamma, "gap": pytest.approx(gap, rel=1e-6, abs=1e-13)},
        f"a_posteriori_above_error_{word}": {
            "gamma": gamma,
            "worst": pytest.approx(worst, rel=1e-6, abs=1e-13),
        },
        # The final error is the curve's last point (the errors are measured against v*).
        f"final_error_below_tol_{word}": {"final": e[-1], "gamma": gamma, "tol": tol},
    }


def _expected_claim_numbers(g: dict) -> dict[str, dict]:
    gamma = g["v_star_gamma"]
    tol = g["vi_tol"]
    w = _worths(gamma, "in")
    exp: dict[str, dict] = {
        "vi_pi_agree": {"main": g["vi_pi_max_diff"], "enter": g["vi_pi_max_diff_enter"], "tol": tol}
    }
    for key in WORDS:
        exp |= _curve_numbers(g, key)
    # One residual per sweep: the sweeps are the residual lists' lengths, increasing gamma.
    sweeps = [len(g["vi_residuals_by_gamma"][k]) for k in WORDS]
    exp["sweeps_grow_with_gamma"] = {"sweeps": sweeps}
    exp["sweeps_like_one_over_log"] = {
        "sweeps_times_log": pytest.approx(
            [t * math.log(1 / float(k)) for t, k in zip(sweeps, WORDS, strict=True)], rel=1e-12
        )
    }
    # V_0 = 0, so ||V_0 - v*|| = max v* = v*(A) = W_A = 10 / (1 - 0.9^5) = 24.4194.
    exp["initial_error_is_v_star_a"] = {
        "error_zero": pytest.approx(w["A"], abs=1e-8),
        "v_star_max": pytest.approx(w["A"], abs=1e-8),
    }
    for name, tkey, vkey in (
        ("main", "trajectories", "v_star"),
        ("enter", "trajectories_enter", "v_star_enter"),
    ):
        trajs, v = g[tkey], g[vkey]
        # The first move of a walk from an ordinary cell pays 0 (no bump, no jump yet).
        assert min(x for t in trajs for x in t["rewards"]) == 0
        exp[f"no_bump_{name}"] = {"min_reward": 0.0}
        # sum_k gamma^k r_{k+1} + gamma^H v*(s_H) against v*(s_0), s_H the last cell visited.
        worst = 0.0
        for t in trajs:
            boot = sum(gamma**i * r for i, r in enumerate(t["rewards"]))
            (r_h, c_h), (r_0, c_0) = t["cells"][-1], t["cells"][0]
            boot += gamma ** len(t["rewards"]) * v[r_h][c_h]
            worst = max(worst, abs(boot - v[r_0][c_0]))
        exp[f"bootstrap_gives_v_{name}"] = {"worst": pytest.approx(worst, abs=1e-12)}
    # Every main-reading start except B and the corner (which head for B) walks to A: its first
    # reward comes after k(s, A) steps, the breadth-first moves to A plus A's own action.
    for t in g["trajectories"]:
        s = tuple(t["start"])
        if s in (B, CORNER):
            continue
        first = next(i for i, x in enumerate(t["rewards"]) if x > 0) + 1
        exp[f"shortest_path_from_{s[0]}_{s[1]}"] = {
            "start": list(s),
            "first_reward_step": first,
            "shortest": _k(s, "A", "in"),
        }
    exp["only_corner_heads_for_b"] = {"cells": _heads_for_b(gamma, "in")}
    exp["enter_right_columns_head_for_b"] = {"cells": _heads_for_b(gamma, "enter")}
    # k(A', A) = 4 moves + A's action = 5; k(B', B) = 2 + 1 = 3; k(B', A) = 4 + 1 = 5.
    exp["a_cycle_not_twice_b"] = {
        "a_cycle": _k(A_PRIME, "A", "in"),
        "b_cycle": _k(B_PRIME, "B", "in"),
    }
    exp["b_prime_as_far_as_a_prime"] = {
        "b_prime": _k(B_PRIME, "A", "in"),
        "a_prime": _k(A_PRIME, "A", "in"),
    }
    # West into B: gamma W_B = 17.4775; round B to A: gamma^(k-1) W_A, k = 6: 14.4194.
    exp["corner_b_wins"] = {
        "via_b": pytest.approx(gamma * w["B"], abs=1e-8),
        "via_a": pytest.approx(gamma ** (_k(CORNER, "A", "in") - 1) * w["A"], abs=1e-8),
    }
    exp["return_to_b_worth_less"] = {
        "target": _target("B", gamma, "in"),
        "worth": {t: pytest.approx(w[t], abs=1e-8) for t in w},
    }
    exp["b_prime_changes_mind"] = {
        "by_gamma": {k: {t: _target(t, float(k), "in") for t in ("A", "B")} for k in WORDS}
    }
    # From (4,0) north to (3,0) and east to (4,1) = A' are worth the same (both 5 steps from A);
    # south and west bump the edge. In the order of ACTIONS.
    exp["tie_at_bottom_left"] = {"actions": ["north", "east"]}
    for name, interp, vkey in (("main", "in", "v_star"), ("enter", "enter", "v_star_enter")):
        closed, v = g["closed_forms"][interp]["v_star"], g[vkey]
        diff = max(abs(closed[r][c] - v[r][c]) for r in range(N) for c in range(N))
        exp[f"closed_forms_agree_{name}"] = {
            "max_abs_diff": pytest.approx(diff, rel=1e-9),
            "tol": tol,
        }
    return exp


def test_q6_every_claim_records_the_numbers_worked_out_by_hand(fragment):
    out = _render(fragment)
    record = {d["name"]: d["numbers"] for d in json.loads(out["claims_q6.json"])["claims"]}
    exp = _expected_claim_numbers(fragment)
    # Hand anchors: the cycle lengths and the cells heading for B, from Figure 2's geometry.
    assert exp["a_cycle_not_twice_b"] == {"a_cycle": 5, "b_cycle": 3}
    assert exp["only_corner_heads_for_b"] == {"cells": [[0, 4]]}
    assert exp["enter_right_columns_head_for_b"]["cells"] == [
        [r, c] for r in range(N) for c in (3, 4) if (r, c) != B
    ]
    assert sorted(record) == sorted(exp)  # no claim missing, none extra
    for name, numbers in exp.items():
        assert record[name] == numbers, name


# ---------------------------------------------------------------------------------------------
# 2. Every table's header against its column.


def _table(tex: str) -> tuple[list[str], list[list[str]]]:
    lines = tex.splitlines()
    assert lines[1] == r"\toprule" and lines[3] == r"\midrule"
    assert lines[-2:] == [r"\bottomrule", r"\end{tabular}"]
    header = lines[2].removesuffix(r" \\").split(" & ")
    body = [line.removesuffix(r" \\").split(" & ") for line in lines[4:-2]]
    return header, body


def _closed_columns(g: dict) -> dict[str, list[str]]:
    """Header -> column of the closed-forms table, one row per reading and special cell."""
    gamma = g["v_star_gamma"]
    cols: dict[str, list[str]] = {}
    rows = []
    for interp, label, vkey in (("in", "main", "v_star"), ("enter", "alternate", "v_star_enter")):
        w = _worths(gamma, interp)
        for t in ("A", "B"):
            cell, prime, _ = SPECIAL[t]
            u = _target(t, gamma, interp)
            v = g[vkey]
            rows.append(
                {
                    "reading": label,
                    "from": f"${t}'$",
                    "heads for": f"${u}$",  # where T' heads
                    "steps": f"${_k(prime, u, interp)}$",  # k(T', U)
                    "$W_T$": f"${_fixed(w[t], 4)}$",
                    r"closed $v_*(T')$": f"${_fixed(_value(prime, gamma, interp, w), 4)}$",
                    r"VI $v_*(T')$": f"${_fixed(v[prime[0]][prime[1]], 4)}$",
                    r"closed $v_*(T)$": f"${_fixed(_value(cell, gamma, interp, w), 4)}$",
                    r"VI $v_*(T)$": f"${_fixed(v[cell[0]][cell[1]], 4)}$",
                }
            )
    for name in rows[0]:
        cols[name] = [row[name] for row in rows]
    return cols


def test_q6_closed_forms_table_columns_hold_what_their_headers_name(fragment):
    header, body = _table(_render(fragment)["q6_closed_forms_table.tex"])
    cols = _closed_columns(fragment)
    # Hand anchors (gamma = 0.9): main W_A = 10 / (1 - 0.9^5) = 24.4194, B' heads for A 5 steps
    # away; alternate B' heads back to B, 2 steps (out of B' and into B).
    assert cols["heads for"] == ["$A$", "$A$", "$A$", "$B$"]
    assert cols["steps"] == ["$5$", "$5$", "$4$", "$2$"]
    assert cols["$W_T$"][0] == "$24.4194$"
    assert header == list(cols)
    assert len(body) == 4
    for j, name in enumerate(header):
        assert [row[j] for row in body] == cols[name], name


def test_q6_qstar_table_columns_hold_what_their_headers_name(fragment):
    # q*(s, a) = r + gamma v*(s'), v* by the closed forms; bold where a is optimal, i.e. q* is
    # the cell's largest (to round-off). Printed in two halves side by side (13 + 12 rows).
    gamma = fragment["v_star_gamma"]
    w = _worths(gamma, "in")
    header, body = _table(_render(fragment)["q6_qstar_table.tex"])
    arrows = {"north": r"$\uparrow$", "south": r"$\downarrow$", "east": r"$\rightarrow$"}
    arrows["west"] = r"$\leftarrow$"
    half = ["cell", *[f"{arrows[a]} {a}" for a in ACTIONS]]
    assert header == half + half
    rows = []
    for r in range(N):
        for c in range(N):
            q = {}
            for a in ACTIONS:
                nxt, rew = _step((r, c), a)
                q[a] = rew + gamma * _value(nxt, gamma, "in", w)
            best = max(q.values())
            cells = [f"$({r},{c})$"]
            for a in ACTIONS:
                text = _fixed(q[a], 2)
                cells.append(f"$\\mathbf{{{text}}}$" if q[a] > best - 1e-9 else f"${text}$")
            rows.append(cells)
    assert rows[0][1:] == ["$18.78$", "$17.80$", r"$\mathbf{21.98}$", "$18.78$"]  # (0,0)
    left, right = rows[:13], rows[13:] + [[""] * 5]
    assert body == [lft + rgt for lft, rgt in zip(left, right, strict=True)]


# ---------------------------------------------------------------------------------------------
# 3. Both v* grids: the closed-form values and the marks of Figure 2.

MARKS = {A: "A", A_PRIME: "A$'$", B: "B", B_PRIME: "B$'$"}


@pytest.mark.parametrize(
    ("table", "interp"),
    [("q6_vstar_table.tex", "in"), ("q6_vstar_enter_table.tex", "enter")],
)
def test_q6_both_vstar_grids_hold_the_closed_forms_and_figure_2s_marks(fragment, table, interp):
    gamma = fragment["v_star_gamma"]
    w = _worths(gamma, interp)
    lines = _render(fragment)[table].splitlines()
    assert lines[:2] == [r"\begin{tabular}{|r|r|r|r|r|}", r"\hline"]
    assert lines[2 + N :] == [r"\end{tabular}"]
    marks = {}
    for r, line in enumerate(lines[2 : 2 + N]):
        cells = line.removesuffix(r" \\ \hline").split(" & ")
        assert len(cells) == N
        for c, cell in enumerate(cells):
            m = re.fullmatch(r"(?:\\textsuperscript\{(.+)\}\\,)?\$(-?\d+\.\d)\$", cell)
            assert m, cell
            assert m.group(2) == _fixed(_value((r, c), gamma, interp, w), 1), (r, c)
            if m.group(1) is not None:
                marks[(r, c)] = m.group(1)
    assert marks == MARKS
    # Anchors: main v*(A) = 24.4 (Sutton & Barto, Figure 3.5); alternate v*(A) = 0.9 * 29.08.
    expected_a = {"in": "24.4", "enter": "26.2"}[interp]
    assert lines[2].split(" & ")[1] == f"\\textsuperscript{{A}}\\,${expected_a}$"
