"""Q7(i)'s renderer (bellman.reporting.sections.q7) on a hand-made chain, and its shared helpers.

Through ``render``: every macro parses back to its datum, every table cell equals its datum,
every claim of the prose is decided and flips; the schedule formulas evaluate to the schedules.
"""

from __future__ import annotations

import copy
import json
import operator
import re
from functools import reduce
from typing import Any

import numpy as np
import pytest

from bellman import paths
from bellman.reporting.claims import ClaimError, prose_claims
from bellman.reporting.results import ResultsError
from bellman.reporting.sections import q7

Q_STAR = [[1.0, 6.561], [5.9049, 7.29], [6.561, 8.1], [7.29, 9.0], [8.1, 10.0]]
Q_GREEDY = [[1.0, 0.0], [0.9, 0.0], [0.81, 0.0], [0.0, 9.0], [0.0, 10.0]]


def fixture() -> dict[str, Any]:
    return copy.deepcopy({"chain": {
        "q_star": Q_STAR, "v_star": [6.561, 7.29, 8.1, 9.0, 10.0],
        "q_learned": [[q + 1e-9 for q in row] for row in Q_STAR],
        "q_error_per_episode": [10.0, 0.5, 5e-3, 5e-7, 1e-9], "q_error_final": 1e-9,
        "visits": [[7, 9], [8, 12], [9, 15], [10, 16], [11, 17]], "steps": 114,
        "q_learned_no_exploration": Q_GREEDY,
        "q_error_per_episode_no_exploration": [9.0, 8.1, 8.1, 8.1, 8.1],
        "q_error_final_no_exploration": 8.1,
        "visits_no_exploration": [[30, 1], [20, 0], [10, 0], [0, 10], [0, 20]],
        "vi_iterations": 6, "states": ["A", "B", "C", "D", "E"], "actions": ["left", "right"],
        "min_visits": 7, "untried_no_exploration": [[1, 1], [2, 1], [3, 0], [4, 0]],
        "episodes_to_error": {"0.01": 3, "1e-06": 4},
        "config": {"n_states": 5, "left_reward": 1.0, "right_reward": 10.0, "gamma": 0.9,
                   "n_episodes": 5, "max_steps": 100, "seed": 0, "q_init": 0.0,
                   "alpha": {"kind": "inverse_time", "start": 1.0, "scale": 20.0, "power": 0.8,
                             "minimum": 0.0},
                   "alpha_formula": "1 / (1 + t/20)^0.8",
                   "epsilon": {"kind": "constant", "value": 0.5}, "epsilon_formula": "0.5"},
    }})  # fmt: skip


def macros(results: dict) -> dict[str, str]:
    text = q7.render(results)["q7_macros.tex"]
    found = re.findall(r"^\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}$", text, flags=re.M)
    assert len(found) == len(dict(found)) == text.count("\n"), "one macro a line, none twice"
    return dict(found)


def evaluate(tex: str, t: float) -> float:
    """A schedule's LaTeX formula evaluated at episode ``t``."""
    py = tex.replace(r"\bigl(", "(").replace(r"\bigr)", ")")
    py = py.replace(r"\max", "max").replace(r"\min", "min").replace(r"\cdot", "*")
    py = re.sub(r"\^\{([^{}]*)\}", r"**(\1)", py.replace(r"\,", "*").replace(r"\ ", " "))
    return eval(py, {"max": max, "min": min, "t": t})  # noqa: S307


