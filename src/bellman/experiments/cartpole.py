"""Q7(ii): tabular Q-learning on CartPole-v1, trained by a compiled loop, judged by gymnasium.

One seed's training (:func:`train`) is one call of the compiled loop :func:`train_episodes`:
episodes of epsilon-greedy steps on the transcription of CartPole-v1's dynamics
(:mod:`bellman.envs.cartpole`, checked bit for bit against gymnasium), each step followed by
the Q-learning update of equation (3) (:func:`~bellman.learning.q_learning.td_update`, the
rule the chain's agent uses too). CartPole-v1 cuts episodes at 500 frames; that cut is a
*truncation*, so the target bootstraps through it, and only a *termination* (the pole past
12 degrees or the cart past 2.4) stops the bootstrap. Each trained agent's greedy policy is
evaluated on gymnasium's own CartPole-v1 (:mod:`bellman.experiments.cartpole_evaluation`);
:func:`run` does both for every seed of a :class:`CartPoleConfig`, its seeds dealt out to
worker processes (:mod:`bellman.experiments.cartpole_workers`).

Seeding: training seed ``k`` starts its episodes where ``gymnasium.make("CartPole-v1")``
would after ``reset(seed=k)`` and later plain resets (:func:`~bellman.envs.cartpole.
reset_states`), and explores with its own stream, numpy's SFC64 seeded with
``[k, AGENT_STREAM]`` (:func:`agent_stream`). A seed's result therefore depends on nothing
but its seed and its config, whatever other seeds run beside it or in which process.
Evaluation episode ``j`` starts from ``reset(seed=eval_seed_base + j)``; the config refuses
training seeds at or above ``eval_seed_base``, so no evaluation episode starts from a
training seed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from functools import partial
from typing import Any

import numpy as np

from bellman.compiled import njit, sfc64_random, sfc64_state, sfc64_stream
from bellman.envs.cartpole import (
    MAX_EPISODE_STEPS,
    THETA_THRESHOLD,
    X_THRESHOLD,
    CartPoleDiscretizer,
    reset_states,
    state_index,
    step,
)
from bellman.learning.q_learning import epsilon_greedy_action, td_update
from bellman.learning.schedules import Constant, LogarithmicDecay, Schedule
from bellman.validation import (
    as_array,
    as_bool,
    as_float,
    as_int,
    as_int_sequence,
    as_probability,
    fail,
)

ENV_ID = "CartPole-v1"
#: Second word of the agent's seed, so the agent's and the environment's streams differ.
AGENT_STREAM = 7_4771
#: CartPole-v1's "solved" bar (its reward threshold) and the window it is averaged over.
SOLVED_THRESHOLD = 475.0
SOLVED_WINDOW = 100
#: The assignment's bar for the greedy policy.
ASSIGNMENT_FRAMES = 200
#: The largest seed numpy's and gymnasium's seeding treat as one 32-bit word.
MAX_SEED = 2**32 - 1


@dataclass(frozen=True)
class CartPoleConfig:
    """Everything a CartPole Q-learning run depends on (recorded in results.json)."""

    bins: tuple[int, int, int, int] = (1, 1, 6, 12)
    """Bins of (x, x_dot, theta, theta_dot); 1 leaves a variable out of the state."""
    low: tuple[float, float, float, float] = (-2.4, -3.0, -0.418879, -math.radians(50))
    """Lower ends of the binned intervals (values below fall in the first bin)."""
    high: tuple[float, float, float, float] = (2.4, 3.0, 0.418879, math.radians(50))
    """Upper ends of the binned intervals (values above fall in the last bin)."""
    gamma: float = 1.0
    """Discount factor of the Q-learning target."""
    alpha: Schedule = field(default_factory=lambda: LogarithmicDecay(minimum=0.1, ratio=25))
    """Step size per training episode (``alpha(t)``, t = 0-based episode index)."""
    epsilon: Schedule = field(default_factory=lambda: LogarithmicDecay(minimum=0.1, ratio=25))
    """Exploration rate per training episode."""
    q_init: float = 0.0
    """Initial value of every entry of the Q-table (the assignment's 0)."""
    mirror: bool = False
    """Also apply each update to the mirrored transition (-s, other action, r, -s')."""
    n_episodes: int = 500
    """Training episodes per seed (the most, if ``stop_when_solved``)."""
    stop_when_solved: bool = False
    """Stop a seed's training at the episode where it meets the solved bar."""
    seeds: tuple[int, ...] = tuple(range(20))
    """Training seeds; each gives one independent agent."""
    eval_episodes: int = 100
    """Greedy evaluation episodes per trained agent (0 to skip evaluation)."""
    eval_seed_base: int = 1_000_000
    """Evaluation episode j uses ``reset(seed=eval_seed_base + j)``; training seeds lie below."""
    name: str = "config"
    """Label of this configuration in tables and figures."""

    def __post_init__(self) -> None:
        """Check every field (naming it) and store it in its canonical type.

        Raises
        ------
        ValueError
            On a bad field: ints (Python or numpy, never bool or float) for the counts and
            seeds, numbers in [0, 1] for gamma, a finite number for q_init, True/False for the
            flags, Schedule objects for alpha and epsilon, bins and bounds as the
            discretizer takes them, distinct seeds in ``[0, eval_seed_base)``, evaluation
            seeds up to ``2**32 - 1``, and a grid symmetric about 0 for ``mirror=True``.
        """
        put = partial(object.__setattr__, self)
        put("n_episodes", as_int(self.n_episodes, "n_episodes", minimum=1))
        put("eval_episodes", as_int(self.eval_episodes, "eval_episodes", minimum=0))
        put("eval_seed_base", as_int(self.eval_seed_base, "eval_seed_base", minimum=1))
        last_eval = self.eval_seed_base + max(self.eval_episodes, 1) - 1
        if last_eval > MAX_SEED:
            raise ValueError(
                f"eval_seed_base must leave every evaluation seed at most 2**32 - 1 = {MAX_SEED}"
                f", got eval_seed_base = {self.eval_seed_base} with {self.eval_episodes} "
                f"evaluation episodes (last seed {last_eval})"
            )
        put("gamma", as_probability(self.gamma, "gamma"))
        for name in ("alpha", "epsilon"):
            if not isinstance(getattr(self, name), Schedule):
                raise fail(name, "a Schedule (bellman.learning.schedules)", getattr(self, name))
        put("q_init", as_float(self.q_init, "q_init"))
        put("mirror", as_bool(self.mirror, "mirror"))
        put("stop_when_solved", as_bool(self.stop_when_solved, "stop_when_solved"))
        if not isinstance(self.name, str):
            raise fail("name", "a string", self.name)
        seeds = as_int_sequence(self.seeds, "seeds", minimum=0, unique=True)
        bad = [s for s in seeds if s >= self.eval_seed_base]
        if bad:
            raise ValueError(
                f"seeds must lie in [0, eval_seed_base = {self.eval_seed_base}) so that "
                f"evaluation seeds are never used in training, got {bad[:5]}"
            )
        put("seeds", seeds)
        disc = CartPoleDiscretizer(self.bins, self.low, self.high)  # checks bins and bounds
        put("bins", disc.bins)
        put("low", disc.low)
        put("high", disc.high)
        if self.mirror and not disc.is_symmetric:
            raise ValueError(
                "mirror=True needs bounds centred on 0 for every binned variable, "
                f"got low={self.low}, high={self.high}"
            )

    def replace(self, **changes: Any) -> CartPoleConfig:
        """A copy with ``changes`` applied (checked as a new config)."""
        return CartPoleConfig(
            **{**{f.name: getattr(self, f.name) for f in fields(self)}, **changes}
        )

    def discretizer(self) -> CartPoleDiscretizer:
        """The observation discretizer of this configuration."""
        return CartPoleDiscretizer(self.bins, self.low, self.high)

    def eval_seeds(self) -> list[int]:
        """The evaluation episodes' reset seeds (the same for every trained agent)."""
        return [self.eval_seed_base + j for j in range(self.eval_episodes)]

    def to_dict(self) -> dict[str, Any]:
        """The hyperparameters as plain data, for results.json."""
        return {
            "name": self.name,
            "env_id": ENV_ID,
            "discretizer": self.discretizer().to_dict(),
            "gamma": float(self.gamma),
            "alpha": self.alpha.to_dict(),
            "alpha_formula": self.alpha.describe(),
            "epsilon": self.epsilon.to_dict(),
            "epsilon_formula": self.epsilon.describe(),
            "q_init": float(self.q_init),
            "mirror": self.mirror,
            "n_episodes": self.n_episodes,
            "stop_when_solved": self.stop_when_solved,
            "seeds": list(self.seeds),
            "eval_episodes": self.eval_episodes,
            "eval_seed_base": self.eval_seed_base,
            "eval_seeds": [self.eval_seed_base, self.eval_seed_base + self.eval_episodes - 1],
            "solved_threshold": SOLVED_THRESHOLD,
            "solved_window": SOLVED_WINDOW,
            "assignment_frames": ASSIGNMENT_FRAMES,
            "max_episode_steps": MAX_EPISODE_STEPS,
            "theta_threshold_degrees": math.degrees(THETA_THRESHOLD),
            "x_threshold": X_THRESHOLD,
        }


@dataclass(frozen=True)
class TrainResult:
    """One seed's training: the learned table and the frames of every episode."""

    seed: int
    q: np.ndarray
    frames: np.ndarray
    """``frames[k]`` = frames (environment steps) of training episode k + 1."""


@dataclass(frozen=True)
class SeedResult:
    """One seed's training and greedy evaluation."""

    seed: int
    q: np.ndarray
    frames: np.ndarray
    eval_frames: np.ndarray
    episodes_to_solve: int | None
    env_steps_to_solve: int | None


@dataclass(frozen=True)
class CartPoleResult:
    """A configuration run over all its seeds."""

    config: CartPoleConfig
    seeds: list[SeedResult]

    @property
    def episodes_to_solve(self) -> list[int | None]:
        """Per seed, :func:`episodes_to_solve` of its training (None: not within budget)."""
        return [s.episodes_to_solve for s in self.seeds]

    @property
    def env_steps_to_solve(self) -> list[int | None]:
        """Per seed, environment steps up to and including the solving episode."""
        return [s.env_steps_to_solve for s in self.seeds]

    def summary(self) -> dict[str, Any]:
        """Median, quartiles and worst of episodes- and steps-to-solve, evaluation minima.

        A seed that does not solve within its budget counts as solving after infinitely many
        episodes, so the median and quartiles stay defined while at least that share of seeds
        solves (a statistic that would be infinite is ``None``: "more than the budget"); the
        worst seed and the means are ``None`` unless every seed solves.
        """
        eps = self.episodes_to_solve
        steps = self.env_steps_to_solve
        solved = [e for e in eps if e is not None]
        everyone = len(solved) == len(eps)
        out: dict[str, Any] = {
            "n_seeds": len(eps),
            "n_solved": len(solved),
            "all_solved": everyone,
            "episodes_median": solve_quantile(eps, 0.5),
            "episodes_q1": solve_quantile(eps, 0.25),
            "episodes_q3": solve_quantile(eps, 0.75),
            "episodes_best": int(min(solved)) if solved else None,
            "episodes_worst": int(max(solved)) if everyone else None,
            "episodes_mean": float(np.mean(solved)) if everyone else None,
            "steps_median": solve_quantile(steps, 0.5),
            "steps_worst": int(max(steps)) if everyone else None,
            "steps_mean": float(np.mean(steps)) if everyone else None,
            "total_training_steps": int(sum(int(s.frames.sum()) for s in self.seeds)),
        }
        if self.config.eval_episodes:
            ev = np.asarray([s.eval_frames for s in self.seeds])
            out |= {
                "eval_min": int(ev.min()),
                "eval_mean": float(ev.mean()),
                "eval_min_per_seed": ev.min(axis=1).tolist(),
                "eval_mean_per_seed": ev.mean(axis=1).tolist(),
                "eval_all_at_least_200": bool(ev.min() >= ASSIGNMENT_FRAMES),
                "eval_all_500": bool(ev.min() >= MAX_EPISODE_STEPS),
                "eval_seeds_all_500": int((ev.min(axis=1) >= MAX_EPISODE_STEPS).sum()),
            }
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain data for results.json."""
        return {
            "hyperparameters": self.config.to_dict(),
            "seeds": list(self.config.seeds),
            "frames_per_episode": [s.frames.tolist() for s in self.seeds],
            "greedy_eval_frames": [s.eval_frames.tolist() for s in self.seeds],
            "episodes_to_solve": self.episodes_to_solve,
            "env_steps_to_solve": self.env_steps_to_solve,
            "summary": self.summary(),
        }


def solve_quantile(values: Sequence[int | None], q: float) -> float | None:
    """The ``q``-quantile of per-seed counts to solve, an unsolved seed (``None``) beyond all.

    numpy's default (linear) percentile of the solved counts with every unsolved seed counted
    as infinitely many; ``None`` ("more than the budget") when the interpolation touches an
    unsolved seed. The median of ``[100, 110, 130, None]`` is ``120.0``; of
    ``[100, None, None]`` it is ``None``.
    """
    q = as_probability(q, "q")
    if isinstance(values, str | bytes) or not isinstance(values, Sequence | np.ndarray):
        raise fail("values", "a sequence of counts (non-negative integers or None)", values)
    if len(values) == 0:
        raise fail("values", "a non-empty sequence of counts", values)
    counts = [
        None if v is None else as_int(v, f"values[{i}]", minimum=0) for i, v in enumerate(values)
    ]
    xs = sorted(math.inf if v is None else float(v) for v in counts)
    pos = q * (len(xs) - 1)
    lo, hi = math.floor(pos), math.ceil(pos)
    if not (math.isfinite(xs[lo]) and math.isfinite(xs[hi])):
        return None
    return float(xs[lo] + (xs[hi] - xs[lo]) * (pos - lo))


def episodes_to_solve(
    frames: Any, window: int | None = None, threshold: float | None = None
) -> int | None:
    """The first episode k (1-based) whose trailing window mean reaches the threshold.

    ``k`` is the smallest integer ``>= window`` with
    ``mean(frames[k - window], ..., frames[k - 1]) >= threshold``, i.e. the mean frames of
    episodes ``k - window + 1 .. k`` (1-based) is at least ``threshold``; ``None`` if no such k.
    ``window`` and ``threshold`` default to ``SOLVED_WINDOW`` and ``SOLVED_THRESHOLD``.

    Raises
    ------
    ValueError
        If ``frames`` is not a 1-d sequence of finite numbers, ``window`` not a positive
        integer or ``threshold`` not a finite number.
    """
    window = SOLVED_WINDOW if window is None else as_int(window, "window", minimum=1)
    threshold = SOLVED_THRESHOLD if threshold is None else as_float(threshold, "threshold")
    f = as_array(frames, "frames", ndim=1)
    if f.size < window:
        return None
    sums = np.convolve(f, np.ones(window), mode="valid")  # sums[i] = f[i:i+window].sum()
    hit = np.flatnonzero(sums >= threshold * window)
    return int(hit[0]) + window if hit.size else None


@njit
def train_episodes(
    q: np.ndarray,
    starts: np.ndarray,
    alphas: np.ndarray,
    epsilons: np.ndarray,
    gamma: float,
    mirror: np.ndarray,
    stop_when_solved: bool,
    cols: np.ndarray,
    edges: np.ndarray,
    strides: np.ndarray,
    stream: np.ndarray,
    frames: np.ndarray,
) -> int:
    """Q-learning on CartPole-v1 for one agent, compiled; returns the episodes trained.

    Episode ``t`` starts from ``starts[t]`` with step size ``alphas[t]`` and exploration rate
    ``epsilons[t]``. Each step draws ``A + 2`` uniforms from the SFC64 ``stream``, picks
    :func:`~bellman.learning.q_learning.epsilon_greedy_action` in ``S``, steps the
    transcribed dynamics, observes ``S'`` (:func:`~bellman.envs.cartpole.state_index`) and
    applies :func:`~bellman.learning.q_learning.td_update` with reward 1 and discount
    ``0`` after a termination, ``gamma`` otherwise (the 500-frame truncation bootstraps); with
    a non-empty ``mirror`` table (``mirror[s]``: the reflected state) also to the reflected
    transition ``(mirror[S], A - 1 - a, 1, mirror[S'])``. ``frames[t]`` receives the episode's
    frames. With ``stop_when_solved``, training stops after the first episode ``k`` whose
    last ``SOLVED_WINDOW`` episodes average at least ``SOLVED_THRESHOLD`` frames (exact
    integer sums). ``q`` and ``stream`` are updated in place.
    """
    n_actions = q.shape[1]
    u = np.empty(n_actions + 2)
    state = np.empty(4)
    window_sum = 0
    bar = SOLVED_THRESHOLD * SOLVED_WINDOW
    for episode in range(starts.shape[0]):
        state[:] = starts[episode]
        s = state_index(state, cols, edges, strides)
        alpha, epsilon = alphas[episode], epsilons[episode]
        n = 0
        while True:
            for k in range(n_actions + 2):
                u[k] = sfc64_random(stream)
            a = epsilon_greedy_action(q, s, epsilon, u)
            terminated = step(state, a)
            n += 1
            s2 = state_index(state, cols, edges, strides)
            discount = 0.0 if terminated else gamma
            td_update(q, s, a, 1.0, s2, discount, alpha)
            if mirror.shape[0] > 0:
                td_update(q, mirror[s], n_actions - 1 - a, 1.0, mirror[s2], discount, alpha)
            s = s2
            if terminated or n >= MAX_EPISODE_STEPS:
                break
        frames[episode] = n
        window_sum += n
        if episode >= SOLVED_WINDOW:
            window_sum -= frames[episode - SOLVED_WINDOW]
        if stop_when_solved and episode + 1 >= SOLVED_WINDOW and window_sum >= bar:
            return episode + 1
    return starts.shape[0]


def agent_stream(seed: int) -> np.random.Generator:
    """The exploration generator of a training seed: SFC64 seeded with ``[seed, AGENT_STREAM]``."""
    return sfc64_stream([int(seed), AGENT_STREAM])


def schedule_table(schedule: Schedule, n_episodes: int) -> np.ndarray:
    """``schedule(t)`` for ``t = 0 .. n_episodes - 1``, computed once for a whole run."""
    return np.asarray(schedule(np.arange(n_episodes)), dtype=float).reshape(n_episodes)


def _check_config(config: Any) -> CartPoleConfig:
    if not isinstance(config, CartPoleConfig):
        raise fail("config", "a CartPoleConfig", config)
    return config


def train(config: CartPoleConfig, seed: int) -> TrainResult:
    """Train one agent with Q-learning on CartPole-v1 (:func:`train_episodes`).

    Parameters
    ----------
    config
        The run's configuration.
    seed
        Training seed (environment and agent, see the module docstring): an integer in
        ``[0, config.eval_seed_base)``.

    Raises
    ------
    ValueError
        If ``config`` is not a :class:`CartPoleConfig` or ``seed`` is not such an integer.
    """
    config = _check_config(config)
    seed = as_int(seed, "seed", minimum=0, maximum=config.eval_seed_base - 1)
    disc = config.discretizer()
    q = np.full((disc.n_states, 2), float(config.q_init))
    frames = np.zeros(config.n_episodes, dtype=np.int64)
    mirror = disc.mirror_table() if config.mirror else np.zeros(0, dtype=np.int64)
    done = train_episodes(
        q,
        reset_states(seed, config.n_episodes),
        schedule_table(config.alpha, config.n_episodes),
        schedule_table(config.epsilon, config.n_episodes),
        float(config.gamma),
        mirror,
        config.stop_when_solved,
        *disc.plan,
        sfc64_state(agent_stream(seed)),
        frames,
    )
    return TrainResult(seed, q, frames[:done])


def run(config: CartPoleConfig, workers: int | None = None) -> CartPoleResult:
    """Train and evaluate one agent per seed of ``config``, on ``workers`` processes.

    The same bits for any ``workers`` (each seed is its own run); see
    :func:`bellman.experiments.cartpole_workers.run_many`.
    """
    from bellman.experiments.cartpole_workers import run_many

    return run_many([_check_config(config)], workers=workers)[0]


#: Our discount factor; the optimistic start is the largest possible return 1 / (1 - gamma).
OURS_GAMMA = 0.99


def ours_config(**overrides: Any) -> CartPoleConfig:
    """Our setup: coarse bins on x_dot, theta and theta_dot, optimistic Q0, mirrored updates.

    Bins 1 x 3 x 4 x 4 (x_dot in +-1 m/s, theta in +-12 degrees, theta_dot in +-1 rad/s, the
    ends open); gamma = 0.99; Q starts at ``1 / (1 - gamma)``, the return of never falling, so
    every untried action looks best until tried (exploration by optimism); epsilon = 0; a
    constant alpha = 0.5; every transition is also learned in its left-right mirror image
    (CartPole's dynamics are odd in the observation, so ``(-s, 1 - a, r, -s')`` is as real a
    transition as ``(s, a, r, s')``), which doubles the data of each step at no cost in
    environment steps.
    """
    base: dict[str, Any] = dict(
        bins=(1, 3, 4, 4),
        low=(-2.4, -1.0, -THETA_THRESHOLD, -1.0),
        high=(2.4, 1.0, THETA_THRESHOLD, 1.0),
        gamma=OURS_GAMMA,
        alpha=Constant(0.5),
        epsilon=Constant(0.0),
        q_init=1.0 / (1.0 - OURS_GAMMA),
        mirror=True,
        name="ours",
    )
    base.update(overrides)
    return CartPoleConfig(**base)


__all__ = [
    "ASSIGNMENT_FRAMES",
    "CartPoleConfig",
    "CartPoleResult",
    "SOLVED_THRESHOLD",
    "SOLVED_WINDOW",
    "SeedResult",
    "TrainResult",
    "agent_stream",
    "episodes_to_solve",
    "ours_config",
    "run",
    "schedule_table",
    "solve_quantile",
    "train",
    "train_episodes",
]
