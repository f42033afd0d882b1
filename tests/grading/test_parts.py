"""The graded parts: every gallery submission's points, precision, mistakes, CartPole's score.

Expected scores are shares of the weights file's points (full, zero, or a recognised
mistake's credit), so a TA's edit of weights.toml moves the expectations with it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from bellman.experiments import random_walk as rw
from bellman.grading import containment, key, parts
from bellman.grading.config import PARTS
from bellman.grading.sandbox import PolicyRun
from bellman.grading.submission import GRADED, load
from bellman.learning.td import n_step_td_batch, offline_lambda_return_batch


def grade(folder, weights, only=None):
    return {r.part: r for r in parts.grade(load(folder), weights, only)}


def write(tmp_path, data, name="s"):
    folder = tmp_path / name
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(data))
    return folder


def test_the_gallery_holds_every_named_submission(gallery):
    assert tuple(e.name for e in gallery.entries()) == gallery.NAMES


@pytest.mark.parametrize("said", ["missing", "null"])
def test_every_graded_key_of_the_schema_is_read_by_a_part(said, weights, tmp_path):
    """Left out, each is said to be missing; left as the template's null, to be null."""
    data = {name: None for name in GRADED} if said == "null" else {"_about": "nothing answered"}
    results = grade(write(tmp_path, data), weights)
    assert list(results) == list(PARTS)
    shown = " ".join(r.output for r in results.values())
    for name in GRADED:
        assert f"{name} is {said}" in shown


def test_gallery_submission_gets_its_expected_score(
    gallery_name, entries, gallery, weights, tmp_path
):
    entry = entries[gallery_name]
    few = dataclasses.replace(weights, episodes=5)  # CartPole's shares are 0 or 1 here
    results = grade(gallery.write(entry, tmp_path / entry.name), few)
    assert list(results) == list(PARTS)
    assert [r.name for r in results.values()] == [r.name for r in parts.grade(load(tmp_path), few)]
    for part, share in entry.shares(few).items():
        r = results[part]
        assert r.max_score == few.points[part]
        if math.isnan(share):
            assert 0 < r.score < r.max_score, (part, r.output)
        else:
            assert_allclose(r.score, share * r.max_score, rtol=0, atol=1e-9, err_msg=r.output)
    for part, phrase in entry.says.items():
        assert phrase in results[part].output, (part, results[part].output)
    for r in results.values():  # what is kept is said only when it is less than everything
        assert all(int(k) < 100 for k in re.findall(r"(\d+)% of the points kept", r.output))
    # No feedback shows a number of the key (two decimals or more, |value| >= 1).
    shown = " ".join(r.output for r in results.values())
    for reading in key.READINGS:
        opt = key.optimal(reading)
        for table in (key.grid_values(reading, "uniform"), key.grid_values(reading, "up"), opt.v):
            for v in np.asarray(table).ravel():
                if abs(v) >= 1:
                    assert f"{v:.2f}" not in shown and f"{v:.4f}" not in shown


@pytest.mark.slow
def test_ec_gallery_rms_submissions_get_their_expected_scores(gallery, weights, tmp_path):
    for entry in gallery.entries(rms=True)[len(gallery.NAMES) :]:
        results = grade(gallery.write(entry, tmp_path / entry.name), weights)
        for part, share in entry.shares(weights).items():
            r = results[part]
            if math.isnan(share):
                assert 0 < r.score < r.max_score, (entry.name, part, r.output)
            else:
                assert_allclose(r.score, share * r.max_score, atol=1e-9, err_msg=r.output)
        for part, phrase in entry.says.items():
            assert phrase in results[part].output


