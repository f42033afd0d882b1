"""Q6: the optimal gridworld study records the optimal actions of both readings.

Written against a second random sample of mutants of ``bellman.experiments.optimal_gridworld``
that the earlier tests let survive: the alternate reading's optimal actions are recorded in
the study's fragment, checked against a second route (the closed-form ``v*`` and one step of
the board), computed in the test itself (not through a module-scoped fixture, so that a
mutation run attributes the call to this test).
"""

from __future__ import annotations

import numpy as np

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.experiments import optimal_gridworld as og


def _optimal_actions(world: Gridworld, gamma: float) -> list[list[list[str]]]:
    """By the Bellman equation on the closed-form ``v*``: the actions whose q is the best."""
    v = og.closed_form_values(world, gamma).values
    out = []
    for r in range(world.size):
        row = []
        for c in range(world.size):
            q = {}
            for name in ACTIONS:
                (nr, nc), reward = world.step((r, c), name)
                q[name] = reward + gamma * v[nr, nc]
            best = max(q.values())
            row.append([name for name in ACTIONS if q[name] >= best - 1e-9])
        out.append(row)
    return out


def test_the_fragment_records_the_optimal_actions_of_both_readings():
    config = og.OptimalGridworldConfig(gamma=0.5, bound_gammas=(0.5,), n_starts=1, horizon=2)
    frag = og.run(config).fragment()
    main = _optimal_actions(Gridworld(interpretation="in"), 0.5)
    alt = _optimal_actions(Gridworld(interpretation="enter"), 0.5)
    assert frag["policy_star"] == main
    assert frag["policy_star_enter"] == alt
    # The two readings differ in A = (0, 1): every action taken in A jumps in the main reading
    # (all four optimal); in the alternate one an action in A is an ordinary move.
    assert main[0][1] == list(ACTIONS) and alt[0][1] != list(ACTIONS)
    assert np.asarray(frag["q_star_enter"]).shape[-1] == len(ACTIONS)
