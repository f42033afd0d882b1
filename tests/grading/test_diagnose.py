"""The mistake-finder: which key, under which mistakes, an answer matches."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from numpy.testing import assert_allclose

from bellman.grading import diagnose, key


def fit(answer, reference, views=diagnose.grid_views, chosen="in", weights=None):
    return diagnose.best_fit(
        views(answer), reference, key.READINGS, chosen, weights.atol, weights.credit
    )


def test_the_eight_symmetries_are_distinct_and_each_undoes_a_named_mistake():
    grid = np.arange(25.0).reshape(5, 5)
    views = [fn(grid) for _, _, fn in diagnose.SYMMETRIES]
    assert len({v.tobytes() for v in views}) == 8
    assert [c for _, c, _ in diagnose.SYMMETRIES].count(None) == 1  # the identity only


@pytest.mark.filterwarnings("error")  # a warning of the search would reach the grader's log
@pytest.mark.parametrize("gamma", [0.8, 0.95, 0.99])
def test_q3_a_discount_other_than_0_9_is_found(gamma, weights):
    answer = np.asarray(key.grid_values("in", "uniform", gamma))
    found = fit(answer, lambda r, g: key.grid_values(r, "uniform", g), weights=weights)
    assert found is not None and found.credits == ("gamma",)
    assert_allclose(found.gamma, gamma, atol=1e-3)
    assert f"gamma = {gamma:.3f}" in found.words[0]


def test_q3_the_right_values_at_0_9_need_no_discount_search(weights):
    answer = np.asarray(key.grid_values("in", "up"))
    found = fit(answer, lambda r, g: key.grid_values(r, "up", g), weights=weights)
    assert found is not None and found.credits == () and found.gamma == key.GAMMA


@pytest.mark.parametrize("perm", list(itertools.permutations(range(4)))[1:6])
def test_q6_transposed_q_star_with_columns_reordered_is_named_both_ways(perm, weights):
    q = np.asarray(key.optimal("in").q).reshape(5, 5, 4).swapaxes(0, 1)[..., list(perm)]
    found = fit(
        q.reshape(25, 4), lambda r, g: key.optimal(r, g).q, diagnose.q_views, weights=weights
    )
    assert found is not None
    assert sorted(found.credits) == ["action_order", "transposed"]
    order = ", ".join(key.ACTIONS[p] for p in perm)
    assert f"the action columns are in the order {order}" in " ".join(found.words)


def test_every_reading_is_tried_when_the_first_fits_only_under_a_mistake(weights):
    answer = np.random.default_rng(0).normal(size=(5, 5))
    refs = {"in": answer.T.copy(), "enter": answer.copy()}  # "in" fits only transposed
    found = fit(answer, lambda r, g: refs[r], chosen=None, weights=weights)
    assert found.reading == "enter" and found.credits == ()


def test_q6_the_other_reading_is_named_when_the_rest_uses_one(weights):
    answer = np.asarray(key.optimal("enter").v)
    found = fit(answer, lambda r, g: key.optimal(r, g).v, weights=weights)
    assert found.reading == "enter" and found.credits == ("inconsistent_reading",)
    free = fit(answer, lambda r, g: key.optimal(r, g).v, chosen=None, weights=weights)
    assert free.reading == "enter" and free.credits == ()


def test_q3_readings_mixed_in_one_grid_are_told_apart_cell_by_cell(weights):
    a, b = key.grid_values("in", "uniform"), key.grid_values("enter", "uniform")
    mixed = np.where(np.arange(25).reshape(5, 5) < 10, a, b)
    only_a, only_b = diagnose.mixed_cells(mixed, a, b, weights.atol)
    differ = np.abs(a - b) > weights.atol
    assert set(only_a) == {
        tuple(i) for i in np.argwhere(differ & (np.arange(25).reshape(5, 5) < 10))
    }
    assert set(only_b) == {
        tuple(i) for i in np.argwhere(differ & (np.arange(25).reshape(5, 5) >= 10))
    }
    assert diagnose.mixed_cells(a, a, b, weights.atol) is None  # one reading only
    assert diagnose.mixed_cells(a + 1, a, b, weights.atol) is None  # neither


def test_off_entries_names_the_cells_but_no_number_of_the_key(weights):
    ref = np.asarray(key.optimal("in").v)
    answer = ref.copy()
    cells = [(0, 1), (2, 3), (4, 4)]
    for r, c in cells:
        answer[r, c] += 1.0
    text = diagnose.off_entries(answer, ref, weights.atol)
    assert text.startswith("3 of 25 entries differ from the key by more than 0.0051")
    listed = ", ".join(f"[{r}][{c}]" for r, c in cells)
    assert text.endswith(f"({listed})")  # every cell off, and nothing else
    assert not any(f"{v:.2f}" in text for v in ref.ravel())
    many = diagnose.off_entries(ref + 1, ref, weights.atol)
    assert many.count("][") == 6 and many.endswith(" ...)")


def test_mixed_cells_counts_a_cell_exactly_atol_away_as_matching():
    """The tolerance is inclusive for either reading, as in every other comparison."""
    first, second = np.zeros(2), np.ones(2)
    answer = np.array([0.25, 0.75])  # exactly 0.25 from first, then from second
    assert diagnose.mixed_cells(answer, first, second, 0.25) == ([(0,)], [(1,)])


def test_the_discount_is_refined_only_within_a_hundredth_of_the_grids_best(weights):
    """The bounded search stays beside the grid's best discount, and its fit is checked."""
    best = key.GAMMA_GRID[10]
    probed = []

    def reference(reading, gamma):
        if gamma not in key.GAMMA_GRID and gamma != key.GAMMA:
            probed.append(gamma)
        return np.array([1.0 + abs(gamma - best)])  # never within atol of the answer 0

    view = diagnose.View((), (), np.zeros(1))
    assert diagnose.best_fit([view], reference, ("in",), None, weights.atol, {}) is None
    assert probed and all(abs(g - best) <= 0.01 + 1e-12 for g in probed)
