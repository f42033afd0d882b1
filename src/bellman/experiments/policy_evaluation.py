"""Q3: the gridworld's values under fixed policies, solved as a linear system.

Everything the Q3 notebook shows is computed here: values of the uniform and up-biased
policies (both interpretations), the recursion checked term by term at a chosen cell, a
comparison of further policies, and how the values move with gamma; and the quantities the
report's sentences about these values are judged on (best and worst cells, the cells a policy
improves, the values of the cycles through A and B, the long-run income and wall cost), so that
the report's renderer only formats them and states its predicates.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bellman.envs.gridworld import ACTIONS, Gridworld
from bellman.mdp import (
    FiniteMDP,
    P_pi,
    check_gamma,
    check_policy,
    deterministic_policy,
    policy_from_probabilities,
    r_pi,
    uniform_policy,
)
from bellman.planning import (
    bellman_expectation,
    greedy_policy,
    iterative_policy_evaluation,
    policy_evaluation,
    policy_from_mask,
    policy_iteration,
)
from bellman.validation import as_array, as_choice, as_float, as_float_sequence, fail

#: Two values of a cell count as different only when they differ by more than this (the exact
#: solves agree to about 1e-14; value iteration's tolerance is 1e-10).
COMPARE_ATOL = 1e-9


@dataclass(frozen=True)
class PolicyEvaluationConfig:
    """Configuration of the Q3 study; every default is the project's convention for Q3."""

    gamma: float = 0.9
    """Discount factor of the main results (the textbook's; the assignment leaves it open)."""
    up_probabilities: dict[str, float] = field(
        default_factory=lambda: {"north": 0.7, "south": 0.1, "east": 0.1, "west": 0.1}
    )
    """The assignment's non-uniform policy: north 0.7, every other action 0.1."""
    check_cell: tuple[int, int] = (2, 2)
    """Cell at which the recursion is written out term by term (the centre)."""
    gammas: tuple[float, ...] = (0.5, 0.9, 0.99)
    """Discount factors of the sensitivity study."""
    long_run_gammas: tuple[float, ...] = (0.9, 0.99, 0.999, 0.9999)
    """Discount factors at which the mean value is set against ``rho / (1 - gamma)``."""

    def __post_init__(self) -> None:
        # The gridworld never ends, so gamma = 1 is refused here (no value would exist).
        gamma = check_gamma(self.gamma, allow_one=False)
        probs = self.up_probabilities
        if not isinstance(probs, dict):
            raise fail("up_probabilities", "a dict from action name to probability", probs)
        checked_probs = {}
        for name, p in probs.items():
            as_choice(name, "up_probabilities key", ACTIONS)
            checked_probs[name] = as_float(p, f"up_probabilities[{name!r}]", low=0.0, high=1.0)
        if abs(sum(checked_probs.values()) - 1.0) > 1e-9:
            raise ValueError(f"up_probabilities must sum to 1, got {sum(checked_probs.values())!r}")
        cell = Gridworld().check_cell(self.check_cell, "check_cell")
        gammas = as_float_sequence(
            self.gammas, "gammas", low=0.0, high=1.0, high_open=True, unique=True
        )
        object.__setattr__(self, "gamma", gamma)
        object.__setattr__(self, "up_probabilities", checked_probs)
        object.__setattr__(self, "check_cell", cell)
        long_run = as_float_sequence(
            self.long_run_gammas, "long_run_gammas", low=0.0, high=1.0, high_open=True, unique=True
        )
        object.__setattr__(self, "gammas", gammas)
        object.__setattr__(self, "long_run_gammas", long_run)


def toward_a_policy(world: Gridworld, mdp: FiniteMDP) -> np.ndarray:
    """A hand-designed deterministic policy: north to the top row, then along it toward A.

    North until row 0, then east or west along row 0 toward A's column; in A any action
    jumps (north is taken). It is written without B in mind, but B lies on its path: from
    columns east of B the walk west along row 0 enters B (and from B's column the walk north
    does), so those starts jump to B' and ride B's cycle B' -> north, north -> B forever.
    :func:`first_jump` reports which special cell each start reaches.
    """
    if not isinstance(world, Gridworld):
        raise fail("world", "a Gridworld", world)
    actions = np.empty(world.n_states, dtype=int)
    for s in range(world.n_states):
        r, c = world.cell(s)
        if r > world.a[0]:
            name = "north"
        elif c < world.a[1]:
            name = "east"
        elif c > world.a[1]:
            name = "west"
        else:
            name = "north"
        actions[s] = ACTIONS.index(name)
    return deterministic_policy(mdp, actions)


