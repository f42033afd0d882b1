"""The "Answers at a glance" and conventions renderer on a hand-made fixture; claims flipped."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import glance
from helpers import parse_macros


@pytest.fixture
def results() -> dict:
    return {
        "gridworld": {"gamma": 0.9},
        "chain": {
            "config": {"left_reward": 1.0, "right_reward": 10.0, "gamma": 0.9},
            "states": ["A", "B"],
            "actions": ["left", "right"],
            # q*(A, right) = 0.9 * 10 = 9, q*(A, left) = 1; q*(B, right) = 10, q*(B, left) = 8.1.
            "q_star": [[1.0, 9.0], [8.1, 10.0], [0.0, 0.0]],
            "q_learned": [[1.0, 9.0], [8.1, 10.0 - 3e-8], [0.0, 0.0]],
            "q_error_per_episode": [5.0, 0.5, 3e-8],
        },
        "cartpole": {
            "seeds": [1, 2],
            "greedy_eval_frames": [[500, 480, 200], [500, 500, 500]],
            "study": {"bar_frames": 200},
            # Seed 7's shortest episode is 199 < 200: one of the three seeds misses the bar.
            "assignment_setup": {
                "seeds": [5, 6, 7],
                "greedy_eval_frames": [[300, 250], [200, 480], [500, 199]],
            },
            # On seeds 4..7 (5, 6, 7 as above, seed 4 with shortest 150): two of four meet it.
            "assignment_setup_wide": {
                "seeds": [4, 5, 6, 7],
                "summary": {"eval_min_per_seed": [150, 250, 200, 199]},
            },
        },
        "random_walk": {"config": {"n_states": 3}, "true_values": [-0.5, 0.0, 0.5]},
    }


def test_glance_render_hand_computed_macros(results):
    m = parse_macros(glance.render(results)["glance_macros.tex"])
    assert m["ConvGridSize"] == "5"
    assert m["ConvA"] == "(0,1)"
    assert m["ConvBprime"] == "(2,3)"
    assert m["ConvRewardA"] == "+10"
    assert m["ConvOffBoard"] == "-1"
    assert m["ConvActions"] == "north, south, east, west"
    assert m["ConvChainLast"] == "B"
    assert m["ConvChainRightReward"] == "+10"
    assert m["ConvWalkLeft"] == "-0.5"
    assert m["GlanceChainEpisodes"] == "3"
    assert m["GlanceChainFinalError"] == "3.0 \\times 10^{-8}"
    assert m["GlanceChainVerdict"] == "Q-learning recovers $q_*$"
    assert m["GlanceChainOptimalAction"] == "right"
    assert m["GlanceCartSeeds"] == "2"
    assert m["GlanceCartEvalEpisodes"] == "3"
    assert m["GlanceCartEvalRange"] == "for between $200$ and $500$ frames (median $500$)"


def test_glance_render_words_follow_the_data(results):
    r = copy.deepcopy(results)
    r["chain"]["q_learned"][1][1] = 9.5
    r["chain"]["q_error_per_episode"][-1] = 0.5
    m = parse_macros(glance.render(r)["glance_macros.tex"])
    assert m["GlanceChainVerdict"] == "Q-learning approaches $q_*$"
    r["cartpole"]["greedy_eval_frames"] = [[500, 500], [500, 500]]
    m = parse_macros(glance.render(r)["glance_macros.tex"])
    assert m["GlanceCartEvalRange"] == "for $500$ frames in every episode"
    r["cartpole"]["assignment_setup"]["greedy_eval_frames"][2][1] = 200
    m = parse_macros(glance.render(r)["glance_macros.tex"])
    assert m["GlanceAssignMeeting"] == "every seed"
    assert m["GlanceAssignShortest"] == "200"
    r["cartpole"]["assignment_setup_wide"]["summary"]["eval_min_per_seed"] = [200] * 4
    m = parse_macros(glance.render(r)["glance_macros.tex"])
    assert m["GlanceAssignWideMeeting"] == "every one of them"


def test_glance_render_assignment_setup_from_its_shortest_episodes(results):
    m = parse_macros(glance.render(results)["glance_macros.tex"])
    assert m["GlanceAssignSeeds"] == "3"
    assert m["GlanceAssignBar"] == "200"
    assert m["GlanceAssignShortest"] == "199"
    assert m["GlanceAssignMeeting"] == "$2$ of the $3$ seeds"
    assert m["GlanceAssignWideSeeds"] == "4"
    assert m["GlanceAssignWideMeeting"] == "$2$ of them"  # 250 and 200 reach 200


FLIPS = [
    ("chain_error_recorded", lambda r: r["chain"]["q_error_per_episode"].__setitem__(-1, 0.0)),
    (
        "chain_optimal_one_direction",
        lambda r: [r["chain"][k][1].reverse() for k in ("q_star", "q_learned")],
    ),
    ("cartpole_eval_per_seed", lambda r: r["cartpole"]["seeds"].append(3)),
    (
        "assignment_eval_per_seed",
        lambda r: r["cartpole"]["assignment_setup"]["seeds"].append(8),
    ),
    (
        "assignment_wide_eval_per_seed",
        lambda r: r["cartpole"]["assignment_setup_wide"]["seeds"].append(8),
    ),
]


@pytest.mark.parametrize(("claim", "edit"), FLIPS)
def test_glance_render_refuses_a_false_claim(results, claim, edit):
    r = copy.deepcopy(results)
    edit(r)
    with pytest.raises(ClaimError, match=f"glance:{claim} "):
        glance.render(r)


def test_glance_every_claim_has_a_flip_test(results):
    # A new claim in the renderer must come with a case above that makes it false; the two
    # worded claims are seen in both wordings in the macro test and test_..._words_follow_the_data.
    record = json.loads(glance.render(results)["claims_glance.json"])
    required = sorted(d["name"] for d in record["claims"] if d["kind"] == "require")
    worded = sorted(d["name"] for d in record["claims"] if d["kind"] == "choose")
    assert required == sorted(name for name, _ in FLIPS)
    assert worded == [
        "GlanceAssignMeeting",
        "GlanceAssignWideMeeting",
        "GlanceCartEvalRange",
        "GlanceChainVerdict",
    ]


def test_glance_render_every_macro_by_hand(results):
    """Every macro of the page from the fixture, worked out by hand.

    The gridworld's conventions are the class defaults (5 x 5, A = (0,1) -> (4,1) for +10,
    B = (0,3) -> (2,3) for +5, -1 off the board). CartPole: six greedy episodes over two
    seeds, shortest 200, longest 500, median of 200, 480, 500, 500, 500, 500 = 500. The
    assignment's setup: shortest episode per seed 250, 200, 199; two reach the bar of 200.
    """
    m = parse_macros(glance.render(results)["glance_macros.tex"])
    assert m == {
        "ConvGridSize": "5",
        "ConvGridStates": "25",
        "ConvA": "(0,1)",
        "ConvAprime": "(4,1)",
        "ConvB": "(0,3)",
        "ConvBprime": "(2,3)",
        "ConvRewardA": "+10",
        "ConvRewardB": "+5",
        "ConvOffBoard": "-1",
        "ConvActions": "north, south, east, west",
        "ConvGamma": "0.9",
        "ConvChainStates": "2",
        "ConvChainFirst": "A",
        "ConvChainLast": "B",
        "ConvChainLeftReward": "+1",
        "ConvChainRightReward": "+10",
        "ConvChainGamma": "0.90",
        "ConvWalkStates": "3",
        "ConvWalkLeft": "-0.5",
        "ConvWalkRight": "0.5",
        "GlanceChainVerdict": "Q-learning recovers $q_*$",
        "GlanceChainEpisodes": "3",
        "GlanceChainFinalError": "3.0 \\times 10^{-8}",
        "GlanceChainOptimalAction": "right",
        "GlanceCartEvalRange": "for between $200$ and $500$ frames (median $500$)",
        "GlanceCartSeeds": "2",
        "GlanceCartEvalEpisodes": "3",
        "GlanceAssignSeeds": "3",
        "GlanceAssignBar": "200",
        "GlanceAssignShortest": "199",
        "GlanceAssignMeeting": "$2$ of the $3$ seeds",
        "GlanceAssignWideSeeds": "4",
        "GlanceAssignWideMeeting": "$2$ of them",
    }


def test_glance_render_median_and_counts_of_an_odd_sample(results):
    """One seed, three episodes 100, 300, 350: the median is 300 (the mean would be 250)."""
    r = copy.deepcopy(results)
    r["cartpole"]["seeds"] = [4]
    r["cartpole"]["greedy_eval_frames"] = [[350, 100, 300]]
    r["chain"]["q_error_per_episode"] = [2.0, 1e-6]  # not below the 1e-6 of "recovers"
    r["chain"]["q_learned"][1][1] = 10.0 - 1e-6
    r["gridworld"]["gamma"] = 0.75
    r["chain"]["config"].update(left_reward=0.0, right_reward=-2.5, gamma=0.5)
    r["random_walk"] = {"config": {"n_states": 19}, "true_values": [-0.9, 0.9]}
    m = parse_macros(glance.render(r)["glance_macros.tex"])
    assert m["GlanceCartEvalRange"] == "for between $100$ and $350$ frames (median $300$)"
    assert m["GlanceCartSeeds"] == "1" and m["GlanceCartEvalEpisodes"] == "3"
    assert m["GlanceChainVerdict"] == "Q-learning approaches $q_*$"
    assert m["GlanceChainEpisodes"] == "2"
    assert m["GlanceChainFinalError"] == "1.0 \\times 10^{-6}"
    assert m["ConvGamma"] == "0.8"  # one decimal, as the text writes gamma = 0.9
    assert m["ConvChainLeftReward"] == "0" and m["ConvChainRightReward"] == "-2.5"
    assert m["ConvChainGamma"] == "0.50"
    assert m["ConvWalkStates"] == "19" and m["ConvWalkRight"] == "0.9"


def test_glance_render_optimal_action_is_the_argmax_of_the_first_state(results):
    r = copy.deepcopy(results)
    r["chain"]["actions"] = ["right", "left"]  # the same table, the columns named the other way
    m = parse_macros(glance.render(r)["glance_macros.tex"])
    assert m["GlanceChainOptimalAction"] == "left"


def test_glance_render_claims_record_the_numbers_they_judged(results):
    record = json.loads(glance.render(results)["claims_glance.json"])
    assert record["section"] == "glance"
    d = {x["name"]: x for x in record["claims"]}
    assert [x["name"] for x in record["claims"]] == [
        "chain_error_recorded",
        "GlanceChainVerdict",
        "chain_optimal_one_direction",
        "cartpole_eval_per_seed",
        "GlanceCartEvalRange",
        "assignment_eval_per_seed",
        "GlanceAssignMeeting",
        "assignment_wide_eval_per_seed",
        "GlanceAssignWideMeeting",
    ]
    assert all(x["holds"] for x in record["claims"] if x["kind"] == "require")
    n = d["chain_error_recorded"]["numbers"]
    assert n["recorded"] == 3e-8 and n["recomputed"] == pytest.approx(3e-8, rel=1e-6)
    assert d["GlanceChainVerdict"]["numbers"] == {"final_error": 3e-8, "threshold": 1e-6}
    assert d["GlanceChainVerdict"]["holds"] is True
    assert d["chain_optimal_one_direction"]["numbers"] == {
        "q_star": [[1.0, 9.0], [8.1, 10.0], [0.0, 0.0]]
    }
    assert d["cartpole_eval_per_seed"]["numbers"] == {"seeds": 2, "evaluations": 2}
    assert d["GlanceCartEvalRange"]["numbers"] == {"min": 200, "max": 500}
    assert d["GlanceCartEvalRange"]["holds"] is False
    assert d["assignment_eval_per_seed"]["numbers"] == {"seeds": 3, "evaluations": 3}
    assert d["GlanceAssignMeeting"]["numbers"] == {
        "meeting": 2,
        "seeds": 3,
        "shortest_per_seed": [250, 200, 199],
    }
    assert d["GlanceAssignMeeting"]["holds"] is False
    assert d["assignment_wide_eval_per_seed"]["numbers"] == {"seeds": 4, "evaluations": 4}
    assert d["GlanceAssignWideMeeting"]["numbers"] == {"meeting": 2, "seeds": 4}
    assert d["GlanceAssignWideMeeting"]["holds"] is False


def test_glance_render_refuses_an_empty_evaluation_and_a_misrecorded_error(results):
    r = copy.deepcopy(results)
    r["cartpole"]["seeds"] = []
    r["cartpole"]["greedy_eval_frames"] = []
    with pytest.raises(ClaimError, match="glance:cartpole_eval_per_seed "):
        glance.render(r)
    r = copy.deepcopy(results)
    r["cartpole"]["assignment_setup"] = {"seeds": [], "greedy_eval_frames": []}
    with pytest.raises(ClaimError, match="glance:assignment_eval_per_seed "):
        glance.render(r)
    # the recorded error may differ from the recomputed one by round-off only (1e-12 absolute
    # plus 1e-9 relative): 2e-12 off at an error of 3e-8 is refused, 0.5e-12 off is not
    r = copy.deepcopy(results)
    direct = float(np.max(np.abs(np.subtract(r["chain"]["q_learned"], r["chain"]["q_star"]))))
    r["chain"]["q_error_per_episode"][-1] = direct + 2e-12
    with pytest.raises(ClaimError, match="glance:chain_error_recorded "):
        glance.render(r)
    r["chain"]["q_error_per_episode"][-1] = direct + 0.5e-12
    glance.render(r)


def test_glance_signed_and_cell_as_the_text_writes_them():
    assert glance._signed(0.0) == "0" and glance._signed(-0.0) == "0"
    assert glance._signed(10) == "+10" and glance._signed(-1.0) == "-1"
    assert glance._signed(2.5) == "+2.5"
    assert glance._cell((np.int64(3), 4.0)) == "(3,4)"


def test_glance_render_compares_the_rows_both_tables_have(results):
    """Tables of different lengths are compared on the rows both have.

    A learned table with an extra row (say a terminal state stored twice) keeps the error of
    the shared rows.
    """
    r = copy.deepcopy(results)
    r["chain"]["q_learned"].append([5.0, 5.0])
    m = parse_macros(glance.render(r)["glance_macros.tex"])
    assert m["GlanceChainFinalError"] == "3.0 \\times 10^{-8}"
    r = copy.deepcopy(results)
    r["chain"]["q_star"].append([7.0, 7.0])
    assert parse_macros(glance.render(r)["glance_macros.tex"])["GlanceChainEpisodes"] == "3"


def test_glance_render_chain_ends_are_its_first_and_last_states(results):
    """Three states A, B, C (q* right in each, the terminal row last): first A, last C."""
    r = copy.deepcopy(results)
    ch = r["chain"]
    ch["states"] = ["A", "B", "C"]
    ch["q_star"] = [[1.0, 9.0], [8.1, 10.0], [7.0, 11.0], [0.0, 0.0]]
    ch["q_learned"] = [[1.0, 9.0], [8.1, 10.0 - 3e-8], [7.0, 11.0], [0.0, 0.0]]
    m = parse_macros(glance.render(r)["glance_macros.tex"])
    assert m["ConvChainStates"] == "3"
    assert m["ConvChainFirst"] == "A" and m["ConvChainLast"] == "C"
