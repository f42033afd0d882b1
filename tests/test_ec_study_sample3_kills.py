"""EC: the bias-variance study refuses estimates that are not a tuple or list, in full.

Written against a third random sample of mutants of ``bellman.experiments.random_walk`` that
the earlier EC tests let survive: the config asks for "a non-empty tuple of 'zero',
'perturbed', 'true'" (a list is taken too); a set has no order to report the estimates in and
a dict's values would be dropped, so both are refused as a whole, not turned into a tuple.
"""

from __future__ import annotations

import pytest

from bellman.experiments.random_walk import BiasVarianceConfig
from helpers import raises_exactly as _raises

MSG = "estimates must be a non-empty tuple of 'zero', 'perturbed', 'true', got {}"


@pytest.mark.parametrize(
    ("estimates", "shown"),
    [({"zero"}, "{'zero'} (set)"), ({"zero": 1, "true": 2}, "{'zero': 1, 'true': 2} (dict)")],
)
def test_estimates_that_are_neither_a_tuple_nor_a_list_are_refused_in_full(estimates, shown):
    _raises(MSG.format(shown), BiasVarianceConfig, estimates=estimates)


def test_a_list_of_estimates_is_taken_as_a_tuple():
    # The counterpart: a list is a sequence in order, stored as the canonical tuple.
    assert BiasVarianceConfig(estimates=["true", "zero"]).estimates == ("true", "zero")
