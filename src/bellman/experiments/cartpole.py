"""Q7(ii): tabular Q-learning on gymnasium's real ``CartPole-v1``, trained and evaluated.

One training run (:func:`train`) for one seed reads top to bottom: make the environment,
seed it and the agent, then episodes of epsilon-greedy steps, each followed by the
Q-learning update of equation (3). CartPole-v1 cuts episodes at 500 frames; that cut is a
*truncation*, so the target bootstraps through it, and only a *termination* (the pole past
12 degrees or the cart past 2.4) stops the bootstrap. :func:`evaluate` runs the greedy policy
(epsilon = 0, no learning) on evaluation seeds disjoint from the training seeds, and
:func:`run` does both for every seed of a :class:`CartPoleConfig`.

Seeding: training seed ``k`` seeds the environment once, ``env.reset(seed=k)`` on the first
episode (later episodes continue the environment's own generator), and the agent's
generator ``numpy.random.default_rng([k, AGENT_STREAM])``, an independent stream. Evaluation
episode ``j`` starts from ``env.reset(seed=eval_seed_base + j)``; the config refuses training
seeds at or above ``eval_seed_base``, so no evaluation episode starts from a training seed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np

from bellman.envs.cartpole import THETA_THRESHOLD, X_THRESHOLD, CartPoleDiscretizer
from bellman.experiments.progress import progress_bar
from bellman.learning.q_learning import greedy_actions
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


@dataclass(frozen=True)
class CartPoleConfig:
    """Everything a CartPole Q-learning study depends on (recorded in results.json)."""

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
    """Stop a seed's training at the episode where it meets the solved bar (saves compute)."""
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
            discretizer takes them, distinct seeds in ``[0, eval_seed_base)``, and a grid
            symmetric about 0 for ``mirror=True``.
        """
        put = partial(object.__setattr__, self)
        put("n_episodes", as_int(self.n_episodes, "n_episodes", minimum=1))
        put("eval_episodes", as_int(self.eval_episodes, "eval_episodes", minimum=0))
        put("eval_seed_base", as_int(self.eval_seed_base, "eval_seed_base", minimum=1))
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
            "max_episode_steps": int(gym.spec(ENV_ID).max_episode_steps),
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
        out: dict[str, Any] = {
            "n_seeds": len(eps),
            "n_solved": len(solved),
            "all_solved": len(solved) == len(eps),
        }
        everyone = out["all_solved"]
        out |= {
            "episodes_median": solve_quantile(eps, 0.5),
            "episodes_q1": solve_quantile(eps, 0.25),
            "episodes_q3": solve_quantile(eps, 0.75),
            "episodes_best": int(min(solved)) if solved else None,
            "episodes_worst": int(max(solved)) if everyone else None,
            "episodes_mean": float(np.mean(solved)) if everyone else None,
            "steps_median": solve_quantile(steps, 0.5),
            "steps_worst": int(max(steps)) if everyone else None,
            "steps_mean": float(np.mean(steps)) if everyone else None,
        }
        out["total_training_steps"] = int(sum(int(s.frames.sum()) for s in self.seeds))
        if self.config.eval_episodes:
            ev = np.asarray([s.eval_frames for s in self.seeds])
            out |= {
                "eval_min": int(ev.min()),
                "eval_mean": float(ev.mean()),
                "eval_min_per_seed": ev.min(axis=1).tolist(),
                "eval_mean_per_seed": ev.mean(axis=1).tolist(),
                "eval_all_at_least_200": bool(ev.min() >= ASSIGNMENT_FRAMES),
                "eval_all_500": bool(ev.min() >= 500),
                "eval_seeds_all_500": int((ev.min(axis=1) >= 500).sum()),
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


class _SolvedWindow:
    """The stopping rule of ``stop_when_solved``, one episode at a time.

    ``add(f)`` records an episode's frames and says whether the last ``SOLVED_WINDOW``
    episodes now meet ``SOLVED_THRESHOLD``, i.e. whether :func:`episodes_to_solve` of the
    frames so far equals their count (a running integer sum, exact, instead of a
    convolution per episode). Both drivers stop by it.
    """

    __slots__ = ("frames", "total", "window", "bar")

    def __init__(self) -> None:
        self.frames: list[int] = []
        self.total = 0
        self.window = SOLVED_WINDOW
        self.bar = SOLVED_THRESHOLD * SOLVED_WINDOW

    def add(self, f: int) -> bool:
        frames = self.frames
        frames.append(f)
        self.total += f
        if len(frames) > self.window:
            self.total -= frames[-self.window - 1]
        return self.solved

    @property
    def solved(self) -> bool:
        """Whether the last ``SOLVED_WINDOW`` episodes recorded meet ``SOLVED_THRESHOLD``."""
        return len(self.frames) >= self.window and self.total >= self.bar


def _make_env() -> gym.Env:
    return gym.make(ENV_ID)


def agent_rng(seed: int) -> np.random.Generator:
    """The exploration generator of a training seed: ``default_rng([seed, AGENT_STREAM])``."""
    return np.random.default_rng([int(seed), AGENT_STREAM])


def schedule_table(schedule: Schedule, n_episodes: int) -> np.ndarray:
    """``schedule(t)`` for ``t = 0 .. n_episodes - 1``, computed once for a whole run.

    Both drivers look their step sizes and exploration rates up in this table, so they use the
    very same floats.
    """
    return np.asarray(schedule(np.arange(n_episodes)), dtype=float).reshape(n_episodes)


#: Steps of exploration uniforms drawn from an agent's generator at a time (the stream is the
#: same as drawing ``A + 2`` per step: numpy fills the block in order).
UNIFORM_BLOCK = 256


# --- the scalar transcriptions of the core rules -----------------------------------------------
# The single-environment driver works on one agent; numpy's per-call overhead on 0-d arrays would
# cost more than the arithmetic. These two functions restate, in plain Python floats on a table
# held as nested lists, the rules of the learning core (bellman.learning.q_learning's
# _epsilon_greedy_kernel and _q_update_kernel), operation for operation, so they give the same
# bits; tests/test_q7_cartpole.py checks them against the core on random inputs with ties. They
# are a reference for this driver only, not a second public implementation.


def _scalar_epsilon_greedy(row: list[float], epsilon: float, u: list[float]) -> int:
    """The core epsilon-greedy rule for one agent (``u`` = its ``A + 2`` uniforms)."""
    if u[0] < epsilon:
        return int(u[1] * len(row))
    greedy, best, best_key = 0, row[0], u[2]
    for k in range(1, len(row)):
        v, key = row[k], u[2 + k]
        if v > best or (v == best and key > best_key):
            greedy, best, best_key = k, v, key
    return greedy


def _scalar_q_update(
    table: list[list[float]],
    s: int,
    a: int,
    reward: float,
    s2: int,
    *,
    discount: float,
    alpha: float,
) -> None:
    """The core update for one agent, in place.

    ``Q[s][a] += alpha (R + discount max Q[s2] - Q[s][a])``.
    """
    row = table[s2]
    best = row[0]
    for v in row[1:]:
        if v > best:
            best = v
    q_sa = table[s][a]
    target = reward + discount * best
    table[s][a] = q_sa + alpha * (target - q_sa)


def train(config: CartPoleConfig, seed: int, progress: Any = None) -> TrainResult:
    """Train one agent with Q-learning on CartPole-v1 for ``config.n_episodes`` episodes.

    Parameters
    ----------
    config
        The study's configuration.
    seed
        Training seed (environment and agent, see the module docstring): an integer in
        ``[0, config.eval_seed_base)``.
    progress
        Optional tqdm bar, advanced by one per episode.

    Raises
    ------
    ValueError
        If ``config`` is not a :class:`CartPoleConfig` or ``seed`` is not such an integer.
    """
    config = _check_config(config)
    seed = as_int(seed, "seed", minimum=0, maximum=config.eval_seed_base - 1)
    disc = config.discretizer()
    env = _make_env()
    rng = agent_rng(seed)
    n_actions = int(env.action_space.n)
    table = np.full((disc.n_states, n_actions), float(config.q_init)).tolist()
    gamma = float(config.gamma)
    mirror = disc.mirror_table().tolist() if config.mirror else None
    alpha_of = schedule_table(config.alpha, config.n_episodes).tolist()
    eps_of = schedule_table(config.epsilon, config.n_episodes).tolist()
    uniforms: list[list[float]] = []
    record = _SolvedWindow()
    frames = record.frames
    for episode in range(config.n_episodes):
        alpha, epsilon = alpha_of[episode], eps_of[episode]
        obs, _ = env.reset(seed=seed if episode == 0 else None)
        state = disc(obs)
        steps = 0
        while True:
            if not uniforms:
                uniforms = rng.random((UNIFORM_BLOCK, n_actions + 2)).tolist()[::-1]
            action = _scalar_epsilon_greedy(table[state], epsilon, uniforms.pop())
            obs, reward, terminated, truncated, _ = env.step(action)
            next_state = disc(obs)
            # Bootstrap unless the pole fell or the cart left: truncation at 500 is not an end.
            discount = 0.0 if terminated else gamma
            _scalar_q_update(
                table, state, action, reward, next_state, discount=discount, alpha=alpha
            )
            if mirror is not None:  # the reflected transition, equally valid (odd dynamics)
                _scalar_q_update(
                    table,
                    mirror[state],
                    n_actions - 1 - action,
                    reward,
                    mirror[next_state],
                    discount=discount,
                    alpha=alpha,
                )
            steps += 1
            state = next_state
            if terminated or truncated:
                break
        solved = record.add(steps)
        if progress is not None:
            progress.update(1)
        if config.stop_when_solved and solved:
            break
    env.close()
    return TrainResult(seed, np.asarray(table, dtype=float), np.asarray(frames, dtype=np.int64))


def _check_tables(q: Any, discretizer: CartPoleDiscretizer, batch: bool) -> np.ndarray:
    """Finite float Q-tables ``(S, 2)`` (``(N, S, 2)`` if ``batch``) for ``discretizer``."""
    shape = ("N, " if batch else "") + f"{discretizer.n_states}, 2"
    want = (discretizer.n_states, 2)
    if (
        not isinstance(q, np.ndarray)
        or q.dtype.kind != "f"
        or q.ndim != (3 if batch else 2)
        or q.shape[-2:] != want
    ):
        raise fail("q", f"a float array of shape ({shape})", q)
    if not np.isfinite(q).all():
        raise ValueError("q must contain only finite numbers, got NaN or infinity")
    return q


def evaluate(q: np.ndarray, discretizer: CartPoleDiscretizer, seeds: Sequence[int]) -> np.ndarray:
    """Frames of the greedy policy of ``q`` (epsilon = 0, no learning), one episode per seed.

    Ties go to the lowest action index, so evaluation uses no random numbers besides the
    environment's ``reset(seed=...)``. The table is fixed, so its greedy action per state is
    computed once (:func:`~bellman.learning.q_learning.greedy_actions`).

    Raises
    ------
    ValueError
        If ``discretizer`` is not a :class:`CartPoleDiscretizer`, ``q`` not a finite float
        ``(S, 2)`` table for it, or ``seeds`` not a sequence of non-negative integers.
    """
    if not isinstance(discretizer, CartPoleDiscretizer):
        raise fail("discretizer", "a CartPoleDiscretizer", discretizer)
    q = _check_tables(q, discretizer, batch=False)
    seeds = as_int_sequence(seeds, "seeds", minimum=0, nonempty=False)
    policy = np.asarray(greedy_actions(q)).reshape(-1).tolist()
    env = _make_env()
    out = []
    for s in seeds:
        obs, _ = env.reset(seed=s)
        steps = 0
        while True:
            obs, _, terminated, truncated, _ = env.step(policy[discretizer(obs)])
            steps += 1
            if terminated or truncated:
                break
        out.append(steps)
    env.close()
    return np.asarray(out, dtype=np.int64)


def _check_config(config: Any) -> CartPoleConfig:
    if not isinstance(config, CartPoleConfig):
        raise fail("config", "a CartPoleConfig", config)
    return config


def run(config: CartPoleConfig, progress: bool = True) -> CartPoleResult:
    """Train and evaluate one agent per seed of ``config`` (``progress``: show a tqdm bar)."""
    config = _check_config(config)
    progress = as_bool(progress, "progress")
    disc = config.discretizer()
    results = []
    with progress_bar(
        total=len(config.seeds) * config.n_episodes,
        desc=f"CartPole {config.name}",
        enabled=progress,
        leave=False,
    ) as bar:
        for seed in config.seeds:
            tr = train(config, seed, progress=bar)
            ev = (
                evaluate(tr.q, disc, config.eval_seeds())
                if config.eval_episodes
                else (np.zeros(0, dtype=np.int64))
            )
            k = episodes_to_solve(tr.frames)
            steps = int(tr.frames[:k].sum()) if k is not None else None
            results.append(SeedResult(tr.seed, tr.q, tr.frames, ev, k, steps))
    return CartPoleResult(config, results)


def peer_config(**overrides: Any) -> CartPoleConfig:
    """A small log-decayed setup binning theta and theta_dot only (used by the driver's tests).

    1 x 1 x 6 x 12 equal bins over +-24 degrees of angle and +-50 degrees/s of angular
    velocity; alpha and epsilon both ``max(0.01, min(1, 1 - log10((t + 1) / 25)))`` per
    episode; gamma = 1; Q starting at 0. It is *not* a re-implementation of a published
    setup: those are :func:`bellman.experiments.cartpole_study.chan_config` and
    :func:`~bellman.experiments.cartpole_study.mutsch_config`, which bucket by rounding.
    """
    base: dict[str, Any] = dict(
        bins=(1, 1, 6, 12),
        low=(-2.4, -3.0, -0.418879, -math.radians(50)),
        high=(2.4, 3.0, 0.418879, math.radians(50)),
        gamma=1.0,
        alpha=LogarithmicDecay(minimum=0.01, ratio=25),
        epsilon=LogarithmicDecay(minimum=0.01, ratio=25),
        q_init=0.0,
        name="peer",
    )
    base.update(overrides)
    return CartPoleConfig(**base)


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


def _fields(config: CartPoleConfig) -> dict[str, Any]:
    return {f: getattr(config, f) for f in config.__dataclass_fields__}


__all__ = [
    "ASSIGNMENT_FRAMES",
    "CartPoleConfig",
    "CartPoleResult",
    "Constant",
    "SOLVED_THRESHOLD",
    "SOLVED_WINDOW",
    "SeedResult",
    "TrainResult",
    "episodes_to_solve",
    "evaluate",
    "ours_config",
    "peer_config",
    "run",
    "solve_quantile",
    "train",
]
