"""Q7(ii)'s CartPole renderer: survivors of a sixth random mutation sample, covered as classes.

Three gaps. (1) No test read the hyperparameter table's row labels against their cells (three
labels were changed or dropped): here every row of that table is checked, label and every cell,
against hyperparameters set by hand for each of its four columns. (2) The generated words and
verdict sentences were checked only through a module-scoped render (credited by mutmut to one
test), so a changed word ("fewer") and a changed sentence survived: here each is checked in full,
in both of its branches, against what the prose of report/sections/q7.tex says around it.
(3) The path macros likewise (a fold printed with two decimals instead of one survived): here
every macro of every path row is worked out by hand from the frames of ``test_q7_render.py``
(PATH_DATA; bar 200 frames, budget 150 episodes, solved: a 100-episode mean >= 475), at the
precision the report prints it. Each test calls the renderer itself.
"""

from __future__ import annotations

from bellman.reporting.sections import q7_cartpole
from helpers import parse_macros
from test_q7_render import SOLVES_AT_100, SOLVES_AT_115, _fixture

# 45 episodes of 10 frames, then 500s. The 100-episode window ending at episode k > 100 holds
# 145 - k tens; (10 n + 500 (100 - n)) / 100 >= 475 iff n <= 5.1, first at n = 5: k = 140
# (window 41..140: mean 475.5; window 40..139: 6 tens, mean 470.6).
SOLVES_AT_140 = [10] * 45 + [500] * 100

VARIABLES = ["cart_position", "cart_velocity", "pole_angle", "pole_angular_velocity"]


def _disc(bins, half_widths):
    """A discretizer record: symmetric intervals [-h, h]; n_states the product of the bins."""
    n = 1
    for b in bins:
        n *= b
    return {
        "variables": VARIABLES,
        "binned": [v for v, b in zip(VARIABLES, bins, strict=True) if b > 1],
        "bins": list(bins),
        "low": [-h for h in half_widths],
        "high": list(half_widths),
        "n_states": n,
    }


# Four columns of distinctive hyperparameters (the assignment's, ours, Chan's, Mütsch's), and
# below each row of the table as worked out by hand from them.
HYPER = {
    "assignment": {
        "discretizer": _disc([3, 3, 4, 4], [2.4, 3.0, 0.20943951023931953, 3.5]),
        "gamma": 0.95,
        "q_init": 0.0,
        "alpha": {"kind": "linear", "start": 0.5, "end": 0.05, "steps": 1000},
        "epsilon": {"kind": "linear", "start": 1.0, "end": 0.01, "steps": 1000},
        "mirror": False,
        "n_episodes": 1500,
        "stop_when_solved": True,
    },
    "ours": {
        "discretizer": _disc([1, 10, 10, 12], [2.4, 1.25, 0.5, 2.0]),
        "gamma": 0.995,
        "q_init": 200.0,
        "alpha": {"kind": "constant", "value": 0.25},
        "epsilon": {"kind": "exponential", "start": 1.0, "rate": 0.99, "minimum": 0.05},
        "mirror": True,
        "n_episodes": 2000,
        "stop_when_solved": False,
    },
    "chan": {
        "discretizer": _disc([1, 1, 6, 3], [4.8, 0.5, 0.20943951023931953, 0.8726646259971648]),
        "gamma": 0.999,
        "q_init": 0.0,
        "alpha": {"kind": "logarithmic", "minimum": 0.1, "ratio": 25, "start": 1.0},
        "epsilon": {"kind": "logarithmic", "minimum": 0.01, "ratio": 25, "start": 1.0},
        "mirror": False,
        "n_episodes": 800,
        "stop_when_solved": True,
    },
    "mutsch": {
        "discretizer": _disc([1, 1, 6, 12], [4.8, 0.5, 0.20943951023931953, 0.8726646259971648]),
        "gamma": 1.0,
        "q_init": -1.5,
        "alpha": {"kind": "inverse_time", "start": 0.5, "scale": 10, "power": 1, "minimum": 0.05},
        "epsilon": {"kind": "inverse_time", "start": 1.0, "scale": 25, "power": 0.5},
        "mirror": True,
        "n_episodes": 700,
        "stop_when_solved": False,
    },
}

