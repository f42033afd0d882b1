"""The textbook's random walks (Sutton & Barto 2018, Example 6.2 and §7.1), with true values.

A row of ``n`` non-terminal states; every step moves left or right with probability 1/2
(a fixed policy, so the walk is a Markov reward process); leaving at either end finishes the
episode. The two walks of the extra credit are :func:`five_state_walk` (Example 6.2) and
:func:`nineteen_state_walk` (Example 7.1, Figures 7.2 and 12.3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bellman.mdp import FiniteMDP
from bellman.validation import as_array, as_float, as_int, fail

#: Action indices of the model (:meth:`RandomWalk.to_mdp`): left, then right.
LEFT, RIGHT = 0, 1
ACTION_NAMES = ("left", "right")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Episode:
    """One episode ``S_0, R_1, S_1, ..., R_T, S_T`` of a random walk.

    Attributes
    ----------
    states
        ``(T + 1,)`` integers ``S_0 .. S_T``; ``S_T`` is the terminal state
        (index :attr:`RandomWalk.terminal`, whose value is 0).
    rewards
        ``(T,)`` floats ``R_1 .. R_T`` (``rewards[k]`` is ``R_{k+1}``).
    """

    states: np.ndarray
    rewards: np.ndarray

    def __post_init__(self) -> None:
        if isinstance(self.states, str | bytes) or self.states is None:
            raise fail("states", "a 1-d array of integer states", self.states)
        states = np.asarray(self.states)
        rewards = as_array(self.rewards, "rewards", ndim=1)
        if states.ndim != 1 or rewards.ndim != 1 or states.shape[0] != rewards.shape[0] + 1:
            raise ValueError(
                "an episode needs T + 1 states and T rewards, got "
                f"{states.shape} states and {rewards.shape} rewards"
            )
        if not np.issubdtype(states.dtype, np.integer):
            raise ValueError(f"states must be integers, got dtype {states.dtype}")
        if states.size and states.min() < 0:
            raise ValueError(f"states must be non-negative indices, got {int(states.min())}")
        object.__setattr__(self, "states", _readonly(states))
        object.__setattr__(self, "rewards", _readonly(rewards))

    @property
    def length(self) -> int:
        """The number of steps ``T``."""
        return int(self.rewards.shape[0])


@dataclass(frozen=True)
class RandomWalk:
    """A symmetric random walk on ``n_states`` states in a row, episodic, undiscounted.

    ## Description
    States ``0 .. n-1`` (A .. E for ``n = 5``) lie in a row. Each step moves to the left or
    right neighbour with probability 1/2 each. Stepping left from state 0 ends the episode
    with reward ``left_reward``; stepping right from state ``n - 1`` ends it with
    ``right_reward``; every other step has reward 0.

    ## State Space
    ``n`` non-terminal states and one terminal state, index ``n`` (:attr:`terminal`), shared
    by both exits: its value is 0 whichever exit was taken.

    ## Rewards
    ``left_reward`` on the left exit, ``right_reward`` on the right exit, 0 otherwise.

    ## Starting State
    The middle state ``n // 2`` (C for ``n = 5``), unless another start is given.

    ## Episode End
    Termination only, on leaving the row (with probability 1); there is no time limit.

    ## True values
    With ``gamma = 1`` the value is the expected exit reward. The probability of leaving on
    the right from state ``s`` solves ``p(s) = (p(s-1) + p(s+1)) / 2`` with ``p(-1) = 0``,
    ``p(n) = 1``, so ``p(s) = (s + 1) / (n + 1)`` and
    ``v(s) = left_reward + (right_reward - left_reward) (s + 1) / (n + 1)``.

    ## Arguments
    ``n_states`` (odd, so the middle exists), ``left_reward``, ``right_reward``.

    >>> walk = five_state_walk()
    >>> [round(6 * v) for v in walk.true_values()]
    [1, 2, 3, 4, 5]
    >>> ep = walk.episode(np.random.default_rng(0))
    >>> int(ep.states[0]), int(ep.states[-1]) == walk.terminal, ep.length == ep.rewards.size
    (2, True, True)
    """

    n_states: int
    left_reward: float = 0.0
    right_reward: float = 1.0

    def __post_init__(self) -> None:
        n = self.n_states
        if (
            isinstance(n, bool | np.bool_)
            or not isinstance(n, int | np.integer)
            or n < 1
            or n % 2 == 0
        ):
            raise fail("n_states", "a positive odd integer", n)
        object.__setattr__(self, "n_states", int(n))
        for name in ("left_reward", "right_reward"):
            object.__setattr__(self, name, as_float(getattr(self, name), name))

    @property
    def gamma(self) -> float:
        """The discount factor: 1 (the walks are undiscounted episodic tasks)."""
        return 1.0

    @property
    def start(self) -> int:
        """The middle state, where every episode starts by default."""
        return self.n_states // 2

    @property
    def terminal(self) -> int:
        """Index of the terminal state (both exits): ``n_states``."""
        return self.n_states

    def true_values(self) -> np.ndarray:
        """The values ``v_pi(s)`` of the ``n`` non-terminal states, shape ``(n,)``."""
        p_right = np.arange(1, self.n_states + 1) / (self.n_states + 1)
        return self.left_reward + (self.right_reward - self.left_reward) * p_right

    def episode(self, rng: np.random.Generator, start: int | None = None) -> Episode:
        """Sample one episode from ``start`` (default: the middle) with ``rng``.

        The steps are drawn in blocks of ``2 n`` signs until the walk leaves the row, so the
        numbers drawn depend only on ``rng``'s state (same seed, same episode).
        """
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        s0 = self.start if start is None else start
        s0 = as_int(s0, "start")
        if not 0 <= s0 < self.n_states:
            raise ValueError(f"start must lie in [0, {self.n_states}), got {s0}")
        n = self.n_states
        path = [np.array([s0])]
        position = int(s0)
        while True:
            steps = 2 * rng.integers(0, 2, size=2 * n) - 1
            walk = position + np.cumsum(steps)
            out = np.flatnonzero((walk < 0) | (walk >= n))
            if out.size:
                path.append(walk[: out[0] + 1])
                break
            path.append(walk)
            position = int(walk[-1])
        states = np.concatenate(path)
        exit_right = states[-1] >= n
        states[-1] = self.terminal
        rewards = np.zeros(states.size - 1)
        rewards[-1] = self.right_reward if exit_right else self.left_reward
        return Episode(states=states, rewards=rewards)

    def episodes(self, rng: np.random.Generator, count: int, start: int | None = None) -> list:
        """``count`` episodes drawn one after the other with the same ``rng``."""
        count = as_int(count, "count", minimum=0)
        return [self.episode(rng, start) for _ in range(count)]

    def to_mdp(self) -> FiniteMDP:
        """The walk as a two-action :class:`~bellman.mdp.FiniteMDP` (left, right).

        Under the uniform policy ``pi(left | s) = pi(right | s) = 1/2`` it is the random walk;
        state ``n`` is the absorbing terminal state. Used to check :meth:`true_values` by an
        exact linear solve.
        """
        n = self.n_states
        P = np.zeros((n + 1, 2, n + 1))
        R = np.zeros((n + 1, 2, n + 1))
        for s in range(n):
            for a, step in ((LEFT, -1), (RIGHT, +1)):
                nxt = s + step
                if nxt < 0:
                    P[s, a, n], R[s, a, n] = 1.0, self.left_reward
                elif nxt >= n:
                    P[s, a, n], R[s, a, n] = 1.0, self.right_reward
                else:
                    P[s, a, nxt] = 1.0
        P[n, :, n] = 1.0
        terminal = np.zeros(n + 1, dtype=bool)
        terminal[n] = True
        return FiniteMDP(P, R, self.gamma, ACTION_NAMES, terminal=terminal)


def five_state_walk() -> RandomWalk:
    """Example 6.2: states A..E, start C, +1 on the right exit; true values 1/6 .. 5/6."""
    return RandomWalk(n_states=5, left_reward=0.0, right_reward=1.0)


def nineteen_state_walk() -> RandomWalk:
    """Example 7.1: 19 states, -1 on the left exit, +1 on the right; true values -0.9 .. 0.9."""
    return RandomWalk(n_states=19, left_reward=-1.0, right_reward=1.0)
