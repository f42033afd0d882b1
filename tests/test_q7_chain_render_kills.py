"""Q7(i): the chain's table, macros and claims in the report, on a two-state chain by hand.

Written against the mutants of ``bellman.reporting.sections.q7`` that the first measured run
let survive: the table of q*, Q with exploration and Q without it must put each of the six
numbers of a state in its own column, with four decimals, under the documented header (every
number of the fixture differs from the others, so a swapped index shows); every macro must
carry its documented name and the number formatted as documented; each claim must hold or
fail exactly at its bound; and the helpers Q7(ii) shares (bins, bounds, solve statistics) must
write the documented text.
"""

from __future__ import annotations

import json

import pytest

from bellman.learning.schedules import Constant
from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import q7
from helpers import parse_macros

CHAIN = {
    "config": {
        "gamma": 0.9,
        "left_reward": 1.0,
        "right_reward": 10.0,
        "n_episodes": 2500,
        "max_steps": 40,
        "alpha": Constant(0.5).to_dict(),
        "epsilon": Constant(0.25).to_dict(),
        "seed": 7,
    },
    "steps": 12345,
    "q_error_final": 2.345e-9,
    "q_error_final_no_exploration": 1.23456,
    "visits": [[3, 4], [5, 6]],
    "visits_no_exploration": [[2, 0], [0, 0]],  # three pairs never tried, one tried twice
    "vi_iterations": 17,
    # first below 1e-2 at episode 3 (0.01 is not below), first below 1e-6 at episode 5
    "q_error_per_episode": [3.0, 0.01, 0.005, 1e-6, 5e-7],
    # state A: q* (1.11111, 2.22222), Q (3.33333, 4.44444), Q without exploration (5.5, 6.66666)
    "q_star": [[1.11111, 2.22222], [7.0, 8.123456]],
    "q_learned": [[3.33333, 4.44444], [-0.00001, 9.99999]],
    "q_learned_no_exploration": [[5.5, 6.66666], [0.0, 0.25]],
    "states": ["A", "B"],
}


def test_q7_chain_table_puts_each_value_in_its_column_with_four_decimals():
    table = q7.render({"chain": CHAIN})["q7_chain_q.tex"]
    assert table == (
        "\\begin{tabular}{lrrrrrr}\n"
        "\\toprule\n"
        "state & $q^*(s,\\mathrm{left})$ & $q^*(s,\\mathrm{right})$ & $Q(s,\\mathrm{left})$ & "
        "$Q(s,\\mathrm{right})$ & $Q_{\\varepsilon=0}(s,\\mathrm{left})$ & "
        "$Q_{\\varepsilon=0}(s,\\mathrm{right})$ \\\\\n"
        "\\midrule\n"
        # 1.11111 -> 1.1111, 2.22222 -> 2.2222, 3.33333 -> 3.3333, 4.44444 -> 4.4444,
        # 5.5 -> 5.5000, 6.66666 -> 6.6667
        "A & $1.1111$ & $2.2222$ & $3.3333$ & $4.4444$ & $5.5000$ & $6.6667$ \\\\\n"
        # 8.123456 -> 8.1235, -0.00001 -> 0.0000 (no minus on a zero), 9.99999 -> 10.0000
        "B & $7.0000$ & $8.1235$ & $0.0000$ & $10.0000$ & $0.0000$ & $0.2500$ \\\\\n"
        "\\bottomrule\n"
        "\\end{tabular}\n"
    )


def test_q7_chain_macros_are_named_and_formatted_as_documented():
    out = q7.render({"chain": CHAIN})
    text = out["q7_macros.tex"]
    lines = text.splitlines(keepends=True)
    assert all(line.startswith("\\newcommand{\\QSevenChain") for line in lines)
    assert "".join(lines) == text and text.endswith("}\n")
    assert parse_macros(text) == {
        "QSevenChainGamma": "0.90",
        "QSevenChainLeftReward": "1",
        "QSevenChainRightReward": "10",
        "QSevenChainEpisodes": "2\\,500",
        "QSevenChainMaxSteps": "40",
        "QSevenChainSteps": "12\\,345",
        "QSevenChainAlpha": "0.5",
        "QSevenChainEpsilon": "0.25",
        "QSevenChainSeed": "7",
        "QSevenChainFinalError": "2.3 \\times 10^{-9}",
        "QSevenChainFinalErrorNoExplore": "1.23",
        "QSevenChainMinVisits": "3",
        "QSevenChainUntriedNoExplore": "3",
        "QSevenChainVIIterations": "17",
        "QSevenChainEpisodesToETwo": "3",
        "QSevenChainLevelTwo": "10^{-2}",
        "QSevenChainEpisodesToESix": "5",
        "QSevenChainLevelSix": "10^{-6}",
        "QSevenChainPairs": "4",
        "QSevenChainStates": "2",
    }
    assert sorted(out) == ["claims_q7.json", "q7_chain_q.tex", "q7_macros.tex"]
    # an error that never falls below a level: "--"
    never = q7.render({"chain": {**CHAIN, "q_error_per_episode": [3.0, 0.005, 2e-6]}})
    m = parse_macros(never["q7_macros.tex"])
    assert m["QSevenChainEpisodesToETwo"] == "2" and m["QSevenChainEpisodesToESix"] == "--"