EXPECTED_HYPER_ROWS = [
    # bin counts in the order x, x-dot, theta, theta-dot
    [
        r"bins ($x\times\dot x\times\theta\times\dot\theta$)",
        r"$3\times3\times4\times4$",
        r"$1\times10\times10\times12$",
        r"$1\times1\times6\times3$",
        r"$1\times1\times6\times12$",
    ],
    # |S| = product of the bins: 3*3*4*4 = 144, 10*10*12 = 1 200, 6*3 = 18, 6*12 = 72
    [r"states $|\mathcal{S}|$", "$144$", r"$1\,200$", "$18$", "$72$"],
    # only the binned coordinates (bins > 1), their [low, high] at three decimals;
    # 0.2094... rad = 12 degrees -> 0.209, 0.87266 rad = 50 degrees -> 0.873
    [
        "binned intervals (ends open)",
        r"$x$: $[-2.400, 2.400]$; $\dot x$: $[-3.000, 3.000]$; "
        r"$\theta$: $[-0.209, 0.209]$; $\dot\theta$: $[-3.500, 3.500]$",
        r"$\dot x$: $[-1.250, 1.250]$; $\theta$: $[-0.500, 0.500]$; "
        r"$\dot\theta$: $[-2.000, 2.000]$",
        r"$\theta$: $[-0.209, 0.209]$; $\dot\theta$: $[-0.873, 0.873]$",
        r"$\theta$: $[-0.209, 0.209]$; $\dot\theta$: $[-0.873, 0.873]$",
    ],
    # gamma as short as exact: 0.95, 0.995, 0.999, and 1 (an integer, no decimals)
    [r"discount $\gamma$", "$0.95$", "$0.995$", "$0.999$", "$1$"],
    # Q_0 at two decimals
    [r"initial $Q_0(s,a)$", "$0.00$", "$200.00$", "$0.00$", "$-1.50$"],
    # alpha_t: linear 0.5 -> 0.05 over 1000, constant 0.25, log-decay (min 0.1, ratio 25),
    # inverse time 0.5 / (1 + t/10)^1 floored at 0.05
    [
        r"step size $\alpha_t$",
        r"$\max\bigl(0.05,\ 0.5 + (0.05 - 0.5)\,t/1\,000\bigr)$",
        "$0.25$",
        r"$\max\bigl(0.1,\ \min\bigl(1,\ 1 - \log_{10}\tfrac{t+1}{25}\bigr)\bigr)$",
        r"$\max(0.05,\ 0.5/(1 + t/10)^{1})$",
    ],
    # epsilon_t: linear 1 -> 0.01 over 1000, exponential max(0.05, 0.99^t), log-decay (min 0.01,
    # ratio 25), inverse time 1 / (1 + t/25)^0.5 with no floor
    [
        r"exploration $\varepsilon_t$",
        r"$\max\bigl(0.01,\ 1 + (0.01 - 1)\,t/1\,000\bigr)$",
        r"$\max(0.05,\ 1\cdot 0.99^{t})$",
        r"$\max\bigl(0.01,\ \min\bigl(1,\ 1 - \log_{10}\tfrac{t+1}{25}\bigr)\bigr)$",
        r"$1/(1 + t/25)^{0.5}$",
    ],
    ["mirrored updates", "no", "yes", "no", "yes"],
    # the budget, and whether a seed stops once solved
    [
        "training episodes per seed",
        r"$1\,500$ (at most; stop when solved)",
        r"$2\,000$",
        "$800$ (at most; stop when solved)",
        "$700$",
    ],
]


def _table_lines(table: str) -> tuple[list[str], list[list[str]]]:
    lines = table.splitlines()
    header = lines[lines.index("\\toprule") + 1].removesuffix(r" \\").split(" & ")
    body = lines[lines.index("\\midrule") + 1 : lines.index("\\bottomrule")]
    return header, [ln.removesuffix(r" \\").split(" & ") for ln in body]


def test_hyper_table_every_row_label_names_the_quantity_of_its_cells():
    r = _fixture()
    cp = r["cartpole"]
    cp["assignment_setup"]["hyperparameters"].update(HYPER["assignment"])
    cp["hyperparameters"].update(HYPER["ours"])
    for key in ("chan", "mutsch"):
        cp["public"][key]["hyperparameters"].update(HYPER[key])
    assert cp["public_order"] == ["chan", "mutsch"]
    header, rows = _table_lines(q7_cartpole.render(r)["q7_hyper_table.tex"])
    assert header == ["", "the assignment's", "ours", "Matthew Chan", "Ferdinand Mütsch"]
    assert rows == EXPECTED_HYPER_ROWS


