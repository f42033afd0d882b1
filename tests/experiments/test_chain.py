"""Q7(i): the chain study (bellman.experiments.chain), against the chain's q* in closed form.

The learned Q is held against q* in closed form, one-state runs against their step sizes
written out, and ``to_dict``'s summaries against the runs they summarise.
"""

from __future__ import annotations

import io
import json
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from bellman import schema
from bellman.envs.chain import LEFT, RIGHT
from bellman.experiments.chain import ERROR_LEVELS, ChainConfig, first_below, run, train
from bellman.learning.schedules import Constant, InverseTimeDecay
from bellman.reporting.io import dumps_json


def closed_form_q_star(n: int, left: float, right: float, gamma: float) -> np.ndarray:
    """q*(s, left) and q*(s, right) from v*(s) = max(left g^s, right g^(n-1-s))."""
    s = np.arange(n)
    v = np.maximum(left * gamma**s, right * gamma ** (n - 1 - s))
    q = np.empty((n, 2))
    q[:, LEFT] = np.where(s == 0, left, gamma * np.roll(v, 1))
    q[:, RIGHT] = np.where(s == n - 1, right, gamma * np.roll(v, -1))
    return q


#: The study's chain, trained for fewer episodes than the report's (it has converged by then).
SHORT = ChainConfig(n_episodes=700)


@pytest.fixture(scope="module")
def study():
    res = run(SHORT, progress=False)
    return res, res.to_dict()


def test_q7_q_learning_reaches_the_closed_form_q_star(study):
    """The model's q* is the closed form; the exploring run ends at it, the greedy one does not."""
    res, out = study
    want = closed_form_q_star(5, 1.0, 10.0, 0.9)
    assert_allclose(res.q_star, want, rtol=0, atol=1e-10)
    assert_allclose(res.v_star, want.max(axis=1), rtol=0, atol=1e-10)
    assert_allclose(res.explore.q, want, rtol=0, atol=1e-6)
    assert out["q_error_final"] == np.max(np.abs(res.explore.q - res.q_star)) < 1e-6
    assert np.all(want[:, RIGHT] > want[:, LEFT])  # the optimal policy goes right everywhere
    # epsilon = 0: some pair is never tried; its estimate stays 0 while q* there is positive
    untried = res.greedy.visits == 0
    assert untried.any() and np.all(res.greedy.q[untried] == 0)
    assert out["q_error_final_no_exploration"] >= want[untried].max()


def test_q7_chain_summaries_read_off_the_runs(study):
    res, out = study
    assert out["min_visits"] == res.explore.visits.min() > 0
    assert out["untried_no_exploration"] == [
        [s, a] for s in range(5) for a in range(2) if res.greedy.visits[s, a] == 0
    ]
    errors = res.explore.errors
    for level in ERROR_LEVELS:
        k = out["episodes_to_error"][f"{level:g}"]
        assert errors[k - 1] < level and np.all(errors[: k - 1] >= level)
    assert out["steps"] == res.explore.visits.sum() and out["config"] == SHORT.to_dict()


def test_q7_chain_to_dict_keys_are_the_results_schemas(study, undeclared):
    out = json.loads(dumps_json(study[1]))
    for key in out:  # each declared, its value as declared
        schema.read({"chain": out}, f"chain.{key}")
    assert undeclared(out, "chain") == []  # the config's keys and every other nested one too
    assert {k.split(".")[1] for k in schema.contract_keys() if k.startswith("chain.")} <= set(out)


@given(st.lists(st.floats(0, 10), min_size=1, max_size=12), st.floats(0, 10))
def test_q7_first_below_is_the_first_crossing(errors, level):
    k = first_below(errors, level)
    below = [i + 1 for i, e in enumerate(errors) if e < level]
    assert k == (below[0] if below else None)


def _one_state(**kwargs) -> ChainConfig:
    base = {"n_states": 1, "left_reward": -1.0, "right_reward": 10.0, "gamma": 0.9}
    return ChainConfig(**{**base, **kwargs})


@pytest.mark.parametrize("seed", range(6))
def test_q7_greedy_one_state_follows_the_step_sizes(seed):
    """Greedy (epsilon = 0) on one state (left -1, right +10), from Q = 0: one update an episode.

    Left first: Q(A, left) = -alpha_0 < 0, and right is greedy from then on; right first:
    Q(A, right) = 10 alpha_0 > 0 and stays greedy. After right-updates in the episodes e,
    Q(A, right) = 10 (1 - prod_e (1 - alpha_e)).
    """
    alpha = InverseTimeDecay(start=0.6, scale=3.0, power=1.0)
    res = train(_one_state(n_episodes=9, alpha=alpha, seed=seed), [[-1.0, 10.0]], Constant(0.0))
    a = np.array([alpha(e) for e in range(9)])
    left_first = res.visits[0, LEFT] == 1
    assert res.visits[0, LEFT] in (0, 1) and res.visits.sum() == 9 == res.steps
    right = np.arange(1, 9) if left_first else np.arange(9)
    q_left = np.full(9, -a[0] if left_first else 0.0)
    q_right = np.array([10 * (1 - np.prod(1 - a[right[right <= k]])) for k in range(9)])
    want = np.maximum(np.abs(q_left + 1.0), np.abs(q_right - 10.0))
    assert_allclose(res.errors, want, rtol=1e-12, atol=1e-12)
    assert_allclose(res.q, [[q_left[-1], q_right[-1]]], rtol=1e-12, atol=1e-12)


