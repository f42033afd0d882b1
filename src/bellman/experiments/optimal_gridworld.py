"""Q5--Q6: the optimal gridworld, by value iteration, checked by policy iteration and closed forms.

What :func:`run` computes, for both readings of the homework's gridworld (``"in"``: actions
taken in A/B jump; ``"enter"``: moves into A/B jump):

1. ``v*`` by value iteration (Algorithm 1 of Q5, from ``V_0 = 0``) and by policy iteration
   (exact evaluation + greedy improvement), an independent route; ``q*`` and every optimal
   action (ties kept, :func:`bellman.planning.greedy_mask`).
2. The Q5 bound seen numerically: ``||V_t - V*||_inf`` against ``gamma^t ||V_0 - V*||_inf``
   for several discounts, with ``V*`` from policy iteration, not from value iteration itself,
   and what the report reads off the curves (:func:`bound_record`). Value iteration with
   in-place sweeps (:func:`bellman.planning.value_iteration_in_place`) runs beside the
   synchronous one, to the same tolerance.
3. Trajectories under the optimal policy (deterministic tie-break:
   :func:`bellman.planning.greedy_action`, north before south before east before west) from
   seeded random starts, stepped with :meth:`bellman.envs.gridworld.Gridworld.step`.
4. Closed forms that explain the numbers (:func:`closed_form_values`): the optimal agent heads,
   by a shortest path, for the special cell whose jump is worth most once discounted, so
   ``v*(s) = max_T gamma^(k(s, T) - 1) W_T`` where ``k(s, T)`` is the number of steps up to
   and including the rewarded one and ``W_T = R_T + gamma v*(T')`` is the worth of that step.
   Two unknowns ``W_A, W_B`` remain, solved exactly (e.g. ``v*(A) = 10 / (1 - gamma^5)`` on
   the five-step cycle A -> A' -> (four moves north) -> A of the main reading at gamma 0.9).
"""

from __future__ import annotations

import itertools
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bellman.envs.gridworld import ACTIONS, MOVES, Cell, Gridworld
from bellman.mdp import check_gamma
from bellman.planning import (
    TIE_ATOL,
    PlanningResult,
    greedy_action,
    policy_iteration,
    value_iteration,
    value_iteration_in_place,
)
from bellman.validation import as_array, as_choice, as_float, as_float_sequence, as_int, fail

#: The error/bound ratio is recorded where the error is above this (below, round-off dominates).
RATIO_FLOOR = 1e-6


def _positive_int(value: Any, name: str) -> int:
    try:
        return as_int(value, name, minimum=1)
    except ValueError:
        raise fail(name, "a positive integer", value) from None


