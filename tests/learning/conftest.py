"""Shared fixtures of the learning tests: episodes of a seven-state walk with random tables."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import strategies as st

from bellman.envs.random_walk import RandomWalk


@st.composite
def _walk_episodes(draw):
    """An episode of a 7-state walk (-1 left, +1 right; revisits are common) and a table."""
    walk = RandomWalk(7, left_reward=-1.0, right_reward=1.0)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    ep = walk.episode(rng, start=draw(st.integers(0, walk.n_states - 1)))
    return np.append(rng.uniform(-1, 1, walk.n_states), 0.0), ep


@pytest.fixture(scope="session")
def walk_episodes():
    """Strategy of ``(V, episode)`` pairs: ``V`` of shape (8,), terminal entry ``V[7] = 0``."""
    return _walk_episodes()
