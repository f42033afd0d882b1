"""Q7 renderers: every claim flips with its data, on the hand-worked fixture of test_q7_render.

For each worded claim of :mod:`bellman.reporting.sections.q7_cartpole`, the fixture and a copy
with one input changed (the frames or evaluation lengths of one run, or one cell of the
sensitivity grid) are rendered; the recorded decision must flip and the words of the macro
that carries it must change. For each required claim of :mod:`bellman.reporting.sections.q7`,
an input that makes it false must stop the build with :class:`ClaimError` naming it. A guard
checks that every claim the fixture records has a case here, so a new claim without a flip
case fails.
"""

from __future__ import annotations

import json

import pytest

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import q7, q7_cartpole
from helpers import parse_macros
from test_q7_render import CHAIN, PATH_DATA, SOLVES_AT_100, SOLVES_AT_115, _fixture

NEVER_SOLVES = [10, 12]  # a mean of 11 frames: never at the solved bar


def _row(key: str, frames=None, evals=None) -> dict:
    """A tweak for one path row: its frames or evaluation lengths replaced."""
    base_frames, base_evals = PATH_DATA[key]
    return {key: (frames or base_frames, evals or base_evals)}


# claim name -> (the macro whose words carry it, the perturbed input); the comments give the
# predicate's value on the fixture and on the perturbed copy, worked out by hand.
WORDED = {
    # 1 of 2 seeds meets the bar -> seed 1's shortest evaluation 150 raised to 250: both meet
    "QSevenAsgVerdict": ("QSevenAsgVerdict", _row("assignment", evals=([220, 500], [500, 250]))),
    # failing seeds [1] -> none
    "QSevenAsgFailing": ("QSevenAsgFailing", _row("assignment", evals=([220, 500], [500, 250]))),
    # seed 1 fails and was never solved -> it solves at episode 100 in training, still fails
    "QSevenAsgFailingUnsolved": (
        "QSevenAsgFailing",
        _row("assignment", frames=([50, 250, 150, 300, 210], SOLVES_AT_100)),
    ),
    # on seeds 0, 1, 2: seed 1 fails -> seed 1's shortest evaluation raised to 250: all meet
    "QSevenAsgWideVerdict": (
        "QSevenAsgWideVerdict",
        _row("assignment", evals=([220, 500], [500, 250])),
    ),
    # failing seeds [1] -> none
    "QSevenAsgWideFailing": (
        "QSevenAsgWideFailing",
        _row("assignment", evals=([220, 500], [500, 250])),
    ),
    # failing [1], never solved -> seed 2 (solved at 100) falls to 150 too: failing [1, 2],
    # one of them solved
    "QSevenAsgWideFailingUnsolved": (
        "QSevenAsgWideFailing",
        {"assignment_wide_extra": (SOLVES_AT_100, [500, 150])},
    ),
    # both unsolved -> no_epsilon solves at 100 after the unsolved assignment's setup
    "QSevenPathNoEpsilonSolveBeyond": (
        "QSevenPathNoEpsilonSolveChange",
        _row("no_epsilon", frames=(SOLVES_AT_100, SOLVES_AT_100)),
    ),
    # 1 -> 0 meeting the bar (delta -1) -> seed 0 meets it (delta 0)
    "QSevenPathNoEpsilonseeds_meeting_bar": (
        "QSevenPathNoEpsilonMeetBarChange",
        _row("no_epsilon", evals=([220, 500], [9, 10])),
    ),
    # 0 -> 0 at 500 -> seed 0 lasts 500 in both evaluations (delta +1)
    "QSevenPathNoEpsilonseeds_all_500": (
        "QSevenPathNoEpsilonAllFiveHundredChange",
        _row("no_epsilon", evals=([500, 500], [9, 10])),
    ),
    # both unsolved -> optimistic solves at 100
    "QSevenPathOptimisticSolveBeyond": (
        "QSevenPathOptimisticSolveChange",
        _row("optimistic", frames=(SOLVES_AT_100, SOLVES_AT_100)),
    ),
    # 0 -> 2 meeting the bar -> 0 -> 0
    "QSevenPathOptimisticseeds_meeting_bar": (
        "QSevenPathOptimisticMeetBarChange",
        _row("optimistic", evals=([10, 10], [9, 10])),
    ),
    # 0 -> 0 at 500 -> 0 -> 1
    "QSevenPathOptimisticseeds_all_500": (
        "QSevenPathOptimisticAllFiveHundredChange",
        _row("optimistic", evals=([500, 500], [300, 300])),
    ),
    # unsolved -> median 107.5 ("comes down") -> unsolved -> unsolved
    "QSevenPathConstantAlphaSolveBeyond": (
        "QSevenPathConstantAlphaSolveChange",
        _row("constant_alpha", frames=(NEVER_SOLVES, NEVER_SOLVES)),
    ),
    # 2 -> 2 meeting the bar -> seed 1's 300 lowered to 150: 2 -> 1
    "QSevenPathConstantAlphaseeds_meeting_bar": (
        "QSevenPathConstantAlphaMeetBarChange",
        _row("constant_alpha", evals=([500, 500], [500, 150])),
    ),
    # 0 -> 1 at 500 -> seed 0's second 500 lowered to 499: 0 -> 0
    "QSevenPathConstantAlphaseeds_all_500": (
        "QSevenPathConstantAlphaAllFiveHundredChange",
        _row("constant_alpha", evals=([500, 499], [500, 300])),
    ),
    # median 107.5 -> 100 (ratio 1.075) -> 107.5 -> 107.5 (ratio 1)
    "QSevenPathNoPositionBinsSolveMoves": (
        "QSevenPathNoPositionBinsSolveChange",
        _row("no_position_bins", frames=(SOLVES_AT_100, SOLVES_AT_115)),
    ),
    # 107.5 -> 100 (falls) -> 107.5 -> 115 (rises)
    "QSevenPathNoPositionBinsSolveChange": (
        "QSevenPathNoPositionBinsSolveChange",
        _row("no_position_bins", frames=(SOLVES_AT_115, SOLVES_AT_115)),
    ),
    # 2 -> 2 meeting the bar -> 2 -> 1
    "QSevenPathNoPositionBinsseeds_meeting_bar": (
        "QSevenPathNoPositionBinsMeetBarChange",
        _row("no_position_bins", evals=([500, 500], [500, 150])),
    ),
    # 1 -> 2 at 500 -> 1 -> 1
    "QSevenPathNoPositionBinsseeds_all_500": (
        "QSevenPathNoPositionBinsAllFiveHundredChange",
        _row("no_position_bins", evals=([500, 500], [500, 300])),
    ),
    # 100 -> 100 (ratio 1) -> 100 -> 107.5
    "QSevenPathMirrorSolveMoves": (
        "QSevenPathMirrorSolveChange",
        _row("mirror", frames=(SOLVES_AT_100, SOLVES_AT_115)),
    ),
    # 2 -> 2 meeting the bar -> 2 -> 1
    "QSevenPathMirrorseeds_meeting_bar": (
        "QSevenPathMirrorMeetBarChange",
        _row("mirror", evals=([500, 500], [500, 150])),
    ),
    # 2 -> 2 at 500 -> 2 -> 1
    "QSevenPathMirrorseeds_all_500": (
        "QSevenPathMirrorAllFiveHundredChange",
        _row("mirror", evals=([500, 500], [500, 300])),
    ),
    # ours 107.5 against Chan unsolved -> Chan solves both seeds at 100
    "QSevenOursVsChan": (
        "QSevenOursVsChan",
        {"chan": ((SOLVES_AT_100, SOLVES_AT_100), ([100, 200], [300, 400]))},
    ),
    # ours 107.5 against Mütsch 100 -> Mütsch solves both seeds at 115
    "QSevenOursVsMutsch": (
        "QSevenOursVsMutsch",
        {"mutsch": ((SOLVES_AT_115, SOLVES_AT_115), ([9, 9], [9, 9]))},
    ),
    # 2 mirrored seeds at 500 against 1 without -> each mirrored seed drops one episode: 0 < 1
    "QSevenMirrorHelps": (
        "QSevenMirrorHelps",
        {"ours": ((SOLVES_AT_100, SOLVES_AT_115), ([400, 500], [500, 400]))},
    ),
    # our row's cell 107.5 against 105 -> 100: our row is fastest (both grids share the cells)
    "QSevenSensMirrorOursBest": ("QSevenSensMirrorOursBest", {"ours_cell": 100.0}),
    "QSevenSensNoMirrorOursBest": ("QSevenSensNoMirrorOursBest", {"ours_cell": 100.0}),
}