def test_path_macros_every_row_by_hand_at_the_printed_precision():
    # Rows after the first (row 0 is quoted as \QSevenAsg...). Seeds meeting the bar: the
    # shortest evaluation episode >= 200; at 500: every evaluation episode 500. Medians at one
    # decimal, ">150" beyond the budget. The change words finish "the median episodes to solve
    # ... (to <median>)" and "seeds meeting the bar ... (to <count>)" in the prose: a median
    # going from 107.5 down to 100 "falls 107.5/100 = 1.075 -> 1.1-fold" (one decimal).
    expected = {
        # evals min 10, 9: 0 meet (1 -> 0), none at 500 (0 -> 0); never solved, nor before
        "NoEpsilon": (
            "0",
            "0",
            ">150",
            "stays beyond the budget",
            "falls by $1$",
            "stays the same",
        ),
        # every frame and evaluation 300: 2 meet (0 -> 2), none at 500; 300 never averages 475
        "Optimistic": (
            "2",
            "0",
            ">150",
            "stays beyond the budget",
            "rises by $2$",
            "stays the same",
        ),
        # solved at 100 and 115 (median 107.5); evals min 500 and 300: 2 meet, 1 at 500 (0 -> 1)
        "ConstantAlpha": (
            "2",
            "1",
            "107.5",
            "comes down from beyond the budget",
            "stays the same",
            "rises by $1$",
        ),
        # both solved at 100, all evaluations 500: 2 and 2 (1 -> 2)
        "NoPositionBins": ("2", "2", "100.0", "falls 1.1-fold", "stays the same", "rises by $1$"),
        # as the row above: ratio exactly 100 / 100 = 1, the median "stays the same"
        "Mirror": ("2", "2", "100.0", "stays the same", "stays the same", "stays the same"),
    }
    fields = (
        "MeetBar",
        "AllFiveHundred",
        "SolveMedian",
        "SolveChange",
        "MeetBarChange",
        "AllFiveHundredChange",
    )
    m = parse_macros(q7_cartpole.render(_fixture())["q7_cartpole_macros.tex"])
    got = {k: tuple(m[f"QSevenPath{k}{f}"] for f in fields) for k in expected}
    assert got == expected
    path_macros = sorted(k for k in m if k.startswith("QSevenPath") and k != "QSevenPathBudget")
    assert path_macros == sorted(f"QSevenPath{k}{f}" for k in expected for f in fields)


def test_path_median_rising_and_going_beyond_the_budget_by_hand():
    # No position bins: both seeds solve at 140 (SOLVES_AT_140), so the median goes from 107.5
    # up to 140.0: ratio 107.5 / 140 = 0.768, it "rises 140 / 107.5 = 1.302 -> 1.3-fold".
    # Mirror: never solves (300 frames), the median goes from 140 to beyond the budget; seed 0
    # evaluates at 500 and 250 (meets), seed 1 at 199 (fails): 2 -> 1 meet, 2 -> 0 at 500.
    out = q7_cartpole.render(
        _fixture(
            no_position_bins=((SOLVES_AT_140, SOLVES_AT_140), ([500, 500], [500, 500])),
            mirror=(([300, 300], [300, 300]), ([500, 250], [199, 500])),
        )
    )
    m = parse_macros(out["q7_cartpole_macros.tex"])
    assert m["QSevenPathNoPositionBinsSolveMedian"] == "140.0"
    assert m["QSevenPathNoPositionBinsSolveChange"] == "rises 1.3-fold"
    assert m["QSevenPathMirrorSolveMedian"] == ">150"
    assert m["QSevenPathMirrorSolveChange"] == "goes beyond the budget"
    assert (m["QSevenPathMirrorMeetBar"], m["QSevenPathMirrorMeetBarChange"]) == (
        "1",
        "falls by $1$",
    )
    assert (m["QSevenPathMirrorAllFiveHundred"], m["QSevenPathMirrorAllFiveHundredChange"]) == (
        "0",
        "falls by $2$",
    )