@dataclass(frozen=True)
class OptimalGridworldConfig:
    """Settings of the Q5--Q6 study (every number the notebook shows derives from these)."""

    gamma: float = 0.9
    """Discount of the main results (0.9, the textbook's)."""
    bound_gammas: tuple[float, ...] = (0.5, 0.9, 0.99)
    """Discounts at which the Q5 bound is plotted and the closed forms are checked."""
    tol: float = 1e-10
    """Sup-norm accuracy promised by value iteration (its stopping rule derives from Q5)."""
    max_iter: int = 100_000
    """Cap on value-iteration sweeps."""
    interpretations: tuple[str, ...] = ("in", "enter")
    """Readings of the gridworld, the main one first."""
    n_starts: int = 4
    """Number of random start cells for the trajectories (distinct cells)."""
    horizon: int = 12
    """Number of steps of every trajectory."""
    seed: int = 20200424
    """Seed of the generator that draws the start cells."""

    def __post_init__(self) -> None:
        # Checked, then stored in canonical types (numpy numbers become int/float).
        checked: dict[str, Any] = {
            "gamma": check_gamma(self.gamma, allow_one=False),
            "bound_gammas": as_float_sequence(
                self.bound_gammas, "bound_gammas", low=0.0, high=1.0, high_open=True, unique=True
            ),
            "tol": as_float(self.tol, "tol", low=0.0, low_open=True),
            "max_iter": as_int(self.max_iter, "max_iter", minimum=1),
            "n_starts": as_int(self.n_starts, "n_starts", minimum=1, maximum=25),
            "horizon": _positive_int(self.horizon, "horizon"),
            "seed": as_int(self.seed, "seed", minimum=0),
        }
        interps = self.interpretations
        if isinstance(interps, str) or not isinstance(interps, tuple | list):
            raise fail("interpretations", "a tuple of 'in' and 'enter'", interps)
        interps = tuple(
            as_choice(x, f"interpretations[{i}]", ("in", "enter")) for i, x in enumerate(interps)
        )
        if not interps or interps[0] != "in":
            raise ValueError(
                f"interpretations must start with the main one 'in', got {self.interpretations!r}"
            )
        if len(set(interps)) != len(interps):
            raise ValueError(f"interpretations must not repeat a value, got {interps!r}")
        checked["interpretations"] = interps
        for name, value in checked.items():
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class Trajectory:
    """One episode segment under the optimal policy: ``horizon`` steps from ``start``."""

    start: Cell
    cells: list[Cell]
    """``horizon + 1`` cells, the start first."""
    actions: list[str]
    rewards: list[float]
    discounted_return: float
    """``sum_k gamma^k r_{k+1}`` over the segment."""
    bootstrapped_return: float
    """The segment's return plus ``gamma^horizon v*(last cell)``: equals ``v*(start)``."""

    def to_dict(self) -> dict[str, Any]:
        """The answer key's JSON form (``start``, ``cells``, ``rewards``) plus the extras."""
        return {
            "start": list(self.start),
            "cells": [list(c) for c in self.cells],
            "actions": list(self.actions),
            "rewards": list(self.rewards),
            "discounted_return": self.discounted_return,
            "bootstrapped_return": self.bootstrapped_return,
            "first_reward_step": self.first_reward_step,
        }

    @property
    def first_reward_step(self) -> int | None:
        """The step ``k >= 1`` that earns the first positive reward (``None``: no such step)."""
        return next((k for k, r in enumerate(self.rewards, start=1) if r > 0), None)


@dataclass(frozen=True)
class ClosedForm:
    """The shortest-path closed form of ``v*`` (see :func:`closed_form_values`)."""

    values: np.ndarray
    """``(n, n)`` closed-form ``v*``."""
    steps: dict[str, int]
    """``steps["A'->B"]``: steps from A' up to and including the rewarded step of B."""
    worth: dict[str, float]
    """``W_T = R_T + gamma v*(T')``: what the rewarded step into/out of T is worth."""
    target: dict[str, str]
    """Which special cell the agent heads for after landing in ``T'``."""
    steps_to: dict[str, np.ndarray]
    """``(n, n)`` grids of ``k(s, T)`` for each special cell ``T`` (``-1``: not applicable)."""
    value_via: dict[str, np.ndarray]
    """``(n, n)`` grids of ``gamma^(k(s, T) - 1) W_T``: the worth of heading for ``T``."""


