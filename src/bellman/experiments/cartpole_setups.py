"""The CartPole setups of Q7(ii): the assignment's, the path from it to ours, two public ones.

*The assignment's setup* (:func:`assignment_config`) is the candidate that
:mod:`bellman.experiments.cartpole_search` chose on tuning seeds: all four variables binned
(3 x 3 x 4 x 4; the cart position and the pole angle as the assignment suggests, and both
velocities, because the two positions alone are not a Markov state: the same (x, theta) is
followed by a fall to the left or to the right depending on which way the pole is already
turning), Q0 = 0, epsilon-greedy from epsilon = 1 decayed linearly to 0.01, alpha decayed
linearly from 0.5 to 0.05, gamma = 1, no mirror, a fixed budget of episodes.

*The path* (:func:`path_configs`) changes one thing at a time from the assignment's setup to
ours (:func:`bellman.experiments.cartpole.ours_config`): our discount, no random actions
(epsilon = 0), the optimistic start (exploration by optimism instead of by chance), a constant
alpha, our grid, and last the mirrored updates. The mirror uses what we know about CartPole --
its equations of motion are odd under reflecting the state and the push -- which an agent
told nothing about its environment does not have; so every mirrored result has the same setup
without the mirror beside it.

*Public setups* (:func:`chan_config`, :func:`mutsch_config`): two published tabular agents,
re-implemented from their descriptions and run by us on the same seeds and evaluation
(the numbers are our measurements, not theirs):

- Matthew Chan, "Cart-Pole Balancing with Q-Learning",
  https://medium.com/@tuzzer/cart-pole-balancing-with-q-learning-b54c6068d947
- Ferdinand Mütsch, "CartPole with Q-Learning - First experiences with OpenAI Gym",
  https://dev.to/n1try/cartpole-with-q-learning---first-experiences-with-openai-gym

Both map a value to bucket ``round((n - 1) (v - lo) / (hi - lo))`` clipped to ``[0, n - 1]``:
end buckets half as wide as the inner ones. That is exactly an equal-width grid of ``n``
bins on ``[lo - h, hi + h]`` with ``h = (hi - lo) / (2 (n - 1))`` (:func:`rounding_bounds`),
which is how they are re-implemented (up to values exactly on an edge, where Python's round
goes to the even bucket; probability 0). Two differences stay and are stated in the report:
their code ran CartPole-v0 (200-frame episodes) and bootstrapped from the state after a fall;
ours runs CartPole-v1 (500 frames) and stops the bootstrap at a termination.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from bellman.envs.cartpole import THETA_THRESHOLD
from bellman.experiments import cartpole_search
from bellman.experiments.cartpole import CartPoleConfig, ours_config
from bellman.learning.schedules import LogarithmicDecay
from bellman.validation import as_int_sequence

#: The observation space's bounds of x and theta (gymnasium's CartPole-v1: 2 x 2.4 and 2 x 12 deg).
OBS_X = 4.8
OBS_THETA = 2 * THETA_THRESHOLD
#: Chan's and Mütsch's clips of the velocities: x_dot to +-0.5, theta_dot to +-50 deg/s.
PUBLIC_X_DOT = 0.5
PUBLIC_THETA_DOT = math.radians(50)

CHAN = {
    "author": "Matthew Chan",
    "title": "Cart-Pole Balancing with Q-Learning",
    "url": "https://medium.com/@tuzzer/cart-pole-balancing-with-q-learning-b54c6068d947",
    "original_env": "CartPole-v0",
    "original_max_frames": 200,
}
MUTSCH = {
    "author": "Ferdinand Mütsch",
    "title": "CartPole with Q-Learning -- First experiences with OpenAI Gym",
    "url": "https://dev.to/n1try/cartpole-with-q-learning---first-experiences-with-openai-gym",
    "original_env": "CartPole-v0",
    "original_max_frames": 200,
}


def rounding_bounds(
    bins: Sequence[int], low: Sequence[float], high: Sequence[float]
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Bounds of the equal-width grid that buckets values as ``round((n-1)(v-lo)/(hi-lo))``.

    The rounding rule puts interior edges at ``lo + (j - 1/2) w`` for ``j = 1..n-1`` with
    ``w = (hi - lo) / (n - 1)``: ``n`` bins whose end bins are open. An equal-width grid of
    ``n`` bins on ``[lo - w/2, hi + w/2]`` has its interior edges at the same places. A
    variable with one bin is left as it is.

    Examples
    --------
    >>> rounding_bounds((1, 1, 6, 3), (0, 0, 0, -1), (0, 0, 1, 1))
    ((0.0, 0.0, -0.1, -1.5), (0.0, 0.0, 1.1, 1.5))
    """
    bins = as_int_sequence(bins, "bins", minimum=1)
    lo_out, hi_out = [], []
    for n, lo, hi in zip(bins, low, high, strict=True):
        lo, hi = float(lo), float(hi)
        half = (hi - lo) / (2 * (n - 1)) if n > 1 else 0.0
        lo_out.append(lo - half)
        hi_out.append(hi + half)
    return tuple(lo_out), tuple(hi_out)


