"""The answers-at-a-glance page: its Q7 lines lead with the assignment's setup, each checked."""

from __future__ import annotations

import copy
import re

import numpy as np
import pytest

from bellman import paths
from bellman.reporting.claims import ClaimError, unmatched
from bellman.reporting.sections import glance


def run(evals: list[list[int]], **hp) -> dict:
    base = dict(q_init=0.0, mirror=False, stop_when_solved=False, n_episodes=1500)
    disc = {"binned": ["a", "b", "c", "d"], "bins": [3, 3, 4, 4], "high": [4.8, 0.5, 0.2, 0.75]}
    base |= dict(eval_episodes=len(evals[0]), discretizer=disc, gamma=1.0)
    base |= dict(epsilon={"kind": "linear", "start": 1.0, "end": 0.01, "steps": 1000})
    base |= dict(alpha={"kind": "linear", "start": 0.5, "end": 0.05, "steps": 1000})
    return {
        "seeds": list(range(len(evals))),
        "greedy_eval_frames": evals,
        "hyperparameters": base | hp,
    }


@pytest.fixture
def results() -> dict:
    q_star = np.array([[8.1, 9.0], [8.1, 9.0], [8.1, 10.0]])
    ours = run([[500, 500], [500, 500]], mirror=True, q_init=100.0)
    ours["hyperparameters"]["epsilon"] = {"kind": "constant", "value": 0.0}
    tip = ["cart_position", "pole_angle"]
    return {
        "gridworld": {"gamma": 0.9},
        "chain": {
            "q_error_per_episode": [1.0, 1e-12],
            "q_star": q_star.tolist(),
            "q_learned": (q_star + 1e-12).tolist(),
            "actions": ["left", "right"],
            "states": ["A", "B", "C"],
            "config": {"left_reward": 1.0, "right_reward": 10.0, "gamma": 0.9},
        },
        "random_walk": {"true_values": [-0.9, 0.9], "config": {"n_states": 19}},
        "cartpole": {
            **ours,
            "study": {"bar_frames": 200},
            "assignment_setup": run([[350, 500, 210], [500, 500, 500], [230, 240, 500]]),
            "assignment_search": {
                "chosen": 1,
                "summary": {"n_candidates": 2, "tip_meeting": 0, "tip_binned": tip},
                "candidates": [
                    {
                        "seeds_meeting_bar": 0,
                        "n_seeds": 4,
                        "hyperparameters": {"discretizer": {"binned": tip}},
                    }
                ],
            },
        },
    }


def test_glance_the_assignments_setup_comes_first_and_is_worded_from_the_data(
    results, macros, decisions, printed
):
    out = glance.render(results)
    m = macros(out["glance_macros.tex"])
    disc = results["cartpole"]["assignment_setup"]["hyperparameters"]["discretizer"]
    printed(m["GlanceAssignXBound"], disc["high"][0], "the bound of x")
    assert (m["GlanceAssignSeeds"], m["GlanceAssignShortest"]) == ("3", "210")
    assert m["GlanceAssignMeeting"] == "every one of the $3$ agents"
    assert m["GlanceCartEvalRange"] == "for $500$ frames in every episode"
    results["cartpole"]["assignment_setup"]["greedy_eval_frames"][2][0] = 150
    m = macros(glance.render(results)["glance_macros.tex"])
    assert m["GlanceAssignMeeting"] == "$2$ of the $3$ agents"
    assert m["GlanceAssignShortest"] == "150"
    tex = (paths.REPORT / "sections" / "glance.tex").read_text()
    item = tex[tex.index(r"\item[Q7") : tex.index(r"\item[Extra")]
    assert item.index("GlanceAssign") < item.index("GlanceCart")  # the assignment's setup leads
    assert unmatched(decisions(out), item) == ([], [])


def test_glance_a_literal_tip_that_meets_the_bar_everywhere_stops_the_build(results):
    results["cartpole"]["assignment_search"]["candidates"][0]["seeds_meeting_bar"] = 4
    with pytest.raises(ClaimError, match="glance-search-tip-falls-short"):
        glance.render(results)


@pytest.mark.parametrize(
    "where, key, value, claim",
    [
        ("assignment_setup", "mirror", True, "glance-assign-follows-the-tips"),
        ("assignment_setup", "q_init", 1.0, "glance-assign-follows-the-tips"),
        ("assignment_setup", "stop_when_solved", True, "glance-assign-follows-the-tips"),
        ("assignment_setup", "discretizer", {"binned": ["a", "b"]}, "glance-assign-bins-all-four"),
        (None, "mirror", False, "glance-ours-adds-knowledge"),
    ],
)
def test_glance_a_description_the_data_contradict_stops_the_build(
    results, where, key, value, claim
):
    r = copy.deepcopy(results)
    run_ = r["cartpole"][where] if where else r["cartpole"]
    run_["hyperparameters"][key] = value
    with pytest.raises(ClaimError, match=claim):
        glance.render(r)


def test_glance_the_chain_line_is_checked(results):
    results["chain"]["q_error_per_episode"][-1] = 0.5
    with pytest.raises(ValueError, match="q_error_per_episode"):
        glance.render(results)
    results["chain"]["q_error_per_episode"][-1] = 1e-12
    results["chain"]["q_star"][1] = [9.5, 9.0]
    results["chain"]["q_learned"][1] = [9.5 + 1e-12, 9.0 + 1e-12]
    with pytest.raises(ClaimError, match="glance-chain-one-action-everywhere"):
        glance.render(results)


def test_glance_every_conv_and_glance_macro_of_the_report_is_rendered(results, macros):
    defined = macros(glance.render(results)["glance_macros.tex"])
    tex = "".join(p.read_text() for p in sorted((paths.REPORT / "sections").glob("*.tex")))
    used = set(re.findall(r"\\((?:Conv|Glance)[A-Za-z]+)", tex))
    assert used and used <= set(defined), f"undefined: {sorted(used - set(defined))}"


def test_glance_decisions_record_the_numbers_they_compare(results, recorded):
    a = results["cartpole"]["assignment_setup"]
    a["greedy_eval_frames"][2][0] = 150  # two of the three agents meet the bar
    out = glance.render(results)
    recorded(out, "GlanceAssignMeeting", 2, 3)
    ahp = a["hyperparameters"]
    recorded(out, "glance-assign-follows-the-tips", ahp["epsilon"], ahp["alpha"], ahp["q_init"])
    tip = results["cartpole"]["assignment_search"]["candidates"][0]
    recorded(out, "glance-search-tip-falls-short", tip["seeds_meeting_bar"], tip["n_seeds"])


def test_glance_an_agent_whose_shortest_episode_is_the_bar_meets_it(results, macros):
    bar = results["cartpole"]["study"]["bar_frames"]
    results["cartpole"]["assignment_setup"]["greedy_eval_frames"][2][0] = bar
    m = macros(glance.render(results)["glance_macros.tex"])
    assert m["GlanceAssignMeeting"] == "every one of the $3$ agents"


def test_glance_the_chain_conventions_name_its_end_states(results, macros):
    states = results["chain"]["states"]
    m = macros(glance.render(results)["glance_macros.tex"])
    assert (m["ConvChainFirst"], m["ConvChainLast"]) == (states[0], states[-1])
    assert m["ConvChainStates"] == str(len(states))
