"""The grading key: every answer a submission is compared with, computed here from the model.

Nothing is read from build/results.json or pasted in: the gridworld's values come from exact
policy evaluation (a linear solve), ``v*`` and ``q*`` from policy iteration (exact evaluation
and greedy improvement, an independent route from the value iteration students run), the
chain's ``q*`` likewise, and the random-walk RMS curves from the extra credit's own study on
our recorded seeds, with the spread of each point over the runs so that a student's curve,
drawn from other random episodes, is judged by a statistical tolerance.

Everything a mistake-finder needs at another discount is computed on demand and cached
(:func:`grid_values`, :func:`optimal`, :func:`chain_q_star`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from bellman.envs.chain import chain_mdp
from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.experiments import random_walk as rw
from bellman.learning.td import n_step_td_batch, offline_lambda_return_batch
from bellman.mdp import policy_from_probabilities, uniform_policy
from bellman.planning import greedy_mask, policy_evaluation, policy_iteration, q_from_v

#: The assignment's discount (it leaves it open; the textbook's 0.9 is the project's).
GAMMA = 0.9
READINGS = ("in", "enter")
#: What each reading means, in the feedback's words.
READING_NAMES = {
    "in": "'in' reading (any action taken in A or B jumps)",
    "enter": "'enter' reading (a move into A or B jumps)",
}
#: The two fixed policies of Q3.
UP_PROBABILITIES = {"north": 0.7, "south": 0.1, "east": 0.1, "west": 0.1}
#: Discounts tried when an answer fits no key at 0.9 (then refined around the best).
GAMMA_GRID: tuple[float, ...] = tuple(np.round(np.arange(0.5, 0.995, 0.01), 2)) + (0.995, 0.999)


@cache
def grid_values(reading: str, policy: str, gamma: float = GAMMA) -> np.ndarray:
    """``(5, 5)`` values of the ``"uniform"`` or ``"up"`` policy, ``(I - gamma P_pi) v = r_pi``."""
    if policy not in ("uniform", "up"):
        raise ValueError(f"policy must be 'uniform' or 'up', got {policy!r}")
    world = Gridworld(interpretation=reading)
    mdp = world.to_mdp(float(gamma))
    pi = (
        uniform_policy(mdp)
        if policy == "uniform"
        else policy_from_probabilities(mdp, UP_PROBABILITIES)
    )
    return _frozen(world.grid(policy_evaluation(mdp, pi)))


@dataclass(frozen=True)
class Optimal:
    """``v*`` ``(5, 5)``, ``q*`` ``(25, 4)`` and the optimal action names per cell (ties kept)."""

    v: np.ndarray
    q: np.ndarray
    actions: tuple[tuple[frozenset[str], ...], ...]


@cache
def optimal(reading: str, gamma: float = GAMMA) -> Optimal:
    """The gridworld solved by policy iteration; ``q* = r + gamma P v*``, ties kept."""
    world = Gridworld(interpretation=reading)
    mdp = world.to_mdp(float(gamma))
    v = policy_iteration(mdp).values
    q = q_from_v(mdp, v)
    mask = greedy_mask(q).reshape(world.size, world.size, len(ACTIONS))
    actions = tuple(
        tuple(frozenset(ACTIONS[a] for a in range(len(ACTIONS)) if mask[r, c, a]) for c in range(5))
        for r in range(5)
    )
    return Optimal(_frozen(world.grid(v)), _frozen(q), actions)


@cache
def value_iteration_iterates(reading: str, sweeps: int = 400) -> np.ndarray:
    """``(sweeps + 1, 5, 5)``: ``V_0 = 0, V_1 = T* V_0, ...`` of Algorithm 1 at gamma 0.9.

    Written out here (one Bellman optimality sweep per step, on the model) so that an answer
    stopped too early can be matched to the sweep it stopped at.
    """
    world = Gridworld(interpretation=reading)
    mdp = world.to_mdp(GAMMA)
    out = [np.zeros(world.n_states)]
    for _ in range(sweeps):
        out.append(q_from_v(mdp, out[-1]).max(axis=1))
    return _frozen(np.asarray(out).reshape(-1, world.size, world.size))


@cache
def chain_q_star(gamma: float = GAMMA) -> np.ndarray:
    """``(5, 2)`` q* of the part-7 chain (left, right) by policy iteration on its model."""
    mdp = chain_mdp(5, 1.0, 10.0, float(gamma))
    v = policy_iteration(mdp).values
    return _frozen(q_from_v(mdp, v)[:5])


@dataclass(frozen=True)
class RMSKey:
    """One random-walk RMS study on our seeds: means and per-run spread, ``[param, alpha]``."""

    params: tuple[str, ...]
    """The JSON keys of n (or lambda), as the answer key writes them."""
    alphas: tuple[str, ...]
    mean: np.ndarray
    std: np.ndarray
    """Standard deviation over the runs of one run's (episode-averaged) RMS error."""
    n_runs: int


def per_run_rms(config: rw.RandomWalkConfig, batches: list, learner, params: tuple) -> np.ndarray:
    """Each run's RMS error, ``(n_runs, len(params), len(alphas))``.

    :func:`bellman.experiments.random_walk.rms_totals` per episode, the runs kept apart (the
    study's :func:`~bellman.experiments.random_walk.rms_study` is their mean; a test checks it).
    """
    return rw.rms_totals(config, batches, learner, params).transpose(1, 0, 2) / len(batches)


@cache
def random_walk_rms() -> dict[str, RMSKey]:
    """``{"n_step_rms": ..., "lambda_return_rms": ...}`` from the extra credit's default study."""
    config = rw.RandomWalkConfig()
    batches = rw.episode_batches(config)
    out = {}
    for name, learner, params in (
        ("n_step_rms", n_step_td_batch, config.ns),
        ("lambda_return_rms", offline_lambda_return_batch, config.lambdas),
    ):
        runs = per_run_rms(config, batches, learner, params)
        out[name] = RMSKey(
            params=tuple(rw.key(p) for p in params),
            alphas=tuple(rw.key(a) for a in config.alphas),
            mean=_frozen(runs.mean(axis=0)),
            std=_frozen(runs.std(axis=0, ddof=1)),
            n_runs=config.n_runs,
        )
    return out


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a
