"""Q7(ii), batched: N independent Q-learning agents on gymnasium's vectorized CartPole-v1.

The same study as :mod:`bellman.experiments.cartpole`, with the agents of all seeds trained
at once: their Q-tables are stacked into one ``(N, S, A)`` array and each agent drives one
sub-environment of ``gymnasium.make_vec("CartPole-v1", num_envs=N,
vectorization_mode="vector_entry_point")`` (gymnasium's own ``CartPoleVectorEnv``: the same
physics as ``CartPoleEnv``, written for arrays). Every step calls the very functions the
scalar driver calls, :func:`~bellman.learning.q_learning.epsilon_greedy` and
:func:`~bellman.learning.q_learning.q_learning_update`, on the whole batch, so there is one
implementation of the update. :func:`run_batched` returns the scalar driver's
:class:`~bellman.experiments.cartpole.CartPoleResult`, so a caller swaps ``run(config)`` for
``run_batched(config)``.

The vector environment resets a finished sub-environment *on the next step*
(``AutoresetMode.NEXT_STEP``): the step after a termination or truncation ignores the action
and returns the first observation of the new episode with reward 0. That step is not a
transition: it is not learned from (the agent's step size is 0 on it, which leaves its table
bit for bit unchanged) and not counted as a frame. A finished agent (its ``n_episodes`` done,
or solved under ``stop_when_solved``) stops learning the same way while the batch runs on
until every agent is finished.

Seeding. The scalar driver gives seed ``k`` its own environment, ``reset(seed=k)``. The vector
environment has ONE random stream for the starting states of all its sub-environments, so a
batched run cannot reproduce the scalar run of a seed, and agent ``i``'s episodes depend on
the whole tuple ``config.seeds`` (their order included), not on ``seeds[i]`` alone. The batch is
seeded once, ``env.reset(seed=env_seed(seeds))``, with ``env_seed`` drawn from
``numpy.random.SeedSequence([ENV_STREAM, *seeds])``; the agents' exploration comes from one
generator ``numpy.random.default_rng([BATCH_AGENT_STREAM, *seeds])`` for the batch. The same
config therefore gives the same Q-tables and frames, bit for bit, every time; the learning
statistics over seeds agree with the scalar driver's (checked in ``tests/test_q7_batched.py``).

Evaluation (:func:`evaluate_batched`) is exactly the scalar :func:`~bellman.experiments.
cartpole.evaluate`: episode ``j`` starts from the state that the scalar environment's
``reset(seed=eval_seed_base + j)`` draws, set into the sub-environments of a vector
environment (CartPole's dynamics are deterministic given the state, and the two classes
compute them with the same float64 operations), and the greedy actions break ties to the
lowest index. All agents times all evaluation episodes run as one batch.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm

from bellman.envs.cartpole import CartPoleDiscretizer
from bellman.experiments.cartpole import (
    ENV_ID,
    SOLVED_WINDOW,
    CartPoleConfig,
    CartPoleResult,
    SeedResult,
    TrainResult,
    _fields,
    episodes_to_solve,
    solve_quantile,
)
from bellman.learning.q_learning import epsilon_greedy, greedy_actions, q_learning_update
from bellman.learning.schedules import Schedule

#: First word of the vector environment's seed sequence (the rest are the config's seeds).
ENV_STREAM = 5_1093
#: First word of the batch's exploration generator (differs from the scalar AGENT_STREAM use).
BATCH_AGENT_STREAM = 7_4772
#: Most sub-environments in one evaluation batch (bounds memory: ~100 bytes per sub-env).
EVAL_CHUNK = 50_000


def env_seed(seeds: Sequence[int]) -> int:
    """The vector environment's ``reset(seed=...)`` for a batch of training seeds."""
    ss = np.random.SeedSequence([ENV_STREAM, *(int(s) for s in seeds)])
    return int(ss.generate_state(1, np.uint64)[0])


def _make_vec_env(num_envs: int) -> gym.vector.VectorEnv:
    return gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point")


def _check_config(config: Any) -> CartPoleConfig:
    if not isinstance(config, CartPoleConfig):
        raise ValueError(f"config must be a CartPoleConfig, got {type(config).__name__}")
    return config


