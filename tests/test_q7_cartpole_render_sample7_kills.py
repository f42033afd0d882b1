"""Q7(ii)'s CartPole renderer: survivors of a seventh random mutation sample, covered as classes.

Two gaps. (1) No test read the compare and hyperparameter tables' column specs (an upper-cased
spec and a width of ``None`` survived) nor the two run tables' header cells (a changed "first
>= bar (median)" survived): here every table's spec is checked, spec by spec, against one
worked out by hand (one spec per column, plain numbers right-aligned, the hyperparameter columns
sharing 0.8 of the line width), and every header cell of the path and compare tables is checked
against the column it names, whose cells are worked out by hand. (2) Statistics printed by
``solve_stat`` were checked only at whole medians, so a worst seed printed with a decimal
survived: here every macro and table cell made by ``solve_stat`` is checked at the precision the
report prints it (episodes to solve: one decimal for medians and quartiles, whole for the worst
seed; environment steps: whole, thin-space thousands), on medians that are not whole numbers.

The fixture is the hand-made two-seed study of ``test_q7_render.py`` (PATH_DATA, ``_fixture``;
bar 200 frames, cut 500, solved: a 100-episode mean >= 475; budgets 150 episodes, the public
runs CartPoleConfig's default of 500), with the tweaks of ``TWEAKS`` below. Each test renders.
"""

from __future__ import annotations

import re

from bellman.reporting.sections import q7_cartpole
from helpers import parse_macros
from test_q7_render import SOLVES_AT_100, SOLVES_AT_115, _fixture

# 13 frames, 19 episodes of 10, then 500s. The window ending at episode 115 (episodes 16..115)
# holds 5 tens: mean (50 + 95 * 500) / 100 = 475.5 >= 475; the window ending at 114 holds 6:
# 470.6 (and every earlier window holds more). Solved at 115 after 13 + 190 + 95 * 500 = 47 703
# steps (an odd count, so a median with 50 000 or 47 700 is not whole); first >= 200 at 21.
ODD_115 = [13] + [10] * 19 + [500] * 100

TWEAKS = {
    # ours: solved at 100 (50 000 steps) and 115 (47 703 steps), evaluations all 500
    "ours": ((SOLVES_AT_100, ODD_115), ([500, 500], [500, 500])),
    # Mütsch's: the same frames, every evaluation episode 9 frames
    "mutsch": ((SOLVES_AT_100, ODD_115), ([9, 9], [9, 9])),
    # path row "constant alpha": 100 and 115 (47 703 steps); evaluations min 500 and 300
    "constant_alpha": ((SOLVES_AT_100, ODD_115), ([500, 500], [500, 300])),
    # path row "no position bins": both at 115, after 47 700 and 47 703 steps; evaluations 500
    "no_position_bins": ((SOLVES_AT_115, ODD_115), ([500, 500], [500, 500])),
}

HEADER = [
    "seeds ${\\ge}$bar in every eval.",
    "all $500$",
    "eval.\\ min",
    "first ${\\ge}$bar (median)",
    "solved",
    "episodes to solve (median)",
    "env.\\ steps to solve (median)",
]


def _table(table: str) -> tuple[list[str], list[str], list[list[str]]]:
    """(column specs, header cells, body rows) of a booktabs table from ``tabular``."""
    lines = table.splitlines()
    align = re.fullmatch(r"\\begin\{tabular\}\{(.*)\}", lines[0]).group(1)
    # LaTeX's column types are lower-case: l, c, r, and p{<width>\linewidth}
    specs = re.findall(r"p\{[0-9.]+\\linewidth\}|[lcr]", align)
    assert "".join(specs) == align, align  # nothing but valid specs
    header = lines[lines.index("\\toprule") + 1].removesuffix(r" \\").split(" & ")
    body = lines[lines.index("\\midrule") + 1 : lines.index("\\bottomrule")]
    return specs, header, [ln.removesuffix(r" \\").split(" & ") for ln in body]


def _width(spec: str) -> float:
    return float(re.fullmatch(r"p\{([0-9.]+)\\linewidth\}", spec).group(1))


NUMBER = re.compile(r"^\$>?[0-9][0-9.\\,]*\$$")


def _check_layout(specs: list[str], header: list[str], rows: list[list[str]]) -> None:
    assert len(specs) == len(header)
    assert all(len(r) == len(specs) for r in rows)
    for j, spec in enumerate(specs):
        if all(NUMBER.match(r[j]) for r in rows):
            assert spec == "r", (j, spec)  # a column of plain numbers is right-aligned