# claim name -> a perturbed copy of CHAIN (with the error lowered so that all three hold) on
# which exactly that claim is false.
CHAIN_OK = {**CHAIN, "q_error_final": 1e-9}
REQUIRED = {
    # every pair is tried once without exploration
    "untried_without_exploration": {**CHAIN_OK, "visits_no_exploration": [[1, 1]] * 5},
    # 1e-3 of the error without exploration, not below it (the bound is strict)
    "exploration_converges_closer": {**CHAIN_OK, "q_error_final": 1e-3},
    # epsilon 0: constant but not positive
    "chain_epsilon_positive_constant": {
        **CHAIN_OK,
        "config": {**CHAIN["config"], "epsilon": {"kind": "constant", "value": 0.0}},
    },
}


def _render(**tweak) -> tuple[dict[str, dict], dict[str, str]]:
    out = q7_cartpole.render(_fixture(**tweak))
    record = json.loads(out["claims_q7_cartpole.json"])
    return {d["name"]: d for d in record["claims"]}, parse_macros(out["q7_cartpole_macros.tex"])


@pytest.fixture(scope="module")
def base():
    return _render()


@pytest.mark.parametrize("name", sorted(WORDED))
def test_worded_claim_flips_with_its_input(base, name):
    claims, macros = base
    macro_name, tweak = WORDED[name]
    flipped_claims, flipped_macros = _render(**tweak)
    assert claims[name]["kind"] == "choose"
    assert name in flipped_claims, f"{name} is not decided on the perturbed input"
    assert flipped_claims[name]["holds"] is not claims[name]["holds"]
    assert flipped_macros[macro_name] != macros[macro_name]