def train_batched(
    config: CartPoleConfig,
    progress: Any = None,
    alphas: Sequence[Schedule] | None = None,
) -> list[TrainResult]:
    """Train one agent per seed of ``config``, all at once, on the vectorized CartPole-v1.

    Agent ``i`` (seed ``config.seeds[i]``) follows the scalar :func:`~bellman.experiments.
    cartpole.train` exactly (epsilon-greedy action, the update of equation (3) bootstrapping
    through the 500-frame truncation, the mirrored update if ``config.mirror``, ``alpha`` and
    ``epsilon`` indexed by its own episode count, its own ``n_episodes`` and
    ``stop_when_solved``); only its random streams differ (see the module docstring).

    Parameters
    ----------
    config
        The study's configuration; one agent per entry of ``config.seeds``.
    progress
        Optional tqdm bar, advanced by one per finished training episode of any agent.
    alphas
        Optional step-size schedule per agent (one per seed), in place of ``config.alpha``;
        this lets agents that differ only in their step size share one batch (the
        sensitivity study).

    Returns
    -------
    list of TrainResult
        One per seed, in the order of ``config.seeds``.
    """
    config = _check_config(config)
    seeds = [int(s) for s in config.seeds]
    n = len(seeds)
    disc = config.discretizer()
    env = _make_vec_env(n)
    n_actions = int(env.single_action_space.n)
    rng = np.random.default_rng([BATCH_AGENT_STREAM, *seeds])
    q = np.full((n, disc.n_states, n_actions), float(config.q_init))
    gamma = float(config.gamma)
    mirror = disc.mirror_table() if config.mirror else None
    agents = np.arange(n)
    episode = np.zeros(n, dtype=np.int64)  # finished episodes of each agent
    steps = np.zeros(n, dtype=np.int64)  # frames of each agent's current episode
    active = np.ones(n, dtype=bool)  # still training
    resetting = np.zeros(n, dtype=bool)  # this step of the sub-env is its autoreset
    frames: list[list[int]] = [[] for _ in range(n)]
    # alpha(t) and epsilon(t) for every episode count t an agent can be at, looked up per step.
    ts = np.arange(config.n_episodes + 1)
    if alphas is None:
        alphas = [config.alpha] * n
    alphas = list(alphas)
    if len(alphas) != n or not all(isinstance(a, Schedule) for a in alphas):
        raise ValueError(
            f"alphas must hold one Schedule per seed ({n}), got {len(alphas)} "
            f"({sorted({type(a).__name__ for a in alphas})})"
        )
    alpha_of = np.stack([np.asarray(a(ts), dtype=float) for a in alphas])  # (agent, episode)
    eps_of = np.asarray(config.epsilon(np.arange(config.n_episodes + 1)), dtype=float)
    flat_q = q.reshape(-1, n_actions)  # row i * S + s is agent i's Q(s, .)
    rows = agents * disc.n_states

    obs, _ = env.reset(seed=env_seed(seeds))
    state = disc(obs)
    while active.any():
        learns = active & ~resetting
        alpha = np.where(learns, alpha_of[agents, episode], 0.0)  # 0: the table stays as is
        action = epsilon_greedy(flat_q[rows + state], eps_of[episode], rng)
        obs, reward, terminated, truncated, _ = env.step(action)
        next_state = disc(obs)
        # Bootstrap unless the pole fell or the cart left: truncation at 500 is not an end.
        # (validate=False: states come from the discretizer, actions from epsilon_greedy and
        # step sizes from the validated schedules, so all lie in range by construction.)
        q_learning_update(
            q, state, action, reward, next_state, terminated, alpha, gamma, out=q, validate=False
        )
        if mirror is not None:  # the reflected transition, equally valid (odd dynamics)
            q_learning_update(
                q,
                mirror[state],
                n_actions - 1 - action,
                reward,
                mirror[next_state],
                terminated,
                alpha,
                gamma,
                out=q,
                validate=False,
            )
        steps += learns
        ended = terminated | truncated
        for i in np.flatnonzero(learns & ended).tolist():
            frames[i].append(int(steps[i]))
            steps[i] = 0
            episode[i] += 1
            if episode[i] >= config.n_episodes or (
                config.stop_when_solved
                and episodes_to_solve(frames[i][-SOLVED_WINDOW:]) is not None
            ):
                active[i] = False
            if progress is not None:
                progress.update(1)
        resetting = ended  # the vector env resets these sub-envs on the next step
        state = next_state
    env.close()
    return [
        TrainResult(seed, q[i].copy(), np.asarray(frames[i], dtype=np.int64))
        for i, seed in enumerate(seeds)
    ]


def initial_states(seeds: Sequence[int]) -> np.ndarray:
    """``(len(seeds), 4)`` float64 states that the scalar ``reset(seed=s)`` starts from."""
    env = gym.make(ENV_ID)
    out = np.empty((len(seeds), 4))
    for j, s in enumerate(seeds):
        env.reset(seed=int(s))
        out[j] = env.unwrapped.state  # type: ignore[attr-defined]
    env.close()
    return out