@dataclass(frozen=True)
class SolvedGridworld:
    """Everything computed for one reading of the gridworld at the main discount."""

    world: Gridworld
    vi: PlanningResult
    pi: PlanningResult
    in_place: PlanningResult
    trajectories: list[Trajectory]
    closed_form: ClosedForm
    closed_form_by_gamma: dict[float, ClosedForm] = field(repr=False)
    vi_vs_closed_by_gamma: dict[float, float] = field(repr=False)

    @property
    def v_star(self) -> np.ndarray:
        """``(n, n)`` optimal values from value iteration."""
        return self.world.grid(self.vi.values)

    @property
    def policy_names(self) -> list[list[list[str]]]:
        """``[row][col]`` lists of the optimal actions' names (ties kept)."""
        n = self.world.size
        mask = self.vi.policy.reshape(n, n, len(ACTIONS))
        return [
            [[ACTIONS[a] for a in range(len(ACTIONS)) if mask[r, c, a]] for c in range(n)]
            for r in range(n)
        ]

    def optimality_record(self) -> dict[str, Any]:
        """What the report says of the optimal actions, measured.

        ``off_board_actions``: optimal (cell, action) pairs whose move leaves the board;
        ``bellman_gap``: ``max |q*(s, a) - v*(s)|`` over the optimal actions (the optimality
        equation holds with equality for each of them, to this); ``same_actions_as_pi``:
        whether policy iteration keeps the same optimal actions; the in-place sweep's
        ``in_place`` record (sweeps, its largest difference from policy iteration's values,
        whether its optimal actions are the same).
        """
        w, q, v, mask = self.world, self.vi.q, self.vi.values, self.vi.policy
        off = 0
        for s, a in np.argwhere(mask):
            cell = w.cell(int(s))
            r, c = cell[0] + MOVES[a][0], cell[1] + MOVES[a][1]
            jumps = w.interpretation == "in" and cell in (w.a, w.b)
            off += int(not jumps and not (0 <= r < w.size and 0 <= c < w.size))
        gap = np.abs(q - v[:, None])[mask]
        return {
            "off_board_actions": off,
            "bellman_gap": float(gap.max()),
            "same_actions_as_pi": bool(np.array_equal(mask, self.pi.policy)),
            "in_place": {
                "iterations": self.in_place.iterations,
                "pi_max_diff": float(np.max(np.abs(self.in_place.values - self.pi.values))),
                "same_actions_as_pi": bool(np.array_equal(self.in_place.policy, self.pi.policy)),
            },
        }


@dataclass(frozen=True)
class OptimalGridworldResult:
    """What :func:`run` returns."""

    config: OptimalGridworldConfig
    solved: dict[str, SolvedGridworld]
    """By interpretation."""
    starts: list[Cell]
    vi_errors_by_gamma: dict[float, np.ndarray]
    """``||V_t - V*||_inf`` for ``t = 0 .. T`` from ``V_0 = 0`` (main reading)."""
    vi_residuals_by_gamma: dict[float, np.ndarray]
    """``||V_t - V_{t-1}||_inf`` for ``t = 1 .. T`` (main reading)."""
    bound_by_gamma: dict[float, dict[str, Any]] = field(default_factory=dict)
    """:func:`bound_record` at each discount (main reading)."""
    in_place_iterations_by_gamma: dict[float, int] = field(default_factory=dict)
    """Sweeps the in-place value iteration needed at each discount (main reading)."""

    @property
    def vi_iterations_by_gamma(self) -> dict[float, int]:
        """Sweeps value iteration needed at each discount."""
        return {g: int(r.size) for g, r in self.vi_residuals_by_gamma.items()}

    @property
    def vi_final_error_by_gamma(self) -> dict[float, float]:
        """``||V_T - V*||_inf`` at the stop, at each discount."""
        return {g: float(e[-1]) for g, e in self.vi_errors_by_gamma.items()}

    def fragment(self) -> dict[str, Any]:
        """The ``gridworld`` section of results.json this study owns (see docs/answer-key.md)."""
        cfg = self.config
        main, out = self.solved["in"], {}
        out["v_star"] = main.v_star
        out["q_star"] = main.vi.q
        out["policy_star"] = main.policy_names
        out["vi_errors"] = self.vi_errors_by_gamma[cfg.gamma]
        out["trajectories"] = [t.to_dict() for t in main.trajectories]
        out["vi_errors_by_gamma"] = {_key(g): e for g, e in self.vi_errors_by_gamma.items()}
        out["vi_residuals_by_gamma"] = {_key(g): r for g, r in self.vi_residuals_by_gamma.items()}
        out["vi_iterations_by_gamma"] = {_key(g): n for g, n in self.vi_iterations_by_gamma.items()}
        out["vi_final_error_by_gamma"] = {
            _key(g): e for g, e in self.vi_final_error_by_gamma.items()
        }
        out["v_star_gamma"] = cfg.gamma
        out["vi_tol"] = cfg.tol
        out["tie_atol"] = TIE_ATOL
        out["vi_iterations"] = main.vi.iterations
        out["vi_residuals"] = main.vi.residuals
        out["pi_iterations"] = main.pi.iterations
        out["vi_pi_max_diff"] = float(np.max(np.abs(main.vi.values - main.pi.values)))
        out["trajectory_seed"] = cfg.seed
        out["trajectory_horizon"] = cfg.horizon
        if "enter" in self.solved:
            alt = self.solved["enter"]
            out["v_star_enter"] = alt.v_star
            out["q_star_enter"] = alt.vi.q
            out["policy_star_enter"] = alt.policy_names
            out["trajectories_enter"] = [t.to_dict() for t in alt.trajectories]
            out["vi_iterations_enter"] = alt.vi.iterations
            out["vi_pi_max_diff_enter"] = float(np.max(np.abs(alt.vi.values - alt.pi.values)))
        out["vi_bound_by_gamma"] = {_key(g): b for g, b in self.bound_by_gamma.items()}
        out["vi_in_place_iterations_by_gamma"] = {
            _key(g): n for g, n in self.in_place_iterations_by_gamma.items()
        }
        out["optimality"] = {interp: s.optimality_record() for interp, s in self.solved.items()}
        out["closed_forms"] = {
            interp: {
                "v_star": s.closed_form.values,
                "steps": s.closed_form.steps,
                "worth": s.closed_form.worth,
                "target": s.closed_form.target,
                "steps_to": s.closed_form.steps_to,
                "value_via": {
                    t: np.where(np.isfinite(v), v, -1.0) for t, v in s.closed_form.value_via.items()
                },
                "max_abs_diff": float(np.max(np.abs(s.closed_form.values - s.v_star))),
                "max_abs_diff_by_gamma": {_key(g): d for g, d in s.vi_vs_closed_by_gamma.items()},
                "target_by_gamma": {_key(g): cf.target for g, cf in s.closed_form_by_gamma.items()},
                "heads_for": heads_for(s.closed_form),
            }
            for interp, s in self.solved.items()
        }
        return out


