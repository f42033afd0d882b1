"""The gridworld of the homework's Figure 2 (Sutton & Barto 2018, Example 3.5).

Description
-----------
An ``n x n`` grid (5 x 5 in the homework). Cells are ``(row, col)``, row 0 at the top (north),
column 0 at the left (west); the state index is ``s = n * row + col``.

Action Space
------------
Four actions, in this order everywhere: ``north``, ``south``, ``east``, ``west``.

Rewards and dynamics (deterministic)
------------------------------------
- Main interpretation (``"in"``): any action taken IN the special cell A gives +10 and moves
  the agent to A'; any action taken in B gives +5 and moves it to B'.
- Alternate interpretation (``"enter"``): an action that would move the agent INTO A gives
  +10 and lands it in A' instead (likewise B: +5, lands in B'); actions taken in A or B are
  ordinary moves.
- A move off the board leaves the position unchanged and gives -1; every other move gives 0.

Examples
--------
>>> g = Gridworld()
>>> g.step((0, 1), "south")      # in A: any action jumps to A' with +10
((4, 1), 10.0)
>>> g.step((0, 0), "north")      # off the board: stay, -1
((0, 0), -1.0)
>>> Gridworld(interpretation="enter").step((0, 0), "east")   # moving into A
((4, 1), 10.0)
>>> g.to_mdp(0.9).n_states
25
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from bellman.mdp import FiniteMDP
from bellman.validation import as_bool, as_choice, as_float, as_int, fail

ACTIONS: tuple[str, ...] = ("north", "south", "east", "west")
#: Row and column change of each action, in the order of :data:`ACTIONS`.
MOVES: tuple[tuple[int, int], ...] = ((-1, 0), (1, 0), (0, 1), (0, -1))
INTERPRETATIONS = ("in", "enter")

Cell = tuple[int, int]


@dataclass(frozen=True)
class Gridworld:
    """The homework's gridworld as a small immutable description.

    Parameters
    ----------
    size
        Side length ``n`` of the square grid.
    a, a_prime, b, b_prime
        The special cells and their targets.
    reward_a, reward_b
        Rewards of the A and B jumps.
    off_board
        Reward of a move off the board (the position is unchanged).
    interpretation
        ``"in"`` (main: actions taken in A/B jump) or ``"enter"`` (moves into A/B jump).
    """

    size: int = 5
    a: Cell = (0, 1)
    a_prime: Cell = (4, 1)
    b: Cell = (0, 3)
    b_prime: Cell = (2, 3)
    reward_a: float = 10.0
    reward_b: float = 5.0
    off_board: float = -1.0
    interpretation: str = "in"

    def __post_init__(self) -> None:
        # Checked and stored in canonical types (int, float, tuple of int), numpy ones alike.
        object.__setattr__(self, "size", as_int(self.size, "size", minimum=2))
        object.__setattr__(
            self,
            "interpretation",
            as_choice(self.interpretation, "interpretation", INTERPRETATIONS),
        )
        for name in ("reward_a", "reward_b", "off_board"):
            object.__setattr__(self, name, as_float(getattr(self, name), name))
        for name in ("a", "a_prime", "b", "b_prime"):
            object.__setattr__(self, name, self.check_cell(getattr(self, name), name))
        if self.a == self.b:
            raise ValueError(f"A and B must be different cells, both are {self.a}")

    def check_cell(self, cell: object, name: str = "cell") -> Cell:
        """``cell`` as a ``(row, col)`` tuple of two Python ints inside the grid.

        A tuple, a list or a 1-d integer array of two coordinates is a cell (results.json
        stores cells as lists); anything else -- floats, bools, strings, a list of cells, a
        cell off the grid -- is refused with a ``ValueError`` naming ``name`` and showing
        the value as it was given.
        """
        listed = isinstance(cell, list) or (isinstance(cell, np.ndarray) and cell.ndim == 1)
        coords = tuple(cell) if listed else cell
        expected = f"a (row, col) cell of two integers inside the {self.size}x{self.size} grid"
        ok = (
            isinstance(coords, tuple)
            and len(coords) == 2
            and all(
                isinstance(x, int | np.integer) and not isinstance(x, bool | np.bool_)
                for x in coords
            )
            and 0 <= coords[0] < self.size
            and 0 <= coords[1] < self.size
        )
        if not ok:
            raise fail(name, expected, cell)
        return (int(coords[0]), int(coords[1]))

    @property
    def n_states(self) -> int:
        """Number of cells."""
        return self.size * self.size

    def state(self, cell: Cell) -> int:
        """State index ``s = n * row + col`` of a cell."""
        cell = self.check_cell(cell)
        return cell[0] * self.size + cell[1]

    def cell(self, s: int) -> Cell:
        """Cell ``(row, col)`` of a state index."""
        s = as_int(s, "state")
        if not 0 <= s < self.n_states:
            raise ValueError(f"state must lie in [0, {self.n_states}), got {s}")
        return divmod(s, self.size)

    @staticmethod
    def action_index(action: str | int) -> int:
        """Index of an action given by name (or by index); unknown actions are refused."""
        if isinstance(action, str):
            if action not in ACTIONS:
                raise ValueError(f"unknown action {action!r}; known actions are {list(ACTIONS)}")
            return ACTIONS.index(action)
        if (
            isinstance(action, int | np.integer)
            and not isinstance(action, bool | np.bool_)
            and 0 <= action < len(ACTIONS)
        ):
            return int(action)
        raise ValueError(f"unknown action {action!r}; known actions are {list(ACTIONS)}")

    def step(self, cell: Cell, action: str | int) -> tuple[Cell, float]:
        """The deterministic move: ``(next cell, reward)`` for ``action`` taken in ``cell``."""
        cell = self.check_cell(cell)
        a = self.action_index(action)
        if self.interpretation == "in":
            if cell == self.a:
                return self.a_prime, float(self.reward_a)
            if cell == self.b:
                return self.b_prime, float(self.reward_b)
        dr, dc = MOVES[a]
        r, c = cell[0] + dr, cell[1] + dc
        if not (0 <= r < self.size and 0 <= c < self.size):
            return cell, float(self.off_board)
        if self.interpretation == "enter":
            if (r, c) == self.a:
                return self.a_prime, float(self.reward_a)
            if (r, c) == self.b:
                return self.b_prime, float(self.reward_b)
        return (r, c), 0.0

    def tables(self) -> tuple[np.ndarray, np.ndarray]:
        """``next_state[s, a]`` and ``reward[s, a]`` for every state and action (vectorized)."""
        n = self.size
        rows, cols = np.divmod(np.arange(n * n), n)
        dr = np.array([m[0] for m in MOVES])
        dc = np.array([m[1] for m in MOVES])
        nr = rows[:, None] + dr[None, :]
        nc = cols[:, None] + dc[None, :]
        off = (nr < 0) | (nr >= n) | (nc < 0) | (nc >= n)
        nxt = np.where(off, (rows * n + cols)[:, None], nr * n + nc)
        rew = np.where(off, float(self.off_board), 0.0)
        sa, sap = self.state(self.a), self.state(self.a_prime)
        sb, sbp = self.state(self.b), self.state(self.b_prime)
        if self.interpretation == "in":
            nxt[sa], rew[sa] = sap, self.reward_a
            nxt[sb], rew[sb] = sbp, self.reward_b
        else:
            into_a, into_b = (nxt == sa) & ~off, (nxt == sb) & ~off
            nxt = np.where(into_a, sap, np.where(into_b, sbp, nxt))
            rew = np.where(into_a, self.reward_a, np.where(into_b, self.reward_b, rew))
        return nxt.astype(np.int64), rew.astype(float)

    def to_mdp(self, gamma: float = 0.9, sparse: bool | None = None) -> FiniteMDP:
        """The gridworld as a :class:`~bellman.mdp.FiniteMDP` with ``R[s, a]`` rewards.

        Dense ``P[s, a, s']`` by default; sparse ``(S*A, S)`` when ``sparse`` is true or, when
        ``sparse`` is ``None``, for grids of more than 2000 cells.
        """
        if sparse is not None:
            sparse = as_bool(sparse, "sparse")
        nxt, rew = self.tables()
        n_s, n_a = self.n_states, len(ACTIONS)
        if sparse is None:
            sparse = n_s > 2000
        # Row-major, s = n * row + col, without a per-state method call (1e6 states at n = 1000).
        names = tuple(f"({r},{c})" for r in range(self.size) for c in range(self.size))
        if sparse:
            P = sp.csr_array(
                (np.ones(n_s * n_a), (np.arange(n_s * n_a), nxt.ravel())), shape=(n_s * n_a, n_s)
            )
        else:
            P = np.zeros((n_s, n_a, n_s))
            P[np.arange(n_s)[:, None], np.arange(n_a)[None, :], nxt] = 1.0
        return FiniteMDP(P, rew, gamma, ACTIONS, names)

    def grid(self, values: np.ndarray) -> np.ndarray:
        """Reshape ``(S,)`` state values into the ``(n, n)`` grid, ``[row][col]``."""
        if isinstance(values, str | bytes) or values is None:
            raise fail("values", f"an array of {self.n_states} values", values)
        values = np.asarray(values)
        if values.ndim == 0 or values.shape[0] != self.n_states:
            raise ValueError(f"expected {self.n_states} values, got shape {values.shape}")
        return values.reshape((self.size, self.size) + values.shape[1:])
