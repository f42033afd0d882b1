"""Our own answers and our own agent as a submission: its files, and full marks."""

from __future__ import annotations

import importlib.util
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bellman.envs.cartpole import CartPoleDiscretizer
from bellman.experiments import cartpole
from bellman.grading import ours, parts
from bellman.grading.config import PARTS
from bellman.grading.submission import KNOWN, load
from bellman.reporting.io import to_jsonable

DISC = CartPoleDiscretizer(bins=(1, 3, 6, 4), low=(0, -2, -0.21, -2), high=(0, 2, 0.21, 2))


def exported_act(folder, q):
    (folder / "policy_table.json").write_text(json.dumps(ours.policy_table(q, DISC)))
    (folder / "policy.py").write_text(ours.POLICY_TEMPLATE)
    spec = importlib.util.spec_from_file_location("exported_policy", folder / "policy.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.act


@settings(max_examples=20)
@given(obs=st.lists(st.floats(-3, 3, width=32), min_size=4, max_size=4))
def test_q7_the_exported_policy_acts_as_the_table_greedily(obs, tmp_path_factory):
    """The exported file's action is the table's greedy one at the discretizer's state."""
    q = np.random.default_rng(0).normal(size=(DISC.n_states, 2))
    q[::7, 1] = q[::7, 0]  # some ties: action 0
    act = exported_act(tmp_path_factory.mktemp("p"), q)
    o = np.asarray(obs, dtype=np.float32)
    state = int(DISC(o))
    assert act(o) == (0 if q[state, 0] >= q[state, 1] else 1)


def test_q7_the_exported_table_records_each_variables_bins_and_edges():
    """One q row per combination of the bins; each binned variable has bins - 1 edges."""
    q = np.zeros((DISC.n_states, 2))
    table = json.loads(json.dumps(ours.policy_table(q, DISC)))
    assert table["bins"] == list(DISC.bins) and math.prod(table["bins"]) == len(table["q"])
    assert [len(p["edges"]) + 1 for p in table["plan"]] == [b for b in DISC.bins if b > 1]


def test_q7_write_policy_exports_the_trained_table(tmp_path, monkeypatch):
    q = np.arange(2 * cartpole.ours_config().discretizer().n_states, dtype=float).reshape(-1, 2)
    seen = {}

    def fake_train(config, seed):
        seen.update(config=config, seed=seed)
        return SimpleNamespace(q=q)

    monkeypatch.setattr(cartpole, "train", fake_train)
    ours.write_policy(tmp_path, seed=3)
    assert seen["seed"] == 3 and seen["config"].seeds == (3,)
    table = json.loads((tmp_path / "policy_table.json").read_text())
    assert (
        np.array_equal(table["q"], q)
        and (tmp_path / "policy.py").read_text() == ours.POLICY_TEMPLATE
    )


def test_write_ours_writes_our_answers(tmp_path):
    folder = ours.write_ours(tmp_path / "o", rms=False, policy=False)
    data = json.loads((folder / "answers.json").read_text())
    assert data == to_jsonable(ours.our_answers(rms=False))
    assert data["gridworld"]["interpretation"] == "in" and not (folder / "policy.py").exists()
    assert set(load(folder).answers) <= set(KNOWN)  # every key one the grader reads


def test_our_answers_take_the_two_rms_tables_from_the_random_walk_study(monkeypatch):
    study = {"n_step_rms": {"1": {"0.1": 0.3}}, "lambda_return_rms": {"0": {"0.1": 0.4}}}
    walk = SimpleNamespace(to_dict=lambda: {**study, "other": 1})
    monkeypatch.setattr(ours.random_walk, "run", lambda: walk)
    assert ours.our_answers(rms=True)["random_walk"] == study


def test_write_ours_exports_the_policy_into_the_folder_new_or_existing(tmp_path, monkeypatch):
    exported = []
    monkeypatch.setattr(ours, "write_policy", exported.append)
    monkeypatch.setattr(ours, "our_answers", lambda rms: {"rms": rms})
    folder = ours.write_ours(tmp_path / "o", rms=False, policy=True)
    again = ours.write_ours(folder, rms=True, policy=True)  # into the folder it made
    assert exported == [folder, again] and again == folder
    assert json.loads((folder / "answers.json").read_text()) == {"rms": True}


def test_our_answers_get_full_marks_on_every_part_they_answer(weights, tmp_path):
    """Q3, Q6 and Q7(i) (the chain's q*: five states, two actions), graded as a submission."""
    folder = tmp_path / "c"
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(to_jsonable(ours.our_answers(rms=False))))
    results = {r.part: r for r in parts.grade(load(folder), weights)}
    answered = [p for p in PARTS if p != "q7_cartpole" and not p.startswith("ec_")]
    assert len(answered) == 6
    for part in answered:
        assert results[part].score == results[part].max_score, (part, results[part].output)


def test_the_command_line_writes_our_submission_where_it_is_told(tmp_path, monkeypatch, capsys):
    written = []
    monkeypatch.setattr(ours, "write_ours", lambda dest: written.append(dest) or dest)
    assert ours.main([str(tmp_path / "dest")]) == 0
    assert written == [tmp_path / "dest"] and str(tmp_path / "dest") in capsys.readouterr().out


@pytest.mark.slow
def test_q7_our_answers_and_our_agent_score_full_marks(tmp_path, gallery, weights):
    folder = tmp_path / "ours"
    folder.mkdir()
    (folder / "answers.json").write_text(json.dumps(gallery.answers_in(rms=True)))
    ours.write_policy(folder)
    results = parts.grade(load(folder), weights)
    assert [r.part for r in results] == list(PARTS)
    for r in results:
        assert r.score == r.max_score, (r.name, r.output)


def test_write_ours_includes_the_rms_tables_unless_told_not_to(tmp_path, monkeypatch):
    study = {"n_step_rms": {"1": {"0.1": 0.3}}, "lambda_return_rms": {"0": {"0.1": 0.4}}}
    monkeypatch.setattr(ours.random_walk, "run", lambda: SimpleNamespace(to_dict=lambda: study))
    folder = ours.write_ours(tmp_path / "o", policy=False)
    assert json.loads((folder / "answers.json").read_text())["random_walk"] == study