@pytest.mark.parametrize("name", sorted(REQUIRED))
def test_required_chain_claim_refuses_when_false(name):
    q7.render({"chain": CHAIN_OK})  # every claim holds on the unperturbed chain
    with pytest.raises(ClaimError, match=f"q7:{name} "):
        q7.render({"chain": REQUIRED[name]})


# q7_cartpole's required claims -> an input that makes each false.
REQUIRED_CARTPOLE = {
    # the wide run's seed 0 evaluated differently from the path's first row's seed 0
    "assignment_wide_holds_the_study_seeds": {
        "assignment_wide": (
            (PATH_DATA["assignment"][0][0], PATH_DATA["assignment"][0][1], SOLVES_AT_100),
            ([500, 500], PATH_DATA["assignment"][1][1], [500, 500]),
        )
    },
}


@pytest.mark.parametrize("name", sorted(REQUIRED_CARTPOLE))
def test_required_cartpole_claim_refuses_when_false(name):
    with pytest.raises(ClaimError, match=f"q7_cartpole:{name} "):
        _render(**REQUIRED_CARTPOLE[name])


def test_every_claim_has_a_flip_case(base):
    claims, _ = base
    worded = {k: d for k, d in claims.items() if d["kind"] == "choose"}
    assert set(worded) == set(WORDED)
    assert set(claims) - set(worded) == set(REQUIRED_CARTPOLE)
    record = json.loads(q7.render({"chain": CHAIN_OK})["claims_q7.json"])
    assert {d["name"] for d in record["claims"]} == set(REQUIRED)
    assert {d["kind"] for d in record["claims"]} == {"require"}
