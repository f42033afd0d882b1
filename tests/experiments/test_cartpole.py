"""Q7(ii): the compiled CartPole trainer, its evaluation on gymnasium, and its seeds."""

from __future__ import annotations

import ast
import dataclasses
import json
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from numpy.testing import assert_array_equal

import bellman
from bellman import compiled, schema
from bellman.experiments import cartpole, cartpole_evaluation, cartpole_workers
from bellman.experiments.cartpole import CartPoleConfig, ours_config
from bellman.learning.schedules import LinearDecay
from bellman.reporting.io import dumps_json


def observed_state(config: CartPoleConfig, obs: np.ndarray) -> int:
    """The discrete state, read independently: edges at or below each value, row-major."""
    d = config.discretizer()
    idx = [np.searchsorted(d.edges[i], float(obs[i]), side="right") for i in range(4)]
    return int(np.ravel_multi_index(idx, config.bins))


def plain_python_training(config: CartPoleConfig, seed: int) -> tuple[list, list]:
    """The trainer read from its equations, on gymnasium.make("CartPole-v1"), in Python floats."""
    env = gym.make("CartPole-v1")
    rng = np.random.Generator(np.random.SFC64([seed, cartpole.AGENT_STREAM]))
    q = [[config.q_init, config.q_init] for _ in range(config.discretizer().n_states)]
    mirror = config.discretizer().mirror_table().tolist() if config.mirror else None
    t = np.arange(config.n_episodes)
    alphas, epsilons = config.alpha(t).tolist(), config.epsilon(t).tolist()
    frames: list[int] = []
    for episode in range(config.n_episodes):
        obs, _ = env.reset(seed=seed if episode == 0 else None)
        s, n = observed_state(config, obs), 0
        while True:
            u = rng.random(4).tolist()  # coin, random action, one tie-break key per action
            if u[0] < epsilons[episode]:
                a = int(u[1] * 2)
            else:
                a = int(q[s][1] > q[s][0] or (q[s][1] == q[s][0] and u[3] > u[2]))
            obs, reward, terminated, truncated, _ = env.step(a)
            s2, n = observed_state(config, obs), n + 1
            discount = 0.0 if terminated else config.gamma  # truncation bootstraps
            pairs = [(s, a, s2)] + ([(mirror[s], 1 - a, mirror[s2])] if mirror else [])
            for i, b, j in pairs:
                target = reward + discount * max(q[j])
                q[i][b] = q[i][b] + alphas[episode] * (target - q[i][b])
            s = s2
            if terminated or truncated:
                break
        frames.append(n)
        if config.stop_when_solved and len(frames) >= 100 and sum(frames[-100:]) >= 47_500:
            break
    return q, frames


@pytest.mark.parametrize(
    "config",
    [
        ours_config(n_episodes=25),  # optimistic, mirrored, greedy: episodes reach the cut
        CartPoleConfig(
            bins=(3, 3, 4, 4),
            low=(-4.8, -0.5, -0.21, -0.75),
            high=(4.8, 0.5, 0.21, 0.75),
            gamma=1.0,
            alpha=LinearDecay(start=0.5, end=0.05, steps=20),
            epsilon=LinearDecay(start=1.0, end=0.2, steps=30),
            n_episodes=60,
        ),
    ],
)
def test_q7_compiled_loop_is_the_plain_python_reading_on_gymnasium(config):
    q, frames = plain_python_training(config, seed=3)
    got = cartpole.train(config, 3)
    assert got.frames.tolist() == frames
    assert got.q.tobytes() == np.array(q).tobytes()
    assert max(frames) == 500 or config.epsilon(0) == 1.0


def test_q7_stop_when_solved_stops_at_the_first_solving_episode():
    full = cartpole.train(ours_config(n_episodes=400), 1)
    stopped = cartpole.train(ours_config(n_episodes=400, stop_when_solved=True), 1)
    k = cartpole.episodes_to_solve(full.frames)
    assert k is not None and len(stopped.frames) == k
    assert_array_equal(stopped.frames, full.frames[:k])


def test_q7_evaluation_is_gymnasiums_greedy_episodes():
    config = ours_config(n_episodes=15)
    d = config.discretizer()
    tables = np.stack([cartpole.train(config, s).q for s in (0, 5)])
    seeds = [2**32 - 1, 77, 1_000_000]
    got = cartpole_evaluation.evaluate(tables, d, seeds)
    env = gym.make("CartPole-v1")
    for i, q in enumerate(tables):
        for j, s in enumerate(seeds):
            obs, _ = env.reset(seed=s)
            n, done = 0, False
            while not done:
                obs, _, terminated, truncated, _ = env.step(int(np.argmax(q[d(obs)])))
                n, done = n + 1, terminated or truncated
            assert got[i, j] == n
    assert_array_equal(cartpole_evaluation.evaluate(tables[1], d, seeds), got[1])


def test_q7_a_short_training_run_holds_the_pole_for_200_frames():
    res = cartpole_workers.run_local([ours_config(n_episodes=200, seeds=(0, 1), eval_episodes=20)])
    assert min(s.eval_frames.min() for s in res[0].seeds) >= 200


def test_q7_result_to_dict_keys_are_the_results_schemas():
    (res,) = cartpole_workers.run_local([ours_config(n_episodes=3, seeds=(0, 1))])
    out = json.loads(dumps_json(res.to_dict()))
    for key in out:  # each declared, its value as declared (a run's keys, as the twin's)
        schema.read({"cartpole": {"no_mirror": out}}, f"cartpole.no_mirror.{key}")


