"""Q7(ii), batched: many independent Q-learning agents on gymnasium's vectorized CartPole-v1.

The same study as :mod:`bellman.experiments.cartpole`, with the agents of many seeds trained
at once: their Q-tables are stacked into one ``(N, S, A)`` array and each busy *slot* (one
sub-environment of ``gymnasium.make_vec("CartPole-v1", num_envs=M,
vectorization_mode="vector_entry_point")``, gymnasium's own ``CartPoleVectorEnv``: the same
physics as ``CartPoleEnv``, written for arrays) runs one agent. Every step calls the learning
core's kernels (:mod:`bellman.learning.q_learning`) on all slots at once, so there is one
implementation of each equation. :func:`run_batched` returns the scalar driver's
:class:`~bellman.experiments.cartpole.CartPoleResult`, so a caller swaps ``run(config)`` for
``run_batched(config)``.

Slots and the queue. The seeds wait in a queue; a slot whose agent has finished (its
``n_episodes`` done, or solved under ``stop_when_solved``) takes the next seed at once, so no
sub-environment idles while seeds wait. Once the queue is empty, a finished slot idles (its
steps go to a scratch table and are neither learned from nor counted), and once an eighth of
the slots idles the busy ones move to a vector environment of their number.

Seeding: each agent is its scalar run. The scalar driver seeds seed ``k``'s environment once,
``reset(seed=k)``, and draws every later episode's start from the same gymnasium generator; it
explores with :func:`~bellman.experiments.cartpole.agent_rng`. Here each agent carries both
streams itself: at the end of an episode its sub-environment is set directly to the agent's next
starting state (so the vector environment's own autoreset, which would ignore the action and
draw from the one stream all sub-environments share, never happens to a busy slot), and its
``A + 2`` exploration uniforms per step come from its own generator, drawn a block of steps at
a time (``ring_block``) into a ring shared by the slots. An agent's table and frames therefore do
not depend on its slot, its batch or its neighbours: ``train_batched`` of seed ``k`` equals
``train`` of seed ``k`` bit for bit (checked in ``tests/test_q7_batched.py``).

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
from gymnasium.utils import seeding

from bellman.envs.cartpole import CartPoleDiscretizer
from bellman.experiments.cartpole import (
    ENV_ID,
    CartPoleConfig,
    CartPoleResult,
    SeedResult,
    TrainResult,
    _check_tables,
    _fields,
    _SolvedWindow,
    agent_rng,
    episodes_to_solve,
    schedule_table,
    solve_quantile,
)
from bellman.experiments.progress import progress_bar
from bellman.learning.q_learning import _epsilon_greedy_kernel, _greedy_kernel, _q_update_kernel
from bellman.learning.schedules import Schedule
from bellman.validation import as_bool, as_int, as_int_sequence, fail

#: Most sub-environments of one training batch by default (more seeds queue for a slot).
MAX_SLOTS = 1024
#: Exploration uniforms held for all slots at once, in doubles (4 MB): a block of
#: ``ring_block(slots)`` steps, refilled every block, one generator call per agent and block.
RING_DOUBLES = 1 << 19


def ring_block(slots: int) -> int:
    """Steps of exploration uniforms drawn per agent at a time, for ``slots`` slots."""
    return int(min(4096, max(64, RING_DOUBLES // (4 * slots))))


#: CartPole-v1's starting states: each variable uniform in [START_LOW, START_HIGH].
START_LOW, START_HIGH = -0.05, 0.05
#: Most sub-environments in one evaluation batch (bounds memory: ~100 bytes per sub-env).
EVAL_CHUNK = 50_000


def _make_vec_env(num_envs: int) -> gym.vector.VectorEnv:
    return gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point")


def _check_config(config: Any, name: str = "config") -> CartPoleConfig:
    if not isinstance(config, CartPoleConfig):
        raise fail(name, "a CartPoleConfig", config)
    return config


def _inner(env: Any) -> Any:
    """Gymnasium's ``CartPoleVectorEnv`` under ``env``, checked for what the trainers touch."""
    inner = env.unwrapped
    state = getattr(inner, "state", None)
    if (
        not isinstance(state, np.ndarray)
        or state.shape != (4, env.num_envs)
        or not isinstance(getattr(inner, "prev_done", None), np.ndarray)
        or not isinstance(getattr(inner, "steps", None), np.ndarray)
    ):
        raise RuntimeError(
            "cannot set the starting states: gymnasium's CartPoleVectorEnv no longer keeps a "
            f"(4, num_envs) float array `state` with `steps` and `prev_done` (got "
            f"{type(state).__name__})"
        )
    return inner