def test_every_table_column_spec_by_hand():
    out = q7_cartpole.render(_fixture(**TWEAKS))
    # Path table: the row index (a number: r), the setup's words (wrapping, 0.26 of the line),
    # the two seed fractions centred, the other five columns right-aligned.
    specs, header, rows = _table(out["q7_path_table.tex"])
    _check_layout(specs, header, rows)
    assert specs == ["r", "p{0.26\\linewidth}", "c", "c", "r", "r", "r", "r", "r"]
    # Compare table: the same seven columns after a setup column of 0.22 of the line.
    specs, header, rows = _table(out["q7_compare_table.tex"])
    _check_layout(specs, header, rows)
    assert specs == ["p{0.22\\linewidth}", "c", "c", "r", "r", "r", "r", "r"]
    # Hyperparameter table: the row labels take 0.17 of the line and the four setups (the
    # assignment's, ours, Chan's, Mütsch's) share 0.8: 0.8 / 4 = 0.200 each, 0.97 in all.
    specs, header, rows = _table(out["q7_hyper_table.tex"])
    _check_layout(specs, header, rows)
    assert specs == ["p{0.17\\linewidth}"] + ["p{0.200\\linewidth}"] * 4
    assert abs(sum(_width(s) for s in specs) - 0.97) < 1e-9


def test_hyper_table_columns_share_the_width_whatever_their_number():
    # With only Chan's public setup listed, three setups share 0.8: 0.8 / 3 = 0.2667 -> 0.267.
    r = _fixture(**TWEAKS)
    r["cartpole"]["public_order"] = ["chan"]
    specs, header, rows = _table(q7_cartpole.render(r)["q7_hyper_table.tex"])
    _check_layout(specs, header, rows)
    assert header == ["", "the assignment's", "ours", "Matthew Chan"]
    assert specs == ["p{0.17\\linewidth}"] + ["p{0.267\\linewidth}"] * 3
    assert abs(sum(_width(s) for s in specs) - (0.17 + 3 * 0.267)) < 1e-9


# Each header cell with its column, worked out by hand from the frames (PATH_DATA, TWEAKS):
# seeds whose shortest evaluation episode is >= 200, and = 500, of n; the shortest evaluation
# episode over all seeds; the median first training episode with >= 200 frames (whole, ">budget"
# if a seed never gets there); seeds solved of n; the median episodes to solve at one decimal and
# the median environment steps to solve, whole (round half to even; the medians 48 851.5 and
# 47 701.5 both round to the even ...2), ">budget" beyond it (150 * 500 = 75 000 steps for the
# study's runs, 500 * 500 = 250 000 for the public ones).
PATH_COLUMNS = {
    "": ["0", "1", "2", "3", "4", "5"],
    # rows: assignment; + no epsilon; + optimistic; + constant alpha; + no position bins; + mirror
    HEADER[0]: ["$1/2$", "$0/2$", "$2/2$", "$2/2$", "$2/2$", "$2/2$"],  # 220|150; 10|9; 300s...
    HEADER[1]: ["$0/2$", "$0/2$", "$0/2$", "$1/2$", "$2/2$", "$2/2$"],
    HEADER[2]: ["$150$", "$9$", "$300$", "$300$", "$500$", "$500$"],
    # first >= 200: 2, 4 -> 3; never; 1, 1; 1, 21 -> 11; 21, 21; 1, 1
    HEADER[3]: ["$3$", "$>150$", "$1$", "$11$", "$21$", "$1$"],
    HEADER[4]: ["$0/2$", "$0/2$", "$0/2$", "$2/2$", "$2/2$", "$2/2$"],
    # median of 100 and 115 = 107.5; of 115 and 115; of 100 and 100
    HEADER[5]: ["$>150$", "$>150$", "$>150$", "$107.5$", "$115.0$", "$100.0$"],
    # (50 000 + 47 703) / 2 = 48 851.5 -> 48 852; (47 700 + 47 703) / 2 = 47 701.5 -> 47 702
    HEADER[6]: [r"$>75\,000$"] * 3 + [r"$48\,852$", r"$47\,702$", r"$50\,000$"],
}
COMPARE_COLUMNS = {
    "setup": [
        "the assignment's setup",
        "ours without the mirror",
        "ours",
        "ours, single-environment driver",
        "Matthew Chan (re-implemented)",
        "Ferdinand Mütsch (re-implemented)",
    ],
    # assignment as path row 0; no mirror: SOLVES_AT_115 twice, evaluations min 500 and 400;
    # ours: TWEAKS; scalar: one seed SOLVES_AT_100, 500s; Chan: one episode of 10 and of 20
    # frames, evaluations min 100 and 300; Mütsch: TWEAKS, every evaluation 9 frames
    HEADER[0]: ["$1/2$", "$2/2$", "$2/2$", "$1/1$", "$1/2$", "$0/2$"],
    HEADER[1]: ["$0/2$", "$1/2$", "$2/2$", "$1/1$", "$0/2$", "$0/2$"],
    HEADER[2]: ["$150$", "$400$", "$500$", "$500$", "$100$", "$9$"],
    HEADER[3]: ["$3$", "$21$", "$11$", "$1$", "$>500$", "$11$"],
    HEADER[4]: ["$0/2$", "$2/2$", "$2/2$", "$1/1$", "$0/2$", "$2/2$"],
    HEADER[5]: ["$>150$", "$115.0$", "$107.5$", "$100.0$", "$>500$", "$107.5$"],
    HEADER[6]: [
        r"$>75\,000$",
        r"$47\,700$",  # 20 * 10 + 95 * 500 on both seeds
        r"$48\,852$",
        r"$50\,000$",
        r"$>250\,000$",
        r"$48\,852$",
    ],
}


