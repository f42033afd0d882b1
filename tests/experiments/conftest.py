"""Shared fixtures of the experiments tests."""

from __future__ import annotations

import pytest

from bellman import schema
from bellman.experiments import cartpole_search


@pytest.fixture(scope="session")
def search_record():
    """The recorded CartPole search (``cartpole_search.json``), as the notebook loads it."""
    return cartpole_search.load_record()


def _key_paths(node, parts):
    """Every mapping key below ``node``, at any depth, as its path (list items by index)."""
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for key, value in items:
        here = [*parts, key]
        if isinstance(key, str):
            yield here
        if isinstance(value, dict | list):
            yield from _key_paths(value, here)


@pytest.fixture(scope="session")
def undeclared():
    """``undeclared(data, *prefix)``: the keys of ``data`` the results schema does not declare.

    ``data`` is what a study writes at ``prefix`` of results.json (``"chain"``, or
    ``"random_walk", "bias_variance"``); every key at any depth is looked up.
    """

    def find(data, *prefix):
        missing = []
        for parts in _key_paths(data, list(prefix)):
            try:
                schema.declaration(parts)
            except schema.SchemaError:
                missing.append(".".join(map(str, parts)))
        return missing

    return find