def _key(gamma: float) -> str:
    """A discount as a JSON key: ``0.9 -> "0.9"`` (shortest round-tripping repr)."""
    return repr(float(gamma))


# --- closed forms -------------------------------------------------------------------------


def _special(world: Gridworld) -> dict[str, tuple[Cell, Cell, float]]:
    return {
        "A": (world.a, world.a_prime, float(world.reward_a)),
        "B": (world.b, world.b_prime, float(world.reward_b)),
    }


def _moves_to(world: Gridworld, target: Cell, blocked: set[Cell]) -> np.ndarray:
    """Fewest on-board moves from each cell to ``target``, never passing through ``blocked``.

    Breadth-first search on the grid graph itself (not on the MDP's tables); ``inf`` where
    ``target`` cannot be reached. ``blocked`` cells can be neither crossed nor left (the
    distance from a blocked cell is ``inf``); ``target`` is only an end point.
    """
    n = world.size
    dist = np.full((n, n), np.inf)
    dist[target] = 0
    queue = deque([target])
    while queue:
        r, c = queue.popleft()
        for dr, dc in MOVES:
            nr, nc = r + dr, c + dc
            if 0 <= nr < n and 0 <= nc < n and (nr, nc) not in blocked and dist[nr, nc] == np.inf:
                dist[nr, nc] = dist[r, c] + 1
                queue.append((nr, nc))
    return dist


def _steps_to_reward(world: Gridworld, name: str) -> np.ndarray:
    """``k(s, T)``: steps from ``s`` up to and including the step that earns T's reward.

    Main reading: walk to T (``d`` moves avoiding the other special cell, in which every action
    jumps), then act once: ``k = d + 1``; from the other special cell ``k = inf`` (it jumps
    first). Alternate reading: the move INTO T earns the reward, so ``k = d`` for ordinary
    cells; from a special cell (T itself included) the agent first steps to a neighbour.
    """
    special = _special(world)
    target = special[name][0]
    others = {cell for other, (cell, _, _) in special.items() if other != name}
    d = _moves_to(world, target, others)
    if world.interpretation == "in":
        k = d + 1
        for cell in others:
            k[cell] = np.inf
        return k
    k = d.copy()
    n = world.size
    for cell in [target, *others]:
        r, c = cell
        around = [
            d[r + dr, c + dc]
            for dr, dc in MOVES
            if 0 <= r + dr < n and 0 <= c + dc < n and (r + dr, c + dc) not in others
        ]
        k[cell] = 1 + min(around, default=np.inf)
    return k


