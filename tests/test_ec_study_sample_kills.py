"""EC: the random-walk study's JSON tables, by hand, and their refusal of a ragged result.

Written against a random sample of mutants of ``bellman.experiments.random_walk`` that the
earlier EC tests let survive: ``as_json`` of a hand-made result, every table entry and best
step size worked out, and a result whose n-step table has a row more than there are n is
refused as such (it is not cut to fit while a later table is checked).
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np
import pytest

from bellman.experiments.random_walk import RandomWalkConfig, RandomWalkResult

CFG = RandomWalkConfig(ns=(1, 2), lambdas=(0.0, 1.0), alphas=(0.1, 0.2))


def test_as_json_of_a_hand_made_result():
    res = RandomWalkResult(
        CFG,
        true_values=np.array([-0.5, 0.0, 0.5]),
        n_step_rms=np.array([[0.5, 0.25], [0.125, 0.75]]),
        lambda_return_rms=np.array([[0.3, 0.4], [0.2, 0.1]]),
        mean_episode_length=7.5,
    )
    out = res.as_json()
    assert out["config"] == asdict(CFG) and out["mean_episode_length"] == 7.5
    assert out["n_step_rms"] == {"1": {"0.1": 0.5, "0.2": 0.25}, "2": {"0.1": 0.125, "0.2": 0.75}}
    assert out["lambda_return_rms"] == {
        "0": {"0.1": 0.3, "0.2": 0.4},
        "1": {"0.1": 0.2, "0.2": 0.1},
    }
    # The best step size per row: the column of the smallest error.
    assert out["n_step_best"] == {
        "1": {"alpha": 0.2, "rms": 0.25},
        "2": {"alpha": 0.1, "rms": 0.125},
    }
    assert out["lambda_return_best"] == {
        "0": {"alpha": 0.1, "rms": 0.3},
        "1": {"alpha": 0.2, "rms": 0.1},
    }


def test_an_n_step_table_with_a_row_too_many_is_refused_before_the_next_table():
    # Three rows for two n (the n-step table is written first), and a lambda table one column
    # short: the first mismatch met, the n-step table's, is the one reported.
    res = RandomWalkResult(
        CFG,
        true_values=np.zeros(3),
        n_step_rms=np.full((3, 2), 0.5),
        lambda_return_rms=np.full((2, 1), 0.5),
        mean_episode_length=1.0,
    )
    with pytest.raises(ValueError, match=r"^zip\(\) argument 2 is longer than argument 1$"):
        res.as_json()