def _public_config(bins: tuple[int, int, int, int], **kw: Any) -> CartPoleConfig:
    low, high = rounding_bounds(
        bins,
        (-OBS_X, -PUBLIC_X_DOT, -OBS_THETA, -PUBLIC_THETA_DOT),
        (OBS_X, PUBLIC_X_DOT, OBS_THETA, PUBLIC_THETA_DOT),
    )
    return CartPoleConfig(bins=bins, low=low, high=high, q_init=0.0, mirror=False, **kw)


def chan_config(**overrides: Any) -> CartPoleConfig:
    """Matthew Chan's setup (see the module docstring for the citation), re-implemented.

    Buckets (1, 1, 6, 3) on (x, x_dot, theta, theta_dot) by rounding, x_dot clipped to +-0.5,
    theta_dot to +-50 deg/s, theta within the observation space's +-24 deg;
    ``alpha_t = max(0.1, min(0.5, 1 - log10((t+1)/25)))``,
    ``epsilon_t = max(0.01, min(1, 1 - log10((t+1)/25)))`` in episode t; gamma = 0.99; Q0 = 0.
    """
    base = dict(
        gamma=0.99,
        alpha=LogarithmicDecay(minimum=0.1, ratio=25, start=0.5),
        epsilon=LogarithmicDecay(minimum=0.01, ratio=25),
        name="chan",
    )
    return _public_config((1, 1, 6, 3), **{**base, **overrides})


def mutsch_config(**overrides: Any) -> CartPoleConfig:
    """Ferdinand Mütsch's setup (see the module docstring for the citation), re-implemented.

    Buckets (1, 1, 6, 12) by rounding on the bounds of :func:`chan_config`;
    ``alpha_t = epsilon_t = max(0.1, min(1, 1 - log10((t+1)/25)))``; gamma = 1; Q0 = 0.
    """
    base = dict(
        gamma=1.0,
        alpha=LogarithmicDecay(minimum=0.1, ratio=25),
        epsilon=LogarithmicDecay(minimum=0.1, ratio=25),
        name="mutsch",
    )
    return _public_config((1, 1, 6, 12), **{**base, **overrides})


def assignment_config(
    record: dict[str, Any], seeds: Sequence[int], eval_seed_base: int, **overrides: Any
) -> CartPoleConfig:
    """The candidate the recorded search chose (:func:`cartpole_search.chosen`), on ``seeds``.

    Raises
    ------
    ValueError
        If the record chose no candidate.
    """
    k = cartpole_search.chosen(record["candidates"])
    if k is None or k != record["chosen"]:
        raise ValueError(f"record must name the candidate its rule chooses, got {record['chosen']}")
    return cartpole_search.candidate_config(
        k, seeds=tuple(seeds), eval_seed_base=eval_seed_base, **{"name": "assignment", **overrides}
    )


#: The steps of the path from the assignment's setup to ours: (key, what changes, fields).
PATH_STEPS = (
    ("our_gamma", "our discount gamma = 0.99", ("gamma",)),
    ("no_epsilon", "no random actions (epsilon = 0)", ("epsilon",)),
    ("optimistic", "optimistic start Q0 = 1/(1-gamma)", ("q_init",)),
    ("constant_alpha", "constant step size", ("alpha",)),
    ("our_grid", "our grid (no cart-position bins)", ("bins", "low", "high")),
    ("mirror", "mirrored updates (uses CartPole's symmetry)", ("mirror",)),
)


def path_configs(
    assignment: CartPoleConfig, ours: CartPoleConfig, budget: int
) -> list[tuple[str, str, CartPoleConfig]]:
    """The path from ``assignment`` to ``ours``: ``[(key, what changed, config), ...]``.

    Row 0 is ``assignment``; each later row takes the fields of one step of
    :data:`PATH_STEPS` from ``ours``, so the last row has every hyperparameter of ours. Every
    row trains on the seeds and evaluation of ``assignment``, each seed until it meets
    CartPole-v1's solved bar or for at most ``budget`` episodes.

    Raises
    ------
    RuntimeError
        If the steps do not reach ``ours`` (a hyperparameter no step changes differs).
    """
    rule = dict(n_episodes=budget, stop_when_solved=True)
    current = assignment.replace(**rule)
    rows = [("assignment", "the assignment's setup", current)]
    for key, what, names in PATH_STEPS:
        current = current.replace(**{f: getattr(ours, f) for f in names}, name=key)
        rows.append((key, what, current))
    for f in ("bins", "low", "high", "gamma", "alpha", "epsilon", "q_init", "mirror"):
        if getattr(current, f) != getattr(ours, f):
            raise RuntimeError(f"the path does not reach our setup: {f} differs")
    return rows


def study_ours(seeds: Sequence[int], eval_seed_base: int, **overrides: Any) -> CartPoleConfig:
    """Our setup (:func:`~bellman.experiments.cartpole.ours_config`) on ``seeds``."""
    return ours_config(**{"seeds": tuple(seeds), "eval_seed_base": eval_seed_base, **overrides})


__all__ = [
    "CHAN",
    "MUTSCH",
    "PATH_STEPS",
    "assignment_config",
    "chan_config",
    "mutsch_config",
    "path_configs",
    "rounding_bounds",
    "study_ours",
]