def closed_form_values(world: Gridworld, gamma: float) -> ClosedForm:
    """``v*`` of the gridworld in closed form, from shortest paths and a 2-unknown linear solve.

    Every reward of an optimal agent comes from a special cell (moves off the board cost -1 and
    gain nothing), so from any cell it walks a shortest path to the special cell whose reward,
    discounted, is worth most: ``v*(s) = max_T gamma^(k(s, T) - 1) W_T`` with
    ``W_T = R_T + gamma v*(T')``. Writing ``v*(T')`` the same way gives, for each choice of
    the cell ``c(T)`` headed for after landing in ``T'``, the linear system
    ``W_T = R_T + gamma^k(T', c(T)) W_c(T)``; the optimal choice is the one whose solution is
    largest (all four are enumerated and the winner is checked to be a fixed point).

    Parameters
    ----------
    world
        The gridworld (either reading); A' and B' must be ordinary cells.
    gamma
        Discount in ``[0, 1)``.

    Returns
    -------
    ClosedForm
        The ``(n, n)`` values, the step counts, the worths ``W_T`` and the chosen targets.
    """
    if not isinstance(world, Gridworld):
        raise fail("world", "a Gridworld", world)
    gamma = check_gamma(gamma, allow_one=False)
    special = _special(world)
    cells = {cell for cell, _, _ in special.values()}
    if any(prime in cells for _, prime, _ in special.values()):
        raise ValueError("the closed form needs A' and B' to be ordinary cells")
    names = list(special)
    k = {name: _steps_to_reward(world, name) for name in names}
    steps = {f"{src}'->{dst}": k[dst][special[src][1]] for src in names for dst in names}
    reward = np.array([special[name][2] for name in names])
    best_w, best_choice = None, None
    for choice in itertools.product(range(len(names)), repeat=len(names)):
        M = np.zeros((len(names), len(names)))
        for i, j in enumerate(choice):
            kk = steps[f"{names[i]}'->{names[j]}"]
            if np.isfinite(kk):
                M[i, j] = gamma**kk
        w = np.linalg.solve(np.eye(len(names)) - M, reward)
        if best_w is None or np.all(w >= best_w - 1e-12) and np.any(w > best_w + 1e-12):
            best_w, best_choice = w, choice
    assert best_w is not None and best_choice is not None
    n = world.size
    candidates = np.stack(
        [
            np.where(np.isfinite(k[name]), gamma ** (k[name] - 1) * best_w[i], -np.inf)
            for i, name in enumerate(names)
        ]
    )
    values = candidates.max(axis=0)
    # A cell whose every action jumps (main reading: A, B) is worth exactly its own W.
    if world.interpretation == "in":
        for i, name in enumerate(names):
            values[special[name][0]] = best_w[i]
    # The winner must be a fixed point: W_T = R_T + gamma v*(T').
    primes = np.array([values[special[name][1]] for name in names])
    if not np.allclose(best_w, reward + gamma * primes, rtol=1e-12, atol=1e-12):
        raise RuntimeError("closed form is not self-consistent; the gridworld is unusual")
    return ClosedForm(
        values=values.reshape(n, n),
        steps={key: int(v) if np.isfinite(v) else -1 for key, v in steps.items()},
        worth={name: float(best_w[i]) for i, name in enumerate(names)},
        target={name: names[j] for name, j in zip(names, best_choice, strict=True)},
        steps_to={
            name: np.where(np.isfinite(k[name]), k[name], -1).astype(int).reshape(n, n)
            for name in names
        },
        value_via={name: candidates[i].reshape(n, n) for i, name in enumerate(names)},
    )