def first_jump(world: Gridworld, pi: np.ndarray) -> list[list[str]] | None:
    """For a deterministic ``pi``: the special cell ("A" or "B") each start reaches first.

    Follows the policy's action from every cell with :meth:`Gridworld.step` until it acts in A
    or B (main interpretation), or until a cell repeats without either (``"none"``, a walk
    that only bumps the wall). ``None`` if ``pi`` is not deterministic.
    """
    pi = np.asarray(pi, dtype=float)
    if not np.all(np.isclose(pi.max(axis=1), 1.0)):
        return None
    out = [["none"] * world.size for _ in range(world.size)]
    for s in range(world.n_states):
        cell, seen = world.cell(s), set()
        while cell not in seen:
            if cell == world.a or cell == world.b:
                out[world.cell(s)[0]][world.cell(s)[1]] = "A" if cell == world.a else "B"
                break
            seen.add(cell)
            cell, _ = world.step(cell, ACTIONS[int(np.argmax(pi[world.state(cell)]))])
    return out


def stationary_distribution(mdp: FiniteMDP, pi: np.ndarray) -> np.ndarray:
    """The stationary distribution ``d`` of the chain that ``pi`` induces on the states.

    Solves ``d^T P_pi = d^T`` with ``sum_s d(s) = 1``: the transposed system
    ``(P_pi^T - I) d = 0`` with one of its (linearly dependent) rows replaced by the
    normalisation. Unique when the chain has a single recurrent class, as every chain of
    the gridworld under a policy with full support has.

    Raises ``ValueError`` if the solution is not a probability vector (several recurrent
    classes make the system singular or the answer negative).
    """
    P = P_pi(mdp, pi)
    P = np.asarray(P.toarray() if hasattr(P, "toarray") else P, dtype=float)
    n = P.shape[0]
    A = P.T - np.eye(n)
    A[-1, :] = 1.0
    b = np.zeros(n)
    b[-1] = 1.0
    try:
        d = np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        raise ValueError(
            "pi induces no unique stationary distribution (the system is singular: the chain "
            "has more than one recurrent class)"
        ) from None
    if np.min(d) < -1e-12 or not np.isclose(d.sum(), 1.0, rtol=0, atol=1e-12):
        raise ValueError(f"pi induces no unique stationary distribution (got {d})")
    return np.clip(d, 0.0, None)


def long_run_average(mdp: FiniteMDP, pi: np.ndarray) -> tuple[np.ndarray, float]:
    """The stationary distribution ``d`` and the long-run average reward ``rho = d^T r_pi``.

    For a chain with one recurrent class, ``(1 - gamma) v_pi^gamma(s) -> rho`` for every
    ``s`` as ``gamma -> 1`` (the Abelian limit; Puterman 1994, section 8.2), so the values
    grow like ``rho / (1 - gamma)`` with the sign of ``rho``.
    """
    d = stationary_distribution(mdp, pi)
    return d, float(d @ r_pi(mdp, pi))


def recursion_terms(
    world: Gridworld, mdp: FiniteMDP, pi: np.ndarray, v: np.ndarray, cell: tuple[int, int]
) -> dict[str, Any]:
    """Every term of ``v(s) = sum_a pi(a|s) sum_s' P(s'|s,a) [R + gamma v(s')]`` at ``cell``.

    With deterministic moves the inner sum has one term per action: ``s' = next(s, a)``.
    """
    if not isinstance(world, Gridworld):
        raise fail("world", "a Gridworld", world)
    pi = check_policy(mdp, pi)
    v = as_array(v, "v", shape=(world.n_states,))
    s = world.state(cell)
    terms = []
    for a, name in enumerate(ACTIONS):
        nxt, reward = world.step(cell, name)
        s2 = world.state(nxt)
        terms.append(
            {
                "action": name,
                "pi": float(pi[s, a]),
                "next": list(nxt),
                "reward": reward,
                "v_next": float(v[s2]),
                "term": float(pi[s, a] * (reward + mdp.gamma * v[s2])),
            }
        )
    total = float(sum(t["term"] for t in terms))
    return {
        "cell": list(cell),
        "v": float(v[s]),
        "terms": terms,
        "sum": total,
        "difference": total - float(v[s]),
    }


