"""Q7(ii): the search that chose the assignment's CartPole setup, and its record."""

from __future__ import annotations

import importlib.util
import json
import re

import numpy as np
import pytest

from bellman.experiments import cartpole_search, cartpole_setups, cartpole_study
from bellman.experiments.cartpole import CartPoleResult, SeedResult
from bellman.experiments.cartpole_workers import run_local


def test_q7_the_recorded_search_chose_by_its_rule_on_tuning_seeds_only(search_record):
    rows, k = search_record["candidates"], search_record["chosen"]
    assert cartpole_search.chosen(rows) == k
    assert rows[k]["seeds_meeting_bar"] == rows[k]["n_seeds"] == len(cartpole_search.TUNING_SEEDS)
    assert all(r["seeds_meeting_bar"] < r["n_seeds"] for r in rows[:k])
    assert len(rows) == len(cartpole_search.CANDIDATES)
    study = cartpole_study.CartPoleStudy()
    for r in rows:
        hp = r["hyperparameters"]
        assert not set(hp["seeds"]) & set(study.seeds)
        assert hp["eval_seed_base"] == cartpole_search.TUNING_EVAL_SEED_BASE
        assert (hp["q_init"], hp["mirror"], hp["stop_when_solved"]) == (0.0, False, False)
        assert hp["epsilon"]["start"] == 1.0 and hp["epsilon"]["end"] < 1.0
    chosen = cartpole_setups.assignment_config(search_record, study.seeds, study.eval_seed_base)
    same = cartpole_search.differences(chosen.to_dict(), rows[k]["hyperparameters"])
    assert same == []  # the judged setup is the chosen candidate, on other seeds


def test_q7_the_candidates_declared_afresh_are_the_recorded_configs(search_record, afresh):
    fresh = afresh(cartpole_search.__name__)  # CANDIDATES is built at import
    rows = search_record["candidates"]
    assert len(rows) == len(fresh.CANDIDATES)
    for k, row in enumerate(rows):
        assert fresh.candidate_config(k).to_dict() == row["hyperparameters"], k


def test_q7_a_stale_search_record_is_refused_and_the_rerun_named(search_record):
    k = search_record["chosen"]
    config = cartpole_search.candidate_config(k, seeds=(1000, 1001))
    result = run_local([config])[0]
    record = {**search_record, "candidates": [dict(c) for c in search_record["candidates"]]}
    with pytest.raises(ValueError, match="result must be a run of the chosen candidate"):
        cartpole_search.check_chosen(record, result)
    record["candidates"][k] = {
        **cartpole_search.judged(result),
        "hyperparameters": config.to_dict(),
        "label": "x",
    }
    cartpole_search.check_chosen(record, result)  # its own numbers pass
    record["candidates"][k]["eval_min"] += 1
    with pytest.raises(ValueError, match="stale") as err:
        cartpole_search.check_chosen(record, result)
    command = re.search(r"rerun python -m ([\w.]+)", str(err.value))
    assert command and importlib.util.find_spec(command[1]).name == cartpole_search.__name__


def test_q7_search_summary_reads_the_record(search_record):
    sm = cartpole_search.summary(search_record)
    rows, k = search_record["candidates"], search_record["chosen"]
    assert sm["best_before"] == max(r["seeds_meeting_bar"] for r in rows[:k])
    assert sm["tip_binned"] == rows[0]["hyperparameters"]["discretizer"]["binned"]
    assert (
        sm["training_frames"]
        == sum(r["training_frames"] for r in rows)
        + search_record["confirmation"]["training_frames"]
    )
    diff = cartpole_search.differences(
        rows[sm["closest"]]["hyperparameters"], rows[k]["hyperparameters"]
    )
    assert diff == sm["closest_differences"]
    unconfirmed = cartpole_search.summary({**search_record, "confirmation": None})
    assert unconfirmed["training_frames"] == sum(r["training_frames"] for r in rows)
    assert all(
        len(cartpole_search.differences(rows[i]["hyperparameters"], rows[k]["hyperparameters"]))
        >= len(diff)
        for i in range(k)
    )


def test_q7_search_judges_each_candidates_run_and_confirms_the_chosen(monkeypatch, search_record):
    calls = []

    def run_many(configs, workers=None):  # candidate 3 alone meets the bar on every seed
        calls.append((configs, workers))
        return [
            CartPoleResult(
                c,
                [
                    SeedResult(
                        s, None, np.array([9, i]), np.full(2, 150 + 50 * (i == 3)), None, None
                    )
                    for s in c.seeds[:2]
                ],
            )
            for i, c in enumerate(configs)
        ]

    monkeypatch.setattr(cartpole_search, "run_many", run_many)
    record = cartpole_search.search(workers=3)
    (configs, _), (confirm, _) = calls
    assert [w for _, w in calls] == [3, 3] and set(record) == set(search_record)
    for config, result, row in zip(configs, run_many(configs), record["candidates"], strict=True):
        want = {"label": config.name, "hyperparameters": config.to_dict()}
        assert row == {**want, **cartpole_search.judged(result)}
    assert record["chosen"] == 3 and confirm[0].seeds == cartpole_search.CONFIRMATION_SEEDS
    assert record["confirmation"]["n_seeds"] == 2


def test_q7_search_main_writes_the_searched_record_and_marks_the_chosen(
    monkeypatch, tmp_path, capsys
):
    rows = [dict(seeds_meeting_bar=m, n_seeds=5, label=f"try {m}") for m in (3, 5, 5)]
    record = {"chosen": 1, "candidates": rows}
    monkeypatch.setattr(cartpole_search, "search", lambda: record)
    monkeypatch.setattr(cartpole_search, "RECORD", tmp_path / "record.json")
    assert cartpole_search.main() == 0
    assert json.loads((tmp_path / "record.json").read_text()) == record
    lines = capsys.readouterr().out.splitlines()
    assert [r["label"] in line for r, line in zip(rows, lines, strict=False)] == [True] * 3
    assert ["chosen" in line for line in lines[:3]] == [False, True, False]
    assert str(tmp_path / "record.json") in lines[3]


def test_q7_search_main_rewrites_the_same_search_as_the_recorded_file_byte_for_byte(
    monkeypatch, tmp_path, search_record
):
    committed = cartpole_search.RECORD.read_bytes()
    monkeypatch.setattr(cartpole_search, "search", lambda: search_record)
    monkeypatch.setattr(cartpole_search, "RECORD", tmp_path / "record.json")
    assert cartpole_search.main() == 0
    assert (tmp_path / "record.json").read_bytes() == committed


@pytest.mark.slow
def test_q7_the_search_record_is_what_the_search_gives(search_record):
    assert cartpole_search.search() == search_record


def test_q7_differences_names_each_differing_field_as_written():
    a = {"Xi": 1, "alpha": 0.1, "discretizer": {"low": [0, 1]}}
    b = {"Xi": 2, "alpha": 0.1, "discretizer": {"low": [0, 2]}}
    assert cartpole_search.differences(a, b) == ["Xi", "discretizer.low[1]"]
