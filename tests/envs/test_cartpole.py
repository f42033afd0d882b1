"""CartPole-v1: the compiled transcription against gymnasium's own env, and the discretizer."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from bellman.envs import cartpole as cp
from bellman.envs.cartpole import CartPoleDiscretizer


def gymnasium_run(seed: int, n_steps: int, noise: float) -> dict[str, np.ndarray]:
    """``n_steps`` of gymnasium.make("CartPole-v1") from ``reset(seed=seed)``, then plain resets.

    The actions are seeded: a balancing rule with probability ``1 - noise`` (so that many
    episodes reach the 500-frame cut), else a uniformly random push.
    """
    env = gym.make("CartPole-v1")
    rng = np.random.default_rng([seed, 5])
    obs, _ = env.reset(seed=seed)
    starts, out = [obs], {k: [] for k in ("action", "obs", "reward", "terminated", "truncated")}
    for _ in range(n_steps):
        balance = int(obs[2] + 0.5 * obs[3] > 0)
        action = balance if rng.random() >= noise else int(rng.integers(2))
        obs, reward, terminated, truncated, _ = env.step(action)
        for k, v in zip(out, (action, obs, reward, terminated, truncated), strict=True):
            out[k].append(v)
        if terminated or truncated:
            obs, _ = env.reset()
            starts.append(obs)
    env.close()
    return {"starts": np.array(starts), **{k: np.array(v) for k, v in out.items()}}


def assert_transcription_matches(seeds: range, n_steps: int) -> int:
    """Run the transcription on gymnasium's actions from the same seeds; return the episodes."""
    episodes = 0
    for i, seed in enumerate(seeds):
        ref = gymnasium_run(seed, n_steps, noise=(0.02, 0.3, 1.0)[i % 3])
        starts = cp.reset_states(seed, len(ref["starts"]))
        assert_array_equal(starts.astype(np.float32), ref["starts"])  # reset's observations
        obs = np.empty((n_steps, 4), dtype=np.float32)
        terminated, truncated = np.empty(n_steps, bool), np.empty(n_steps, bool)
        episodes += cp.rollout(starts, ref["action"].astype(np.int64), obs, terminated, truncated)
        assert obs.tobytes() == ref["obs"].tobytes()  # bit for bit, signed zeros included
        assert_array_equal(terminated, ref["terminated"])
        assert_array_equal(truncated, ref["truncated"])
        assert_array_equal(ref["reward"], 1.0)  # the reward of every step, the last included
    return episodes


def test_transcription_is_gymnasiums_cartpole_bit_for_bit_on_ten_thousand_steps():
    episodes = assert_transcription_matches(range(4), 2_500)
    assert episodes > 40


@pytest.mark.slow
def test_transcription_is_gymnasiums_cartpole_bit_for_bit_on_a_million_steps():
    assert assert_transcription_matches(range(100, 200), 10_000) > 2_000


def test_constants_are_gymnasiums():
    inner = gym.make("CartPole-v1").unwrapped
    for ours, theirs in [
        (cp.GRAVITY, inner.gravity),
        (cp.TOTAL_MASS, inner.total_mass),
        (cp.POLEMASS_LENGTH, inner.polemass_length),
        (cp.LENGTH, inner.length),
        (cp.MASSPOLE, inner.masspole),
        (cp.FORCE_MAG, inner.force_mag),
        (cp.TAU, inner.tau),
        (cp.X_THRESHOLD, inner.x_threshold),
        (cp.THETA_THRESHOLD, inner.theta_threshold_radians),
        (cp.MAX_EPISODE_STEPS, gym.spec("CartPole-v1").max_episode_steps),
    ]:
        assert ours == theirs
    assert inner.kinematics_integrator == "euler"


def test_reset_states_refuses_seeds_outside_32_bits():
    for seed in (-1, 2**32):
        with pytest.raises(ValueError, match="seed.*4294967295"):
            cp.reset_states(seed, 3)
    with pytest.raises(ValueError, match="n_episodes"):
        cp.reset_states(0, 0)


# --- the discretizer ---------------------------------------------------------------------------