def extreme_cells(grid: Any) -> dict[str, list[list[int]]]:
    """The cells holding the largest and the smallest value of a ``(n, n)`` grid, ties all kept.

    Returns ``{"argmax": [[r, c], ...], "argmin": [[r, c], ...]}``, cells in row-major order;
    two cells tie when their values are equal (no tolerance: a tie is exact).
    """
    grid = as_array(grid, "grid")
    if grid.ndim != 2:
        raise ValueError(f"grid must be 2-D (n, n), got shape {grid.shape}")
    return {
        "argmax": [[int(r), int(c)] for r, c in np.argwhere(grid == grid.max())],
        "argmin": [[int(r), int(c)] for r, c in np.argwhere(grid == grid.min())],
    }


def inward_neighbour(cell: tuple[int, int], size: int) -> tuple[int, int]:
    """The neighbour of a boundary cell one step toward the centre (diagonal at a corner)."""
    mid = (size - 1) / 2
    r, c = cell
    r2 = r - int(np.sign(r - mid)) if r in (0, size - 1) else r
    c2 = c - int(np.sign(c - mid)) if c in (0, size - 1) else c
    return r2, c2


def edges_below_inward(world: Gridworld, grid: Any) -> dict[str, int]:
    """How many edge cells below the top row are worth less than their inward neighbour.

    The edge cells are those of the bottom row and of the two side columns, rows 1 to n - 1;
    each is compared (strictly) with :func:`inward_neighbour`. Returns ``{"edge_cells": ...,
    "below_inward": ...}``.
    """
    grid = as_array(grid, "grid", shape=(world.size, world.size))
    n = world.size
    edge = [(r, c) for r in range(1, n) for c in range(n) if r == n - 1 or c in (0, n - 1)]
    lower = [cell for cell in edge if grid[cell] < grid[inward_neighbour(cell, n)]]
    return {"edge_cells": len(edge), "below_inward": len(lower)}


def compare_cells(world: Gridworld, v: Any, v_ref: Any) -> dict[str, Any]:
    """Where ``v`` is above, below or equal to ``v_ref`` (grids), by more than COMPARE_ATOL.

    Returns the number of cells ``better`` and the lists of cells ``worse`` and ``tied``
    (``[r, c]``), and for each worse cell the special cells (``"A"``, ``"B"``) it borders.
    """
    v = as_array(v, "v", shape=(world.size, world.size))
    v_ref = as_array(v_ref, "v_ref", shape=(world.size, world.size))
    worse = [[int(r), int(c)] for r, c in np.argwhere(v < v_ref - COMPARE_ATOL)]
    tied = [[int(r), int(c)] for r, c in np.argwhere(np.abs(v - v_ref) <= COMPARE_ATOL)]

    def borders(cell: list[int]) -> list[str]:
        near = {"A": world.a, "B": world.b}
        return [k for k, t in near.items() if abs(t[0] - cell[0]) + abs(t[1] - cell[1]) == 1]

    return {
        "better": int(np.sum(v > v_ref + COMPARE_ATOL)),
        "worse": worse,
        "tied": tied,
        "worse_borders": [borders(cell) for cell in worse],
    }


