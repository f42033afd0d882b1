"""The five-state chain of part 7 of the assignment, as a gymnasium environment and as a model.

The drawing of part 7 did not survive conversion of the assignment to text; the project fixes
the chain that stands in for it (stated in the report's conventions section), and the
rewards and length are parameters here.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from bellman.mdp import FiniteMDP
from bellman.validation import as_float, as_int

#: Action indices, in the order of every array and table: left, then right.
LEFT, RIGHT = 0, 1
ACTION_NAMES = ("left", "right")


def _check_chain(
    n_states: int, left_reward: float, right_reward: float
) -> tuple[int, float, float]:
    # 26 real states are named A .. Z (and "end"); a longer chain would need other names.
    return (
        as_int(n_states, "n_states", minimum=1, maximum=26),
        as_float(left_reward, "left_reward"),
        as_float(right_reward, "right_reward"),
    )


def state_names(n_states: int) -> tuple[str, ...]:
    """``("A", "B", ...)`` for the real states, then ``"end"`` for the absorbing state."""
    n_states = as_int(n_states, "n_states", minimum=1, maximum=26)
    return tuple(chr(ord("A") + i) for i in range(n_states)) + ("end",)


class ChainEnv(gym.Env):
    """A row of states; walk left or right; leaving at either end finishes the episode.

    ## Description
    States ``0 .. n-1`` (A .. E for ``n = 5``) lie in a row. Moving left from state 0 ends
    the episode with reward ``left_reward``; moving right from state ``n-1`` ends it with
    ``right_reward``. Every other move goes to the neighbour with reward 0. The optimal
    policy (for ``right_reward > left_reward`` and gamma large enough) is "right" everywhere.

    ## Action Space
    ``Discrete(2)``: 0 = left, 1 = right.

    ## Observation Space
    ``Discrete(n + 1)``: the index of the current state; ``n`` is the absorbing "end" state,
    observed only on the step that ends the episode (as in :func:`chain_mdp`).

    ## Rewards
    ``left_reward`` for leaving on the left, ``right_reward`` for leaving on the right, else 0.

    ## Starting State
    Uniform over the ``n`` real states ("randomly drop an agent into this MDP").

    ## Episode End
    Termination: leaving the chain at either end. Truncation: after ``max_steps`` steps if
    ``max_steps`` is given (a time limit, not part of the MDP).

    ## Arguments
    ``n_states`` (5), ``left_reward`` (1.0), ``right_reward`` (10.0), ``max_steps`` (None).

    >>> env = ChainEnv()
    >>> obs, info = env.reset(seed=0)
    >>> env.step(RIGHT)[0] == min(obs + 1, 5)
    True
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        n_states: int = 5,
        left_reward: float = 1.0,
        right_reward: float = 10.0,
        max_steps: int | None = None,
    ) -> None:
        n_states, left_reward, right_reward = _check_chain(n_states, left_reward, right_reward)
        if max_steps is not None:
            max_steps = as_int(max_steps, "max_steps", minimum=1)
        self.n_states = n_states
        self.left_reward = left_reward
        self.right_reward = right_reward
        self.max_steps = max_steps
        self.observation_space = gym.spaces.Discrete(self.n_states + 1)
        self.action_space = gym.spaces.Discrete(2)
        self._state: int | None = None
        self._steps = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        """Start in a state drawn uniformly from the real states."""
        super().reset(seed=seed)
        self._state = int(self.np_random.integers(self.n_states))
        self._steps = 0
        return self._state, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        """Move one state left or right; leaving the row ends the episode."""
        if self._state is None or self._state == self.n_states:
            raise RuntimeError("call reset() before step() (the episode has ended)")
        if isinstance(action, bool | np.bool_) or not self.action_space.contains(action):
            raise ValueError(f"action must be 0 (left) or 1 (right), got {action!r}")
        s = self._state
        reward, terminated = 0.0, False
        if action == LEFT:
            if s == 0:
                s, reward, terminated = self.n_states, self.left_reward, True
            else:
                s -= 1
        elif s == self.n_states - 1:
            s, reward, terminated = self.n_states, self.right_reward, True
        else:
            s += 1
        self._state = s
        self._steps += 1
        truncated = (
            (not terminated) and self.max_steps is not None and self._steps >= self.max_steps
        )
        return s, reward, terminated, bool(truncated), {}


def chain_mdp(
    n_states: int = 5, left_reward: float = 1.0, right_reward: float = 10.0, gamma: float = 0.9
) -> FiniteMDP:
    """The chain's finite MDP: ``n`` real states plus one absorbing terminal state ``n``.

    ``P[s, a, s']`` is deterministic; leaving at either end moves to the terminal state (index
    ``n``, value fixed at 0) with the exit reward. Actions are (left, right).
    """
    n, left_reward, right_reward = _check_chain(n_states, left_reward, right_reward)
    P = np.zeros((n + 1, 2, n + 1))
    R = np.zeros((n + 1, 2))
    for s in range(n):
        P[s, LEFT, s - 1 if s > 0 else n] = 1.0
        P[s, RIGHT, s + 1 if s < n - 1 else n] = 1.0
    R[0, LEFT] = left_reward
    R[n - 1, RIGHT] = right_reward
    P[n, :, n] = 1.0
    terminal = np.zeros(n + 1, dtype=bool)
    terminal[n] = True
    return FiniteMDP(
        P, R, gamma, action_names=ACTION_NAMES, state_names=state_names(n), terminal=terminal
    )
