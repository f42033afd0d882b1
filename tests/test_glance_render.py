"""The "Answers at a glance" and conventions renderer on a hand-made fixture; claims flipped."""

from __future__ import annotations

import copy
import json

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