def test_q7_both_first_choices_occur_among_those_seeds():
    firsts = {
        int(train(_one_state(n_episodes=1, seed=s), np.zeros((1, 2)), Constant(0.0)).visits[0, 0])
        for s in range(6)
    }
    assert firsts == {0, 1}


def test_q7_time_limit_bootstraps_and_starts_are_drawn_anew():
    """max_steps = 1: every episode is one step, from a fresh uniform start; a cut bootstraps."""
    cfg = ChainConfig(n_states=5, n_episodes=200, max_steps=1, alpha=Constant(0.5), seed=2)
    res = train(cfg, np.zeros((5, 2)), Constant(1.0))
    assert res.steps == 200 == res.visits.sum() and res.visits.sum(axis=1).min() > 15
    assert res.q[0, LEFT] > 0.9 and res.q[4, RIGHT] > 9.0 and res.q[1, LEFT] > 0.5


@pytest.mark.parametrize(
    ("n", "left", "right", "gamma"), [(2, 0.0, 10.0, 0.5), (3, 0.0, 5e-12, 0.9)]
)
def test_q7_run_solves_the_configured_model(n, left, right, gamma):
    """q* of the configured chain to 1e-9 relative, whatever the rewards' scale."""
    cfg = ChainConfig(n_states=n, left_reward=left, right_reward=right, gamma=gamma, n_episodes=1)
    res = run(cfg, progress=False)
    assert_allclose(res.q_star, closed_form_q_star(n, left, right, gamma), rtol=1e-9, atol=0)
    final = np.max(np.abs(res.explore.q - res.q_star))  # after the one episode
    assert res.to_dict()["q_error_final"] == final


def test_q7_chain_seed_drives_both_streams():
    cfg = ChainConfig(n_states=3, n_episodes=30, seed=5)
    a, b = (run(cfg, progress=False).to_dict() for _ in range(2))
    for key in ("q_learned", "visits", "q_error_per_episode", "q_learned_no_exploration"):
        assert_array_equal(a[key], b[key])
    c = run(ChainConfig(n_states=3, n_episodes=30, seed=6), progress=False).to_dict()
    assert not np.array_equal(a["visits"], c["visits"])


def test_q7_chain_progress_bar_is_drawn_by_default_and_cleared(monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.delenv("TQDM_DISABLE", raising=False)
    for progress in (True, False):
        monkeypatch.setattr(sys, "stderr", stream := Terminal())
        run(_one_state(n_episodes=2), **({} if progress else {"progress": False}))
        text = stream.getvalue()
        assert (text.startswith("\rchain: ") and text.endswith("\r")) if progress else text == ""


BAD_SETTINGS = {
    "n_states": (27, 0, 1.5), "gamma": (1.0, -0.1, True, "0.9"), "max_steps": (0,),
    "n_episodes": (0, np.float64(3), True), "seed": (-1, 1.5, True), "left_reward": ("1",),
    "right_reward": (np.nan, np.inf), "alpha": (0.1,), "epsilon": ("0.5",),
}  # fmt: skip


@pytest.mark.parametrize(("field", "value"), [(f, v) for f, vs in BAD_SETTINGS.items() for v in vs])
def test_q7_chain_bad_settings_are_named(field, value):
    with pytest.raises(ValueError, match=rf"^{field} must"):
        ChainConfig(**{field: value})


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: train("c", np.zeros((2, 2)), Constant(0.1)), "config.*ChainConfig"),
        (lambda: train(ChainConfig(), np.zeros((5, 2)), 0.1), "epsilon.*Schedule"),
        (lambda: train(ChainConfig(), np.zeros((4, 2)), Constant(0.1)), "q_star"),
        (lambda: run(3), "config.*ChainConfig"),
        (lambda: run(ChainConfig(n_episodes=1), progress="yes"), "progress"),
        (lambda: first_below([[1.0]], 0.5), "errors"),
        (lambda: first_below([1.0], "x"), "level"),
    ],
)
def test_q7_chain_bad_input_is_named(make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make()


def test_q7_chain_run_is_deterministic():
    cfg = ChainConfig(n_episodes=50, epsilon=Constant(0.3))
    a, b = run(cfg, progress=False), run(cfg, progress=False)
    assert_array_equal(a.explore.q, b.explore.q)
    assert_array_equal(a.explore.errors, b.explore.errors)
