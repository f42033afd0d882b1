"""Q7(ii)'s CartPole renderer: survivors of a fifth random mutation sample.

Two gaps, each covered as a class: every claim of the section records the numbers it was
judged on (a claim dropped ``failing``), and every row label of the compare table names the run
whose numbers the row holds (the assignment's row label was changed). The fixture is the
hand-made two-seed study of ``test_q7_render.py`` (its frames and evaluations are written out
there, PATH_DATA and ``_fixture``); every expected number below is worked out by hand from those
frames (bar 200 frames, CartPole-v1's cut 500, solved: a 100-episode mean >= 475, budgets 150
episodes). Each test calls the renderer itself.
"""

from __future__ import annotations

import json

from bellman.reporting.sections import q7_cartpole
from helpers import parse_macros
from test_q7_render import SOLVES_AT_100, _fixture


def _claims(out: dict[str, str]) -> dict[str, dict]:
    return {d["name"]: d for d in json.loads(out["claims_q7_cartpole.json"])["claims"]}


def _body_rows(table: str) -> list[list[str]]:
    lines = table.splitlines()
    body = lines[lines.index("\\midrule") + 1 : lines.index("\\bottomrule")]
    return [ln.removesuffix(r" \\").split(" & ") for ln in body]


# (holds, numbers) of every claim, by hand.
#
# The assignment's setup (seeds 0, 1): shortest evaluation episodes 220 and 150, so 1 of 2 seeds
# meets the bar and seed 1 fails it; neither seed reaches a 100-episode mean of 475 (4 and 5
# episodes), so seed 1 is unsolved. On the wide seeds 0, 1, 2 seed 2 solves at episode 100 and
# evaluates at 500: 2 of 3 meet the bar, seed 1 still the only one failing (and unsolved).
#
# The path (assignment, no epsilon, optimistic, constant alpha, no position bins, mirror):
# median episodes to solve None, None, None (300 frames never average 475), 107.5 (100 and
# 115), 100, 100; seeds meeting the bar 1, 0 (10 and 9), 2 (300s), 2 (500 and 300), 2, 2; seeds
# at 500 in every evaluation 0, 0, 0, 1, 2, 2. A ratio (before / after) exists only when both
# medians do: none for no epsilon, optimistic, constant alpha; 107.5 / 100 = 1.075 for no
# position bins (it moves and falls); 100 / 100 = 1 for the mirror (it stays the same).
#
# Ours: medians 107.5; Chan never solves (None), Mütsch solves both seeds at 100. Mirrored,
# both seeds evaluate at 500 throughout (2); without the mirror seed 1 has a 400 (1). Both
# sensitivity grids: bins [1,3,4,4] (ours, row 0) median 107.5, bins [1,3,6,6] median 105: the
# fastest cell is row 1, column 0.
EXPECTED = {
    "QSevenAsgVerdict": (False, {"seeds_meeting_bar": 1, "n_seeds": 2}),
    "QSevenAsgFailing": (False, {"failing": [1]}),
    "QSevenAsgFailingUnsolved": (True, {"failing": [1], "unsolved_failing": [1]}),
    "assignment_wide_holds_the_study_seeds": (True, {"study_seeds": [0, 1]}),
    "QSevenAsgWideVerdict": (False, {"seeds_meeting_bar": 2, "n_seeds": 3}),
    "QSevenAsgWideFailing": (False, {"failing": [1]}),
    "QSevenAsgWideFailingUnsolved": (True, {"failing": [1], "unsolved_failing": [1]}),
    "QSevenPathNoEpsilonSolveBeyond": (False, {"before": None, "after": None}),
    "QSevenPathNoEpsilonseeds_meeting_bar": (True, {"delta": -1}),
    "QSevenPathNoEpsilonseeds_all_500": (False, {"delta": 0}),
    "QSevenPathOptimisticSolveBeyond": (False, {"before": None, "after": None}),
    "QSevenPathOptimisticseeds_meeting_bar": (True, {"delta": 2}),
    "QSevenPathOptimisticseeds_all_500": (False, {"delta": 0}),
    "QSevenPathConstantAlphaSolveBeyond": (True, {"before": None, "after": 107.5}),
    "QSevenPathConstantAlphaseeds_meeting_bar": (False, {"delta": 0}),
    "QSevenPathConstantAlphaseeds_all_500": (True, {"delta": 1}),
    "QSevenPathNoPositionBinsSolveMoves": (True, {"ratio": 1.075}),
    "QSevenPathNoPositionBinsSolveChange": (True, {"ratio": 1.075}),
    "QSevenPathNoPositionBinsseeds_meeting_bar": (False, {"delta": 0}),
    "QSevenPathNoPositionBinsseeds_all_500": (True, {"delta": 1}),
    "QSevenPathMirrorSolveMoves": (False, {"ratio": 1.0}),
    "QSevenPathMirrorseeds_meeting_bar": (False, {"delta": 0}),
    "QSevenPathMirrorseeds_all_500": (False, {"delta": 0}),
    "QSevenOursVsChan": (True, {"ours_median": 107.5, "public_median": None}),
    "QSevenOursVsMutsch": (False, {"ours_median": 107.5, "public_median": 100.0}),
    "QSevenMirrorHelps": (True, {"mirrored": 2, "no_mirror": 1}),
    "QSevenSensMirrorOursBest": (False, {"ours_row": 0, "best_cell": [1, 0]}),
    "QSevenSensNoMirrorOursBest": (False, {"ours_row": 0, "best_cell": [1, 0]}),
}