@pytest.mark.parametrize(
    "changes, match",
    [
        (dict(eval_seed_base=2**32 - 50), "eval_seed_base.*2\\*\\*32 - 1"),
        (dict(seeds=(5, 1_000_000)), "seeds.*eval_seed_base"),
        (dict(seeds=(1, 1)), "seeds.*repeat"),
        (dict(seeds=(-1, 2)), r"seeds\[0\].*>= 0"),
        (dict(gamma=1.5), "gamma"),
        (dict(alpha=0.5), "alpha.*Schedule"),
        (dict(mirror=1), "mirror"),
        (dict(n_episodes=0), "n_episodes"),
        (dict(mirror=True, low=(-2.4, -1.0, -0.1, -1.0)), "mirror=True.*centred"),
    ],
)
def test_q7_config_refuses_bad_fields_by_name(changes, match):
    with pytest.raises(ValueError, match=match):
        ours_config().replace(**changes)


def test_q7_evaluation_takes_exactly_the_32_bit_seeds_and_refuses_bad_tables():
    d = ours_config().discretizer()
    q = np.zeros((d.n_states, 2))
    assert cartpole_evaluation.evaluate(q, d, [0, cartpole.MAX_SEED]).min() >= 1  # both ends
    for bad in (-1, 2**32):
        with pytest.raises(ValueError, match=r"seeds\[0\]"):
            cartpole_evaluation.evaluate(q, d, [bad])
    with pytest.raises(ValueError, match="q must be"):
        cartpole_evaluation.evaluate(np.zeros((3, 2)), d, [0])


def test_q7_episodes_to_solve_is_the_first_window_at_the_threshold():
    frames = [10] * 99 + [475] * 100 + [500]
    assert cartpole.episodes_to_solve(frames) == 199  # episodes 100..199 average 475
    assert cartpole.episodes_to_solve(frames, window=1, threshold=475) == 100
    assert cartpole.episodes_to_solve([500] * 99) is None
    assert cartpole.solve_quantile([100, 110, 130, None], 0.5) == 120.0
    assert cartpole.solve_quantile([100, None, None], 0.5) is None


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: cartpole.episodes_to_solve([500.0] * 3, threshold=np.nan), "threshold"),
        (lambda: cartpole.episodes_to_solve([[500.0]]), "frames"),
        (lambda: cartpole.solve_quantile([100, -1], 0.5), r"values\[1\]"),
        (lambda: cartpole.train(ours_config(), -1), "seed"),
        (lambda: cartpole.train(ours_config(n_episodes=1), ours_config().eval_seed_base), "seed"),
        (lambda: cartpole.train("ours", 0), "config"),
    ],
)
def test_q7_solve_counts_refuse_bad_input_by_name(call, name):
    with pytest.raises(ValueError, match=f"^{name} must"):
        call()


def test_sfc64_in_compiled_code_is_numpys_stream():
    for seed in ([0, 1], 12345, [2**32 - 1, cartpole.AGENT_STREAM]):
        state = compiled.sfc64_state(compiled.sfc64_stream(seed))
        got = [compiled.sfc64_random(state) for _ in range(1000)]
        assert got == compiled.sfc64_stream(seed).random(1000).tolist()
    with pytest.raises(ValueError, match="generator.*SFC64"):
        compiled.sfc64_state(np.random.default_rng(0))


def test_every_module_with_compiled_code_names_the_cache():
    package = Path(bellman.__file__).parent
    users = sorted(
        p.relative_to(package).as_posix()
        for p in package.rglob("*.py")
        if any(
            isinstance(n, ast.ImportFrom) and n.module == "bellman.compiled"
            for n in ast.walk(ast.parse(p.read_text()))
        )
    )
    assert set(users) | {"compiled.py"} == set(compiled.COMPILED_MODULES)


def test_q7_a_run_exactly_one_window_long_can_solve():
    assert cartpole.episodes_to_solve([500] * cartpole.SOLVED_WINDOW) == cartpole.SOLVED_WINDOW
    assert cartpole.episodes_to_solve([2.0, 4.0], window=2, threshold=3.0) == 2


def test_q7_summary_counts_evaluations_of_exactly_the_episode_cap_as_full():
    cap = cartpole.MAX_EPISODE_STEPS
    config = ours_config(seeds=(0, 1))
    evals = [np.full(config.eval_episodes, cap), np.full(config.eval_episodes, cap)]
    seeds = [
        cartpole.SeedResult(s, np.zeros((2, 2)), np.array([cap]), e, None, None)
        for s, e in zip(config.seeds, evals, strict=True)
    ]
    out = cartpole.CartPoleResult(config, seeds).summary()
    assert out["eval_all_500"] is True and out["eval_seeds_all_500"] == 2
    bar = cartpole.ASSIGNMENT_FRAMES  # exactly the bar meets it, one frame short does not
    for low, meets in ((bar, True), (bar - 1, False)):
        seeds[0] = dataclasses.replace(seeds[0], eval_frames=np.full(config.eval_episodes, low))
        out = cartpole.CartPoleResult(config, seeds).summary()
        assert out["eval_all_at_least_200"] is meets and out["eval_all_500"] is False


@pytest.mark.parametrize(
    "call, name, bad",
    [
        (lambda bad: cartpole.solve_quantile(bad, 0.5), "values", "abc"),
        (lambda bad: cartpole_evaluation.evaluate(np.zeros((1, 2)), bad, [0]), "discretizer", 7),
        (lambda bad: cartpole_evaluation.trained_result(bad, []), "config", "ours"),
    ],
)
def test_q7_errors_name_the_parameter_and_show_the_bad_value(call, name, bad):
    with pytest.raises(ValueError, match=rf"^{name} must .*got {re.escape(repr(bad))}"):
        call(bad)