@settings(max_examples=12)
@given(
    field=st.sampled_from(["v_uniform", "v_up", "v_star"]),
    cell=st.tuples(st.integers(0, 4), st.integers(0, 4)),
    sign=st.sampled_from([-1, 1]),
)
def test_q3_q6_a_table_to_one_decimal_is_right_exactly_at_the_rounded_key(
    field, cell, sign, answers, weights, tmp_path_factory
):
    """The key rounded to one decimal: full marks, with a note; one entry off: it is wrong."""
    table = [[round(v, 1) for v in row] for row in answers["gridworld"][field]]
    part = "q3_" + field if field != "v_star" else "q6_v_star"
    folder = write(tmp_path_factory.mktemp("p"), {"gridworld": {field: table}})
    r = grade(folder, weights, only=(part,))[part]
    assert r.score == r.max_score and "(1 decimal)" in r.output
    r_, c_ = cell
    key_value = answers["gridworld"][field][r_][c_]
    table[r_][c_] = round(key_value + sign * 0.06, 1)  # rounds to a neighbour of the key's
    enter = key.optimal("enter").v if field == "v_star" else key.grid_values("enter", field[2:])
    if min(abs(table[r_][c_] - key_value), abs(table[r_][c_] - enter[r_, c_])) <= 0.05 + 1e-9:
        return  # still the rounded key (a key on a rounding tie), or the other reading's
    folder = write(tmp_path_factory.mktemp("p"), {"gridworld": {field: table}})
    r = grade(folder, weights, only=(part,))[part]
    assert r.score < r.max_score and f"[{r_}][{c_}]" in r.output


def test_q6_precision_deduction_applies_only_to_coarse_answers(answers, weights, tmp_path):
    strict = dataclasses.replace(weights, precision_deduction=0.25)
    full = answers["gridworld"]["q_star"]
    coarse = [[round(v, 1) for v in row] for row in full]
    for name, table, share in (("full", full, 1.0), ("coarse", coarse, 0.75)):
        r = grade(write(tmp_path, {"gridworld": {"q_star": table}}, name), strict)["q6_q_star"]
        assert r.score == share * r.max_score, r.output
        assert ("25% of the points deducted" in r.output) == (share < 1)


def test_q3_an_integer_table_is_judged_at_the_coarsest_precision(answers, weights, tmp_path):
    """Given to 0 decimals, it is judged at ``coarsest_decimals`` (1): integers do not pass."""
    ints = [[round(v) for v in row] for row in answers["gridworld"]["v_uniform"]]
    r = grade(write(tmp_path, {"gridworld": {"v_uniform": ints}}), weights)["q3_v_uniform"]
    assert r.score < r.max_score
    assert parts.tolerance(weights, 0).judged_at == weights.coarsest_decimals
    assert parts.tolerance(weights, 2).judged_at is None  # two decimals: atol already accepts
    assert parts.tolerance(weights, 1).atol == pytest.approx(0.05, abs=1e-8)
    edge = dataclasses.replace(weights, atol=0.05)  # one decimal's half-step is the tolerance
    assert parts.tolerance(edge, 1) == parts.Tolerance(0.05)


def test_q3_a_declared_reading_is_used_and_a_bad_one_is_noted(weights, tmp_path):
    enter = np.asarray(key.grid_values("enter", "uniform")).tolist()
    inconsistent = weights.credit["inconsistent_reading"]
    for declared, reading, share in (
        ("enter", "enter", 1.0),
        ("in", "in", inconsistent),
        ("sideways", "enter", 1.0),
    ):
        folder = write(
            tmp_path, {"gridworld": {"interpretation": declared, "v_uniform": enter}}, declared
        )
        sub = load(folder)
        r = parts.grade(sub, weights, only=("q3_v_uniform",))[0]
        assert f"Reading: {reading!r}" in r.output
        assert r.score == share * weights.points["q3_v_uniform"]
        if declared == "sideways":
            assert "gridworld.interpretation is the string 'sideways'" in sub.notes[0]