def test_every_claim_records_the_numbers_it_was_judged_on():
    rec = _claims(q7_cartpole.render(_fixture()))
    assert sorted(rec) == sorted(EXPECTED)
    for name, (holds, numbers) in EXPECTED.items():
        assert (rec[name]["holds"], rec[name]["numbers"]) == (holds, numbers), name


def test_failing_seeds_some_solved_in_training_are_counted_and_recorded():
    # The assignment's seed 0 now solves at episode 100 (100 episodes of 500 frames) but its
    # greedy policy lasts only 150 frames from one evaluation start; seed 1 is as before
    # (never solved, shortest evaluation 150). Both fail the bar of 200: failing = [0, 1], of
    # which seed 1 alone never met the solved bar: 2 - 1 = 1 solved yet failing, 1 unsolved.
    # The wide run repeats seeds 0 and 1 and adds seed 2 (solved, 500s): the same two fail.
    assignment = ((SOLVES_AT_100, [30, 40, 199, 200]), ([500, 150], [500, 150]))
    out = q7_cartpole.render(_fixture(assignment=assignment))
    rec = _claims(out)
    for prefix in ("QSevenAsg", "QSevenAsgWide"):
        assert (rec[f"{prefix}Failing"]["holds"], rec[f"{prefix}Failing"]["numbers"]) == (
            False,
            {"failing": [0, 1]},
        )
        unsolved = rec[f"{prefix}FailingUnsolved"]
        assert (unsolved["holds"], unsolved["numbers"]) == (
            False,
            {"failing": [0, 1], "unsolved_failing": [1]},
        )
    m = parse_macros(out["q7_cartpole_macros.tex"])
    assert m["QSevenAsgFailing"] == (
        "The seeds that fail the assignment's bar ($0$, $1$) are kept in every statistic; "
        "$1$ of them met the solved bar in training yet their greedy policies fail some "
        "evaluation starts, and $1$ did not meet it within the budget."
    )
    assert rec["QSevenAsgVerdict"]["numbers"] == {"seeds_meeting_bar": 0, "n_seeds": 2}


def test_compare_table_each_row_label_names_the_run_whose_numbers_it_holds():
    # Columns: seeds >= bar in every evaluation, all 500, shortest evaluation episode, median
    # first episode >= bar, solved, median episodes to solve (1 decimal), median environment
    # steps to solve (whole, thin-space thousands); ">budget" when beyond the run's budget (150
    # episodes for the study's runs, 150 * 500 = 75 000 steps).
    expected = [
        # frames PATH_DATA["assignment"]; evals min 220, 150; first >= 200 at 2 and 4
        (
            "the assignment's setup",
            ["$1/2$", "$0/2$", "$150$", "$3$", "$0/2$", "$>150$", r"$>75\,000$"],
        ),
        # both seeds SOLVES_AT_115 (first >= 200 at 21; 20 * 10 + 95 * 500 = 47 700 steps);
        # evals min 500 and 400
        (
            "ours without the mirror",
            ["$2/2$", "$1/2$", "$400$", "$21$", "$2/2$", "$115.0$", r"$47\,700$"],
        ),
        # SOLVES_AT_100 and SOLVES_AT_115: first >= 200 at 1 and 21 (median 11), solved at 100
        # and 115 (median 107.5), steps 50 000 and 47 700 (median 48 850); evals all 500
        (
            "ours",
            ["$2/2$", "$2/2$", "$500$", "$11$", "$2/2$", "$107.5$", r"$48\,850$"],
        ),
        # one seed, SOLVES_AT_100: solved at 100 after 50 000 steps, evals 500
        (
            "ours, single-environment driver",
            ["$1/1$", "$1/1$", "$500$", "$1$", "$1/1$", "$100.0$", r"$50\,000$"],
        ),
        # one episode of 10 and of 20 frames: never >= 200, never solved; evals min 100, 300.
        # The fixture builds the public runs with chan_config(**STUDY.common()), no budget:
        # CartPoleConfig's default of 500 episodes, so beyond it is ">500", ">250 000" steps.
        (
            "Matthew Chan (re-implemented)",
            ["$1/2$", "$0/2$", "$100$", "$>500$", "$0/2$", "$>500$", r"$>250\,000$"],
        ),
        # both SOLVES_AT_100, but every evaluation episode lasts 9 frames
        (
            "Ferdinand Mütsch (re-implemented)",
            ["$0/2$", "$0/2$", "$9$", "$1$", "$2/2$", "$100.0$", r"$50\,000$"],
        ),
    ]
    rows = _body_rows(q7_cartpole.render(_fixture())["q7_compare_table.tex"])
    assert [(r[0], r[1:]) for r in rows] == expected