def test_q7_chain_claims_are_recorded_with_their_statements_and_numbers():
    record = json.loads(q7.render({"chain": CHAIN})["claims_q7.json"])
    assert record == {
        "section": "q7",
        "claims": [
            {
                "name": "untried_without_exploration",
                "kind": "require",
                "statement": "without exploration some pairs are never tried (condition 1 fails)",
                "holds": True,
                "numbers": {"untried": 3},
            },
            {
                "name": "exploration_converges_closer",
                "kind": "require",
                "statement": "with exploration the error ends far below the error without it",
                "holds": True,
                "numbers": {"explore": 2.345e-9, "no_explore": 1.23456},
            },
            {
                "name": "chain_epsilon_positive_constant",
                "kind": "require",
                "statement": "the chain explores with a constant epsilon > 0 (the per-pair "
                "argument uses it)",
                "holds": True,
                "numbers": {"epsilon": {"kind": "constant", "value": 0.25}},
            },
        ],
    }


def test_q7_chain_claims_hold_or_fail_at_their_bounds():
    # exactly one untried pair is "some pairs never tried"
    one = q7.render({"chain": {**CHAIN, "visits_no_exploration": [[2, 0], [1, 1]]}})
    assert parse_macros(one["q7_macros.tex"])["QSevenChainUntriedNoExplore"] == "1"
    # "far below" is 1e-3 times the error without exploration: 1e-3 < 1e-3 x 4 holds
    q7.render({"chain": {**CHAIN, "q_error_final": 1e-3, "q_error_final_no_exploration": 4.0}})
    with pytest.raises(ClaimError, match="exploration_converges_closer"):
        q7.render({"chain": {**CHAIN, "q_error_final": 4e-3, "q_error_final_no_exploration": 4.0}})


def test_q7_shared_helpers_write_bins_bounds_and_solve_statistics():
    disc = {
        "variables": ["cart_position", "cart_velocity", "pole_angle", "pole_angular_velocity"],
        "bins": [1, 2, 3, 12],
        "low": [-2.4, -3.0, -0.2095, -0.87654],
        "high": [2.4, 3.0, 0.2095, 0.87654],
    }
    assert q7.bins_tex(disc) == "1\\times2\\times3\\times12"
    # x has one bin (not binned); 2 bins is binned; three decimals each end
    assert q7.bounds_tex(disc) == (
        "$\\dot x$: $[-3.000, 3.000]$; $\\theta$: $[-0.209, 0.209]$; "
        "$\\dot\\theta$: $[-0.877, 0.877]$"
    )
    with pytest.raises(ValueError):
        q7.bounds_tex({**disc, "high": [2.4, 3.0, 0.2095]})  # one bound missing
    assert q7.solve_stat(12.345, 500) == "12.3"  # one decimal by default
    assert q7.solve_stat(12.345, 500, digits=0) == "12"
    assert q7.solve_stat(None, 1500) == ">1\\,500"


def test_q7_hyperparameters_are_integers_below_a_million_else_six_digits():
    assert q7.num(25.0) == "25" and q7.num(999999) == "999\\,999" and q7.num(-3) == "-3"
    assert q7.num(1e6) == "1e+06"  # a million is not below a million
    assert q7.num(0.99) == "0.99" and q7.num(1 / 3) == "0.333333"


def test_q7_schedules_are_written_as_their_formulas():
    from bellman.learning.schedules import (
        ExponentialDecay,
        InverseTimeDecay,
        LinearDecay,
        LogarithmicDecay,
    )

    tex = q7.schedule_tex
    assert tex(Constant(0.25).to_dict()) == "0.25"
    assert tex(LinearDecay(start=1.0, end=0.05, steps=200).to_dict()) == (
        r"\max\bigl(0.05,\ 1 + (0.05 - 1)\,t/200\bigr)"
    )
    assert tex(ExponentialDecay(start=0.5, rate=0.99, minimum=0.01).to_dict()) == (
        r"\max(0.01,\ 0.5\cdot 0.99^{t})"
    )
    assert tex(LogarithmicDecay(minimum=0.1, ratio=25.0, start=0.8).to_dict()) == (
        r"\max\bigl(0.1,\ \min\bigl(0.8,\ 1 - \log_{10}\tfrac{t+1}{25}\bigr)\bigr)"
    )
    assert tex(InverseTimeDecay(start=0.5, scale=100.0, power=0.75).to_dict()) == (
        r"0.5/(1 + t/100)^{0.75}"
    )
    assert tex(InverseTimeDecay(start=0.5, scale=100.0, power=0.75, minimum=0.02).to_dict()) == (
        r"\max(0.02,\ 0.5/(1 + t/100)^{0.75})"
    )
    with pytest.raises(ValueError, match=r"^unknown schedule kind 'cosine'$"):
        tex({"kind": "cosine"})