GRIDS = [
    ((1, 1, 6, 12), (0, 0, -0.21, -0.87), (0, 0, 0.21, 0.87)),
    ((3, 3, 4, 4), (-4.8, -0.5, -0.21, -0.75), (4.8, 0.5, 0.21, 0.75)),
    ((2, 5, 1, 3), (-1.0, -2.0, 0.0, -1.0), (1.0, 3.0, 0.0, 2.0)),
]
values = st.floats(-5.0, 5.0, allow_nan=False, width=32)


@pytest.mark.parametrize("bins, low, high", GRIDS)
@given(obs=st.lists(st.lists(values, min_size=4, max_size=4), min_size=1, max_size=20))
def test_state_is_the_row_major_index_of_the_counts_of_edges_at_or_below(bins, low, high, obs):
    d = CartPoleDiscretizer(bins, low, high)
    obs = np.asarray(obs, dtype=np.float32)
    # an independent reading: numpy's right-sided search counts the edges <= each value
    idx = [np.searchsorted(d.edges[i], obs[:, i].astype(float), side="right") for i in range(4)]
    want = np.ravel_multi_index(idx, bins)
    assert_array_equal(d(obs), want)
    assert [d(o) for o in obs] == want.tolist()  # one observation gives an int, the same
    assert d.n_states == math.prod(bins) and want.max() < d.n_states


def test_edges_equal_bins_and_open_ends():
    d = CartPoleDiscretizer((1, 1, 4, 1), (0, 0, -1.0, 0), (0, 0, 1.0, 0))
    assert_array_equal(d.edges[2], [-0.5, 0.0, 0.5])
    assert [d([0, 0, v, 0]) for v in (-np.inf, -0.5, 0.0, 0.49, 7.0)] == [0, 1, 2, 2, 3]
    assert d.binned == ("pole_angle",)


@pytest.mark.parametrize("bins, low, high", GRIDS[:2])
def test_mirror_table_is_the_state_of_the_reflected_observation(bins, low, high):
    d = CartPoleDiscretizer(bins, low, high)
    mirror = d.mirror_table()
    assert_array_equal(mirror[mirror], np.arange(d.n_states))
    obs = np.random.default_rng(3).uniform(-3, 3, size=(500, 4)).astype(np.float32)
    assert_array_equal(mirror[d(obs)], d(-obs))


def test_the_configuration_is_kept_as_tuples_so_equal_grids_are_equal_and_hashable():
    bins, low, high = GRIDS[0]
    d = CartPoleDiscretizer(list(bins), np.asarray(low), list(high))
    assert (d.bins, d.low, d.high) == (bins, low, high)
    assert d == CartPoleDiscretizer(*GRIDS[0]) and hash(d) == hash(CartPoleDiscretizer(*GRIDS[0]))


def test_mirror_needs_a_symmetric_grid():
    with pytest.raises(ValueError, match="not symmetric"):
        CartPoleDiscretizer(*GRIDS[2]).mirror_table()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(bins=(1, 1, 6), low=(0,) * 4, high=(1,) * 4), "bins"),
        (dict(bins=(1, 1, 0, 2), low=(0,) * 4, high=(1,) * 4), r"bins\[2\]"),
        (dict(bins=(1, 1, 2.0, 2), low=(0,) * 4, high=(1,) * 4), r"bins\[2\]"),
        (dict(bins=(1, 1, 2, 2), low=(0,) * 3, high=(1,) * 4), "low.*4 numbers"),
        (dict(bins=(1, 1, 2, 2), low=(0,) * 4, high=(1,) * 5), "high.*4 numbers"),
        (dict(bins=(1, 1, 2, 2), low=(0,) * 4, high=(1, 1, 0, 1)), "pole_angle.*low < high"),
        (dict(bins=(1, 1, 2, 2), low=(0, 0, np.inf, 0), high=(1,) * 4), r"low\[2\]"),
        (dict(bins=(1, 1, 4096, 4097), low=(0,) * 4, high=(1,) * 4), "at most 16777216 states"),
    ],
)
def test_bad_configuration_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CartPoleDiscretizer(**kwargs)


@pytest.mark.parametrize("obs, match", [([0.0, 0.0, 0.0], "shape"), ([0, 0, np.nan, 0], "NaN")])
def test_bad_observation_is_refused(obs, match):
    with pytest.raises(ValueError, match=f"obs.*{match}"):
        CartPoleDiscretizer(*GRIDS[0])(obs)