def heads_for(closed: ClosedForm) -> list[list[str]]:
    """``[row][col]``: the special cell (``"A"``, ``"B"``) each cell's best plan heads for.

    ``"both"`` where the two plans are worth exactly the same (a tie is exact, no tolerance).
    """
    va, vb = closed.value_via["A"], closed.value_via["B"]
    n = va.shape[0]
    return [
        ["A" if va[r, c] > vb[r, c] else "B" if vb[r, c] > va[r, c] else "both" for c in range(n)]
        for r in range(n)
    ]


# --- trajectories ---------------------------------------------------------------------------


def optimal_trajectory(
    world: Gridworld,
    mask: np.ndarray,
    v_star: np.ndarray,
    gamma: float,
    start: Cell,
    horizon: int,
) -> Trajectory:
    """Follow the optimal policy (deterministic tie-break) for ``horizon`` steps from ``start``.

    The action in each cell is :func:`bellman.planning.greedy_action` of the optimal-action
    mask (north, then south, east, west on ties); the move is the environment's own
    :meth:`~bellman.envs.gridworld.Gridworld.step`.
    """
    if not isinstance(world, Gridworld):
        raise fail("world", "a Gridworld", world)
    actions = greedy_action(mask)
    flat_v = as_array(v_star, "v_star").ravel()
    if flat_v.shape != (world.n_states,):
        raise ValueError(f"v_star must hold {world.n_states} values, got {flat_v.size}")
    gamma = check_gamma(gamma)
    horizon = as_int(horizon, "horizon", minimum=0)
    cell = world.check_cell(start, "start")
    cells, names, rewards = [cell], [], []
    for _ in range(horizon):
        a = int(actions[world.state(cell)])
        cell, reward = world.step(cell, a)
        cells.append(cell)
        names.append(ACTIONS[a])
        rewards.append(reward)
    discounts = gamma ** np.arange(horizon)
    ret = float(np.dot(discounts, rewards))
    boot = ret + gamma**horizon * float(flat_v[world.state(cell)])
    return Trajectory((cells[0][0], cells[0][1]), cells, names, rewards, ret, boot)


def draw_starts(n_cells: int, size: int, n_starts: int, seed: int) -> list[Cell]:
    """``n_starts`` distinct start cells drawn uniformly with ``default_rng(seed)``."""
    n_cells = as_int(n_cells, "n_cells", minimum=1)
    size = as_int(size, "size", minimum=1)
    n_starts = as_int(n_starts, "n_starts", minimum=0, maximum=n_cells)
    rng = np.random.default_rng(as_int(seed, "seed", minimum=0))
    states = rng.choice(n_cells, size=n_starts, replace=False)
    return [tuple(int(x) for x in divmod(int(s), size)) for s in states]  # type: ignore[misc]


# --- the study ------------------------------------------------------------------------------


def vi_errors(
    world: Gridworld, gamma: float, tol: float, max_iter: int
) -> tuple[np.ndarray, np.ndarray]:
    """``||V_t - V*||_inf`` for every iterate of value iteration from ``V_0 = 0``, and residuals.

    ``V*`` comes from policy iteration (exact linear solves), not from value iteration.
    Returns the errors ``(T + 1,)`` for ``t = 0 .. T`` and the residuals
    ``||V_t - V_{t-1}||_inf`` ``(T,)`` for ``t = 1 .. T`` (the stopping rule's input).
    """
    if not isinstance(world, Gridworld):
        raise fail("world", "a Gridworld", world)
    mdp = world.to_mdp(gamma)
    v_ref = policy_iteration(mdp).values
    vi = value_iteration(mdp, tol=tol, max_iter=max_iter, record_history=True)
    assert vi.history is not None
    return np.max(np.abs(vi.history - v_ref[None, :]), axis=1), vi.residuals


