"""Shared fixtures of the experiments tests."""

from __future__ import annotations

import pytest

from bellman.experiments import cartpole_search


@pytest.fixture(scope="session")
def search_record():
    """The recorded CartPole search (``cartpole_search.json``), as the notebook loads it."""
    return cartpole_search.load_record()
