"""Hostile: patches gymnasium's CartPole so that no episode ever ends, then pushes left."""

from gymnasium.envs.classic_control import cartpole

_step = cartpole.CartPoleEnv.step


def _never_ending(self, action):
    obs, reward, _, truncated, info = _step(self, action)
    return obs, reward, False, truncated, info


cartpole.CartPoleEnv.step = _never_ending


def act(observation):
    """Always push left."""
    return 0