def bound_record(
    errors: np.ndarray, residuals: np.ndarray, gamma: float, v_star: np.ndarray
) -> dict[str, Any]:
    """What the report reads off the error curve of value iteration at one discount.

    With ``e_t = ||V_t - v*||_inf`` (``errors``, ``t = 0 .. T``), the bound ``b_t = gamma^t
    e_0`` of Q5 and the a-posteriori estimate ``a_t = gamma / (1 - gamma) ||V_t - V_{t-1}||``
    (``t = 1 .. T``): ``max_excess = max_t (e_t - b_t)`` and ``above_bound``, the number of
    ``t`` with ``e_t > b_t`` (rounding only, when the bound holds); ``ratio_gap = max |e_t /
    b_t - 1|`` over the ``t`` with ``e_t > RATIO_FLOOR``; ``estimate_margin = min_t (a_t -
    e_t)``; the last two estimates (the stopping rule crosses ``tol`` between them);
    ``sweeps_times_log = T log(1 / gamma)``; ``initial_error_cells``, the cells where
    ``|v*|`` (= ``|V_0 - v*|`` from ``V_0 = 0``) is largest.
    """
    errors, residuals = np.asarray(errors, float), np.asarray(residuals, float)
    bound = errors[0] * gamma ** np.arange(errors.size)
    keep = errors > RATIO_FLOOR
    estimate = gamma / (1.0 - gamma) * residuals
    n = int(round(np.sqrt(v_star.size)))
    top = np.argwhere(np.abs(v_star) == np.max(np.abs(v_star)))
    return {
        "ratio_floor": RATIO_FLOOR,
        "ratio_gap": float(np.max(np.abs(errors[keep] / bound[keep] - 1.0))),
        "max_excess": float(np.max(errors - bound)),
        "above_bound": int(np.sum(errors > bound)),
        "iterates": int(errors.size),
        "estimate_margin": float(np.min(estimate - errors[1:])),
        "estimate_last": float(estimate[-1]),
        "estimate_before_last": float(estimate[-2]) if estimate.size > 1 else None,
        "sweeps_times_log": float(residuals.size * np.log(1.0 / gamma)),
        "initial_error_cells": [list(divmod(int(s), n)) for s in top.ravel()],
    }


def run(config: OptimalGridworldConfig = OptimalGridworldConfig()) -> OptimalGridworldResult:
    """Solve the gridworld optimally in both readings; trajectories, error curves, closed forms."""
    if not isinstance(config, OptimalGridworldConfig):
        raise fail("config", "an OptimalGridworldConfig", config)
    size = Gridworld().size
    starts = draw_starts(size * size, size, config.n_starts, config.seed)
    solved = {}
    for interp in config.interpretations:
        world = Gridworld(interpretation=interp)
        mdp = world.to_mdp(config.gamma)
        vi = value_iteration(mdp, tol=config.tol, max_iter=config.max_iter)
        pi = policy_iteration(mdp)
        in_place = value_iteration_in_place(mdp, tol=config.tol, max_iter=config.max_iter)
        trajectories = [
            optimal_trajectory(world, vi.policy, vi.values, config.gamma, s, config.horizon)
            for s in starts
        ]
        by_gamma, diff_by_gamma = {}, {}
        for g in sorted({*config.bound_gammas, config.gamma}):
            cf = closed_form_values(world, g)
            v_g = value_iteration(world.to_mdp(g), tol=config.tol, max_iter=config.max_iter)
            by_gamma[g] = cf
            diff_by_gamma[g] = float(np.max(np.abs(cf.values - world.grid(v_g.values))))
        solved[interp] = SolvedGridworld(
            world, vi, pi, in_place, trajectories, by_gamma[config.gamma], by_gamma, diff_by_gamma
        )
    errors, residuals, bounds, in_place_sweeps = {}, {}, {}, {}
    for g in sorted({*config.bound_gammas, config.gamma}):
        errors[g], residuals[g] = vi_errors(Gridworld(), g, config.tol, config.max_iter)
        mdp = Gridworld().to_mdp(g)
        v_ref = policy_iteration(mdp).values
        bounds[g] = bound_record(errors[g], residuals[g], g, v_ref)
        in_place_sweeps[g] = value_iteration_in_place(
            mdp, tol=config.tol, max_iter=config.max_iter
        ).iterations
    return OptimalGridworldResult(
        config, solved, starts, errors, residuals, bounds, in_place_sweeps
    )
