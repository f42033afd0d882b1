"""Valid variants are accepted and give the same answer: numpy scalars, lists, tuples, arrays.

Each case computes a result twice, from the canonical Python input and from a variant, and
requires equal results (exactly: the variants denote the same numbers). The cases of the
algorithms, environments and learners are in tests/{algorithms,envs,learning}/; what is left
here are the studies' configs and the reporting helpers.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.experiments.cartpole import CartPoleConfig
from bellman.experiments.chain import ChainConfig
from bellman.experiments.optimal_gridworld import OptimalGridworldConfig, draw_starts
from bellman.experiments.policy_evaluation import PolicyEvaluationConfig
from bellman.experiments.random_walk import BiasVarianceConfig, RandomWalkConfig
from bellman.experiments.scale import ScaleConfig
from bellman.reporting.results import lookup
from bellman.reporting.tex import fmt, fmt_int, fmt_sci


def _same(a, b):
    if hasattr(a, "values") and hasattr(a, "iterations"):
        assert_array_equal(a.values, b.values)
        assert a.iterations == b.iterations
    elif dataclasses.is_dataclass(a):  # a config stores the canonical Python types too
        assert a == b
        assert [type(getattr(b, f.name)) for f in dataclasses.fields(a)] == [
            type(getattr(a, f.name)) for f in dataclasses.fields(a)
        ]
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert_array_equal(a, b)
    else:
        assert a == b


VARIANTS = [
    (
        "cfg-chain-np",
        lambda: ChainConfig().to_dict(),
        lambda: ChainConfig(n_episodes=np.int64(2000), gamma=np.float64(0.9)).to_dict(),
    ),
    (
        "cfg-cartpole-np",
        lambda: CartPoleConfig(),
        lambda: CartPoleConfig(
            **{f: np.int64(getattr(CartPoleConfig(), f)) for f in ("n_episodes", "eval_episodes")}
        ),
    ),
    (
        "cfg-og-list",
        lambda: OptimalGridworldConfig(),
        lambda: OptimalGridworldConfig(
            bound_gammas=[0.5, 0.9, 0.99], interpretations=["in", "enter"]
        ),
    ),
    (
        "cfg-og-np",
        lambda: OptimalGridworldConfig(),
        lambda: OptimalGridworldConfig(
            n_starts=np.int64(4), horizon=np.int32(12), max_iter=np.int64(100_000)
        ),
    ),
    (
        "cfg-pe-array-cell",
        lambda: PolicyEvaluationConfig().check_cell,
        lambda: PolicyEvaluationConfig(check_cell=np.array([2, 2])).check_cell,
    ),
    (
        "cfg-pe-list-gammas",
        lambda: PolicyEvaluationConfig().gammas,
        lambda: PolicyEvaluationConfig(gammas=[0.5, 0.9, 0.99]).gammas,
    ),
    (
        "cfg-rw-array-ns",
        lambda: RandomWalkConfig(),
        lambda: RandomWalkConfig(ns=np.array([1, 2, 4, 8, 16, 32, 64, 128, 256, 512])),
    ),
    (
        "cfg-rw-list-lambdas",
        lambda: RandomWalkConfig(),
        lambda: RandomWalkConfig(lambdas=[0.0, 0.4, 0.8, 0.9, 0.95, 0.975, 0.99, 1]),
    ),
    (
        "cfg-bv-np",
        lambda: BiasVarianceConfig(),
        lambda: BiasVarianceConfig(n_samples=np.int64(2000), noise_scale=np.float64(0.5)),
    ),
    (
        "cfg-scale-array",
        lambda: ScaleConfig(),
        lambda: ScaleConfig(sizes=np.array([5, 10, 20, 40, 100, 200, 400, 1000])),
    ),
    ("cfg-scale-np", lambda: ScaleConfig(), lambda: ScaleConfig(gamma=np.float64(0.9))),
    (
        "draw-starts-np",
        lambda: draw_starts(25, 5, 4, 3),
        lambda: draw_starts(np.int64(25), 5, np.int64(4), np.uint32(3)),
    ),
    ("lookup-int-as-number", lambda: 3.0, lambda: lookup({"a": 3}, "a", "number")),
    (
        "lookup-array-of-ints",
        lambda: np.array([[1.0, 2.0]]),
        lambda: lookup({"a": [[1, 2]]}, "a", shape=(1, 2)),
    ),
    ("fmt-np-float", lambda: fmt(0.25, 2), lambda: fmt(np.float64(0.25), 2)),
    ("fmt-np-int", lambda: fmt_int(65000), lambda: fmt_int(np.int64(65000))),
    ("fmt-sci-np", lambda: fmt_sci(1.5e-3), lambda: fmt_sci(np.float32(1.5e-3).item())),
]


@pytest.mark.parametrize(
    ("canonical", "variant"), [pytest.param(c, v, id=n) for n, c, v in VARIANTS]
)
def test_validation_valid_variants_give_the_same_answer(canonical, variant):
    _same(canonical(), variant())


@pytest.mark.parametrize(
    "config",
    [
        CartPoleConfig,
        ChainConfig,
        OptimalGridworldConfig,
        PolicyEvaluationConfig,
        BiasVarianceConfig,
        RandomWalkConfig,
        ScaleConfig,
    ],
)
def test_validation_configs_store_numpy_numbers_as_python_numbers(config):
    default = config()
    numbers = {
        f.name: getattr(default, f.name)
        for f in dataclasses.fields(default)
        if type(getattr(default, f.name)) in (int, float)
    }
    given = {k: np.int64(v) if type(v) is int else np.float64(v) for k, v in numbers.items()}
    stored = config(**given)
    assert {k: (type(getattr(stored, k)), getattr(stored, k)) for k in numbers} == {
        k: (type(v), v) for k, v in numbers.items()
    }
