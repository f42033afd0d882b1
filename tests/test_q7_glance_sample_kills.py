"""The "Answers at a glance" chain claims: their exact messages, and how results.json spells q*.

A two-state chain (A, B, and the terminal row) on which q* is integer-valued, so results.json
may spell it ``9`` or ``9.0``; the claims are judged on the same real numbers either way.
"""

from __future__ import annotations

import copy
import json

import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import glance
from helpers import raises_exactly


@pytest.fixture
def results() -> dict:
    return {
        "gridworld": {"gamma": 0.9},
        "chain": {
            "config": {"left_reward": 1.0, "right_reward": 10.0, "gamma": 0.9},
            "states": ["A", "B"],
            "actions": ["left", "right"],
            # integer-valued tables, learned exactly (final error 0)
            "q_star": [[1, 9], [8, 10], [0, 0]],
            "q_learned": [[1, 9], [8, 10], [0, 0]],
            "q_error_per_episode": [5.0, 0.5, 0.0],
        },
        "cartpole": {
            "seeds": [1],
            "greedy_eval_frames": [[500, 500]],
            "study": {"bar_frames": 200},
            "assignment_setup": {"seeds": [5], "greedy_eval_frames": [[300, 250]]},
            "assignment_setup_wide": {"seeds": [5], "summary": {"eval_min_per_seed": [250]}},
        },
        "random_walk": {"config": {"n_states": 3}, "true_values": [-0.5, 0.0, 0.5]},
    }


def _as_floats(table):
    return [[float(x) for x in row] for row in table]


def test_claim_record_does_not_depend_on_the_spelling_of_q_star(results):
    floats = copy.deepcopy(results)
    for key in ("q_star", "q_learned"):
        floats["chain"][key] = _as_floats(results["chain"][key])
    assert glance.render(results) == glance.render(floats)
    record = json.loads(glance.render(results)["claims_glance.json"])
    (one,) = [d for d in record["claims"] if d["name"] == "chain_optimal_one_direction"]
    assert json.dumps(one["numbers"]) == '{"q_star": [[1.0, 9.0], [8.0, 10.0], [0.0, 0.0]]}'


def test_optimal_direction_claim_message_quotes_q_star_as_real_numbers(results):
    # In B, left (8) now beats right (2): the optimal action is not the same in every state.
    results["chain"]["q_star"][1] = [8, 2]
    results["chain"]["q_learned"][1] = [8, 2]
    raises_exactly(
        "claim glance:chain_optimal_one_direction is contradicted by the data: the report says "
        "'the optimal action is the same in every state of the chain', but "
        "q_star = [[1.0, 9.0], [8.0, 2.0], [0.0, 0.0]]",
        glance.render,
        results,
        exc=ClaimError,
    )


def test_recorded_error_claim_message_names_its_statement(results):
    # The learned table is 0.5 off in B (9.5 for 10), but the recorded final error says 0.
    results["chain"]["q_learned"][1] = [8, 9.5]
    raises_exactly(
        "claim glance:chain_error_recorded is contradicted by the data: the report says "
        "'the final error on the page is ||Q - q*||_inf of the learned table', but "
        "recorded = 0.0, recomputed = 0.5",
        glance.render,
        results,
        exc=ClaimError,
    )