@pytest.mark.parametrize(("field", "part"), [("v_star", "q6_v_star"), ("q_star", "q6_q_star")])
def test_q6_optimal_values_at_another_discount_are_the_gamma_mistake(
    field, part, weights, tmp_path
):
    opt = key.optimal("in", 0.8)
    table = np.asarray(opt.v if field == "v_star" else opt.q).tolist()
    data = {"gridworld": {"interpretation": "in", field: table}}
    r = grade(write(tmp_path, data), weights, only=(part,))[part]
    assert r.score == pytest.approx(weights.credit["gamma"] * r.max_score), r.output
    assert "gamma = 0.800" in r.output


@pytest.mark.parametrize(
    ("undo", "mistakes"),
    [
        (lambda q: q[:, ::-1], ["action_order"]),
        (lambda q: q[::-1], ["flipped"]),
        (lambda q: q[::-1, ::-1], ["action_order", "flipped"]),
    ],
)
def test_q7_a_chain_q_star_reversed_or_swapped_is_named(undo, mistakes, weights, tmp_path):
    q = undo(np.asarray(key.chain_q_star(key.GAMMA)))
    r = grade(write(tmp_path, {"chain": {"q_star": q.tolist()}}), weights)["q7_chain_q_star"]
    share = math.prod(weights.credit[m] for m in mistakes)
    assert r.score == pytest.approx(share * r.max_score), r.output
    said = {"action_order": "(right, left)", "flipped": "E..A"}
    assert [m for m, words in said.items() if words in r.output] == sorted(mistakes)


def test_q7_a_chain_q_star_nothing_explains_scores_its_right_entries(weights, tmp_path):
    q = np.asarray(key.chain_q_star(key.GAMMA)).copy()
    q[:2] += 1.0  # four entries off, six right; no sweep of the gridworld is looked for
    r = grade(write(tmp_path, {"chain": {"q_star": q.tolist()}}), weights)["q7_chain_q_star"]
    assert "no recognised mistake explains them" in r.output
    assert r.score == pytest.approx(0.6 * r.max_score)


@pytest.mark.parametrize("n_other", [3, 10])
def test_q3_mixed_readings_name_the_other_readings_first_cells(n_other, weights, tmp_path):
    a, b = (np.asarray(key.grid_values(r, "uniform")) for r in ("in", "enter"))
    mixed = np.where(np.arange(25).reshape(5, 5) < n_other, b, a)
    folder = write(tmp_path, {"gridworld": {"interpretation": "in", "v_uniform": mixed.tolist()}})
    r = grade(folder, weights, only=("q3_v_uniform",))["q3_v_uniform"]
    listed = r.output.split("entries ", 1)[1].split(" are those", 1)[0]
    cells = [tuple(map(int, c)) for c in re.findall(r"\[(\d+), (\d+)\]", listed)]
    other = [tuple(map(int, c)) for c in np.argwhere((mixed == b) & (np.abs(a - b) > weights.atol))]
    assert len(other) == n_other and cells == other[:6]
    assert listed.endswith(" ...") == (n_other > 6)
    assert r.score == pytest.approx(weights.credit["inconsistent_reading"] * r.max_score)


@pytest.mark.parametrize("wrong", [[(0, 0), (3, 2)], [(r, c) for r in (1, 2) for c in range(4)]])
def test_q6_policy_star_lists_wrong_cells_and_scores_the_right_ones(
    wrong, answers, weights, tmp_path
):
    grid = [[list(c) for c in row] for row in answers["gridworld"]["policy_star"]]
    for r_, c_ in wrong:
        opt = key.optimal("in").actions[r_][c_]
        grid[r_][c_] = [next(a for a in ("north", "south", "east", "west") if a not in opt)]
    folder = write(tmp_path, {"gridworld": {"policy_star": grid}})
    r = grade(folder, weights, only=("q6_policy_star",))["q6_policy_star"]
    assert r.score == pytest.approx(r.max_score * (25 - len(wrong)) / 25)
    shown = ", ".join(f"[{r_}][{c_}]" for r_, c_ in wrong[:6])
    more = " ..." if len(wrong) > 6 else ""
    assert (
        f"{len(wrong)} of 25 cells list an action that is not optimal ({shown}{more})" in r.output
    )