def train_batched(
    config: CartPoleConfig,
    progress: Any = None,
    alphas: Sequence[Schedule] | None = None,
    slots: int | None = None,
) -> list[TrainResult]:
    """Train one agent per seed of ``config`` on sub-environments of one vectorized CartPole-v1.

    Agent ``i`` (seed ``config.seeds[i]``) is exactly the scalar :func:`~bellman.experiments.
    cartpole.train` of that seed, bit for bit: the same starting states (its own gymnasium
    generator seeded with the seed), the same exploration uniforms (its own
    :func:`~bellman.experiments.cartpole.agent_rng`), the same kernels of
    :mod:`bellman.learning.q_learning`, the same schedules, ``n_episodes`` and
    ``stop_when_solved``. Which slot, batch or neighbours it has does not change its learning.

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
    slots
        Sub-environments stepped at once, a positive integer (default: one per seed, at most
        ``MAX_SLOTS``); with fewer slots than seeds the seeds queue for a free slot.

    Returns
    -------
    list of TrainResult
        One per seed, in the order of ``config.seeds``.

    Raises
    ------
    ValueError
        If ``config`` is not a :class:`CartPoleConfig`, ``alphas`` not one Schedule per seed,
        or ``slots`` not a positive integer.
    """
    config = _check_config(config)
    seeds = list(config.seeds)
    n = len(seeds)
    if alphas is None:
        alphas = [config.alpha] * n
    if isinstance(alphas, Schedule | str | bytes) or not isinstance(alphas, Sequence):
        raise fail("alphas", f"a sequence of one Schedule per seed ({n})", alphas)
    alphas = list(alphas)
    if len(alphas) != n or not all(isinstance(a, Schedule) for a in alphas):
        raise ValueError(
            f"alphas must hold one Schedule per seed ({n}), got {len(alphas)} "
            f"({sorted({type(a).__name__ for a in alphas})})"
        )
    n_slots = MAX_SLOTS if slots is None else as_int(slots, "slots", minimum=1)
    n_slots = min(n_slots, n)
    disc = config.discretizer()
    n_states, n_actions, n_u = disc.n_states, 2, 4
    n_episodes = config.n_episodes
    gamma = float(config.gamma)
    # Per agent (plus one scratch agent, index n, that idle slots write into): its table, its
    # step size and exploration rate per episode, and its frames per episode.
    q = np.full((n + 1, n_states, n_actions), float(config.q_init))
    flat_q = q.reshape(-1)
    tables: dict[Schedule, np.ndarray] = {}
    alpha_of = np.zeros((n + 1, n_episodes))
    for i, a in enumerate(alphas):
        alpha_of[i] = (
            tables[a] if a in tables else tables.setdefault(a, schedule_table(a, n_episodes))
        )
    eps_of = schedule_table(config.epsilon, n_episodes)
    alpha_rows = [row.tolist() for row in alpha_of[:n]]
    eps_list = eps_of.tolist()
    records = [_SolvedWindow() for _ in range(n)]  # each agent's frames and stopping rule
    # Flat offsets: Q(s, a) of agent i is flat_q[i * S * A + s * A + a].
    table_size = n_states * n_actions
    if config.mirror:  # flat index of Q(s, a) of any agent -> that of Q(mirror(s), A - 1 - a)
        mirror_of = disc.mirror_table()[:, None] * n_actions + np.arange(n_actions)[::-1]
        mirror_sa = (np.arange(n + 1)[:, None] * table_size + mirror_of.reshape(-1)).reshape(-1)
        # mirror_row[j] = mirror_sa[j + A - 1]: Q(s, 0) -> Q(mirror(s), 0)
        mirror_row = mirror_sa[n_actions - 1 :]
    # Each agent's episode starts (its gymnasium generator's uniforms, as in the scalar
    # reset) and the offsets of their observed states, drawn when the agent takes a slot.
    starts: dict[int, np.ndarray] = {}
    start_offsets: dict[int, list[int]] = {}
    rngs: dict[int, np.random.Generator] = {}
    queue = list(range(n - 1, -1, -1))  # pop() gives the seeds in order

    env = _make_vec_env(n_slots)
    env.reset(seed=0)  # allocates the state arrays; every busy slot's start is then set
    inner = _inner(env)
    slot_agent = [n] * n_slots  # n: idle
    base = np.full(n_slots, n * table_size, dtype=np.int64)  # flat offset of the slot's table
    row = np.zeros(n_slots, dtype=np.int64)  # flat index of Q(S, 0) of the slot's state
    began = np.zeros(n_slots, dtype=np.int64)  # step at which the current episode began
    slot_alpha = np.zeros(n_slots)
    slot_eps = np.zeros(n_slots)
    # Exploration uniforms: ring[i, t % B] holds slot i's A + 2 uniforms for step t. Every
    # B steps each busy slot draws the next B steps' worth from its agent's generator; an
    # agent that takes a slot in between draws what is left of the current B steps.
    block = ring_block(n_slots)
    ring = np.zeros((n_slots, block, n_u))
    t = 0

    def refill() -> None:
        for i, k in enumerate(slot_agent):
            if k != n:  # an idle slot keeps stale uniforms (its steps are not learned)
                rngs[k].random(out=ring[i])

    def begin(i: int, k: int, when: int) -> None:
        """Slot i starts agent k's next episode at step ``when``."""
        e = len(records[k].frames)
        inner.state[:, i] = starts[k][e]
        inner.steps[i] = 0
        inner.prev_done[i] = False
        row[i] = base[i] + start_offsets[k][e]
        began[i] = when
        slot_alpha[i] = alpha_rows[k][e]
        slot_eps[i] = eps_list[e]

    def load(i: int, when: int) -> bool:
        """Slot i takes the next seed of the queue (True), or idles on the scratch table."""
        if not queue:
            slot_agent[i] = n
            base[i] = n * table_size
            slot_alpha[i] = slot_eps[i] = 0.0
            return False
        k = queue.pop()
        gen = seeding.np_random(seeds[k])[0]  # the scalar env's reset(seed=seeds[k])
        starts[k] = gen.uniform(low=START_LOW, high=START_HIGH, size=(n_episodes, 4))
        start_offsets[k] = disc._batch_states(starts[k].astype(np.float32), n_actions).tolist()
        rngs[k] = agent_rng(seeds[k])
        slot_agent[i] = k
        base[i] = k * table_size
        r = when % block
        if r:  # the rest of this block now; the whole next block at its start
            rngs[k].random(out=ring[i, r:])
        begin(i, k, when)
        return True

    busy = sum(load(i, 0) for i in range(n_slots))
    columns: list[Any] = [None] * n_actions
    shifted = [flat_q[k:] for k in range(n_actions)]  # shifted[k][j] = flat_q[j + k]
    while busy:
        if t % block == 0:
            refill()
        u = ring[:, t % block].T  # u[j] = the j-th uniform of every slot
        for k in range(n_actions):
            columns[k] = shifted[k][row]  # Q(S, k)
        action = _epsilon_greedy_kernel(columns, slot_eps, u)
        obs, reward, terminated, truncated, _ = env.step(action)
        next_row = base + disc._batch_states(obs, n_actions)
        # Bootstrap unless the pole fell or the cart left: truncation at 500 is not an end.
        discount = np.where(terminated, 0.0, gamma)
        sa = row + action
        _q_update_kernel(
            flat_q, sa, next_row, n_actions, reward, discount=discount, alpha=slot_alpha
        )
        if config.mirror:  # the reflected transition, equally valid (odd dynamics)
            _q_update_kernel(
                flat_q,
                mirror_sa[sa],
                mirror_row[next_row],
                n_actions,
                reward,
                discount=discount,
                alpha=slot_alpha,
            )
        row = next_row
        t += 1
        ended = terminated | truncated
        if not ended.any():
            continue
        for i in np.flatnonzero(ended).tolist():
            k = slot_agent[i]
            if k == n:
                continue  # an idle slot: gymnasium's own autoreset takes it on
            solved = records[k].add(t - int(began[i]))
            if progress is not None:
                progress.update(1)
            if len(records[k].frames) >= n_episodes or (config.stop_when_solved and solved):
                del starts[k], start_offsets[k], rngs[k]
                busy -= not load(i, t)
            else:
                begin(i, k, t)
        if not queue and busy and 8 * busy <= 7 * len(slot_agent) and len(slot_agent) > 1:
            # An eighth of the slots idle, nobody waiting: the busy ones move to a smaller env.
            keep = np.array([i for i, k in enumerate(slot_agent) if k != n])
            small = _make_vec_env(len(keep))
            small.reset(seed=0)
            small_inner = _inner(small)
            small_inner.state[:] = inner.state[:, keep]
            small_inner.steps[:] = inner.steps[keep]
            small_inner.prev_done[:] = False
            env.close()
            env, inner = small, small_inner
            slot_agent = [slot_agent[i] for i in keep.tolist()]
            base, row, began = base[keep], row[keep], began[keep]
            slot_alpha, slot_eps = slot_alpha[keep], slot_eps[keep]
            ring = ring[keep]
    env.close()
    return [
        TrainResult(seed, q[i].copy(), np.asarray(records[i].frames, dtype=np.int64))
        for i, seed in enumerate(seeds)
    ]


