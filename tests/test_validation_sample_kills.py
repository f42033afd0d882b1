"""Refusals of the shared argument checks, message by message (mutation sample survivors).

Each expected message is the package's pattern ``name must be <expected>, got <value> (<type>)``
written out by hand for the value passed (an array is shown as its elements, shape and dtype).
"""

from __future__ import annotations

import numpy as np

from bellman.envs.gridworld import Gridworld
from bellman.mdp import FiniteMDP
from bellman.planning import greedy_action, policy_from_mask
from bellman.validation import as_choice, as_index_array
from helpers import raises_exactly as _raises


def test_validation_choice_is_refused_for_an_array_that_compares_equal():
    # np.array(["in"]) == "in" is array([True]): a choice must be a string, not such an array
    _raises(
        "interpretation must be one of 'in', 'enter', got ['in'] (array of shape (1,), dtype <U2)",
        as_choice,
        np.array(["in"]),
        "interpretation",
        ("in", "enter"),
    )
    _raises(
        "method must be one of 'auto', 'dense', got 1 (int)",
        as_choice,
        1,
        "method",
        ("auto", "dense"),
    )
    assert as_choice(np.str_("dense"), "method", ("auto", "dense")) == "dense"


def test_validation_index_refusals_name_the_expected_indices():
    _raises(
        "state must be integer indices in [0, 5), got 'a' (str)", as_index_array, "a", "state", 5
    )
    _raises(
        "state must be integer indices in [0, 3), got [1.5] (list)",
        as_index_array,
        [1.5],
        "state",
        3,
    )
    _raises("state must hold integer indices in [0, 3), got 3", as_index_array, [0, 3], "state", 3)


def test_q3_gridworld_interpretation_is_stored_as_a_python_string():
    g = Gridworld(interpretation=np.str_("enter"))
    assert type(g.interpretation) is str and g.interpretation == "enter"
    assert g == Gridworld(interpretation="enter")


def test_q4_mask_refusal_shows_the_string_it_was_given():
    expected = "mask must be an (S, A) boolean array with at least one True per row, got {}"
    _raises(expected.format("'mask' (str)"), greedy_action, "mask")
    _raises(expected.format("b'xy' (bytes)"), policy_from_mask, b"xy")


def test_validation_choice_among_numbers_needs_the_same_type():
    # as_choice's rule: the type must match, so 2 is one of (1, 2) but 2.0 and True are not
    assert as_choice(2, "order", (1, 2)) == 2
    _raises("order must be one of 1, 2, got 2.0 (float)", as_choice, 2.0, "order", (1, 2))
    _raises("order must be one of 1, 2, got True (bool)", as_choice, True, "order", (1, 2))


def test_q2_mdp_stores_gamma_as_a_python_float():
    # a numpy gamma is checked and stored as the float it stands for: 0.5 is exact in float32
    P = np.array([[[1.0]]])
    mdp = FiniteMDP(P=P, R=np.zeros((1, 1)), gamma=np.float32(0.5), action_names=("stay",))
    assert type(mdp.gamma) is float and mdp.gamma == 0.5
    assert type(FiniteMDP(P=P, R=np.zeros((1, 1)), gamma=1, action_names=("stay",)).gamma) is float