def _set_states(env: Any, states: np.ndarray) -> np.ndarray:
    """Start every sub-env of a freshly reset ``CartPoleVectorEnv`` from ``states`` (M, 4)."""
    inner = env.unwrapped
    current = getattr(inner, "state", None)
    if (
        not isinstance(current, np.ndarray)
        or current.shape != states.T.shape
        or not hasattr(inner, "prev_done")
    ):
        raise RuntimeError(
            "cannot set the starting states: gymnasium's CartPoleVectorEnv no longer keeps a "
            f"(4, num_envs) float array `state` (got {type(current).__name__})"
        )
    inner.state = np.ascontiguousarray(states.T, dtype=np.float64)
    inner.steps[:] = 0
    inner.prev_done[:] = False
    return inner.state.T.astype(np.float32)  # what reset would have observed


def evaluate_batched(
    q: np.ndarray, discretizer: CartPoleDiscretizer, seeds: Sequence[int]
) -> np.ndarray:
    """Frames of the greedy policies of a batch of tables, one episode per (agent, seed).

    The same as :func:`~bellman.experiments.cartpole.evaluate` applied to each ``q[i]``
    (epsilon = 0, no learning, ties to the lowest action; episode ``j`` starts from the
    scalar ``reset(seed=seeds[j])``), computed on one vector environment.

    Parameters
    ----------
    q
        ``(N, S, A)`` float tables, ``S = discretizer.n_states``, ``A = 2``, no NaN.
    discretizer
        The observation discretizer the tables were learned with.
    seeds
        Reset seeds of the evaluation episodes (non-negative integers).

    Returns
    -------
    numpy.ndarray
        ``(N, len(seeds))`` int64 frames; ``out[i, j]`` is agent ``i``'s episode ``j``.
    """
    if not isinstance(discretizer, CartPoleDiscretizer):
        raise ValueError(
            f"discretizer must be a CartPoleDiscretizer, got {type(discretizer).__name__}"
        )
    if (
        not isinstance(q, np.ndarray)
        or q.ndim != 3
        or q.shape[1:] != (discretizer.n_states, 2)
        or not np.issubdtype(q.dtype, np.floating)
    ):
        raise ValueError(
            f"q must be a float array of shape (N, {discretizer.n_states}, 2), got "
            f"{type(q).__name__} with shape {getattr(q, 'shape', None)}"
        )
    if np.isnan(q).any():
        raise ValueError("q contains NaN")
    seeds = list(seeds)
    bad = [s for s in seeds if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0]
    if bad:
        raise ValueError(f"seeds must be non-negative integers, got {bad[:5]}")
    n, e = q.shape[0], len(seeds)
    out = np.zeros(n * e, dtype=np.int64)
    if n * e == 0:
        return out.reshape(n, e)
    starts = np.tile(initial_states(seeds), (n, 1))  # row m: agent m // e, episode m % e
    agent_of = np.repeat(np.arange(n), e)
    for lo in range(0, n * e, EVAL_CHUNK):
        hi = min(lo + EVAL_CHUNK, n * e)
        out[lo:hi] = _greedy_frames(q, agent_of[lo:hi], starts[lo:hi], discretizer)
    return out.reshape(n, e)


def _greedy_frames(
    q: np.ndarray, agent_of: np.ndarray, starts: np.ndarray, disc: CartPoleDiscretizer
) -> np.ndarray:
    env = _make_vec_env(len(starts))
    env.reset(seed=0)  # allocates the state; every start is then overwritten
    obs = _set_states(env, starts)
    frames = np.zeros(len(starts), dtype=np.int64)
    running = np.ones(len(starts), dtype=bool)
    while running.any():
        obs, _, terminated, truncated, _ = env.step(greedy_actions(q[agent_of, disc(obs)]))
        frames += running
        running &= ~(terminated | truncated)  # later steps of a finished sub-env do not count
    env.close()
    return frames


def run_batched(config: CartPoleConfig, progress: bool = True) -> CartPoleResult:
    """Train (batched) and evaluate (batched) one agent per seed: ``run`` for all seeds at once."""
    config = _check_config(config)
    disc = config.discretizer()
    with tqdm(
        total=len(config.seeds) * config.n_episodes,
        desc=f"CartPole {config.name} (batched)",
        disable=not progress or None,
        leave=False,
    ) as bar:
        trained = train_batched(config, progress=bar)
    if config.eval_episodes:
        ev = evaluate_batched(np.stack([t.q for t in trained]), disc, config.eval_seeds())
    else:
        ev = np.zeros((len(trained), 0), dtype=np.int64)
    results = []
    for tr, frames in zip(trained, ev, strict=True):
        k = episodes_to_solve(tr.frames)
        steps = int(tr.frames[:k].sum()) if k is not None else None
        results.append(SeedResult(tr.seed, tr.q, tr.frames, frames, k, steps))
    return CartPoleResult(config, results)


