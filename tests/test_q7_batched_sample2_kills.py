"""Q7(ii), batched: the trainer's refusals and its slots, checked against its docstrings.

Written against a second random sample of mutants of ``bellman.experiments.cartpole_batched``
that the earlier Q7 tests let survive: ``train_many`` refuses what is not a sequence of
configs as a whole (not element by element), passes its ``slots`` on (refused when not a
positive integer, and the size of the vector environment it steps), and the check of
gymnasium's vector environment names the class it expects, quoted in full.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import bellman.experiments.cartpole as cp
import bellman.experiments.cartpole_batched as cb
from bellman.validation import describe
from helpers import raises_exactly as _raises

#: One-bin cart variables, 2 x 2 pole bins: 4 states, short episodes.
SMALL = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=2, seeds=(4,), eval_episodes=0)


# --- train_many refuses what is not a sequence of configs ---------------------------------------


@pytest.mark.parametrize(
    ("configs", "shown"),
    [
        ("peer", "'peer' (str)"),  # a string is a sequence, but of characters
        (b"ab", "b'ab' (bytes)"),
        (SMALL, None),  # one config, not a list of them
        (5, "5 (int)"),
    ],
)
def test_train_many_refuses_what_is_not_a_sequence_of_configs_as_a_whole(configs, shown):
    shown = describe(configs) if shown is None else shown
    _raises(f"configs must be a sequence of CartPoleConfig, got {shown}", cb.train_many, configs)


def test_train_many_refuses_an_iterable_that_is_not_a_sequence():
    # A set or a generator of configs has no order to put the results in: refused whole.
    with pytest.raises(ValueError, match=r"^configs must be a sequence of CartPoleConfig, got "):
        cb.train_many({SMALL})
    with pytest.raises(ValueError, match=r"^configs must be a sequence of CartPoleConfig, got "):
        cb.train_many(c for c in [SMALL])


# --- train_many passes its slots on ------------------------------------------------------------


@pytest.mark.parametrize(
    ("slots", "shown"), [(0, "0 (int)"), (-2, "-2 (int)"), (1.0, "1.0 (float)")]
)
def test_train_many_refuses_slots_that_are_not_a_positive_integer(slots, shown):
    _raises(f"slots must be an integer >= 1, got {shown}", cb.train_many, [SMALL], slots=slots)


def test_train_many_steps_as_many_sub_environments_as_slots_asked_for(monkeypatch):
    # Three agents (two configs) on one slot: the trainer's first vector environment has one
    # sub-environment and the seeds queue for it. By default it has one per agent (three).
    # Either way each agent is its scalar run.
    sizes = []
    real = cb._make_vec_env

    def recording(num_envs):
        sizes.append(num_envs)
        return real(num_envs)

    monkeypatch.setattr(cb, "_make_vec_env", recording)
    other = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=1, seeds=(2, 9), eval_episodes=0)
    out = cb.train_many([SMALL, other], slots=1, tail=0)
    assert sizes[0] == 1
    sizes.clear()
    again = cb.train_many([SMALL, other], tail=0)
    assert sizes[0] == 3
    for config, results, twins in zip([SMALL, other], out, again, strict=True):
        for seed, tr, twin in zip(config.seeds, results, twins, strict=True):
            scalar = cp.train(config, seed)
            assert tr.seed == twin.seed == seed
            assert_array_equal(tr.frames, scalar.frames)
            assert_array_equal(twin.frames, scalar.frames)
            assert_array_equal(tr.q, scalar.q)


# --- the check of gymnasium's vector environment -----------------------------------------------


@pytest.mark.parametrize(
    ("inner", "got"),
    [
        (SimpleNamespace(), "NoneType"),  # no state at all
        (SimpleNamespace(state=[0.0] * 4, prev_done=np.zeros(2), steps=np.zeros(2)), "list"),
        # the right arrays but a state of the wrong shape
        (
            SimpleNamespace(state=np.zeros((2, 4)), prev_done=np.zeros(2), steps=np.zeros(2)),
            "ndarray",
        ),
    ],
)
def test_a_vector_env_without_the_state_the_trainers_set_is_refused_in_full(inner, got):
    env = SimpleNamespace(unwrapped=inner, num_envs=2)
    _raises(
        "cannot set the starting states: gymnasium's CartPoleVectorEnv no longer keeps a "
        "(4, num_envs) float array `state` with `steps` and `prev_done` (got " + got + ")",
        cb._inner,
        env,
        exc=RuntimeError,
    )
