"""Q7 renderers on a small hand-worked fixture: every macro checked against hand arithmetic.

The fixture is a study of two seeds and two evaluation episodes whose frames are written by
hand below; :meth:`StudyResult.to_dict` derives the statistics and the renderer formats them.
The expected values in the comments were worked out by hand from those frames.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from bellman.experiments import cartpole_study as cs
from bellman.experiments.cartpole import CartPoleResult, SeedResult, episodes_to_solve
from bellman.learning.schedules import Constant
from bellman.reporting.claims import ClaimError
from bellman.reporting.io import dumps_json
from bellman.reporting.sections import q7_cartpole

STUDY = cs.CartPoleStudy(
    seeds=(0, 1),
    scalar_seeds=(0,),
    eval_episodes=2,
    path_budget=150,
    ours_episodes=150,
    public_budget=150,
    sensitivity_bins=((1, 3, 4, 4), (1, 3, 6, 6)),
    sensitivity_alpha=(Constant(0.5),),
    sensitivity_seeds=(0, 1),
    sensitivity_budget=150,
)

SOLVES_AT_100 = [500] * 100  # mean 500 over episodes 1..100: solved at 100
# 20 episodes of 10 frames, then 500s: the window ending at episode k holds 120 - k tens, and
# (10 n + 500 (100 - n)) / 100 >= 475 first holds for n = 5 tens: solved at episode 115.
SOLVES_AT_115 = [10] * 20 + [500] * 100


def _result(config, frames, evals):
    seeds = []
    for seed, f, e in zip(config.seeds, frames, evals, strict=True):
        f = np.asarray(f, dtype=np.int64)
        k = episodes_to_solve(f)
        steps = int(f[:k].sum()) if k is not None else None
        seeds.append(SeedResult(seed, np.zeros((1, 2)), f, np.asarray(e, dtype=np.int64), k, steps))
    return CartPoleResult(config, seeds)


# (frames of seed 0, frames of seed 1), (eval of seed 0, eval of seed 1) per path row
PATH_DATA = {
    # seed 0: first >= 200 at episode 2, keeps from 4; seed 1: first at 4, keeps from 4.
    # eval: seed 0 min 220 (meets), seed 1 min 150 (fails); none at 500.
    "assignment": (([50, 250, 150, 300, 210], [30, 40, 199, 200]), ([220, 500], [500, 150])),
    "no_epsilon": (([10, 10], [10, 12]), ([10, 10], [9, 10])),  # nobody meets: 1 -> 0
    "optimistic": (([300, 300], [300, 300]), ([300, 300], [300, 300])),  # 0 -> 2
    "constant_alpha": ((SOLVES_AT_100, SOLVES_AT_115), ([500, 500], [500, 300])),  # median 107.5
    "no_position_bins": ((SOLVES_AT_100, SOLVES_AT_100), ([500, 500], [500, 500])),  # 100
    "mirror": ((SOLVES_AT_100, SOLVES_AT_100), ([500, 500], [500, 500])),  # 100: no change
}


def _fixture(**tweak):
    path = []
    for key, what, cfg in cs.path_configs(STUDY):
        frames, evals = tweak.get(key, PATH_DATA[key])
        path.append((key, what, _result(cfg, frames, evals)))
    ours = _result(
        cs.study_ours(STUDY),
        *tweak.get("ours", ((SOLVES_AT_100, SOLVES_AT_115), ([500, 500], [500, 500]))),
    )
    no_mirror = _result(
        cs.study_ours(STUDY, mirror=False),
        (SOLVES_AT_115, SOLVES_AT_115),
        tweak.get("no_mirror_eval", ([500, 500], [500, 400])),
    )
    scalar = _result(cs.study_ours(STUDY, seeds=(0,)), (SOLVES_AT_100,), ([500, 500],))
    public = {
        "chan": _result(
            cs.chan_config(**STUDY.common()),
            *tweak.get("chan", (([10], [20]), ([100, 200], [300, 400]))),
        ),
        "mutsch": _result(
            cs.mutsch_config(**STUDY.common()),
            *tweak.get("mutsch", ((SOLVES_AT_100, SOLVES_AT_100), ([9, 9], [9, 9]))),
        ),
    }
    grid = {
        "bins": [[1, 3, 4, 4], [1, 3, 6, 6]],
        "alpha": [Constant(0.5).to_dict()],
        "alpha_formula": ["0.5"],
        "seeds": [0, 1],
        "n_episodes": 150,
        "median_episodes": [[tweak.get("ours_cell", 107.5)], [105.0]],
        "n_solved": [[2], [1]],
        "episodes_to_solve": [[[100, 120]], [[105, None]]],
        "training_steps": [[1], [1]],
    }
    sens = {"mirror": grid, "no_mirror": grid}
    # The assignment's setup on seeds 0, 1, 2: seeds 0 and 1 are the path's first row (as
    # run() takes them from this run); seed 2 solves at episode 100 and meets the bar.
    first_frames, first_evals = tweak.get("assignment", PATH_DATA["assignment"])
    extra_frames, extra_evals = tweak.get("assignment_wide_extra", (SOLVES_AT_100, [500, 500]))
    wide_cfg = cs.assignment_config(STUDY, seeds=(0, 1, 2))
    wide = _result(
        wide_cfg,
        *tweak.get(
            "assignment_wide",
            ((*first_frames, extra_frames), (*first_evals, extra_evals)),
        ),
    )
    res = cs.StudyResult(
        STUDY, path[0][2], ours, no_mirror, scalar, path, public, sens, assignment_wide=wide
    )
    return {"cartpole": json.loads(dumps_json(res.to_dict()))}


def _macros(tex: str) -> dict[str, str]:
    return dict(re.findall(r"\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}\n", tex))


@pytest.fixture(scope="module")
def rendered():
    return q7_cartpole.render(_fixture())


def test_assignment_on_the_wide_seeds_by_hand(rendered):
    m = _macros(rendered["q7_cartpole_macros.tex"])
    assert m["QSevenAsgWideSeeds"] == "3"
    assert (m["QSevenAsgWideSeedFirst"], m["QSevenAsgWideSeedLast"]) == ("0", "2")
    assert "policy of $2$ of the $3$ seeds" in m["QSevenAsgWideVerdict"]  # seed 1: 150
    assert m["QSevenAsgWideEvalMin"] == "150"
    assert m["QSevenAsgWideSolved"] == "1"  # seed 2 only (seeds 0 and 1 never reach 475)
    assert "($1$)" in m["QSevenAsgWideFailing"]
    assert "none of them met" in m["QSevenAsgWideFailing"]  # seed 1 never solved


def test_assignment_macros_by_hand(rendered):
    m = _macros(rendered["q7_cartpole_macros.tex"])
    assert m["QSevenAsgSeeds"] == "2"
    assert "policy of $1$ of the $2$ seeds" in m["QSevenAsgVerdict"]  # shortest: 220, 150
    assert m["QSevenAsgAllFiveHundred"] == "0"
    assert m["QSevenAsgEvalMin"] == "150"
    assert m["QSevenAsgEvalMean"] == "342.5"  # (220 + 500 + 500 + 150) / 4
    assert m["QSevenAsgFirstMedian"] == "3"  # median of episodes 2 and 4
    assert m["QSevenAsgFirstWorst"] == "4"
    assert m["QSevenAsgKeepMedian"] == "4"  # both keep >= 200 from episode 4
    assert m["QSevenAsgKeep"] == "2"
    assert m["QSevenAsgSolved"] == "0"
    assert m["QSevenAsgSolveMedian"] == ">150"  # nobody solves within the budget of 150
    assert m["QSevenAsgBins"] == r"3\times3\times4\times4"
    assert m["QSevenAsgStates"] == "144"  # 3 * 3 * 4 * 4
    assert "not met on every seed" in m["QSevenAsgVerdict"]
    assert m["QSevenAsgFailing"].startswith("The seeds that fail the assignment's bar ($1$)")


def test_path_changes_by_hand(rendered):
    m = _macros(rendered["q7_cartpole_macros.tex"])
    assert m["QSevenPathNoEpsilonMeetBarChange"] == "falls by $1$"  # 1 -> 0
    assert m["QSevenPathOptimisticMeetBarChange"] == "rises by $2$"  # 0 -> 2
    assert m["QSevenPathConstantAlphaSolveMedian"] == "107.5"  # median of 100 and 115
    assert m["QSevenPathConstantAlphaSolveChange"] == "comes down from beyond the budget"
    assert m["QSevenPathNoPositionBinsSolveChange"] == "falls 1.1-fold"  # 107.5 / 100
    assert m["QSevenPathNoPositionBinsAllFiveHundredChange"] == "rises by $1$"  # 1 -> 2
    assert m["QSevenPathMirrorSolveChange"] == "stays the same"
    assert m["QSevenPathMirrorAllFiveHundredChange"] == "stays the same"
    table = rendered["q7_path_table.tex"]
    assert table.count(r"\\") == 1 + 6  # header and six rows
    assert r"$1/2$ & $0/2$ & $150$ & $3$ & $0/2$ & $>150$ & $>75\,000$" in table


def test_ours_public_and_mirror_words_by_hand(rendered):
    m = _macros(rendered["q7_cartpole_macros.tex"])
    assert m["QSevenOursSolveMedian"] == "107.5"
    assert m["QSevenOursAllFiveHundred"] == "2"
    assert m["QSevenNoMirrorAllFiveHundred"] == "1"  # seed 1's shortest is 400
    assert m["QSevenMirrorHelps"] == "no more"  # 1 without the mirror, 2 with it
    assert m["QSevenOursVsChan"] == "fewer"  # Chan unsolved
    assert m["QSevenOursVsMutsch"] == "no fewer"  # Mütsch's median is 100 < 107.5
    assert m["QSevenChanMeetBar"] == "1"  # shortest episodes 100 (fails) and 300 (meets)
    assert m["QSevenChanBins"] == r"1\times1\times6\times3"
    assert m["QSevenPublicThetaDotDeg"] == "50"
    assert m["QSevenSensMirrorCellsAllSolved"] == "1"  # only the first cell solves both seeds
    assert m["QSevenSensMirrorBestMedian"] == "105.0"
    assert m["QSevenSensMirrorOursBest"] == "is not the fastest cell of the grid"
    assert "Matthew Chan (re-implemented)" in rendered["q7_compare_table.tex"]


def test_claims_flip_with_the_data():
    m = _macros(
        q7_cartpole.render(_fixture(no_mirror_eval=([500, 500], [500, 500]), ours_cell=100.0))[
            "q7_cartpole_macros.tex"
        ]
    )
    assert m["QSevenSensMirrorOursBest"] == "is the fastest cell of the grid"
    every = {"assignment": (PATH_DATA["assignment"][0], ([220, 500], [500, 250]))}
    out = q7_cartpole.render(_fixture(**every))
    m = _macros(out["q7_cartpole_macros.tex"])
    assert "the assignment's bar is met on every seed" in m["QSevenAsgVerdict"]
    assert m["QSevenAsgFailing"] == ""
    record = json.loads(out["claims_q7_cartpole.json"])
    assert any(d["name"] == "QSevenAsgVerdict" and d["holds"] for d in record["claims"])


# A hand-made chain: exploration does not help (1.0 vs 1.0) until q_error_final is lowered.
CHAIN = {
    "config": {
        "gamma": 0.9,
        "left_reward": 1.0,
        "right_reward": 10.0,
        "n_episodes": 3,
        "max_steps": 10,
        "alpha": Constant(0.5).to_dict(),
        "epsilon": Constant(0.5).to_dict(),
        "seed": 0,
    },
    "steps": 12,
    "q_error_final": 1.0,
    "q_error_final_no_exploration": 1.0,
    "visits": [[1, 1]] * 5,
    "visits_no_exploration": [[1, 0]] * 5,
    "vi_iterations": 4,
    "q_error_per_episode": [3.0, 2.0, 1.0],
    "q_star": [[1.0, 2.0]] * 5,
    "q_learned": [[1.0, 2.0]] * 5,
    "q_learned_no_exploration": [[1.0, 0.0]] * 5,
    "states": list("ABCDE"),
}


def test_chain_claims_refuse_when_exploration_does_not_help():
    from bellman.reporting.sections import q7

    chain = CHAIN
    with pytest.raises(ClaimError, match="exploration_converges_closer"):
        q7.render({"chain": chain})
    out = q7.render({"chain": {**chain, "q_error_final": 1e-9}})
    m = _macros(out["q7_macros.tex"])
    assert m["QSevenChainStates"] == "5"
    assert m["QSevenChainUntriedNoExplore"] == "5"
