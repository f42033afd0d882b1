"""The answers-at-a-glance page reads Q7's tables checked before it compares them.

The chain's q* and learned Q (tables of two dimensions), its error curve (one dimension) and
each seed's greedy evaluation lengths are read with :func:`bellman.reporting.results.lookup`,
so a ``null``, a ``true`` or a number written as a string in ``results.json`` is refused with
its key named. Before, ``true`` in q* was compared as 1.0 (a wrong "recovers q*" verdict could
follow) and a string frame count was read by ``int`` as a number. Messages are written from
lookup's documented format.
"""

from __future__ import annotations

import copy

import pytest

from bellman.reporting.sections import glance
from helpers import refuses_read, spoil
from test_q7_glance_sample_kills import results  # noqa: F401  (the hand-made fixture)


def _array(dims: str) -> str:
    return f"an array {dims}of finite numbers"


READS = [
    (("chain", "q_star"), (1, 0), _array("of dimension 2 ")),
    (("chain", "q_learned"), (2, 1), _array("of dimension 2 ")),
    (("chain", "q_error_per_episode"), (1,), _array("of dimension 1 ")),
    (("cartpole", "greedy_eval_frames", 0), (1,), _array("")),
    (("cartpole", "assignment_setup", "greedy_eval_frames", 0), (0,), _array("")),
]
IDS = [".".join(map(str, p)) for p, _, _ in READS]


@pytest.mark.parametrize("bad", [None, True, "300"], ids=["null", "true", "string"])
@pytest.mark.parametrize("path, at, expected", READS, ids=IDS)
def test_q7_glance_refuses_an_entry_that_is_no_number(results, path, at, expected, bad):  # noqa: F811
    spoilt = copy.deepcopy(results)
    spoil(spoilt, path, at, bad)
    refuses_read(glance.render, spoilt, ".".join(map(str, path)), expected)


def test_q7_glance_refuses_a_q_table_of_one_dimension(results):  # noqa: F811
    spoilt = copy.deepcopy(results)
    spoilt["chain"]["q_learned"] = [1, 9, 8, 10]
    refuses_read(glance.render, spoilt, "chain.q_learned", _array("of dimension 2 "), "shape (4,)")