def test_verdict_and_failing_sentences_in_full():
    # The assignment's setup (seeds 0, 1): shortest evaluations 220 and 150, so 1 of 2 meets
    # the bar of 200 and seed 1 fails; it never reaches a 100-episode mean of 475, so it trained
    # for the whole budget of 150 episodes. On the wide seeds 0, 1, 2 seed 2 also meets it.
    m = parse_macros(q7_cartpole.render(_fixture())["q7_cartpole_macros.tex"])
    failing = (
        "The seeds that fail the assignment's bar ($1$) are kept in every statistic; none of them "
        "met CartPole-v1's solved bar within the budget, so each was evaluated after all $150$ "
        "of its training episodes: its greedy policy had not settled."
    )
    assert m["QSevenAsgVerdict"] == (
        "the greedy policy of $1$ of the $2$ seeds lasts at least $200$ frames in every "
        "evaluation episode; the assignment's bar is not met on every seed"
    )
    assert m["QSevenAsgFailing"] == failing
    assert m["QSevenAsgWideVerdict"] == (
        "the greedy policy of $2$ of the $3$ seeds lasts at least $200$ frames in every "
        "evaluation episode; the assignment's bar is not met on every seed"
    )
    assert m["QSevenAsgWideFailing"] == failing
    # Seed 1's shortest evaluation raised to 250: every seed meets the bar, nobody fails.
    every = {
        "assignment": (([50, 250, 150, 300, 210], [30, 40, 199, 200]), ([220, 500], [500, 250]))
    }
    m = parse_macros(q7_cartpole.render(_fixture(**every))["q7_cartpole_macros.tex"])
    for prefix, n in (("QSevenAsg", 2), ("QSevenAsgWide", 3)):
        assert m[f"{prefix}Verdict"] == (
            f"the greedy policy of every one of the ${n}$ seeds lasts at least $200$ frames in "
            "every evaluation episode: the assignment's bar is met on every seed"
        )
        assert m[f"{prefix}Failing"] == ""


def _words(**tweak) -> tuple[str, ...]:
    m = parse_macros(q7_cartpole.render(_fixture(**tweak))["q7_cartpole_macros.tex"])
    return tuple(m[k] for k in ("QSevenOursVsChan", "QSevenOursVsMutsch", "QSevenMirrorHelps"))


def test_public_and_mirror_words_both_ways_and_at_ties():
    # Prose: "Ours needs \QSevenOursVsChan{} episodes to solve than Chan's setup at the median,
    # and \QSevenOursVsMutsch{} than Mütsch's": "fewer" only when our median is strictly below
    # theirs (or theirs is beyond the budget and ours is not), else "no fewer". And "Its twin
    # without the mirror ... has N agents at 500 ..., \QSevenMirrorHelps{} than with it":
    # "no more" when N <= ours, "more" when N > ours.
    #
    # Default: ours 107.5 (100, 115), Chan never solves, Mütsch 100; mirrored 2 at 500, 1
    # without the mirror.
    assert _words() == ("fewer", "no fewer", "no more")
    # Mütsch solves at 115 and 115: 107.5 < 115 -> fewer. Without the mirror both at 500: a tie
    # of 2 and 2 -> "no more".
    mutsch_slow = ((SOLVES_AT_115, SOLVES_AT_115), ([9, 9], [9, 9]))
    no_mirror_all = ([500, 500], [500, 500])
    assert _words(mutsch=mutsch_slow, no_mirror_eval=no_mirror_all) == ("fewer", "fewer", "no more")
    # Mütsch at 100 and 115: median 107.5, a tie -> "no fewer". Ours with a 400 on seed 1 (1 at
    # 500) against 2 without the mirror -> "more".
    mutsch_tie = ((SOLVES_AT_100, SOLVES_AT_115), ([9, 9], [9, 9]))
    ours_400 = ((SOLVES_AT_100, SOLVES_AT_115), ([500, 500], [500, 400]))
    assert _words(mutsch=mutsch_tie, ours=ours_400, no_mirror_eval=no_mirror_all) == (
        "fewer",
        "no fewer",
        "more",
    )
    # Ours never solving (300 frames): no median, "no fewer" than either, even than Chan's
    # unsolved setup.
    ours_never = (([300, 300], [300, 300]), ([500, 500], [500, 500]))
    assert _words(ours=ours_never)[:2] == ("no fewer", "no fewer")