def test_every_header_cell_names_the_column_it_heads():
    out = q7_cartpole.render(_fixture(**TWEAKS))
    for name, expected in (
        ("q7_path_table.tex", PATH_COLUMNS),
        ("q7_compare_table.tex", COMPARE_COLUMNS),
    ):
        _, header, rows = _table(out[name])
        # the path's "setup" labels (column 1) are checked in the sample-3 kill file
        skip = 1 if name == "q7_path_table.tex" else None
        got = {h: [r[j] for r in rows] for j, h in enumerate(header) if j != skip}
        assert list(got) == list(expected), name  # the headers, in order
        assert got == expected, name


def test_every_solve_stat_macro_at_the_printed_precision():
    # Prose: "after a median of \QSevenOursSolveMedian episodes (interquartile range
    # \QSevenOursSolveQOne--\QSevenOursSolveQThree, worst \QSevenOursSolveWorst), a median of
    # \QSevenOursStepsMedian environment steps". Ours solve at 100 and 115: median 107.5;
    # numpy's linear quartiles 100 + 0.25 * 15 = 103.75 and 100 + 0.75 * 15 = 111.25, at one
    # decimal (exact binary ties, rounded half to even) 103.8 and 111.2; the worst seed, an
    # episode count, whole: 115; steps (50 000 + 47 703) / 2 = 48 851.5, whole: 48 852.
    m = parse_macros(q7_cartpole.render(_fixture(**TWEAKS))["q7_cartpole_macros.tex"])
    expected = {
        "QSevenOursSolveMedian": "107.5",
        "QSevenOursSolveQOne": "103.8",
        "QSevenOursSolveQThree": "111.2",
        "QSevenOursSolveWorst": "115",
        "QSevenOursStepsMedian": r"48\,852",
        # the assignment's setup never solves within its 150 episodes; its first episodes
        # >= 200 frames are 2 and 4 (median 3, worst 4), both keep it from episode 4
        "QSevenAsgSolveMedian": ">150",
        "QSevenAsgFirstMedian": "3",
        "QSevenAsgFirstWorst": "4",
        "QSevenAsgKeepMedian": "4",
        # the path's medians as in PATH_COLUMNS, at one decimal
        "QSevenPathNoEpsilonSolveMedian": ">150",
        "QSevenPathOptimisticSolveMedian": ">150",
        "QSevenPathConstantAlphaSolveMedian": "107.5",
        "QSevenPathNoPositionBinsSolveMedian": "115.0",
        "QSevenPathMirrorSolveMedian": "100.0",
        # Chan's never solves within CartPoleConfig's default budget of 500; Mütsch's as ours
        "QSevenChanSolveMedian": ">500",
        "QSevenMutschSolveMedian": "107.5",
    }
    stat = re.compile(
        r"(SolveMedian|SolveQOne|SolveQThree|SolveWorst|StepsMedian|FirstMedian|FirstWorst"
        r"|KeepMedian)$"
    )
    got = {k: v for k, v in m.items() if stat.search(k)}
    assert got == expected