def initial_states(seeds: Sequence[int]) -> np.ndarray:
    """``(len(seeds), 4)`` float64 states that the scalar ``reset(seed=s)`` starts from."""
    seeds = as_int_sequence(seeds, "seeds", minimum=0, nonempty=False)
    env = gym.make(ENV_ID)
    out = np.empty((len(seeds), 4))
    for j, s in enumerate(seeds):
        env.reset(seed=int(s))
        out[j] = env.unwrapped.state  # type: ignore[attr-defined]
    env.close()
    return out


def _set_states(env: Any, states: np.ndarray) -> np.ndarray:
    """Start every sub-env of a freshly reset ``CartPoleVectorEnv`` from ``states`` (M, 4)."""
    inner = _inner(env)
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
        ``(N, S, 2)`` float tables, ``S = discretizer.n_states``, finite.
    discretizer
        The observation discretizer the tables were learned with.
    seeds
        Reset seeds of the evaluation episodes (non-negative integers).

    Returns
    -------
    numpy.ndarray
        ``(N, len(seeds))`` int64 frames; ``out[i, j]`` is agent ``i``'s episode ``j``.

    Raises
    ------
    ValueError
        If ``discretizer`` is not a :class:`CartPoleDiscretizer`, ``q`` not finite float
        tables of that shape, or ``seeds`` not non-negative integers.
    """
    if not isinstance(discretizer, CartPoleDiscretizer):
        raise fail("discretizer", "a CartPoleDiscretizer", discretizer)
    q = _check_tables(q, discretizer, batch=True)
    seeds = list(as_int_sequence(seeds, "seeds", minimum=0, nonempty=False))
    n, e = q.shape[0], len(seeds)
    out = np.zeros(n * e, dtype=np.int64)
    if n * e == 0:
        return out.reshape(n, e)
    policy = _greedy_kernel(q)  # (N, S): the tables are fixed during evaluation
    starts = np.tile(initial_states(seeds), (n, 1))  # row m: agent m // e, episode m % e
    agent_of = np.repeat(np.arange(n), e)
    for lo in range(0, n * e, EVAL_CHUNK):
        hi = min(lo + EVAL_CHUNK, n * e)
        out[lo:hi] = _greedy_frames(policy, agent_of[lo:hi], starts[lo:hi], discretizer)
    return out.reshape(n, e)


def _greedy_frames(
    policy: np.ndarray, agent_of: np.ndarray, starts: np.ndarray, disc: CartPoleDiscretizer
) -> np.ndarray:
    env = _make_vec_env(len(starts))
    env.reset(seed=0)  # allocates the state; every start is then overwritten
    obs = _set_states(env, starts)
    frames = np.zeros(len(starts), dtype=np.int64)
    running = np.ones(len(starts), dtype=bool)
    rows = agent_of * disc.n_states
    flat_policy = policy.reshape(-1)
    while running.any():
        obs, _, terminated, truncated, _ = env.step(flat_policy[rows + disc._batch_states(obs)])
        frames += running
        running &= ~(terminated | truncated)  # later steps of a finished sub-env do not count
    env.close()
    return frames


def run_batched(config: CartPoleConfig, progress: bool = True) -> CartPoleResult:
    """Train (batched) and evaluate (batched) one agent per seed: ``run`` for all seeds at once."""
    config = _check_config(config)
    progress = as_bool(progress, "progress")
    disc = config.discretizer()
    with progress_bar(
        total=len(config.seeds) * config.n_episodes,
        desc=f"CartPole {config.name} (batched)",
        enabled=progress,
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
    base = _check_config(base, "base")
    if isinstance(bins_options, str | bytes) or not isinstance(bins_options, Sequence):
        raise fail("bins_options", "a sequence of bin counts (4 integers each)", bins_options)
    if not bins_options:
        raise fail("bins_options", "a non-empty sequence of bin counts", bins_options)
    bins_options = [
        as_int_sequence(b, f"bins_options[{i}]", minimum=1, length=4)
        for i, b in enumerate(bins_options)
    ]
    if isinstance(alpha_options, Schedule | str | bytes) or not isinstance(alpha_options, Sequence):
        raise fail("alpha_options", "a sequence of Schedule objects", alpha_options)
    alpha_options = list(alpha_options)
    if not alpha_options or not all(isinstance(a, Schedule) for a in alpha_options):
        raise fail("alpha_options", "a non-empty sequence of Schedule objects", alpha_options)
    seeds = as_int_sequence(seeds, "seeds", minimum=0, unique=True)
    n_episodes = as_int(n_episodes, "n_episodes", minimum=1)
    progress = as_bool(progress, "progress")
    n_seeds, n_cols = len(seeds), len(alpha_options)
    # One batch per row: column j's agents get the seeds ``seeds + j * COLUMN_SEED_STRIDE``
    # (a config's seeds must be distinct) and column j's step-size schedule.
    batch_seeds = tuple(j * COLUMN_SEED_STRIDE + k for j in range(n_cols) for k in seeds)
    batch_alphas = [a for a in alpha_options for _ in seeds]
    median: list[list[float | None]] = []
    solved: list[list[int]] = []
    per_seed: list[list[list[int | None]]] = []
    used: list[list[int]] = []
    with progress_bar(
        total=len(bins_options),
        desc="sensitivity",
        enabled=progress,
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
    "MAX_SLOTS",
    "evaluate_batched",
    "initial_states",
    "run_batched",
    "sensitivity",
    "train_batched",
]
