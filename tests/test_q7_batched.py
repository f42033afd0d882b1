"""Q7(ii): the batched CartPole trainer against the scalar driver it vectorizes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from numpy.testing import assert_array_equal

import bellman.experiments.cartpole as cp
import bellman.experiments.cartpole_batched as cb
from bellman.learning.q_learning import epsilon_greedy, q_learning_update
from bellman.learning.schedules import Constant, InverseTimeDecay, LinearDecay
from helpers import StubGenerator, one_state_cartpole_config


def _same(a: list[cp.TrainResult], b: list[cp.TrainResult]) -> None:
    assert [x.seed for x in a] == [y.seed for y in b]
    for x, y in zip(a, b, strict=True):
        assert_array_equal(x.frames, y.frames)
        assert_array_equal(x.q, y.q)  # identical bits, not merely close


def _scalar(cfg: cp.CartPoleConfig) -> list[cp.TrainResult]:
    return [cp.train(cfg, s) for s in cfg.seeds]


#: Three configs that differ in everything the trainer reads per slot.
CONFIGS = {
    # ours: mirrored updates, gamma < 1, optimistic Q0, epsilon = 0 (ties decide early)
    "ours": cp.ours_config(n_episodes=12, seeds=(0, 1, 2, 3), eval_episodes=0),
    # peer: gamma = 1, alpha and epsilon log-decayed (exploration and its coin matter)
    "peer": cp.peer_config(n_episodes=40, seeds=(7, 3, 11), eval_episodes=0),
    # Q0 = 0, epsilon linearly decayed from 1, alpha inverse-time, gamma = 0.9, x binned
    "decaying": cp.CartPoleConfig(
        bins=(3, 1, 6, 6),
        gamma=0.9,
        alpha=InverseTimeDecay(start=0.5, scale=10.0, power=0.8),
        epsilon=LinearDecay(start=1.0, end=0.05, steps=30),
        n_episodes=35,
        seeds=(5, 6, 100),
        eval_episodes=0,
    ),
}


@pytest.mark.parametrize("tail", [0, 2, None], ids=["vector-only", "tail-2", "tail-default"])
@pytest.mark.parametrize("name", list(CONFIGS))
def test_batched_trainer_is_the_scalar_driver_bit_for_bit(name, tail):
    # Each agent of the batch has the scalar run's own streams (starting states, exploration
    # uniforms), the same kernels and the same schedules: identical tables and frames. With
    # tail=0 every step is a vector step; with tail=2 the last two agents are handed to the
    # scalar path in the middle of an episode; by default (TAIL_AGENTS >= 4) all of them are.
    cfg = CONFIGS[name]
    _same(cb.train_batched(cfg, tail=tail), _scalar(cfg))


@pytest.mark.parametrize("tail", [0, 3])
@pytest.mark.parametrize("slots", [None, 4])
def test_configs_differing_in_everything_share_one_batch(slots, tail):
    # train_many: the three configs' ten agents in one batch (with 4 slots they queue and
    # slots pass from an agent of one config to an agent of another) give each config's
    # scalar runs, bit for bit.
    configs = list(CONFIGS.values())
    out = cb.train_many(configs, slots=slots, tail=tail)
    assert len(out) == len(configs)
    for cfg, trained in zip(configs, out, strict=True):
        _same(trained, _scalar(cfg))


def test_the_tail_hands_over_in_the_middle_of_an_episode(monkeypatch):
    # The hand-over must happen mid-episode for the test above to exercise it: record the
    # frames each agent had in its episode when it left its slot.
    seen = []
    real = cb._finish_alone

    def spy(*args, **kw):
        seen.append(kw["frames"])
        return real(*args, **kw)

    monkeypatch.setattr(cb, "_finish_alone", spy)
    cfg = CONFIGS["ours"]
    _same(cb.train_batched(cfg, tail=2), _scalar(cfg))
    assert len(seen) == 2 and any(f > 0 for f in seen)


def test_a_seed_alone_equals_the_seed_in_any_batch_and_slot():
    cfg = cp.ours_config(n_episodes=10, seeds=(4,), eval_episodes=0)
    alone = cb.train_batched(cfg)[0]
    for seeds, slots in [((9, 4, 2), None), ((2, 9, 4), 1), ((4, 1, 2, 3, 5), 2), ((8, 4), 3)]:
        batch = cb.train_batched(
            cp.ours_config(n_episodes=10, seeds=seeds, eval_episodes=0), slots=slots
        )
        (mine,) = [t for t in batch if t.seed == 4]
        _same([mine], [alone])


def test_slots_refill_from_the_queue_and_shrink_at_the_end():
    # 7 seeds through 3 slots: each slot takes the next waiting seed when its agent finishes;
    # at the end the busy slots move to smaller environments. Nothing of that shows in the
    # results, which are the scalar runs.
    cfg = cp.peer_config(n_episodes=25, seeds=tuple(range(7)), eval_episodes=0)
    _same(cb.train_batched(cfg, slots=3, tail=0), _scalar(cfg))
    bar_counts = []

    class Bar:
        def update(self, k):
            bar_counts.append(k)

    cb.train_batched(cfg, slots=2, progress=Bar())
    assert sum(bar_counts) == 7 * 25  # one tick per finished episode


def test_stop_when_solved_agrees_with_the_definition_in_both_drivers(monkeypatch):
    # A bar CartPole meets within a few episodes (mean >= 40 frames over 5 episodes): each seed
    # stops exactly at the episode episodes_to_solve names, in both drivers alike.
    monkeypatch.setattr(cp, "SOLVED_WINDOW", 5)
    monkeypatch.setattr(cp, "SOLVED_THRESHOLD", 40.0)
    cfg = cp.peer_config(
        n_episodes=60, seeds=tuple(range(8)), stop_when_solved=True, eval_episodes=0
    )
    batched = cb.train_batched(cfg, slots=3, tail=0)
    _same(batched, _scalar(cfg))
    stopped = 0
    for t in batched:
        k = cp.episodes_to_solve(t.frames)
        assert k == t.frames.size or (k is None and t.frames.size == 60)
        stopped += k is not None
    assert 0 < stopped < 8  # some seeds stopped early, some used the whole budget


def test_scalar_transcriptions_equal_the_core_kernels_bit_for_bit():
    # The single-environment driver's plain-Python rules against the learning core, on
    # random tables with many ties, terminations and step sizes 0 and 1 included.
    rng = np.random.default_rng(11)
    for n_actions in (2, 3):
        q = rng.integers(-2, 3, size=(9, n_actions)).astype(float) * 0.5
        table = q.tolist()
        for _ in range(400):
            s, s2, a = int(rng.integers(9)), int(rng.integers(9)), int(rng.integers(n_actions))
            r, term = float(rng.choice([0.0, 1.0, -0.5])), bool(rng.random() < 0.2)
            alpha = float(rng.choice([0.0, 1.0, rng.random()]))
            q_learning_update(q, s, a, r, s2, term, alpha=alpha, gamma=0.99, out=q)
            cp._scalar_q_update(table, s, a, r, s2, discount=0.0 if term else 0.99, alpha=alpha)
            eps = float(rng.choice([0.0, 0.3, 1.0]))
            u = rng.random(n_actions + 2)
            core = epsilon_greedy(q[s], eps, StubGenerator(u))
            assert cp._scalar_epsilon_greedy(table[s], eps, u.tolist()) == core
        assert_array_equal(np.asarray(table), q)


def test_two_action_epsilon_greedy_matches_an_argmax_formulation():
    # The kernel compares action columns; an independent formulation takes the argmax of the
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
    for tr in cb.train_batched(cfg):
        assert_array_equal(tr.frames, [3, 3, 3, 3])  # 4 frames would count the reset step
    _same(cb.train_batched(cfg), _scalar(cfg))
    assert_array_equal(cp.train(cfg, 0).frames, [3, 3, 3, 3])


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
    _same(cb.train_batched(cfg), cb.train_batched(cfg))
    # the order of the seeds changes only the order of the results
    _same(
        cb.train_batched(_short_ours(seeds=(6, 5, 4, 3), n_episodes=8))[::-1], cb.train_batched(cfg)
    )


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
    monkeypatch.setattr(cp, "SOLVED_THRESHOLD", 3.0)  # read by the trainer and the summaries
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
            r"seeds\[1\] must be an integer >= 0",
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


def test_seeds_dealt_out_to_processes_give_the_same_runs():
    # run_many with two processes deals each config's seeds out (seed i to process i % 2, so
    # a 3-seed config is split 2 + 1); the results, evaluation included, are the bits of one
    # process training everything.
    configs = [
        cp.CartPoleConfig(**{**cp._fields(c), "eval_episodes": 3, "n_episodes": 8})
        for c in CONFIGS.values()
    ]
    one = cb.run_many(configs, progress=False)
    two = cb.run_many(configs, progress=False, workers=2)
    for a, b in zip(one, two, strict=True):
        assert [s.seed for s in a.seeds] == [s.seed for s in b.seeds]
        for x, y in zip(a.seeds, b.seeds, strict=True):
            assert_array_equal(x.q, y.q)
            assert_array_equal(x.frames, y.frames)
            assert_array_equal(x.eval_frames, y.eval_frames)