def test_q6_policy_star_with_ties_left_out_names_the_cells(answers, weights, tmp_path):
    opt = key.optimal("in").actions
    grid = [[sorted(c)[:1] for c in row] for row in opt]
    tied = [(r, c) for r in range(5) for c in range(5) if len(opt[r][c]) > 1]
    r = grade(write(tmp_path, {"gridworld": {"policy_star": grid}}), weights)["q6_policy_star"]
    assert r.score == weights.credit["subset_of_ties"] * r.max_score
    shown = ", ".join(f"[{r_}][{c_}]" for r_, c_ in tied[:6])
    more = " ..." if len(tied) > 6 else ""
    assert f"{len(tied)} cells leave out tied optimal actions ({shown}{more})" in r.output


def small_rms_key():
    """A cheap stand-in for the key's RMS study: 6 runs, two n, two lambdas, four alphas."""
    alphas = (0.0, 0.2, 0.25, 1.0)  # 0.25: not one of the textbook's step sizes
    config = rw.RandomWalkConfig(n_runs=6, ns=(1, 4), lambdas=(0.0, 0.9), alphas=alphas)
    batches = rw.episode_batches(config)
    out = {}
    for name, learner, params in (
        ("n_step_rms", n_step_td_batch, config.ns),
        ("lambda_return_rms", offline_lambda_return_batch, config.lambdas),
    ):
        runs = key.per_run_rms(config, batches, learner, params)
        out[name] = key.RMSKey(
            tuple(rw.key(p) for p in params),
            tuple(rw.key(a) for a in config.alphas),
            runs.mean(axis=0),
            runs.std(axis=0, ddof=1),
            config.n_runs,
        )
    return out


def test_ec_rms_points_are_judged_within_the_band_and_named_when_outside(
    monkeypatch, weights, tmp_path
):
    ref = small_rms_key()
    monkeypatch.setattr(key, "random_walk_rms", lambda: ref)
    k = ref["n_step_rms"]
    band = weights.rms_sigmas * k.std * math.sqrt(2 / k.n_runs) + weights.atol
    graded = [
        (i, j) for i in range(2) for j in range(4) if k.mean[i, j] <= weights.rms_graded_below
    ]
    table = {
        p: {a: float(k.mean[i, j]) for j, a in enumerate(k.alphas)} for i, p in enumerate(k.params)
    }
    exact = grade(write(tmp_path, {"random_walk": {"n_step_rms": table}}, "exact"), weights)
    assert exact["ec_n_step_rms"].score == exact["ec_n_step_rms"].max_score  # full, not more
    i, j = graded[0]
    table[k.params[i]][k.alphas[j]] = float(k.mean[i, j] + 1.01 * band[i, j])  # just outside
    i2, j2 = graded[1]
    table[k.params[i2]][k.alphas[j2]] = float(k.mean[i2, j2] - 0.99 * band[i2, j2])  # inside
    i3, j3 = graded[2]
    table[k.params[i3]][k.alphas[j3]] = float(k.mean[i3, j3] - 1.01 * band[i3, j3])  # outside
    folder = write(tmp_path, {"random_walk": {"n_step_rms": table}})
    r = grade(folder, weights, only=("ec_n_step_rms",))["ec_n_step_rms"]
    share = (len(graded) - 2) / len(graded)
    expected = 1.0 if share >= weights.rms_full_share else share
    assert r.score == pytest.approx(expected * r.max_score)
    assert f"{len(graded) - 2} of {len(graded)} graded points" in r.output
    first, third = (
        f"n={k.params[i]}, alpha={k.alphas[j]}",
        f"n={k.params[i3]}, alpha={k.alphas[j3]}",
    )
    assert f"Outside the tolerance: {first}; {third}." in r.output
    # A textbook step size left out is missing; one of ours outside the textbook's is optional.
    del table[k.params[0]]["0"]
    del table[k.params[0]]["0.25"]
    r = grade(write(tmp_path, {"random_walk": {"n_step_rms": table}}, "t"), weights)[
        "ec_n_step_rms"
    ]
    assert "Missing: n=1, alpha=0." in r.output and "0.25" not in r.output
    optional = (0, k.alphas.index("0.25")) in graded  # graded when given, not when left out
    assert f"of {len(graded) - optional} graded points" in r.output  # the rest still graded
    del table[k.params[1]]  # a whole n left out: each of its graded points is missing
    r = grade(write(tmp_path, {"random_walk": {"n_step_rms": table}}, "u"), weights)
    assert f"n={k.params[1]}, alpha=" in r["ec_n_step_rms"].output.split("Missing: ")[1]
    # Every point outside: the first five are named, then "..."; the part keeps its name.
    far = {p: dict.fromkeys(k.alphas, 9.0) for p in k.params}
    r = grade(write(tmp_path, {"random_walk": {"n_step_rms": far}}, "far"), weights)
    outside = r["ec_n_step_rms"].output.split("Outside the tolerance: ")[1]
    assert len(graded) > 5 and len(re.findall(r"n=\d+, alpha=", outside)) == 5
    assert " ..." in outside and r["ec_n_step_rms"].score == 0
    assert (
        r["ec_n_step_rms"].name == grade(write(tmp_path, {}, "none"), weights)["ec_n_step_rms"].name
    )


