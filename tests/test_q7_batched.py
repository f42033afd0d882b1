"""Q7(ii): the batched CartPole trainer against the scalar driver it vectorizes."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from numpy.testing import assert_array_equal

import bellman.experiments.cartpole as cp
import bellman.experiments.cartpole_batched as cb
from bellman.learning.q_learning import epsilon_greedy, q_learning_update
from bellman.learning.schedules import Constant
from helpers import one_state_cartpole_config


def test_batched_update_equals_scalar_update_bit_for_bit():
    # Random transitions of N agents, mirrored updates included: the batched call (in place,
    # validation off as in the trainer) against the scalar hot path applied agent by agent.
    rng = np.random.default_rng(11)
    disc = cp.ours_config().discretizer()
    mirror = disc.mirror_table()
    n, n_s = 64, disc.n_states
    q_batch = rng.normal(scale=50.0, size=(n, n_s, 2))
    q_scalar = q_batch.copy()
    for _ in range(300):
        s, a, s2 = rng.integers(n_s, size=n), rng.integers(2, size=n), rng.integers(n_s, size=n)
        r = rng.choice([0.0, 1.0], size=n).astype(np.float32)
        term, alpha = rng.random(n) < 0.1, np.where(rng.random(n) < 0.2, 0.0, rng.random(n))
        q_learning_update(q_batch, s, a, r, s2, term, alpha, 0.99, out=q_batch, validate=False)
        q_learning_update(
            q_batch, mirror[s], 1 - a, r, mirror[s2], term, alpha, 0.99, out=q_batch, validate=False
        )
        for i in range(n):
            q_learning_update(
                q_scalar[i],
                int(s[i]),
                int(a[i]),
                float(r[i]),
                int(s2[i]),
                bool(term[i]),
                float(alpha[i]),
                0.99,
                out=q_scalar[i],
            )
            q_learning_update(
                q_scalar[i],
                int(mirror[s[i]]),
                1 - int(a[i]),
                float(r[i]),
                int(mirror[s2[i]]),
                bool(term[i]),
                float(alpha[i]),
                0.99,
                out=q_scalar[i],
            )
    assert_array_equal(q_batch, q_scalar)  # identical bits, not merely close


def test_batched_update_validates_by_default():
    q = np.zeros((3, 4, 2))
    ok = dict(
        state=np.zeros(3, int),
        action=np.zeros(3, int),
        reward=1.0,
        next_state=np.zeros(3, int),
        terminated=False,
        alpha=0.5,
        gamma=0.9,
    )
    for key, bad, match in [
        ("state", np.array([0, 4, 0]), "state must lie in"),
        ("action", np.array([0, 2, 0]), "action must lie in"),
        ("next_state", np.zeros(2, int), "batch shape"),
        ("alpha", np.array([0.5, np.nan, 0.5]), "alpha must lie"),
    ]:
        with pytest.raises(ValueError, match=match):
            q_learning_update(q, **{**ok, key: bad}, out=q)


def test_two_action_epsilon_greedy_matches_the_general_rule():
    # The (N, 2) case uses elementwise max/compare; the general rule is argmax over the
    # tie-break keys of the maximal actions. Ties are frequent here (values in {0, 1}).
    rng = np.random.default_rng(5)
    q = rng.integers(0, 2, size=(5000, 2)).astype(float)
    eps = rng.random(5000) * 0.5
    got = epsilon_greedy(q, eps, np.random.default_rng(9))
    u = np.random.default_rng(9).random((5000, 4))
    keys = np.where(q == q.max(axis=1, keepdims=True), u[:, 2:], -1.0)
    want = np.where(u[:, 0] < eps, np.minimum((u[:, 1] * 2).astype(int), 1), keys.argmax(1))
    assert_array_equal(got, want)


def _both_drivers(monkeypatch, max_steps: int) -> None:
    monkeypatch.setattr(
        cp, "_make_env", lambda: gym.make("CartPole-v1", max_episode_steps=max_steps)
    )
    monkeypatch.setattr(
        cb,
        "_make_vec_env",
        lambda n: gym.make_vec(
            "CartPole-v1",
            num_envs=n,
            vectorization_mode="vector_entry_point",
            max_episode_steps=max_steps,
        ),
    )


def test_autoreset_step_is_neither_learned_nor_counted(monkeypatch):
    # One state, alpha = 1, gamma = 0.5, Q0 = 10, greedy; episodes cut at 3 frames (the pole
    # cannot fall that fast), so every learned transition has reward 1 and the sorted table
    # evolves the same whichever way ties break. The vector env's autoreset step has reward 0:
    # learning from it would set some Q(a) = 0 + 0.5 max Q, which the scalar driver never does.
    _both_drivers(monkeypatch, max_steps=3)
    cfg = one_state_cartpole_config(n_episodes=4, seeds=(0, 1, 2))
    scalar = cp.train(cfg, 0)
    for tr in cb.train_batched(cfg):
        assert_array_equal(tr.frames, [3, 3, 3, 3])  # 4 frames would count the reset step
        assert_array_equal(np.sort(tr.q[0]), np.sort(scalar.q[0]))
    assert_array_equal(scalar.frames, [3, 3, 3, 3])


def test_finished_agents_stop_learning(monkeypatch):
    # n_episodes = 1: each agent stops after its first episode while the vector env steps on
    # (its autoreset, and the other agent's steps); its table must stay what one episode
    # leaves, the hand-computed [4, 6] of test_q7_cartpole's truncation test.
    _both_drivers(monkeypatch, max_steps=3)
    cfg = one_state_cartpole_config(n_episodes=1, seeds=(0, 1))
    for tr in cb.train_batched(cfg):
        assert_array_equal(np.sort(tr.q[0]), [4.0, 6.0])  # as the scalar test computes by hand
        assert_array_equal(tr.frames, [3])


def _short_ours(**kw):
    return cp.ours_config(**{"eval_episodes": 0, "n_episodes": 15, **kw})


def test_batched_evaluation_equals_scalar_evaluate_exactly():
    cfg = _short_ours(seeds=(0, 1, 2))
    disc = cfg.discretizer()
    trained = [cp.train(cfg, s).q for s in cfg.seeds]  # briefly trained: mixed episode lengths
    rng = np.random.default_rng(3)
    random_tables = [rng.normal(size=(disc.n_states, 2)) for _ in range(3)]
    ties = np.zeros((disc.n_states, 2))  # all ties: always action 0
    q = np.stack(trained + random_tables + [ties])
    seeds = [cfg.eval_seed_base + j for j in range(25)]
    batched = cb.evaluate_batched(q, disc, seeds)
    scalar = np.stack([cp.evaluate(qi, disc, seeds) for qi in q])
    assert_array_equal(batched, scalar)
    assert len(np.unique(batched)) > 5  # a real mix of short and long episodes was compared


def test_initial_states_are_the_scalar_resets():
    env = gym.make("CartPole-v1")
    got = cb.initial_states([5, 17])
    for row, seed in zip(got, [5, 17], strict=True):
        obs, _ = env.reset(seed=seed)
        assert_array_equal(row.astype(np.float32), obs)


def test_same_config_twice_is_identical():
    cfg = _short_ours(seeds=(3, 4, 5, 6), n_episodes=8)
    a, b = cb.train_batched(cfg), cb.train_batched(cfg)
    for x, y in zip(a, b, strict=True):
        assert_array_equal(x.q, y.q)
        assert_array_equal(x.frames, y.frames)
    assert cb.env_seed(cfg.seeds) != cb.env_seed(cfg.seeds[::-1])  # the tuple, order included


def test_learning_statistics_agree_with_the_scalar_driver():
    # 20 seeds each, ours_config for 12 episodes: the two drivers differ only in their random
    # streams, so the per-seed mean frames per episode are draws from one distribution. The
    # difference of the two 20-seed means must lie within 4 standard errors of a difference,
    # sqrt(s_scalar^2 / 20 + s_batched^2 / 20), estimated from the seed-to-seed spread itself
    # (two-sided p ~ 6e-5 under equal means; the streams are fixed, so the test is derandomized).
    cfg = _short_ours(seeds=tuple(range(20)), n_episodes=12)
    scalar = np.array([cp.train(cfg, s).frames.mean() for s in cfg.seeds])
    batched = np.array([t.frames.mean() for t in cb.train_batched(cfg)])
    se = math.sqrt(scalar.var(ddof=1) / 20 + batched.var(ddof=1) / 20)
    assert se > 0
    assert abs(scalar.mean() - batched.mean()) <= 4 * se, (scalar.mean(), batched.mean(), se)


def test_run_batched_returns_the_scalar_result_types(monkeypatch):
    _both_drivers(monkeypatch, max_steps=30)
    cfg = _short_ours(seeds=(0, 1), n_episodes=3, eval_episodes=4)
    res = cb.run_batched(cfg, progress=False)
    assert isinstance(res, cp.CartPoleResult) and res.config is cfg
    assert [s.seed for s in res.seeds] == [0, 1]
    for s in res.seeds:
        assert isinstance(s, cp.SeedResult)
        assert s.frames.shape == (3,) and s.eval_frames.shape == (4,)
        assert s.episodes_to_solve is None  # fewer episodes than the solved window
    assert res.summary()["n_seeds"] == 2
    assert set(res.to_dict()) >= {"frames_per_episode", "greedy_eval_frames", "summary"}


def test_stop_when_solved_per_agent_and_the_sensitivity_grid(monkeypatch):
    # Episodes of at most 5 frames against a bar of 4.75 (window 100 kept): impossible, so
    # every seed uses its full budget and the grid reports nothing solved; with the bar at
    # 3 frames every seed solves at episode 100 exactly (every episode lasts 5 frames: the
    # pole cannot fall in 5 steps).
    _both_drivers(monkeypatch, max_steps=5)
    base = _short_ours()
    out = cb.sensitivity(
        base,
        [(1, 3, 4, 4), (1, 1, 4, 4)],
        [Constant(0.5)],
        seeds=(0, 1, 2),
        n_episodes=110,
        progress=False,
    )
    assert out["n_solved"] == [[0], [0]] and out["median_episodes"] == [[None], [None]]
    assert out["episodes_to_solve"][0][0] == [None, None, None]
    assert out["training_steps"] == [[3 * 110 * 5], [3 * 110 * 5]]
    monkeypatch.setattr(cb, "episodes_to_solve", lambda f: cp.episodes_to_solve(f, threshold=3.0))
    out = cb.sensitivity(
        base,
        [(1, 3, 4, 4)],
        [Constant(0.5), Constant(0.1)],
        seeds=(0, 1, 2),
        n_episodes=110,
        progress=False,
    )
    assert out["n_solved"] == [[3, 3]] and out["median_episodes"] == [[100.0, 100.0]]
    assert out["training_steps"] == [[3 * 100 * 5, 3 * 100 * 5]]  # each agent stopped at 100
    assert out["alpha_formula"] == ["0.5", "0.1"] and out["bins"] == [[1, 3, 4, 4]]


def test_median_counts_unsolved_seeds_as_infinite():
    assert cp.solve_quantile([100, 120, None], 0.5) == 120.0
    assert cp.solve_quantile([100, None, None], 0.5) is None
    assert cp.solve_quantile([100, 110, 130, None], 0.5) == 120.0


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: cb.train_batched("ours"), "config must be a CartPoleConfig"),
        (
            lambda: cb.evaluate_batched(np.zeros((2, 5, 2)), cp.ours_config().discretizer(), [1]),
            r"shape \(N, 48, 2\)",
        ),
        (
            lambda: cb.evaluate_batched(
                np.full((1, 48, 2), np.nan), cp.ours_config().discretizer(), [1]
            ),
            "NaN",
        ),
        (
            lambda: cb.evaluate_batched(
                np.zeros((1, 48, 2)), cp.ours_config().discretizer(), [1, -2]
            ),
            "non-negative integers",
        ),
        (lambda: cb.evaluate_batched(np.zeros((1, 48, 2)), "disc", [1]), "CartPoleDiscretizer"),
        (lambda: cb.sensitivity(cp.ours_config(), [], [Constant(0.5)]), "non-empty"),
        (lambda: cb.sensitivity(cp.ours_config(), [(1, 3, 4, 4)], [0.5]), "Schedule"),
        (lambda: cb.sensitivity(cp.ours_config(), [(1, 3, 4)], [Constant(0.5)]), "sequence of 4"),
    ],
)
def test_bad_input_is_refused(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_sensitivity_heatmap_draws_solved_and_unsolved_cells():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bellman.plots.sensitivity import plot_sensitivity

    fig, ax = plt.subplots()
    plot_sensitivity(
        ax,
        [[107.0, None], [150.5, 200.0]],
        [[20, 3], [20, 12]],
        20,
        ["1x3x4x4", "1x1x4x4"],
        ["0.5", "0.1"],
    )
    texts = sorted(t.get_text() for t in ax.texts)
    assert texts == ["107\n20/20", "150.5\n20/20", "200\n12/20", "unsolved\n3/20"]
    with pytest.raises(ValueError, match="labels must match"):
        plot_sensitivity(ax, [[1.0]], [[1]], 1, ["a", "b"], ["c"])
    plt.close(fig)


def test_per_agent_step_sizes_in_one_batch():
    # alpha = 0 freezes an agent's table at Q0 while its neighbours in the batch learn; the
    # step-size schedule of each agent is its own.
    cfg = _short_ours(seeds=(0, 1, 2, 3), n_episodes=5)
    out = cb.train_batched(cfg, alphas=[Constant(0.0), Constant(0.5), Constant(0.0), Constant(1.0)])
    q0 = cfg.q_init
    assert np.all(out[0].q == q0) and np.all(out[2].q == q0)
    assert np.any(out[1].q != q0) and np.any(out[3].q != q0)
    with pytest.raises(ValueError, match="one Schedule per seed"):
        cb.train_batched(cfg, alphas=[Constant(0.5)])
    with pytest.raises(ValueError, match="one Schedule per seed"):
        cb.train_batched(cfg, alphas=[0.5, 0.5, 0.5, 0.5])