UNTRIED = (np.array([1, 2, 3, 4]), np.array([1, 1, 0, 0]))
NUMBERS = {
    "QSevenChainGamma": lambda c: c["config"]["gamma"],
    "QSevenChainLeftReward": lambda c: c["config"]["left_reward"],
    "QSevenChainRightReward": lambda c: c["config"]["right_reward"],
    "QSevenChainQInit": lambda c: c["config"]["q_init"],
    "QSevenChainEpisodes": lambda c: c["config"]["n_episodes"],
    "QSevenChainMaxSteps": lambda c: c["config"]["max_steps"],
    "QSevenChainSteps": lambda c: c["steps"],
    "QSevenChainAlphaPower": lambda c: c["config"]["alpha"]["power"],
    "QSevenChainEpsilon": lambda c: c["config"]["epsilon"]["value"],
    "QSevenChainSeed": lambda c: c["config"]["seed"],
    "QSevenChainFinalError": lambda c: c["q_error_final"],
    "QSevenChainFinalErrorNoExplore": lambda c: c["q_error_final_no_exploration"],
    "QSevenChainMinVisits": lambda c: c["min_visits"],
    "QSevenChainUntriedNoExplore": lambda c: len(c["untried_no_exploration"]),
    "QSevenChainVIIterations": lambda c: c["vi_iterations"],
    "QSevenChainPairs": lambda c: np.size(c["q_star"]),
    "QSevenChainStates": lambda c: len(c["states"]),
    "QSevenChainEpisodesToETwo": lambda c: c["episodes_to_error"]["0.01"],
    "QSevenChainEpisodesToESix": lambda c: c["episodes_to_error"]["1e-06"],
    "QSevenChainLevelTwo": lambda c: 1e-2,
    "QSevenChainLevelSix": lambda c: 1e-6,
    "QSevenChainUntriedMinQStar": lambda c: np.min(np.array(c["q_star"])[UNTRIED]),
    "QSevenChainUntriedMaxQStar": lambda c: np.max(np.array(c["q_star"])[UNTRIED]),
}


def test_q7_every_macro_parses_back_to_its_datum(number):
    results = fixture()
    m = macros(results)
    assert set(m) == set(NUMBERS) | {"QSevenChainAlpha"}
    for name, datum in NUMBERS.items():
        got, half = number(m[name])
        assert abs(got - datum(results["chain"])) <= half * (1 + 1e-9), (name, m[name])
    for name in ("Gamma", "FinalErrorNoExplore", "UntriedMinQStar", "UntriedMaxQStar"):
        assert re.fullmatch(r"\d+\.\d\d", m[f"QSevenChain{name}"]), name
    assert re.fullmatch(r"\d\.\d \\times 10\^\{-\d+\}", m["QSevenChainFinalError"])
    for t in (0, 7, 300):
        assert evaluate(m["QSevenChainAlpha"], t) == pytest.approx(1 / (1 + t / 20) ** 0.8)


def test_q7_the_table_shows_q_star_q_and_q_without_exploration():
    results = fixture()
    table = q7.render(results)["q7_chain_q.tex"]
    body = table.split("\\midrule\n")[1].split("\\bottomrule")[0].strip().splitlines()
    chain = results["chain"]
    assert table.endswith("\\end{tabular}\n")
    for i, line in enumerate(body):
        cells = [c.strip().strip("$") for c in line.removesuffix(r" \\").split(" & ")]
        assert cells[0] == chain["states"][i] and all(
            re.fullmatch(r"-?\d+\.\d{4}", c) for c in cells[1:]
        )
        want = [*chain["q_star"][i], *chain["q_learned"][i], *chain["q_learned_no_exploration"][i]]
        np.testing.assert_allclose([float(c) for c in cells[1:]], want, rtol=0, atol=5e-5)
    assert len(body) == 5
    head = table.split("\\toprule\n")[1].split(" \\\\\n\\midrule")[0].split(" & ")
    actions = [re.fullmatch(r"\$[^$]*\\mathrm\{(\w+)\}\)\$", h) for h in head[1:]]
    assert [a and a.group(1) for a in actions] == chain["actions"] * 3  # each head its action


def test_q7_the_prose_names_every_decision(decisions):
    tex = "".join(
        (paths.REPORT / "sections" / f).read_text(encoding="utf-8")
        for f in ("q7.tex", "conventions.tex")
    )
    out = q7.render(fixture())
    decided = {d["name"] for d in decisions(out)}
    (file,) = [f for f in out if f.startswith("claims_")]
    assert file == f"claims_{json.loads(out[file])['section']}.json" == "claims_q7.json"
    assert decided == {n for n in prose_claims(tex) if n.startswith("q7-chain-")} == set(FLIPS)
    used = set(re.findall(r"\\(QSevenChain[A-Za-z]+)", tex))
    assert used <= set(macros(fixture()))


