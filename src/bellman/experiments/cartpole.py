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
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm

from bellman.envs.cartpole import THETA_THRESHOLD, X_THRESHOLD, CartPoleDiscretizer
from bellman.learning.q_learning import epsilon_greedy, greedy_actions, q_learning_update
from bellman.learning.schedules import Constant, LogarithmicDecay, Schedule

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
        for what in ("n_episodes",):
            v = getattr(self, what)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{what} must be a positive integer, got {v!r}")
        if (
            isinstance(self.eval_episodes, bool)
            or not isinstance(self.eval_episodes, int)
            or (self.eval_episodes < 0)
        ):
            raise ValueError(
                f"eval_episodes must be a non-negative integer, got {self.eval_episodes!r}"
            )
        if not 0.0 <= float(self.gamma) <= 1.0:
            raise ValueError(f"gamma must lie in [0, 1], got {self.gamma}")
        if not (isinstance(self.alpha, Schedule) and isinstance(self.epsilon, Schedule)):
            raise ValueError(
                "alpha and epsilon must be Schedule objects (bellman.learning."
                f"schedules), got {type(self.alpha).__name__} and "
                f"{type(self.epsilon).__name__}"
            )
        if not math.isfinite(float(self.q_init)):
            raise ValueError(f"q_init must be finite, got {self.q_init}")
        if not self.seeds or len(set(self.seeds)) != len(self.seeds):
            raise ValueError(
                f"seeds must be a non-empty sequence of distinct ints, got {self.seeds}"
            )
        bad = [s for s in self.seeds if not (0 <= int(s) < self.eval_seed_base)]
        if bad:
            raise ValueError(
                f"training seeds must lie in [0, eval_seed_base = "
                f"{self.eval_seed_base}) so that evaluation seeds are never used "
                f"in training, got {bad}"
            )
        disc = self.discretizer()  # validates bins and bounds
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
    xs = sorted(math.inf if v is None else float(v) for v in values)
    if not xs:
        raise ValueError("solve_quantile needs at least one value")
    pos = q * (len(xs) - 1)
    lo, hi = math.floor(pos), math.ceil(pos)
    if not (math.isfinite(xs[lo]) and math.isfinite(xs[hi])):
        return None
    return float(xs[lo] + (xs[hi] - xs[lo]) * (pos - lo))


def episodes_to_solve(
    frames: Any, window: int = SOLVED_WINDOW, threshold: float = SOLVED_THRESHOLD
) -> int | None:
    """The first episode k (1-based) whose trailing window mean reaches the threshold.

    ``k`` is the smallest integer ``>= window`` with
    ``mean(frames[k - window], ..., frames[k - 1]) >= threshold``, i.e. the mean frames of
    episodes ``k - window + 1 .. k`` (1-based) is at least ``threshold``; ``None`` if no such k.
    """
    f = np.asarray(frames, dtype=float)
    if f.ndim != 1:
        raise ValueError(f"frames must be 1-D, got shape {f.shape}")
    if f.size < window:
        return None
    sums = np.convolve(f, np.ones(window), mode="valid")  # sums[i] = f[i:i+window].sum()
    hit = np.flatnonzero(sums >= threshold * window)
    return int(hit[0]) + window if hit.size else None


def _make_env() -> gym.Env:
    return gym.make(ENV_ID)


def train(config: CartPoleConfig, seed: int, progress: Any = None) -> TrainResult:
    """Train one agent with Q-learning on CartPole-v1 for ``config.n_episodes`` episodes.

    Parameters
    ----------
    config
        The study's configuration.
    seed
        Training seed (environment and agent, see the module docstring).
    progress
        Optional tqdm bar, advanced by one per episode.
    """
    disc = config.discretizer()
    env = _make_env()
    rng = np.random.default_rng([int(seed), AGENT_STREAM])
    q = np.full((disc.n_states, int(env.action_space.n)), float(config.q_init))
    gamma = float(config.gamma)
    mirror = disc.mirror_table() if config.mirror else None
    n_actions = q.shape[1]
    frames: list[int] = []
    for episode in range(config.n_episodes):
        alpha, epsilon = config.alpha(episode), config.epsilon(episode)
        obs, _ = env.reset(seed=int(seed) if episode == 0 else None)
        state = disc(obs)
        steps = 0
        while True:
            action = epsilon_greedy(q[state], epsilon, rng)
            obs, reward, terminated, truncated, _ = env.step(action)
            next_state = disc(obs)
            # Bootstrap unless the pole fell or the cart left: truncation at 500 is not an end.
            q_learning_update(q, state, action, reward, next_state, terminated, alpha, gamma, out=q)
            if mirror is not None:  # the reflected transition, equally valid (odd dynamics)
                q_learning_update(
                    q,
                    int(mirror[state]),
                    n_actions - 1 - action,
                    reward,
                    int(mirror[next_state]),
                    terminated,
                    alpha,
                    gamma,
                    out=q,
                )
            steps += 1
            state = next_state
            if terminated or truncated:
                break
        frames.append(steps)
        if progress is not None:
            progress.update(1)
        if config.stop_when_solved and episodes_to_solve(frames[-SOLVED_WINDOW:]) is not None:
            break
    env.close()
    return TrainResult(int(seed), q, np.asarray(frames, dtype=np.int64))


def evaluate(q: np.ndarray, discretizer: CartPoleDiscretizer, seeds: list[int]) -> np.ndarray:
    """Frames of the greedy policy of ``q`` (epsilon = 0, no learning), one episode per seed.

    Ties go to the lowest action index, so evaluation uses no random numbers besides the
    environment's ``reset(seed=...)``.
    """
    env = _make_env()
    out = []
    for s in seeds:
        obs, _ = env.reset(seed=int(s))
        steps = 0
        while True:
            obs, _, terminated, truncated, _ = env.step(greedy_actions(q[discretizer(obs)]))
            steps += 1
            if terminated or truncated:
                break
        out.append(steps)
    env.close()
    return np.asarray(out, dtype=np.int64)


def run(config: CartPoleConfig, progress: bool = True) -> CartPoleResult:
    """Train and evaluate one agent per seed of ``config``."""
    disc = config.discretizer()
    results = []
    with tqdm(
        total=len(config.seeds) * config.n_episodes,
        desc=f"CartPole {config.name}",
        disable=not progress or None,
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