def repeated_action_value(
    world: Gridworld, start: tuple[int, int], action: str, gamma: float
) -> dict[str, Any]:
    """The value of taking ``action`` forever from ``start``, in closed form.

    The walk is deterministic, so it enters a cycle: a prefix of rewards ``r_0 .. r_{m-1}``,
    then a cycle of ``L`` steps with rewards ``c_0 .. c_{L-1}`` repeated forever, and
    ``v = sum_k gamma^k r_k + gamma^m (sum_k gamma^k c_k) / (1 - gamma^L)``. Returns
    ``{"value": v, "cycle_steps": L, "cycle_rewards": [c_0, ...]}``. An independent route to
    the values of always-north and of the hand-designed policy's cycle through B.
    """
    if not isinstance(world, Gridworld):
        raise fail("world", "a Gridworld", world)
    gamma = check_gamma(gamma, allow_one=False)
    cell = world.check_cell(start, "start")
    seen: dict[tuple[int, int], int] = {}
    rewards: list[float] = []
    while cell not in seen:
        seen[cell] = len(rewards)
        cell, reward = world.step(cell, action)
        rewards.append(reward)
    m = seen[cell]
    prefix, cycle = rewards[:m], rewards[m:]
    value = sum(gamma**k * r for k, r in enumerate(prefix)) + gamma**m * sum(
        gamma**k * r for k, r in enumerate(cycle)
    ) / (1.0 - gamma ** len(cycle))
    return {"value": float(value), "cycle_steps": len(cycle), "cycle_rewards": cycle}


def columns_first_reaching(first: list[list[str]] | None) -> dict[str, list[int]] | None:
    """For a :func:`first_jump` grid: the columns in which every start reaches each target.

    Returns ``{"A": [...], "B": [...], "none": [...]}`` (a column where the starts disagree is
    in none of the lists), or ``None`` for a policy that is not deterministic.
    """
    if first is None:
        return None
    grid = np.asarray(first)
    return {
        t: [int(c) for c in range(grid.shape[1]) if np.all(grid[:, c] == t)]
        for t in ("A", "B", "none")
    }