@pytest.mark.parametrize(
    ("curve", "param", "params"),
    [("n_step_rms", "n", ("1", "2")), ("lambda_return_rms", "lambda", ("0", "0.4"))],
)
def test_ec_rms_points_left_out_are_named_by_the_curves_parameter(
    curve, param, params, monkeypatch, weights, tmp_path
):
    """As docs/submission.md keys the curves: by n (n-step TD) and by lambda (lambda-return)."""
    alphas = ("0", "0.1")
    ref = key.RMSKey(params, alphas, np.full((2, 2), 0.3), np.full((2, 2), 0.1), 100)
    monkeypatch.setattr(key, "random_walk_rms", lambda: {curve: ref})
    table = {params[0]: dict.fromkeys(alphas, 0.3125)}  # the second parameter's points left out
    part = f"ec_{curve}"
    r = grade(write(tmp_path, {"random_walk": {curve: table}}), weights, only=(part,))[part]
    named = re.findall(r"(\w+)=([\d.]+), alpha=(\d+(?:\.\d+)?)", r.output.split("Missing: ")[1])
    assert named == [(param, params[1], a) for a in alphas]


@pytest.mark.parametrize(
    ("frames", "share"),
    [((500,) * 5, 1.0), ((200, 199, 500, 9, 200), 0.6), ((199,) * 5, 0.0)],
)
def test_q7_cartpole_points_are_in_proportion_to_the_episodes_that_reach_the_frames(
    frames, share, monkeypatch, weights, tmp_path
):
    folder = tmp_path / "s"
    folder.mkdir()
    (folder / "policy.py").write_text("def act(o):\n    return 0\n")
    seen = {}

    def fake(where, seeds, limits):
        seen.update(seeds=list(seeds), limits=limits)
        return PolicyRun("ok", frames, level="process-group")

    monkeypatch.setattr(parts, "run_policy", fake)
    w = dataclasses.replace(weights, episodes=5)
    r = grade(folder, w, only=("q7_cartpole",))["q7_cartpole"]
    assert r.score == pytest.approx(share * r.max_score)
    good = sum(f >= w.frames for f in frames)
    assert f"{good} of 5 episodes" in r.output
    assert (
        f"shortest {min(frames)}, median {np.median(frames):g}, longest {max(frames)}" in r.output
    )
    assert seen["seeds"] == [w.seed_base + j for j in range(5)]
    assert (seen["limits"].time_seconds, seen["limits"].call_seconds) == (
        w.time_limit_seconds,
        w.call_time_limit_seconds,
    )
    assert str(w.seed_base) not in r.output
    assert ("every episode must reach" in r.output) == (share < 1)


