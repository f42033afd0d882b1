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

import os
import pickle
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

import bellman
from bellman.envs.cartpole import CartPoleDiscretizer
from bellman.experiments.cartpole import (
    ENV_ID,
    UNIFORM_BLOCK,
    CartPoleConfig,
    CartPoleResult,
    SeedResult,
    TrainResult,
    _check_tables,
    _fields,
    _scalar_epsilon_greedy,
    _scalar_q_update,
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
    tail: int | None = None,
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
        this lets agents that differ only in their step size share one batch.
    slots
        Sub-environments stepped at once, a positive integer (default: one per seed, at most
        ``MAX_SLOTS``); with fewer slots than seeds the seeds queue for a free slot.
    tail
        When no seed waits and at most this many agents are still training, each finishes
        alone on the scalar path (:func:`_finish_alone`); default ``TAIL_AGENTS``, 0 never.

    Returns
    -------
    list of TrainResult
        One per seed, in the order of ``config.seeds``.

    Raises
    ------
    ValueError
        If ``config`` is not a :class:`CartPoleConfig`, ``alphas`` not one Schedule per seed,
        or ``slots`` or ``tail`` not a non-negative (``slots``: positive) integer.
    """
    config = _check_config(config)
    n = len(config.seeds)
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
    agents = [_Agent(0, seed, a) for seed, a in zip(config.seeds, alphas, strict=True)]
    return _train_agents([config], agents, progress, slots, tail)


def train_many(
    configs: Sequence[CartPoleConfig],
    progress: Any = None,
    slots: int | None = None,
    tail: int | None = None,
) -> list[list[TrainResult]]:
    """Train every seed of every config in ``configs`` as one batch: ``train_batched`` of each.

    The configs may differ in everything (bins and bounds, gamma, schedules, ``q_init``, the
    mirror, ``n_episodes``, ``stop_when_solved``): each slot carries its agent's own
    discretization, discount, step size and exploration rate. One batch keeps every
    sub-environment busy until the last agent of all the configs is done, where a batch per
    config waits for its own slowest seed. ``out[c][i]`` is ``train_batched(configs[c])[i]``,
    bit for bit (an agent's learning does not depend on its batch).

    Raises
    ------
    ValueError
        If ``configs`` is not a non-empty sequence of :class:`CartPoleConfig`, or ``slots``
        or ``tail`` as in :func:`train_batched`.
    """
    if isinstance(configs, CartPoleConfig | str | bytes) or not isinstance(configs, Sequence):
        raise fail("configs", "a sequence of CartPoleConfig", configs)
    configs = [_check_config(c, f"configs[{j}]") for j, c in enumerate(configs)]
    if not configs:
        raise fail("configs", "a non-empty sequence of CartPoleConfig", configs)
    agents = [_Agent(g, seed, c.alpha) for g, c in enumerate(configs) for seed in c.seeds]
    flat = _train_agents(configs, agents, progress, slots, tail)
    out, i = [], 0
    for c in configs:
        out.append(flat[i : i + len(c.seeds)])
        i += len(c.seeds)
    return out


#: Agents left (and no seed waiting) at which the batch hands each one to the scalar path: one
#: vector step costs about as much as this many scalar steps (``make bench``, ``tail``).
TAIL_AGENTS = 8


@dataclass(frozen=True)
class _Agent:
    group: int
    """Index of its config."""
    seed: int
    alpha: Schedule


class _Group:
    """What every agent of one config shares, precomputed for the trainer."""

    def __init__(self, config: CartPoleConfig, n_actions: int) -> None:
        self.config = config
        self.disc = disc = config.discretizer()
        self.n_states = disc.n_states
        self.size = disc.n_states * n_actions
        self.gamma = float(config.gamma)
        self.eps = schedule_table(config.epsilon, config.n_episodes).tolist()
        self.n_episodes = int(config.n_episodes)
        self.stop = bool(config.stop_when_solved)
        self.mirror = bool(config.mirror)
        # Flat offset of Q(mirror(s), A - 1 - a) within a table, for every flat (s, a).
        table = disc.mirror_table() if self.mirror else None
        self.mirror_of = (
            None
            if table is None
            else (table[:, None] * n_actions + np.arange(n_actions)[::-1]).reshape(-1)
        )
        self.mirror_list = None if table is None else table.tolist()
        cols, _, edges32, weights = disc._compare_plan  # type: ignore[attr-defined]
        self.cols, self.edges32, self.weights = cols, edges32, weights * float(n_actions)


def _train_agents(
    configs: list[CartPoleConfig],
    agents: list[_Agent],
    progress: Any,
    slots: int | None,
    tail: int | None,
) -> list[TrainResult]:
    """The trainer of :func:`train_batched` and :func:`train_many` (one agent per entry)."""
    n = len(agents)
    n_slots = MAX_SLOTS if slots is None else as_int(slots, "slots", minimum=1)
    n_slots = min(n_slots, n)
    tail = TAIL_AGENTS if tail is None else as_int(tail, "tail", minimum=0)
    n_actions, n_u = 2, 4
    groups = [_Group(c, n_actions) for c in configs]
    # Flat tables: agent k's Q(s, a) at flat_q[offset[k] + s * A + a]; after them a scratch
    # table, as large as the largest (and A entries more), that idle slots and the reflected
    # updates of agents without the mirror write into (never read as a result).
    sizes = [groups[a.group].size for a in agents]
    offset = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    scratch = int(offset[-1])
    flat_q = np.empty(scratch + max(sizes) + n_actions)
    for k, a in enumerate(agents):
        flat_q[offset[k] : offset[k + 1]] = float(configs[a.group].q_init)
    flat_q[scratch:] = 0.0
    mirror_sa = None
    if any(g.mirror for g in groups):  # flat index of Q(s, a) -> that of Q(mirror(s), A-1-a)
        # Every slot makes the reflected update (one update of all slots costs less than
        # picking the mirrored ones out): an agent without the mirror makes it in the scratch
        # table, at its own (s, a) there, and so does an idle slot (scratch entries map to
        # themselves).
        mirror_sa = np.arange(flat_q.size, dtype=np.int64)
        for k, a in enumerate(agents):
            g = groups[a.group]
            if g.mirror:
                mirror_sa[offset[k] : offset[k + 1]] = offset[k] + g.mirror_of
            else:
                mirror_sa[offset[k] : offset[k + 1]] = scratch + np.arange(g.size)
        # mirror_row[j] = mirror_sa[j + A - 1]: Q(s, 0) -> Q(mirror(s), 0)
        mirror_row = np.concatenate([mirror_sa[n_actions - 1 :], np.zeros(n_actions - 1, int)])
    alpha_tables: dict[tuple[Schedule, int], list[float]] = {}
    alpha_rows = []
    for a in agents:
        key = (a.alpha, groups[a.group].n_episodes)
        if key not in alpha_tables:
            alpha_tables[key] = schedule_table(a.alpha, key[1]).tolist()
        alpha_rows.append(alpha_tables[key])
    records = [_SolvedWindow() for _ in range(n)]  # each agent's frames and stopping rule
    # Each agent's episode starts (its gymnasium generator's uniforms, as in the scalar
    # reset) and the flat offsets of their observed states, drawn when the agent takes a slot.
    starts: dict[int, np.ndarray] = {}
    start_offsets: dict[int, list[int]] = {}
    rngs: dict[int, np.random.Generator] = {}
    queue = list(range(n - 1, -1, -1))  # pop() gives the agents in order

    # Per slot: its agent's discretization, padded to the most comparisons of any config with
    # edges no observation reaches (+inf) and weight 0.
    width = max(1, max(g.cols.size for g in groups))
    slot_cols = np.zeros((n_slots, width), dtype=np.intp)
    slot_edges = np.full((n_slots, width), np.inf, dtype=np.float32)
    slot_w = np.zeros((n_slots, width))
    env = _make_vec_env(n_slots)
    env.reset(seed=0)  # allocates the state arrays; every busy slot's start is then set
    inner = _inner(env)
    slot_agent = [n] * n_slots  # n: idle
    base = np.full(n_slots, scratch, dtype=np.int64)  # flat offset of the slot's table
    row = np.zeros(n_slots, dtype=np.int64)  # flat index of Q(S, 0) of the slot's state
    began = np.zeros(n_slots, dtype=np.int64)  # step at which the current episode began
    slot_alpha = np.zeros(n_slots)
    slot_eps = np.zeros(n_slots)
    slot_gamma = np.zeros(n_slots)
    # Exploration uniforms: ring[t % B, :, i] holds slot i's A + 2 uniforms for step t (one
    # step's uniforms of all slots contiguous, as the kernel reads them). Every
    # B steps each busy slot draws the next B steps' worth from its agent's generator; an
    # agent that takes a slot in between draws what is left of the current B steps.
    block = ring_block(n_slots)
    ring = np.zeros((block, n_u, n_slots))
    t = 0

    def refill() -> None:
        for i, k in enumerate(slot_agent):
            if k != n:  # an idle slot keeps stale uniforms (its steps are not learned)
                ring[:, :, i] = rngs[k].random((block, n_u))

    def begin(i: int, k: int, when: int) -> None:
        """Slot i starts agent k's next episode at step ``when``."""
        e = len(records[k].frames)
        inner.state[:, i] = starts[k][e]
        inner.steps[i] = 0
        inner.prev_done[i] = False
        row[i] = base[i] + start_offsets[k][e]
        began[i] = when
        slot_alpha[i] = alpha_rows[k][e]
        slot_eps[i] = groups[agents[k].group].eps[e]

    def load(i: int, when: int) -> bool:
        """Slot i takes the next agent of the queue (True), or idles on the scratch table."""
        if not queue:
            slot_agent[i] = n
            base[i] = scratch
            slot_alpha[i] = slot_eps[i] = 0.0
            return False
        k = queue.pop()
        g = groups[agents[k].group]
        seed = agents[k].seed
        gen = seeding.np_random(seed)[0]  # the scalar env's reset(seed=seed)
        starts[k] = gen.uniform(low=START_LOW, high=START_HIGH, size=(g.n_episodes, 4))
        start_offsets[k] = g.disc._batch_states(starts[k].astype(np.float32), n_actions).tolist()
        rngs[k] = agent_rng(seed)
        slot_agent[i] = k
        base[i] = offset[k]
        slot_gamma[i] = g.gamma
        m = g.cols.size
        slot_cols[i, :m], slot_edges[i, :m], slot_w[i, :m] = g.cols, g.edges32, g.weights
        slot_edges[i, m:], slot_w[i, m:] = np.inf, 0.0
        r = when % block
        if r:  # the rest of this block now; the whole next block at its start
            ring[r:, :, i] = rngs[k].random((block - r, n_u))
        begin(i, k, when)
        return True

    def finished(k: int) -> bool:
        g = groups[agents[k].group]
        rec = records[k]
        return len(rec.frames) >= g.n_episodes or (g.stop and rec.solved)

    busy = sum(load(i, 0) for i in range(n_slots))

    def slot_views() -> tuple[bool, np.ndarray]:
        """What the loop reads per slot, redone whenever slots change agent or number.

        Whether a busy slot's agent learns mirrored transitions, and ``flat_cols[i, j]``:
        where, in the (slots, 4) observations flattened column by column (gymnasium returns
        them so, a transposed copy of its state: ``ravel(order="F")`` is then a view), slot
        i's j-th comparison reads its variable.
        """
        mirrored = any(groups[agents[k].group].mirror for k in slot_agent if k != n)
        return mirrored, slot_cols * len(slot_agent) + np.arange(len(slot_agent))[:, None]

    mirrored, flat_cols = slot_views()
    columns: list[Any] = [None] * n_actions
    shifted = [flat_q[k:] for k in range(n_actions)]  # shifted[k][j] = flat_q[j + k]
    while busy:
        if not queue and busy <= tail:
            break  # the rest finish alone, below
        if t % block == 0:
            refill()
        u = ring[t % block]  # u[j] = the j-th uniform of every slot
        for k in range(n_actions):
            columns[k] = shifted[k][row]  # Q(S, k)
        action = _epsilon_greedy_kernel(columns, slot_eps, u)
        obs, reward, terminated, truncated, _ = env.step(action)
        hits = obs.ravel(order="F")[flat_cols] >= slot_edges
        next_row = base + np.einsum("ij,ij->i", hits, slot_w).astype(np.int64)
        # Bootstrap unless the pole fell or the cart left: truncation at 500 is not an end.
        discount = np.where(terminated, 0.0, slot_gamma)
        sa = row + action
        _q_update_kernel(
            flat_q, sa, next_row, n_actions, reward, discount=discount, alpha=slot_alpha
        )
        if mirrored:  # the reflected transition, equally valid (odd dynamics)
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
        changed = False
        for i in np.flatnonzero(ended).tolist():
            k = slot_agent[i]
            if k == n:
                continue  # an idle slot: gymnasium's own autoreset takes it on
            records[k].add(t - int(began[i]))
            if progress is not None:
                progress.update(1)
            if finished(k):
                del starts[k], start_offsets[k], rngs[k]
                busy -= not load(i, t)
                changed = True
            else:
                begin(i, k, t)
        if changed:
            mirrored, flat_cols = slot_views()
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
            slot_alpha, slot_eps, slot_gamma = slot_alpha[keep], slot_eps[keep], slot_gamma[keep]
            slot_cols, slot_edges, slot_w = slot_cols[keep], slot_edges[keep], slot_w[keep]
            mirrored, flat_cols = slot_views()
            ring = ring[:, :, keep]
    # The tail: each agent still training continues alone from where its slot stands.
    lone = gym.make(ENV_ID).unwrapped if busy else None
    cut = int(inner.max_episode_steps)  # the vector env's truncation, which the tail goes on
    for i, k in enumerate(slot_agent):
        if k == n:
            continue
        g = groups[agents[k].group]
        r = t % block
        left = ring[r:, :, i].tolist() if r else []  # its uniforms already drawn for this block
        table = flat_q[offset[k] : offset[k + 1]].reshape(g.n_states, n_actions)
        q_rows = table.tolist()
        _finish_alone(
            lone,
            g,
            q_rows,
            records[k],
            cut=cut,
            state=inner.state[:, i].copy(),
            s=int(row[i] - base[i]) // n_actions,
            frames=t - int(began[i]),
            uniforms=left[::-1],
            rng=rngs[k],
            alphas=alpha_rows[k],
            starts=starts[k],
            start_states=[o // n_actions for o in start_offsets[k]],
            progress=progress,
        )
        table[:] = q_rows
    if lone is not None:
        lone.close()
    env.close()
    return [
        TrainResult(
            a.seed,
            flat_q[offset[k] : offset[k + 1]].reshape(groups[a.group].n_states, n_actions).copy(),
            np.asarray(records[k].frames, dtype=np.int64),
        )
        for k, a in enumerate(agents)
    ]


def _finish_alone(
    env: Any,
    g: _Group,
    table: list[list[float]],
    record: _SolvedWindow,
    *,
    cut: int,
    state: np.ndarray,
    s: int,
    frames: int,
    uniforms: list[list[float]],
    rng: np.random.Generator,
    alphas: list[float],
    starts: np.ndarray,
    start_states: list[int],
    progress: Any,
) -> None:
    """One agent's remaining training, alone, from the middle of an episode (the tail).

    The scalar path of the batched trainer: gymnasium's own single ``CartPoleEnv`` (the class
    the vector environment restates for arrays, the same float64 operations) set to the
    agent's state, and the scalar transcriptions of the learning core
    (:func:`~bellman.experiments.cartpole._scalar_epsilon_greedy`,
    :func:`~bellman.experiments.cartpole._scalar_q_update`), so the agent goes on exactly as
    in its slot; it draws its uniforms where the slot stopped (``uniforms`` = the rest of its
    current block, reversed) and then from its generator. The vector environment's cut at
    ``cut`` frames (CartPole-v1's 500, which ``TimeLimit`` makes in
    :func:`~bellman.experiments.cartpole.train`) is counted here. ``train_batched`` with
    ``tail=0`` never takes this path (``tests/test_q7_batched.py`` compares both with the
    scalar driver).
    """
    n_actions = len(table[0])
    gamma, mirror = g.gamma, g.mirror_list
    state_of = g.disc._state  # the discretizer's own scalar path, without its input checks
    e = len(record.frames)
    alpha, epsilon = alphas[e], g.eps[e]
    env.state = state
    env.steps_beyond_terminated = None
    while True:
        if not uniforms:
            uniforms = rng.random((UNIFORM_BLOCK, n_actions + 2)).tolist()[::-1]
        action = _scalar_epsilon_greedy(table[s], epsilon, uniforms.pop())
        obs, reward, terminated, _, _ = env.step(action)
        s2 = state_of(obs.tolist())
        frames += 1
        discount = 0.0 if terminated else gamma
        _scalar_q_update(table, s, action, reward, s2, discount=discount, alpha=alpha)
        if mirror is not None:
            _scalar_q_update(
                table,
                mirror[s],
                n_actions - 1 - action,
                reward,
                mirror[s2],
                discount=discount,
                alpha=alpha,
            )
        s = s2
        if not (terminated or frames >= cut):
            continue
        record.add(frames)
        if progress is not None:
            progress.update(1)
        e = len(record.frames)
        if e >= g.n_episodes or (g.stop and record.solved):
            return
        alpha, epsilon = alphas[e], g.eps[e]
        env.state = starts[e].copy()
        env.steps_beyond_terminated = None
        s, frames = start_states[e], 0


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
    return run_many([_check_config(config)], progress=progress)[0]


def run_many(
    configs: Sequence[CartPoleConfig],
    progress: bool = True,
    workers: int = 1,
    meanwhile: Callable[[], Any] | None = None,
) -> list[CartPoleResult]:
    """:func:`run_batched` of every config, all trained as one batch (:func:`train_many`).

    ``workers`` > 1 splits every config's seeds among that many processes (seed ``i`` of a
    config to process ``i % workers``), each training and evaluating its share as one batch;
    an agent's learning and evaluation do not depend on its batch, so the results are the
    same bits for any ``workers``. The progress bar then advances once per finished process.
    ``meanwhile``, if given, is called in this process while the worker processes run (with
    one worker: after the training); its result is not kept.
    """
    progress = as_bool(progress, "progress")
    workers = as_int(workers, "workers", minimum=1)
    if isinstance(configs, CartPoleConfig | str | bytes) or not isinstance(configs, Sequence):
        raise fail("configs", "a sequence of CartPoleConfig", configs)
    configs = [_check_config(c, f"configs[{j}]") for j, c in enumerate(configs)]
    if meanwhile is not None and not callable(meanwhile):
        raise fail("meanwhile", "a callable or None", meanwhile)
    names = ", ".join(dict.fromkeys(c.name for c in configs))
    with progress_bar(
        total=sum(len(c.seeds) * c.n_episodes for c in configs) if workers == 1 else workers,
        desc=f"CartPole {names if len(names) < 40 else f'{len(configs)} setups'} (batched)",
        enabled=progress,
        leave=False,
    ) as bar:
        if workers > 1:
            return _run_in_processes(configs, workers, bar, meanwhile)
        trained = train_many(configs, progress=bar)
    out = [_evaluated(c, t) for c, t in zip(configs, trained, strict=True)]
    if meanwhile is not None:
        meanwhile()
    return out


def _serve_share() -> None:
    """A worker process of :func:`_run_in_processes`: configs in on stdin, results out."""
    configs = pickle.load(sys.stdin.buffer)
    out = run_many(configs, progress=False)
    pickle.dump(out, sys.stdout.buffer)
    sys.stdout.buffer.flush()


#: Set in the environment of a worker process of :func:`_run_in_processes`, which trains its
#: share itself: a worker asked to start workers of its own refuses (no chain of processes).
WORKER_ENV = "BELLMAN_CARTPOLE_WORKER"


def _run_in_processes(
    configs: list[CartPoleConfig], workers: int, bar: Any, meanwhile: Callable[[], Any] | None
) -> list[CartPoleResult]:
    """:func:`run_many` of ``configs``, the seeds of each dealt out to ``workers`` processes.

    Each process is a fresh interpreter importing this very package (not ``multiprocessing``,
    whose spawned children re-run the caller's ``__main__`` script, and whose forked ones
    copy a Jupyter kernel's threads unsafely); configs go in and results come back pickled.
    """
    if os.environ.get(WORKER_ENV):
        raise RuntimeError(
            f"a CartPole worker process ({WORKER_ENV} is set) was asked to start worker "
            "processes of its own; it trains its share itself"
        )
    shares: list[list[CartPoleConfig]] = [[] for _ in range(workers)]
    where: list[list[int]] = [[] for _ in range(workers)]  # the config of each share entry
    for c_index, c in enumerate(configs):
        for w in range(workers):
            seeds = c.seeds[w::workers]
            if seeds:
                where[w].append(c_index)
                shares[w].append(CartPoleConfig(**{**_fields(c), "seeds": seeds}))
    package_root = str(Path(bellman.__file__).resolve().parents[1])
    path = os.pathsep.join([package_root, os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "PYTHONPATH": path, WORKER_ENV: "1"}
    code = "from bellman.experiments.cartpole_batched import _serve_share; _serve_share()"
    procs = []  # (w, its process): a share is empty only when every config has <= w seeds
    for w, share in enumerate(shares):
        if share:
            proc = subprocess.Popen(
                [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env
            )
            pickle.dump(share, proc.stdin)
            proc.stdin.close()
            procs.append((w, proc))
    seeds_of: list[list[Any]] = [[None] * len(c.seeds) for c in configs]
    try:
        if meanwhile is not None:
            meanwhile()
        for w, proc in procs:
            data = proc.stdout.read()
            if proc.wait() != 0:
                raise RuntimeError(
                    f"a CartPole training process ({w + 1} of {workers}) failed with exit code "
                    f"{proc.returncode}; its error is printed above"
                )
            for c_index, result in zip(where[w], pickle.loads(data), strict=True):
                seeds_of[c_index][w::workers] = result.seeds
            if bar is not None:
                bar.update(1)
    finally:
        for _, proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    return [CartPoleResult(c, seeds) for c, seeds in zip(configs, seeds_of, strict=True)]


def _evaluated(config: CartPoleConfig, trained: list[TrainResult]) -> CartPoleResult:
    """The trained agents of ``config`` with their greedy evaluation and solve statistics."""
    if config.eval_episodes:
        disc = config.discretizer()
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


def sensitivity_configs(
    base: CartPoleConfig,
    bins_options: Sequence[tuple[int, int, int, int]],
    alpha_options: Sequence[Schedule],
    seeds: Sequence[int] = tuple(range(20)),
    n_episodes: int = 300,
) -> list[list[CartPoleConfig]]:
    """The cells of the sensitivity grid, ``[row][col]``: ``base`` with bins and alpha replaced.

    Each cell trains with ``stop_when_solved=True`` and a budget of ``n_episodes`` episodes
    per seed, without evaluation; bounds, gamma, epsilon, q_init and mirror are those of
    ``base``. Column ``j`` trains the seeds ``seeds + j * COLUMN_SEED_STRIDE``, so that no two
    cells of a row train the same seed (a seed names an agent's random streams).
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
    # Integers (a cell's seeds are computed from them); their range and uniqueness, and the
    # budget, are checked by each cell's CartPoleConfig, with the same messages.
    seeds = as_int_sequence(seeds, "seeds")
    return [
        [
            CartPoleConfig(
                **{
                    **_fields(base),
                    "bins": bins,
                    "alpha": alpha,
                    "seeds": tuple(j * COLUMN_SEED_STRIDE + k for k in seeds),
                    "n_episodes": n_episodes,
                    "stop_when_solved": True,
                    "eval_episodes": 0,
                    "name": f"{base.name} bins={bins} alpha={j}",
                }
            )
            for j, alpha in enumerate(alpha_options)
        ]
        for bins in bins_options
    ]


def sensitivity_summary(
    cells: list[list[CartPoleConfig]], trained: list[list[Sequence[Any]]]
) -> dict[str, Any]:
    """Plain data for results.json from the trained cells (see :func:`sensitivity`).

    ``trained[row][col]`` holds the cell's agents, anything with the training ``frames`` of
    each (:class:`TrainResult` or :class:`SeedResult`).
    """
    first = cells[0][0]
    seeds = list(first.seeds)  # column 0 trains the grid's seeds themselves
    median: list[list[float | None]] = []
    solved: list[list[int]] = []
    per_seed: list[list[list[int | None]]] = []
    used: list[list[int]] = []
    for row in trained:
        median.append([]), solved.append([]), per_seed.append([]), used.append([])
        for cell in row:
            eps = [episodes_to_solve(t.frames) for t in cell]
            median[-1].append(solve_quantile(eps, 0.5))
            solved[-1].append(sum(e is not None for e in eps))
            per_seed[-1].append(eps)
            used[-1].append(int(sum(int(t.frames.sum()) for t in cell)))
    return {
        "bins": [list(r[0].bins) for r in cells],
        "alpha": [c.alpha.to_dict() for c in cells[0]],
        "alpha_formula": [c.alpha.describe() for c in cells[0]],
        "seeds": seeds,
        "column_seed_stride": COLUMN_SEED_STRIDE,
        "n_episodes": first.n_episodes,
        "median_episodes": median,
        "n_solved": solved,
        "episodes_to_solve": per_seed,
        "training_steps": used,
    }


def sensitivity(
    base: CartPoleConfig,
    bins_options: Sequence[tuple[int, int, int, int]],
    alpha_options: Sequence[Schedule],
    seeds: Sequence[int] = tuple(range(20)),
    n_episodes: int = 300,
    progress: bool = True,
) -> dict[str, Any]:
    """Episodes-to-solve over a grid of bin counts (rows) and step-size schedules (columns).

    The cells are :func:`sensitivity_configs`, all trained as one batch.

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
    cells = sensitivity_configs(base, bins_options, alpha_options, seeds, n_episodes)
    progress = as_bool(progress, "progress")
    flat = [c for row in cells for c in row]
    with progress_bar(
        total=sum(len(c.seeds) * c.n_episodes for c in flat),
        desc="sensitivity",
        enabled=progress,
        leave=False,
    ) as bar:
        out = train_many(flat, progress=bar)
    return sensitivity_summary(cells, _rows(cells, out))


def _rows(cells: list[list[Any]], flat: list[Any]) -> list[list[Any]]:
    """``flat`` (one entry per cell, row by row) in the shape of ``cells``."""
    it = iter(flat)
    return [[next(it) for _ in row] for row in cells]


__all__ = [
    "MAX_SLOTS",
    "evaluate_batched",
    "initial_states",
    "run_batched",
    "run_many",
    "sensitivity",
    "sensitivity_configs",
    "sensitivity_summary",
    "train_batched",
    "train_many",
]
