"""Reference implementations and shared configurations for the tests.

Independent reference implementations (plain loops, no vectorization), and the small
hand-computable configurations several test files share.
"""

from __future__ import annotations

import numpy as np
import pytest

from bellman.experiments.cartpole import CartPoleConfig
from bellman.learning.schedules import Constant
from bellman.mdp import FiniteMDP


def reward_array(mdp: FiniteMDP) -> np.ndarray:
    """``R[s, a, s']`` even when the MDP stores ``R[s, a]``."""
    if mdp.R.ndim == 3:
        return np.asarray(mdp.R)
    return np.repeat(np.asarray(mdp.R)[:, :, None], mdp.n_states, axis=2)


def recursion_rhs_loops(mdp: FiniteMDP, pi: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``sum_a pi(a|s) sum_s' P(s'|s,a) [R_a(s,s') + gamma v(s')]`` by explicit loops (Q1)."""
    P = np.asarray(mdp.P)
    R = reward_array(mdp)
    out = np.zeros(mdp.n_states)
    for s in range(mdp.n_states):
        total = 0.0
        for a in range(mdp.n_actions):
            inner = 0.0
            for s2 in range(mdp.n_states):
                inner += P[s, a, s2] * (R[s, a, s2] + mdp.gamma * v[s2])
            total += pi[s, a] * inner
        out[s] = total
    return out


def monte_carlo_returns(
    mdp: FiniteMDP, pi: np.ndarray, start: int, n_episodes: int, horizon: int, rng
) -> np.ndarray:
    """Discounted returns of ``n_episodes`` rollouts from ``start``, truncated at ``horizon``.

    Sampled step by step from ``P`` and ``pi`` (vectorized over episodes only).
    """
    P = np.asarray(mdp.P)
    R = reward_array(mdp)
    states = np.full(n_episodes, start)
    returns = np.zeros(n_episodes)
    discount = 1.0
    cum_pi = np.cumsum(pi, axis=1)
    cum_P = np.cumsum(P, axis=2)
    for _ in range(horizon):
        u = rng.random(n_episodes)
        actions = np.minimum((u[:, None] > cum_pi[states]).sum(axis=1), mdp.n_actions - 1)
        u = rng.random(n_episodes)
        nxt = np.minimum((u[:, None] > cum_P[states, actions]).sum(axis=1), mdp.n_states - 1)
        returns += discount * R[states, actions, nxt]
        discount *= mdp.gamma
        states = nxt
    return returns


def one_state_cartpole_config(n_episodes: int, seeds: tuple[int, ...]) -> CartPoleConfig:
    """CartPole with no variable binned (one state), alpha = 1, gamma = 0.5, Q0 = 10, greedy.

    Every update is then computable by hand: ``Q(a) <- R + 0.5 max Q`` (or ``R`` at a
    termination). No evaluation episodes.
    """
    return CartPoleConfig(
        bins=(1, 1, 1, 1),
        low=(0, 0, 0, 0),
        high=(0, 0, 0, 0),
        gamma=0.5,
        alpha=Constant(1.0),
        epsilon=Constant(0.0),
        q_init=10.0,
        n_episodes=n_episodes,
        eval_episodes=0,
        seeds=seeds,
    )


def parse_macros(tex: str) -> dict[str, str]:
    r"""``{name: body}`` of every ``\newcommand{\name}{body}`` line a section renderer wrote."""
    import re

    out = {}
    for line in tex.splitlines():
        m = re.fullmatch(r"\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}", line)
        if m:
            if m.group(1) in out:
                raise AssertionError(f"macro \\{m.group(1)} is defined twice")
            out[m.group(1)] = m.group(2)
    return out


class StubGenerator(np.random.Generator):
    """A Generator whose ``random(size)`` returns prescribed uniforms (in order, reshaped).

    Records the sizes asked for, so a test can check how many uniforms a function draws.
    """

    def __init__(self, values) -> None:
        super().__init__(np.random.PCG64(0))
        self.values = np.asarray(values, dtype=float)
        self.sizes: list[tuple[int, ...]] = []

    def random(self, size=None, dtype=np.float64, out=None):  # noqa: D102
        self.sizes.append(tuple(np.atleast_1d(size)))
        return self.values.reshape(size)


def raises_exactly(message: str, fn, *args, exc: type[Exception] = ValueError, **kwargs) -> None:
    """``fn(*args, **kwargs)`` raises ``exc`` whose message is exactly ``message``."""
    with pytest.raises(exc) as info:
        fn(*args, **kwargs)
    assert str(info.value) == message


def spoil(data: dict, path: tuple[str, ...], at: tuple[int, ...], value) -> None:
    """Put ``value`` at ``data[path...][at...]``: one entry of a table of results, in place."""
    node = data
    for part in (*path, *at[:-1]):
        node = node[part]
    node[at[-1]] = value


def refuses_read(render, results: dict, key: str, expected: str, got: str = "") -> None:
    """``render(results)`` refuses the table at ``key`` with lookup's message (file: results.json).

    The message is ``results.json: key '<key>' must be <expected>, got <found>``, as
    :func:`bellman.reporting.results.lookup` documents it; ``got`` checks its end when given.
    """
    import re

    from bellman.reporting.results import ResultsError, view

    start = f"results.json: key '{key}' must be {expected}, got "
    pattern = "^" + re.escape(start + got) + ("$" if got else "")
    with pytest.raises(ResultsError, match=pattern):
        render(view(results, "results.json"))


def fixed_by_hand(x: float, digits: int) -> str:
    """``digits`` decimals and no ``-0``: the convention of the report's numbers, written out."""
    text = f"{x:.{digits}f}"
    return text.lstrip("-") if float(text) == 0 else text


def sci_by_hand(x: float, digits: int) -> str:
    """``m \\times 10^{e}`` with ``digits`` decimals in the mantissa, ``0`` for 0, by hand."""
    if x == 0:
        return "0"
    mant, exp = f"{x:.{digits}e}".split("e")
    return f"{mant} \\times 10^{{{int(exp)}}}"


def figure2_step(cell: tuple[int, int], action: str) -> tuple[tuple[int, int], float]:
    """The gridworld of the assignment's Figure 2 (main reading), by hand: next cell, reward.

    From A = (0,1) every action leads to A' = (4,1) and pays +10; from B = (0,3) to B' = (2,3),
    +5; a move off the 5 x 5 board stays put and pays -1; every other move pays 0.
    """
    if cell == (0, 1):
        return (4, 1), 10.0
    if cell == (0, 3):
        return (2, 3), 5.0
    dr, dc = {"north": (-1, 0), "south": (1, 0), "east": (0, 1), "west": (0, -1)}[action]
    r, c = cell[0] + dr, cell[1] + dc
    if 0 <= r < 5 and 0 <= c < 5:
        return (r, c), 0.0
    return cell, -1.0


class RecordingBar:
    """A stand-in progress bar: the keyword arguments it was made with, and how far it went."""

    def __init__(self, **kwargs) -> None:
        self.kwargs, self.n = kwargs, 0

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> bool:
        return False

    def update(self, k: int = 1) -> None:
        """Advance by ``k`` steps, as tqdm's ``update``."""
        self.n += k


def record_progress_bars(monkeypatch, module) -> list[RecordingBar]:
    """Make ``module.progress_bar`` return :class:`RecordingBar`\\ s; the list of those made."""
    made: list[RecordingBar] = []

    def make(**kwargs) -> RecordingBar:
        made.append(RecordingBar(**kwargs))
        return made[-1]

    monkeypatch.setattr(module, "progress_bar", make)
    return made