def test_q7_cartpole_a_run_the_grader_cannot_contain_is_a_grader_failure(
    monkeypatch, weights, tmp_path
):
    (tmp_path / "policy.py").write_text("def act(o):\n    return 0\n")
    monkeypatch.setattr(parts, "run_policy", lambda *a: PolicyRun("not-run", reason="no way"))
    with pytest.raises(parts.GraderFailure, match="no way"):
        grade(tmp_path, weights, only=("q7_cartpole",))


def test_q6_every_answer_credited_is_explained_in_words(entries, gallery, weights, tmp_path):
    """A share between 0 and full always names what it was kept for (a mistake or a count)."""
    for name in ("transposed", "action_order", "gamma_095", "value_iteration_stopped_early"):
        results = grade(gallery.write(entries[name], tmp_path / name), weights)
        for r in results.values():
            if 0 < r.score < r.max_score:
                assert re.search(r"\d+% of the points kept|in proportion", r.output), r.output


def test_q3_the_reading_is_inferred_past_an_answer_that_cannot_be_read(weights, tmp_path):
    enter = np.asarray(key.grid_values("enter", "up")).tolist()
    folder = write(tmp_path, {"gridworld": {"v_uniform": "not a table", "v_up": enter}})
    r = grade(folder, weights, only=("q3_v_up",))["q3_v_up"]
    assert "Reading: 'enter'" in r.output and r.score == r.max_score


def test_q3_a_wrong_answer_is_judged_against_the_declared_readings_values(weights, tmp_path):
    """Under the 'enter' reading, three entries off: the other 22 of 25 count as right."""
    table = np.asarray(key.grid_values("enter", "uniform")).copy()
    table[0, :3] += 7.0
    data = {"gridworld": {"interpretation": "enter", "v_uniform": table.tolist()}}
    r = grade(write(tmp_path, data), weights)["q3_v_uniform"]
    assert "no recognised mistake explains them" in r.output
    assert r.score == pytest.approx(22 / 25 * r.max_score)


def test_a_parts_score_is_its_share_of_the_points_at_four_decimals(weights, tmp_path):
    """A TA's points of many decimals: the score keeps four (docs/submission-gradescope.md)."""
    few = dataclasses.replace(weights, points={**weights.points, "q3_v_uniform": 0.123456})
    table = np.asarray(key.grid_values("enter", "uniform")).copy()
    table[0, :3] += 7.0
    data = {"gridworld": {"interpretation": "enter", "v_uniform": table.tolist()}}
    r = grade(write(tmp_path, data), few)["q3_v_uniform"]
    assert r.score == round(22 / 25 * 0.123456, 4)


@pytest.mark.parametrize(
    ("part", "data"),
    [
        ("ec_n_step_rms", {"random_walk": {"n_step_rms": "a table"}}),
        ("ec_lambda_return_rms", {"random_walk": {"lambda_return_rms": [1, 2]}}),
        ("q6_policy_star", {"gridworld": {"policy_star": [["north"] * 5] * 5}}),
        ("q6_policy_star", {"gridworld": {"policy_star": "a table"}}),
    ],
)
def test_every_part_result_carries_its_part_and_title_whatever_the_answer(
    part, data, weights, tmp_path
):
    """The part's key, its points, and a title naming the field of answers.json it grades."""
    r = parts.grade(load(write(tmp_path, data)), weights, (part,))[0]
    ((section, answer),) = data.items()
    assert r.part == part and f"{section}.{next(iter(answer))}" in r.name
    assert r.max_score == weights.points[part]  # also when the answer cannot be read
    assert r.score < r.max_score


def test_q6_a_q_star_of_a_known_wrong_shape_is_told_how_to_fix_it(weights, tmp_path):
    q = np.asarray(key.optimal("in").q).T.tolist()  # 4x25: transposed
    r = grade(write(tmp_path, {"gridworld": {"q_star": q}}), weights)["q6_q_star"]
    assert r.score == 0 and "has shape 4x25" in r.output and "transpose" in r.output