def run(config: PolicyEvaluationConfig = PolicyEvaluationConfig()) -> dict[str, Any]:
    """Run the Q3 study; arrays are ``[row][col]`` grids."""
    if not isinstance(config, PolicyEvaluationConfig):
        raise fail("config", "a PolicyEvaluationConfig", config)
    world = Gridworld(interpretation="in")
    world_enter = Gridworld(interpretation="enter")
    mdp = world.to_mdp(config.gamma)
    mdp_enter = world_enter.to_mdp(config.gamma)

    uniform = uniform_policy(mdp)
    up = policy_from_probabilities(mdp, config.up_probabilities)
    v_uniform = policy_evaluation(mdp, uniform)
    v_up = policy_evaluation(mdp, up)

    greedy_on_uniform = policy_from_mask(greedy_policy(mdp, v_uniform))
    policies = {
        "uniform": ("uniform random, 1/4 each", uniform),
        "up": ("up-biased: north 0.7, others 0.1", up),
        "north": ("always north", deterministic_policy(mdp, np.zeros(world.n_states, int))),
        "toward_a": (
            "hand-designed: north, then along row 0 toward A",
            toward_a_policy(world, mdp),
        ),
        "greedy_uniform": ("greedy on the uniform values", greedy_on_uniform),
    }
    v_star = policy_iteration(mdp).values
    comparison = {}
    for key, (label, pi) in policies.items():
        v = policy_evaluation(mdp, pi)
        first = first_jump(world, pi)
        comparison[key] = {
            "label": label,
            "values": world.grid(v),
            "mean": float(v.mean()),
            "min": float(v.min()),
            "max": float(v.max()),
            "states_above_uniform": int(np.sum(v > v_uniform + COMPARE_ATOL)),
            "first_jump": first,
            "columns_first_reaching": columns_first_reaching(first),
            "recursion_residual": float(np.max(np.abs(bellman_expectation(mdp, pi, v) - v))),
            "cells_below_optimal": int(np.sum(v < v_star - COMPARE_ATOL)),
            "max_above_optimal": float(np.max(v - v_star)),
        }
    best_mean = max(row["mean"] for row in comparison.values())

    iterative = iterative_policy_evaluation(mdp, uniform, tol=1e-10)
    sweep = {}
    for g in config.gammas:
        m = world.to_mdp(g)
        v_g = policy_evaluation(m, uniform_policy(m))
        rest = np.delete(v_g, [world.state(world.a), world.state(world.b)])
        sweep[f"{g:g}"] = {
            "gamma": g,
            "v_uniform": world.grid(v_g),
            "v_up": world.grid(
                policy_evaluation(m, policy_from_probabilities(m, config.up_probabilities))
            ),
            "v_uniform_rest": {"min": float(rest.min()), "max": float(rest.max())},
        }

    long_run = {}
    for key, probs in (("uniform", None), ("up", config.up_probabilities)):
        d, rho = long_run_average(
            mdp, uniform if probs is None else policy_from_probabilities(mdp, probs)
        )
        means = {}
        for g in config.long_run_gammas:
            m = world.to_mdp(g)
            pi = uniform_policy(m) if probs is None else policy_from_probabilities(m, probs)
            v = policy_evaluation(m, pi)
            means[f"{g:g}"] = {
                "gamma": g,
                "mean": float(v.mean()),
                "rho_over_one_minus_gamma": rho / (1.0 - g),
                "scaled_mean": float((1.0 - g) * v.mean()),
                "min": float(v.min()),
                "max": float(v.max()),
                "spread": float(v.max() - v.min()),
                "spread_share": float((v.max() - v.min()) / abs(v.mean())),
            }
        income = float(world.reward_a * d[world.state(world.a)])
        income += float(world.reward_b * d[world.state(world.b)])
        visits = float(d[world.state(world.a)] + d[world.state(world.b)])
        negative = [row["gamma"] for row in means.values() if row["mean"] < 0]
        long_run[key] = {
            "stationary": world.grid(d),
            "average_reward": rho,
            "mean_value_by_gamma": means,
            "income_ab": income,
            "wall_cost": rho - income,
            "ab_visit_rate": visits,
            "wall_over_ab_visits": (income - rho) / visits,
            "first_negative_mean_gamma": min(negative) if negative else None,
        }

    grids = {"v_uniform": world.grid(v_uniform), "v_up": world.grid(v_up)}
    grids["v_uniform_enter"] = world.grid(policy_evaluation(mdp_enter, uniform_policy(mdp_enter)))
    grids["v_up_enter"] = world.grid(
        policy_evaluation(mdp_enter, policy_from_probabilities(mdp_enter, config.up_probabilities))
    )
    hand, greedy = comparison["toward_a"]["values"], comparison["greedy_uniform"]["values"]
    return {
        "gamma": config.gamma,
        "compare_atol": COMPARE_ATOL,
        "extreme_cells": {key: extreme_cells(grid) for key, grid in grids.items()},
        "uniform_edges": edges_below_inward(world, grids["v_uniform"]),
        "up_vs_uniform": compare_cells(world, grids["v_up"], grids["v_uniform"]),
        "cycles": {
            "a": repeated_action_value(world, world.a, "north", config.gamma),
            "b": repeated_action_value(world, world.b, "north", config.gamma),
            "wall": repeated_action_value(world, (0, 0), "north", config.gamma),
        },
        "greedy_vs_hand_max_difference": float(np.max(np.abs(greedy - hand))),
        "best_mean_policies": sorted(k for k, r in comparison.items() if r["mean"] == best_mean),
        "long_run": long_run,
        **grids,
        "up_probabilities": dict(config.up_probabilities),
        "recursion_check": {
            "uniform": recursion_terms(world, mdp, uniform, v_uniform, config.check_cell),
            "up": recursion_terms(world, mdp, up, v_up, config.check_cell),
            "uniform_at_a": recursion_terms(world, mdp, uniform, v_uniform, world.a),
            "max_residual_uniform": float(
                np.max(np.abs(bellman_expectation(mdp, uniform, v_uniform) - v_uniform))
            ),
            "max_residual_up": float(np.max(np.abs(bellman_expectation(mdp, up, v_up) - v_up))),
        },
        "iterative_check": {
            "sweeps": iterative.iterations,
            "max_difference": float(np.max(np.abs(iterative.values - v_uniform))),
            "tol": 1e-10,
        },
        "policy_comparison": comparison,
        "gamma_sweep": sweep,
    }
