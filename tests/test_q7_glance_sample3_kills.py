"""The "Answers at a glance" CartPole claims: refused with their statements written out.

Written against a survivor of a third random sample of ``bellman.reporting.sections.glance``
(the wide-seeds claim's statement marked). The fixture is the small hand-made study of
``test_q7_glance_sample_kills.py`` (one seed of the main run, one of the assignment's setup).
Messages follow :meth:`Claims.require`; the statements are the report's sentences.
"""

from __future__ import annotations

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import glance
from helpers import raises_exactly
from test_q7_glance_sample_kills import results  # noqa: F401  (the fixture)


def _refusal(name: str, statement: str, numbers: str) -> str:
    return (
        f"claim glance:{name} is contradicted by the data: the report says '{statement}', "
        f"but {numbers}"
    )


def test_wide_seeds_claim_refused_with_its_statement(results):  # noqa: F811
    # Two wide seeds but one shortest evaluation: one seed has none.
    results["cartpole"]["assignment_setup_wide"]["seeds"] = [5, 6]
    raises_exactly(
        _refusal(
            "assignment_wide_eval_per_seed",
            "the assignment's setup on the wide seeds has one greedy evaluation per seed",
            "seeds = 2, evaluations = 1",
        ),
        glance.render,
        results,
        exc=ClaimError,
    )


def test_wide_seeds_claim_refused_when_there_are_none(results):  # noqa: F811
    results["cartpole"]["assignment_setup_wide"]["seeds"] = []
    results["cartpole"]["assignment_setup_wide"]["summary"]["eval_min_per_seed"] = []
    raises_exactly(
        _refusal(
            "assignment_wide_eval_per_seed",
            "the assignment's setup on the wide seeds has one greedy evaluation per seed",
            "seeds = 0, evaluations = 0",
        ),
        glance.render,
        results,
        exc=ClaimError,
    )


def test_assignment_claim_refused_with_its_statement(results):  # noqa: F811
    results["cartpole"]["assignment_setup"]["seeds"] = [5, 7]  # two seeds, one evaluation
    raises_exactly(
        _refusal(
            "assignment_eval_per_seed",
            "the assignment's setup has one greedy evaluation per seed",
            "seeds = 2, evaluations = 1",
        ),
        glance.render,
        results,
        exc=ClaimError,
    )


def test_main_run_claim_refused_with_its_statement(results):  # noqa: F811
    results["cartpole"]["seeds"] = [1, 2]  # two seeds, one evaluation
    raises_exactly(
        _refusal(
            "cartpole_eval_per_seed",
            "there is one greedy evaluation per seed",
            "seeds = 2, evaluations = 1",
        ),
        glance.render,
        results,
        exc=ClaimError,
    )