@pytest.mark.parametrize("field", ["v_uniform", "v_up", "v_star"])
def test_q3_q6_a_flat_list_of_25_values_is_told_to_be_reshaped(field, answers, weights, tmp_path):
    flat = [v for row in answers["gridworld"][field] for v in row]
    part = "q6_v_star" if field == "v_star" else f"q3_{field}"
    r = grade(write(tmp_path, {"gridworld": {field: flat}}), weights, only=(part,))[part]
    assert r.score == 0 and "has shape 25" in r.output and "reshape" in r.output


def test_q6_value_iteration_stopped_early_is_recognised_exactly_at_the_tolerance(weights, tmp_path):
    """One entry of the sweep V_3 moved by exactly the tolerance still counts as V_3."""
    sweep = np.asarray(key.value_iteration_iterates("in")[3])
    answer = sweep.copy()
    answer[2, 2] += 0.004
    w = dataclasses.replace(weights, atol=float(np.max(np.abs(sweep - answer))))
    data = {"gridworld": {"interpretation": "in", "v_star": answer.tolist()}}
    r = grade(write(tmp_path, data), w, only=("q6_v_star",))["q6_v_star"]
    assert r.score == pytest.approx(w.credit["early_stop"] * r.max_score) and "V_3" in r.output


@pytest.mark.parametrize(
    ("status", "level"), [(s, v) for s in ("ok", "timeout") for v in containment.CONTAINED]
)
def test_q7_cartpole_tells_the_staff_how_policy_py_was_contained(
    status, level, monkeypatch, weights, tmp_path
):
    (tmp_path / "policy.py").write_text("def act(o):\n    return 0\n")
    run = PolicyRun(status, (500,) * 5, reason="too slow", level=level)
    monkeypatch.setattr(parts, "run_policy", lambda *a: run)
    ctx = parts.context(load(tmp_path), dataclasses.replace(weights, episodes=5))
    parts.grade_cartpole(ctx)
    (line,) = ctx.log
    assert repr(level) in line and containment.CONTAINED[level] in line


@pytest.mark.parametrize(
    ("undo", "mistake"),
    [(lambda g: g.T, "transposed"), (lambda g: g[::-1], "flipped")],
)
def test_q6_policy_star_under_a_symmetry_keeps_that_mistakes_credit(
    undo, mistake, weights, tmp_path
):
    opt = np.empty((5, 5), dtype=object)
    for r_, row in enumerate(key.optimal("in").actions):
        for c_, cell in enumerate(row):
            opt[r_, c_] = sorted(cell)
    data = {"gridworld": {"interpretation": "in", "policy_star": undo(opt).tolist()}}
    r = grade(write(tmp_path, data), weights, only=("q6_policy_star",))["q6_policy_star"]
    assert r.score == pytest.approx(weights.credit[mistake] * r.max_score), r.output


def test_ec_rms_points_left_out_are_named_five_at_most_in_order(monkeypatch, weights, tmp_path):
    alphas = parts.TEXTBOOK_ALPHAS
    ref = key.RMSKey(("1", "2"), alphas, np.full((2, 11), 0.3), np.full((2, 11), 0.1), 100)
    monkeypatch.setattr(key, "random_walk_rms", lambda: {"n_step_rms": ref})
    table = {"1": dict.fromkeys(alphas, 0.3)}  # every point of n=2 left out
    data = {"random_walk": {"n_step_rms": table}}
    r = grade(write(tmp_path, data), weights, only=("ec_n_step_rms",))["ec_n_step_rms"]
    listed, more = re.search(r"Missing: (.*?)( \.\.\.)?\.(?: |$)", r.output).groups()
    assert listed.split("; ") == [f"n=2, alpha={a}" for a in alphas[:5]] and more
