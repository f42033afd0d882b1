"""Grading (issue 13): the key by independent routes, the mistake-finder and the messages.

Also the template, the weights file and the format of the results.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.envs.gridworld import Gridworld
from bellman.experiments import random_walk as rw
from bellman.grading import diagnose, key, parts
from bellman.grading.config import PARTS, load_weights
from bellman.grading.gradescope import results_json, table
from bellman.grading.submission import AnswerError, load, numbers
from bellman.grading.template import template, write_template
from bellman.learning.td import n_step_td_batch, offline_lambda_return_batch
from bellman.planning import value_iteration

WEIGHTS = load_weights()


def test_key_per_run_rms_averages_to_the_studys_rms():
    config = rw.RandomWalkConfig(n_runs=6, ns=(1, 4), lambdas=(0.0, 0.9), alphas=(0.0, 0.2, 0.6))
    batches = rw.episode_batches(config)
    for learner, params in (
        (n_step_td_batch, config.ns),
        (offline_lambda_return_batch, config.lambdas),
    ):
        per_run = key.per_run_rms(config, batches, learner, params)
        assert per_run.shape == (6, 2, 3)
        assert_allclose(
            per_run.mean(axis=0),
            rw.rms_study(config, batches, learner, params),
            rtol=1e-12,
            atol=1e-15,
        )


@pytest.mark.parametrize("reading", key.READINGS)
def test_key_v_star_by_policy_iteration_matches_value_iteration(reading):
    vi = value_iteration(Gridworld(interpretation=reading).to_mdp(0.9), tol=1e-10)
    assert_allclose(key.optimal(reading).v.ravel(), vi.values, rtol=0, atol=1e-9)
    assert_allclose(key.optimal(reading).q, vi.q, rtol=0, atol=1e-9)
    # The iterates the early-stop finder uses converge to the same v*.
    assert_allclose(key.value_iteration_iterates(reading)[-1], key.optimal(reading).v, atol=1e-9)


def test_key_chain_q_star_satisfies_the_bellman_optimality_equation():
    q = key.chain_q_star()
    # Hand-derived: right is optimal everywhere, q*(s, right) = 10 * 0.9^(4 - s).
    assert_allclose(q[:, 1], 10 * 0.9 ** np.arange(4, -1, -1), rtol=1e-12, atol=1e-12)
    assert_allclose(q[0, 0], 1.0, atol=1e-12)  # left from A: +1, the episode ends
    assert_allclose(q[1:, 0], 0.9 * q[:-1].max(axis=1), rtol=1e-12, atol=1e-12)


def test_the_eight_symmetries_are_distinct():
    grid = np.arange(25.0).reshape(5, 5)
    views = {fn(grid).tobytes() for _, _, fn in diagnose.SYMMETRIES}
    assert len(views) == 8


@pytest.mark.parametrize("gamma", [0.8, 0.95, 0.99])
def test_a_discount_other_than_0_9_is_found(gamma):
    answer = np.asarray(key.grid_values("in", "uniform", gamma))
    fit = diagnose.best_fit(
        diagnose.grid_views(answer),
        lambda r, g: key.grid_values(r, "uniform", g),
        key.READINGS,
        "in",
        WEIGHTS.atol,
        WEIGHTS.credit,
    )
    assert fit is not None and fit.credits == ("gamma",)
    assert_allclose(fit.gamma, gamma, atol=1e-3)
    assert f"gamma = {gamma:.3f}" in fit.words[0]


def test_transposed_q_star_with_columns_reordered_is_named_both_ways():
    q = np.asarray(key.optimal("in").q).reshape(5, 5, 4).swapaxes(0, 1)[..., [2, 3, 0, 1]]
    fit = diagnose.best_fit(
        diagnose.q_views(q.reshape(25, 4)),
        lambda r, g: key.optimal(r, g).q,
        key.READINGS,
        "in",
        WEIGHTS.atol,
        WEIGHTS.credit,
    )
    assert fit is not None
    assert sorted(fit.credits) == ["action_order", "transposed"]
    assert "east, west, north, south" in " ".join(fit.words)


@pytest.mark.parametrize(
    ("value", "phrase"),
    [
        ([[1.0] * 5] * 4, "x has 4 entries; expected 5"),
        ([[1.0] * 5] * 4 + [[1.0] * 4], "x[4] has 4 entries; expected 5"),
        ([[1.0] * 5] * 4 + [[1.0, True, 1.0, 1.0, 1.0]], "x[4][1] is the boolean true"),
        ([[1.0] * 5] * 4 + [[1.0, float("inf"), 1.0, 1.0, 1.0]], "x[4][1] is inf"),
        ({"a": 1}, "x is an object {...}; expected a list of 5"),
        (list(range(25)), "x has shape 25; expected 5 rows of 5"),
    ],
)
def test_a_bad_grid_gets_a_message_naming_the_entry(value, phrase):
    with pytest.raises(AnswerError) as info:
        numbers(value, "x", (5, 5), parts.GRID, parts.GRID_HINTS)
    assert phrase in str(info.value)


def test_flat_dotted_keys_read_as_the_nested_ones(tmp_path):
    nested = {"gridworld": {"v_up": [[0.0] * 5] * 5}, "chain": {"q_star": [[0.0] * 2] * 5}}
    flat = {
        "gridworld.v_up": nested["gridworld"]["v_up"],
        "chain.q_star": nested["chain"]["q_star"],
        "colour": "blue",
    }
    for name, data in (("nested", nested), ("flat", flat)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "answers.json").write_text(json.dumps(data))
    a, b = load(tmp_path / "nested"), load(tmp_path / "flat")
    assert a.answers == b.answers
    assert b.notes == ["key 'colour' is not graded and was ignored"]


def test_misplaced_keys_are_noted_with_where_they_belong(tmp_path):
    (tmp_path / "answers.json").write_text(json.dumps({"v_star": [], "chain": [1, 2]}))
    assert load(tmp_path).notes == [
        "key 'v_star' is not graded and was ignored (did you mean gridworld.v_star?)",
        "chain must be an object {...} holding its answers, got a list of 2; its answers were "
        "not read",
    ]


def test_a_declared_reading_is_used_and_a_bad_one_is_noted(tmp_path):
    enter = np.asarray(key.grid_values("enter", "uniform")).tolist()
    inconsistent = WEIGHTS.credit["inconsistent_reading"]
    for declared, reading, share in (
        ("enter", "enter", 1.0),
        ("in", "in", inconsistent),
        ("sideways", "enter", 1.0),
    ):
        folder = tmp_path / declared
        folder.mkdir()
        (folder / "answers.json").write_text(
            json.dumps({"gridworld": {"interpretation": declared, "v_uniform": enter}})
        )
        sub = load(folder)
        result = parts.grade(sub, WEIGHTS, only=("q3_v_uniform",))[0]
        assert f"Reading: {reading!r}" in result.output
        assert result.score == share * WEIGHTS.points["q3_v_uniform"]
        if declared == "sideways":
            assert "gridworld.interpretation is the string 'sideways'" in sub.notes[0]


def test_the_template_names_every_answer_and_scores_zero_with_placeholder_messages(tmp_path):
    write_template(tmp_path / "t")
    data = json.loads((tmp_path / "t" / "answers.json").read_text())
    assert data == template()
    assert set(data["gridworld"]["_about"]) >= {
        "v_uniform",
        "v_up",
        "v_star",
        "q_star",
        "policy_star",
        "interpretation",
    }
    results = parts.grade(load(tmp_path / "t"), dataclasses.replace(WEIGHTS, time_limit_seconds=60))
    assert [r.score for r in results] == [0.0] * len(PARTS)
    for r in results:
        if r.part == "q7_cartpole":
            assert "0 of 100 episodes" in r.output  # the stub always pushes left
        else:
            assert "placeholder" in r.output or "is null" in r.output, r.output


def test_weights_file_errors_name_the_entry(tmp_path):
    text = (load_weights.__globals__["WEIGHTS"]).read_text()
    bad = tmp_path / "w.toml"
    bad.write_text(text.replace("q6_v_star = 10", "q6_v_star = -1"))
    with pytest.raises(ValueError, match=r"points.q6_v_star must lie in \[0"):
        load_weights(bad)
    bad.write_text(text.replace("gamma = 0.5 ", "gamma = 2.0 "))
    with pytest.raises(ValueError, match=r"credit.gamma must lie in \[0, 1\]"):
        load_weights(bad)


def test_results_json_is_gradescopes_format():
    results = [
        parts.PartResult("q3_v_up", "Q3", 5.0, 10.0, "half"),
        parts.PartResult("q6_v_star", "Q6", 10.0, 10.0, "ok"),
    ]
    data = results_json(results, ["a note"])
    assert data["score"] == 15.0 and data["output"] == "a note"
    assert data["tests"][0] == {
        "name": "Q3",
        "score": 5.0,
        "max_score": 10.0,
        "output": "half",
        "visibility": "visible",
    }
    assert "15 / 20" in table(results)