#: In the sensitivity study, column j of the grid trains seeds ``seeds + j * COLUMN_SEED_STRIDE``.
COLUMN_SEED_STRIDE = 10_000


def sensitivity(
    base: CartPoleConfig,
    bins_options: Sequence[tuple[int, int, int, int]],
    alpha_options: Sequence[Schedule],
    seeds: Sequence[int] = tuple(range(20)),
    n_episodes: int = 300,
    progress: bool = True,
) -> dict[str, Any]:
    """Episodes-to-solve over a grid of bin counts (rows) and step-size schedules (columns).

    Each cell is ``base`` with its ``bins`` and ``alpha`` replaced, trained with
    ``stop_when_solved=True`` and a budget of ``n_episodes`` episodes per seed, without
    evaluation. Bounds, gamma, epsilon, q_init and mirror are those of ``base``. The cells of
    one row share one batch (agents may differ in their step size, see :func:`train_batched`),
    so column ``j`` trains the seeds ``seeds + j * COLUMN_SEED_STRIDE``: as everywhere in the
    batched trainer, a seed names a member of a batch rather than its own random stream.

    Returns
    -------
    dict
        Plain data for results.json: ``bins`` (rows), ``alpha`` (columns, ``to_dict()``),
        ``alpha_formula`` (``describe()``), ``seeds``, ``n_episodes``, and per cell
        ``[row][col]``: ``median_episodes`` (median episodes-to-solve over seeds, an unsolved
        seed counting as +infinity, so ``None`` when half or more of the seeds are unsolved),
        ``n_solved``, ``episodes_to_solve`` (per seed, ``None`` = not within budget) and
        ``training_steps`` (environment steps the cell used).
    """
    base = _check_config(base)
    bins_options = [tuple(int(b) for b in bins) for bins in bins_options]
    alpha_options = list(alpha_options)
    if not bins_options or not alpha_options:
        raise ValueError(
            f"bins_options and alpha_options must be non-empty, got {len(bins_options)} and "
            f"{len(alpha_options)}"
        )
    bad = [a for a in alpha_options if not isinstance(a, Schedule)]
    if bad:
        raise ValueError(f"alpha_options must be Schedule objects, got {bad!r}")
    seeds = tuple(int(s) for s in seeds)
    n_seeds, n_cols = len(seeds), len(alpha_options)
    # One batch per row: column j's agents get the seeds ``seeds + j * COLUMN_SEED_STRIDE``
    # (a config's seeds must be distinct) and column j's step-size schedule.
    batch_seeds = tuple(j * COLUMN_SEED_STRIDE + k for j in range(n_cols) for k in seeds)
    batch_alphas = [a for a in alpha_options for _ in seeds]
    median: list[list[float | None]] = []
    solved: list[list[int]] = []
    per_seed: list[list[list[int | None]]] = []
    used: list[list[int]] = []
    with tqdm(
        total=len(bins_options),
        desc="sensitivity",
        disable=not progress or None,
        leave=False,
    ) as bar:
        for bins in bins_options:
            cfg = CartPoleConfig(
                **{
                    **_fields(base),
                    "bins": bins,
                    "seeds": batch_seeds,
                    "n_episodes": n_episodes,
                    "stop_when_solved": True,
                    "eval_episodes": 0,
                    "name": f"{base.name} bins={bins}",
                }
            )
            trained = train_batched(cfg, alphas=batch_alphas)
            median.append([]), solved.append([]), per_seed.append([]), used.append([])
            for j in range(n_cols):
                cell = trained[j * n_seeds : (j + 1) * n_seeds]
                eps = [episodes_to_solve(t.frames) for t in cell]
                median[-1].append(solve_quantile(eps, 0.5))
                solved[-1].append(sum(e is not None for e in eps))
                per_seed[-1].append(eps)
                used[-1].append(int(sum(int(t.frames.sum()) for t in cell)))
            bar.update(1)
    return {
        "bins": [list(b) for b in bins_options],
        "alpha": [a.to_dict() for a in alpha_options],
        "alpha_formula": [a.describe() for a in alpha_options],
        "seeds": list(seeds),
        "column_seed_stride": COLUMN_SEED_STRIDE,
        "n_episodes": n_episodes,
        "median_episodes": median,
        "n_solved": solved,
        "episodes_to_solve": per_seed,
        "training_steps": used,
    }


__all__ = [
    "BATCH_AGENT_STREAM",
    "ENV_STREAM",
    "env_seed",
    "evaluate_batched",
    "initial_states",
    "run_batched",
    "sensitivity",
    "train_batched",
]
