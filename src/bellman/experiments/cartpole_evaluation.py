"""Greedy evaluation of trained CartPole agents on gymnasium's own CartPole-v1.

The assignment's bar is judged here, by gymnasium and not by the transcription the trainer
runs on: :func:`evaluate` plays each table's greedy policy (epsilon = 0, no learning, ties to
the lowest action) for one episode from each evaluation seed's start, the state that
``gymnasium.make("CartPole-v1").reset(seed=s)`` draws (:func:`evaluation_starts`), on
gymnasium's vector CartPole, and :func:`trained_result` attaches the evaluation and the
solve statistics to a config's trained agents.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from bellman.envs.cartpole import CartPoleDiscretizer
from bellman.experiments.cartpole import (
    ENV_ID,
    MAX_SEED,
    CartPoleConfig,
    CartPoleResult,
    SeedResult,
    TrainResult,
    episodes_to_solve,
)
from bellman.learning.q_learning import greedy_actions
from bellman.validation import as_array, as_int_sequence, fail

#: Most sub-environments of gymnasium's vector env stepped at once in an evaluation.
EVAL_CHUNK = 20_000


def evaluation_starts(seeds: Sequence[int]) -> np.ndarray:
    """``(len(seeds), 4)``: the state ``gymnasium.make("CartPole-v1").reset(seed=s)`` draws."""
    env = gym.make(ENV_ID)
    out = []
    for s in seeds:
        env.reset(seed=int(s))
        out.append(np.array(env.unwrapped.state, dtype=np.float64))
    env.close()
    return np.array(out).reshape(len(out), 4)


def evaluate(q: np.ndarray, discretizer: CartPoleDiscretizer, seeds: Sequence[int]) -> np.ndarray:
    """Frames of the greedy policies of tables ``q``, one episode per (agent, seed), on gymnasium.

    The greedy policy (epsilon = 0, no learning, ties to the lowest action) of each table
    ``q[i]`` plays one episode from each evaluation seed's start, the state that
    ``gymnasium.make("CartPole-v1").reset(seed=s)`` draws, on gymnasium's own vector
    CartPole (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``, the same
    dynamics as ``CartPoleEnv``, 500-frame cut): every (agent, seed) pair is one
    sub-environment set to that start, stepped until its episode ends.

    Parameters
    ----------
    q
        ``(N, S, 2)`` (or one ``(S, 2)``) finite float tables, ``S = discretizer.n_states``.
    discretizer
        The observation discretizer the tables were learned with.
    seeds
        Reset seeds of the evaluation episodes (integers in ``[0, 2**32 - 1]``).

    Returns
    -------
    numpy.ndarray
        ``(N, len(seeds))`` int64 frames (``(len(seeds),)`` for one table).

    Raises
    ------
    ValueError
        If ``discretizer`` is not a :class:`CartPoleDiscretizer`, ``q`` not finite float
        tables of that shape, or ``seeds`` not such integers.
    """
    if not isinstance(discretizer, CartPoleDiscretizer):
        raise fail("discretizer", "a CartPoleDiscretizer", discretizer)
    want = (discretizer.n_states, 2)
    if not isinstance(q, np.ndarray) or q.ndim not in (2, 3) or q.shape[-2:] != want:
        raise fail("q", f"a float array of shape (N, {want[0]}, 2) or {want}", q)
    one = q.ndim == 2
    tables = as_array(q, "q").reshape(-1, *want)
    seeds = as_int_sequence(seeds, "seeds", minimum=0, maximum=MAX_SEED, nonempty=False)
    n, e = tables.shape[0], len(seeds)
    out = np.zeros(n * e, dtype=np.int64)
    if n * e:
        policy = np.asarray(greedy_actions(tables)).reshape(n, -1)  # the tables are fixed
        starts = np.tile(evaluation_starts(seeds), (n, 1))  # row m: agent m // e, episode m % e
        agent = np.repeat(np.arange(n), e)
        for lo in range(0, n * e, EVAL_CHUNK):
            hi = min(lo + EVAL_CHUNK, n * e)
            out[lo:hi] = _greedy_frames(policy, agent[lo:hi], starts[lo:hi], discretizer)
    return out.reshape(e) if one else out.reshape(n, e)


def _greedy_frames(
    policy: np.ndarray, agent: np.ndarray, starts: np.ndarray, disc: CartPoleDiscretizer
) -> np.ndarray:
    """Episode lengths of ``policy[agent[m]]`` from ``starts[m]`` on one vector env."""
    env = gym.make_vec(ENV_ID, num_envs=len(starts), vectorization_mode="vector_entry_point")
    env.reset(seed=0)  # allocates the state arrays; every start is then overwritten
    inner = env.unwrapped
    if not (isinstance(inner.state, np.ndarray) and inner.state.shape == (4, len(starts))):
        raise RuntimeError("gymnasium's CartPoleVectorEnv no longer keeps a (4, n) state array")
    inner.state = np.ascontiguousarray(starts.T, dtype=np.float64)
    obs = inner.state.T.astype(np.float32)  # what reset would have observed
    frames = np.zeros(len(starts), dtype=np.int64)
    running = np.ones(len(starts), dtype=bool)
    while running.any():
        obs, _, terminated, truncated, _ = env.step(policy[agent, disc(obs)])
        frames += running
        running &= ~(terminated | truncated)  # later steps of a finished sub-env do not count
    env.close()
    return frames


def trained_result(config: CartPoleConfig, trained: Sequence[TrainResult]) -> CartPoleResult:
    """The trained agents of ``config`` with their greedy evaluation and solve statistics."""
    if not isinstance(config, CartPoleConfig):
        raise fail("config", "a CartPoleConfig", config)
    disc = config.discretizer()
    if config.eval_episodes and trained:
        ev = evaluate(np.stack([t.q for t in trained]), disc, config.eval_seeds())
    else:
        ev = np.zeros((len(trained), 0), dtype=np.int64)
    results = []
    for tr, frames in zip(trained, ev, strict=True):
        k = episodes_to_solve(tr.frames)
        steps = int(tr.frames[:k].sum()) if k is not None else None
        results.append(SeedResult(tr.seed, tr.q, tr.frames, frames, k, steps))
    return CartPoleResult(config, results)


__all__ = ["evaluate", "evaluation_starts", "trained_result"]
