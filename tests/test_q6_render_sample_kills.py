"""Q6's renderer against the report that reads it, its claims log by hand, and its refusals' order.

Written against survivors of a random mutation sample of ``bellman.reporting.sections.q6``:
claims that drop (or blank) a number they were judged on, and the gammas walked in another
order than increasing. The class checks (every macro and table the report reads is written,
no stray marker) guard the section the same way as Q3's.

Hand values (gamma = 0.9, main reading; A = (0,1) -> A' = (4,1) pays 10, B = (0,3) -> B' =
(2,3) pays 5): A' -> A is 4 moves north plus the action in A, 5 steps, so v*(A) = 10 / (1 -
0.9^5) = 24.4194; B' -> A is 2 north, 2 west, plus A's action, 5 steps too; B' -> B is 2
north plus B's action, 3 steps; v*(B) = 5 + 0.9^5 v*(A) = 19.4194. From the corner (0,4) the
step west lands in B (worth 0.9 v*(B) = 17.4775), while going round B to A takes 5 moves
(south, three west, north) before A's action: 0.9^5 v*(A) = 14.4194.
"""

from __future__ import annotations

import copy
import json
import re

import pytest

from bellman import paths
from bellman.experiments.optimal_gridworld import run
from bellman.reporting.io import dumps_json
from bellman.reporting.sections import q6
from helpers import parse_macros, raises_exactly

GAMMA = 0.9
V_A = 10 / (1 - GAMMA**5)
V_B = 5 + GAMMA**5 * V_A


@pytest.fixture(scope="module")
def results() -> dict:
    return {"gridworld": json.loads(dumps_json(run().fragment()))}


@pytest.fixture(scope="module")
def out(results) -> dict[str, str]:
    return q6.render(copy.deepcopy(results))


def _report_text() -> str:
    return "".join(p.read_text(encoding="utf-8") for p in sorted(paths.REPORT.rglob("*.tex")))


def _record(out: dict[str, str]) -> dict[str, dict]:
    return {d["name"]: d for d in json.loads(out["claims_q6.json"])["claims"]}


def test_q6_every_macro_and_table_the_report_reads_is_written(out):
    text = _report_text()
    used = set(re.findall(r"\\(QSix[A-Za-z]*)", text))
    defined = parse_macros(out["q6_macros.tex"])
    assert used and sorted(used - set(defined)) == []
    assert all(k.startswith("QSix") for k in defined)
    inputs = set(re.findall(r"\\input\{generated/(q6_[A-Za-z_]+)\}", text))
    assert {f"{k}.tex" for k in inputs} | {"claims_q6.json"} == set(out)


def test_q6_no_generated_text_carries_a_stray_marker(out):
    # No sentence, header or macro of the report contains "XX" (mutmut's string marker).
    assert [k for k, text in out.items() if "XX" in text or "XX" in k] == []


def test_q6_claims_record_the_numbers_they_were_judged_on(results, out):
    g = results["gridworld"]
    rec = _record(out)
    # Policy iteration against value iteration: both readings' differences and the tolerance.
    assert rec["vi_pi_agree"]["numbers"] == {
        "main": g["vi_pi_max_diff"],
        "enter": g["vi_pi_max_diff_enter"],
        "tol": g["vi_tol"],
    }
    # Only the corner (0,4) heads for B in the main reading (B itself excepted).
    assert rec["only_corner_heads_for_b"]["numbers"] == {"cells": [[0, 4]]}
    # Alternate reading: columns 3 and 4, every row, B = (0,3) excepted: nine cells.
    right = [[r, c] for r in range(5) for c in (3, 4) if (r, c) != (0, 3)]
    assert sorted(rec["enter_right_columns_head_for_b"]["numbers"]["cells"]) == right
    nums = rec["corner_b_wins"]["numbers"]
    assert set(nums) == {"via_a", "via_b"}
    assert nums["via_b"] == pytest.approx(GAMMA * V_B, abs=1e-8)  # 17.4775
    assert nums["via_a"] == pytest.approx(GAMMA**5 * V_A, abs=1e-8)  # 14.4194
    assert rec["a_cycle_not_twice_b"]["numbers"] == {"a_cycle": 5, "b_cycle": 3}
    assert rec["b_prime_as_far_as_a_prime"]["numbers"] == {"a_prime": 5, "b_prime": 5}


def test_q6_gammas_are_walked_in_increasing_order_so_the_smallest_unnamed_one_is_refused(results):
    # Keys as f"{gamma:g}" writes them: 1e-05 is the smaller gamma although "0.3" sorts first
    # as text. Neither has a macro name; the refusal names the first in increasing order.
    r = copy.deepcopy(results)
    r["gridworld"]["vi_errors_by_gamma"] = {"0.3": [1.0, 0.3], "1e-05": [1.0, 1e-05]}
    raises_exactly("no macro name for gamma = 1e-05; add it to _WORDS", q6.render, r)
