"""Q7(ii)'s CartPole renderer: the set-up macros, the tables' rows, and the report's macro names.

The fixture is the hand-made two-seed study of ``test_q7_render.py``, with the set-up numbers
(seeds, evaluation seeds, budgets, hyperparameters) replaced here by distinctive values, so each
macro's expected text below is worked out by hand from the value put in and the formatting
rule it documents (``fmt_int``: thin-space thousands; ``fmt(x, d)``: d decimals; ``num``: an
integer without decimals, else up to six significant digits).
"""

from __future__ import annotations

import re

import pytest

from bellman.reporting.sections import q7, q7_cartpole
from helpers import parse_macros
from test_q7_render import CHAIN, _fixture
from test_report_macros import used_macros


def _results() -> dict:
    r = _fixture()
    cp = r["cartpole"]
    cp["study"].update(
        seeds=[3, 8, 11],
        eval_episodes=25,
        eval_seed_base=1_000_000,
        tuning_seeds=[40, 41, 59],
        tuning_eval_seed_base=2000,
        n_candidates=12,
        path_budget=1500,
        public_budget=800,
    )
    cp["hyperparameters"].update(
        solved_threshold=475.0,
        solved_window=100,
        assignment_frames=200,
        theta_threshold_degrees=12.0,
        x_threshold=2.4,
        gamma=0.995,
        q_init=12.5,
        alpha={"kind": "constant", "value": 0.25},
        epsilon={"kind": "exponential", "start": 1.0, "rate": 0.99, "minimum": 0.05},
    )
    cp["scalar"]["seeds"] = [4, 5, 9]
    cp["assignment_setup"]["hyperparameters"].update(gamma=0.95, q_init=0.0)
    return r


@pytest.fixture(scope="module")
def rendered():
    return q7_cartpole.render(_results())


def test_setup_macros_by_hand(rendered):
    m = parse_macros(rendered["q7_cartpole_macros.tex"])
    expected = {
        "QSevenSeeds": "3",
        "QSevenSeedFirst": "3",
        "QSevenSeedLast": "11",
        "QSevenEvalEpisodes": "25",
        "QSevenEvalSeedFirst": r"1\,000\,000",
        "QSevenEvalSeedLast": r"1\,000\,024",  # 1 000 000 + 25 - 1
        "QSevenBar": "200",  # the fixture's bar
        "QSevenTuneSeedFirst": "40",
        "QSevenTuneSeedLast": "59",
        "QSevenTuneEvalFirst": r"2\,000",
        "QSevenTuneEvalLast": r"2\,024",  # 2000 + 25 - 1
        "QSevenTuneCandidates": "12",
        "QSevenPathBudget": r"1\,500",
        "QSevenPublicBudget": "800",
        "QSevenSolvedThreshold": "475",
        "QSevenSolvedWindow": "100",
        "QSevenAssignmentFrames": "200",
        "QSevenMaxFrames": "500",  # the fixture's CartPole-v1 limit
        "QSevenThetaDeg": "12",
        "QSevenXThreshold": "2.4",
        "QSevenGamma": "0.995",
        "QSevenQInit": "12.50",  # two decimals
        "QSevenAlpha": "0.25",
        "QSevenEpsilon": r"\max(0.05,\ 1\cdot 0.99^{t})",
        "QSevenBins": r"1\times3\times4\times4",  # ours: cart position not binned
        "QSevenStates": "48",  # 1 * 3 * 4 * 4
        # pole angle: 12 degrees = 0.20944 rad, three decimals
        "QSevenBounds": r"$\dot x$: $[-1.000, 1.000]$; $\theta$: $[-0.209, 0.209]$; "
        r"$\dot\theta$: $[-1.000, 1.000]$",
        "QSevenScalarSeedFirst": "4",
        "QSevenScalarSeedLast": "9",
        "QSevenAsgBins": r"3\times3\times4\times4",
        "QSevenAsgStates": "144",
        "QSevenAsgGamma": "0.95",
        # the assignment's schedules: linear 0.5 -> 0.05 and 1 -> 0.01 over 1000 episodes
        "QSevenAsgAlpha": r"\max\bigl(0.05,\ 0.5 + (0.05 - 0.5)\,t/1\,000\bigr)",
        "QSevenAsgEpsilon": r"\max\bigl(0.01,\ 1 + (0.01 - 1)\,t/1\,000\bigr)",
        "QSevenAsgDecay": r"1\,000",
        "QSevenAsgEpsilonEnd": "0.01",
        "QSevenAsgEpsilonStart": "1",
        "QSevenAsgQInit": "0",
    }
    assert {k: m.get(k) for k in expected} == expected


def test_every_q7_macro_the_report_uses_is_written():
    # Route one: the names the report's LaTeX uses; route two: the names the two Q7 renderers
    # write on hand-made fixtures that exercise every branch that defines a name.
    out = [
        q7_cartpole.render(_results()),
        q7.render({"chain": {**CHAIN, "q_error_final": 1e-9}}),
    ]
    written = set()
    for files in out:
        for name, text in files.items():
            if name.endswith(".tex"):
                written |= set(re.findall(r"\\newcommand\{\\([A-Za-z]+)\}", text))
    used = {u for u in used_macros() if u.startswith("QSeven")}
    assert used, "the report uses Q7 macros"
    assert sorted(used - written) == []


def _row(table: str, label: str) -> str:
    rows = [ln for ln in table.splitlines() if ln.startswith(label + " & ")]
    assert len(rows) == 1, (label, table)
    return rows[0]


def test_compare_table_rows_by_hand(rendered):
    table = rendered["q7_compare_table.tex"]
    # Ours: seeds 0 and 1 evaluate at 500 in every episode; seed 0 trains at 500 frames from
    # episode 1 and solves at 100 (100 * 500 = 50 000 steps), seed 1 has 20 episodes of 10
    # frames (first >= 200 at 21) and solves at 115 (200 + 95 * 500 = 47 700 steps).
    # Medians: first (1 + 21) / 2 = 11, episodes (100 + 115) / 2 = 107.5,
    # steps (50 000 + 47 700) / 2 = 48 850.
    assert _row(table, "ours") == (
        r"ours & $2/2$ & $2/2$ & $500$ & $11$ & $2/2$ & $107.5$ & $48\,850$ \\"
    )
    # Without the mirror both seeds train as seed 1 above; seed 1's shortest evaluation is 400.
    assert _row(table, "ours without the mirror") == (
        r"ours without the mirror & $2/2$ & $1/2$ & $400$ & $21$ & $2/2$ & $115.0$ & $47\,700$ \\"
    )


def test_hyper_table_mirror_and_q_init_rows(rendered):
    table = rendered["q7_hyper_table.tex"]
    # columns: the assignment's, ours, Chan, Mütsch; only ours mirrors its updates
    assert _row(table, "mirrored updates") == r"mirrored updates & no & yes & no & no \\"
    assert _row(table, r"initial $Q_0(s,a)$").split(" & ")[1:3] == ["$0.00$", "$12.50$"]
    r = _results()
    r["cartpole"]["hyperparameters"]["mirror"] = False
    r["cartpole"]["assignment_setup"]["hyperparameters"]["mirror"] = True
    table = q7_cartpole.render(r)["q7_hyper_table.tex"]
    assert _row(table, "mirrored updates") == r"mirrored updates & yes & no & no & no \\"