def edit(*path: Any, value: Any):
    return lambda chain: operator.setitem(
        reduce(operator.getitem, path[:-1], chain), path[-1], value
    )


FLIPS = {
    "q7-chain-optimal-moves-right": edit("q_star", 2, value=[8.2, 8.1]),
    "q7-chain-step-sizes": edit("config", "alpha", "power", value=0.5),
    "q7-chain-epsilon-constant": edit("config", "epsilon", "value", value=0.0),
    "q7-chain-error-levels": edit("q_error_per_episode", value=[10.0, 0.5, 5e-3, 2e-2, 1e-9]),
    "q7-chain-estimates-nonnegative": edit("config", "left_reward", value=-1.0),
    "q7-chain-untried-without-exploration": edit("q_learned_no_exploration", 3, 0, value=0.5),
}  # fmt: skip
MORE_FLIPS = [
    ("q7-chain-step-sizes", edit("config", "alpha", "minimum", value=0.01)),
    ("q7-chain-step-sizes", edit("config", "alpha", "start", value=1.5)),
    ("q7-chain-step-sizes", edit("config", "alpha", "scale", value=0.0)),
    ("q7-chain-step-sizes", edit("config", "alpha", value={"kind": "constant", "value": 0.1})),
    ("q7-chain-epsilon-constant",
     edit("config", "epsilon", value={"kind": "linear", "start": 1.0, "end": 0.5, "steps": 10})),
    ("q7-chain-error-levels", edit("episodes_to_error", "1e-06", value=None)),
    ("q7-chain-untried-without-exploration", edit("untried_no_exploration", value=[])),
    ("q7-chain-estimates-nonnegative", edit("config", "q_init", value=1.0)),
]  # fmt: skip


@pytest.mark.parametrize(("claim", "change"), [*FLIPS.items(), *MORE_FLIPS])
def test_q7_every_claim_flips(claim, change):
    results = fixture()
    change(results["chain"])
    with pytest.raises(ClaimError, match=re.escape(claim)) as err:
        q7.render(results)
    assert err.value.claim == claim


def test_q7_claims_hold_at_their_edges(decisions):
    """Power 1 and 1/2 < p; a scale below 1; a level reached on the last episode; a reward of 0."""
    results = fixture()
    chain = results["chain"]
    edit("config", "alpha", "power", value=1.0)(chain)
    edit("config", "alpha", "scale", value=0.5)(chain)
    edit("q_error_per_episode", value=[10.0, 0.5, 5e-3, 5e-3, 5e-7])(chain)
    edit("episodes_to_error", "1e-06", value=5)(chain)
    edit("config", "left_reward", value=0.0)(chain)
    assert [d["holds"] for d in decisions(q7.render(results))] == [True] * len(FLIPS)


def test_q7_a_missing_or_ill_typed_key_is_named():
    results = fixture()
    del results["chain"]["min_visits"]
    with pytest.raises(ResultsError, match="chain.min_visits"):
        q7.render(results)
    results = fixture()
    results["chain"]["q_star"] = Q_STAR[:4]
    with pytest.raises(ResultsError, match="chain.q_star.*\\(5, 2\\)"):
        q7.render(results)


def test_q7_the_error_levels_claim_records_the_episodes_it_checks(recorded):
    results = fixture()
    recorded(q7.render(results), "q7-chain-error-levels", results["chain"]["episodes_to_error"])


def test_q7_the_nonnegative_estimates_claim_records_the_rewards_it_checks(recorded):
    results = fixture()
    cfg = results["chain"]["config"]
    out = q7.render(results)
    name = "q7-chain-estimates-nonnegative"
    recorded(out, name, cfg["q_init"], cfg["left_reward"], cfg["right_reward"])
