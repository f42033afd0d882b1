"""Q7(ii)'s CartPole renderer: the path table by hand, its layout, and the claims log's numbers.

Written against survivors of a third random sample of ``bellman.reporting.sections.q7_cartpole``
(episode counts printed with a decimal, every path row labelled as the first, the words' claims
dropping a number they were judged on). The fixture is the hand-made two-seed study of
``test_q7_render.py``, whose frames are written out there; each test renders it itself (mutmut
credits a module-scoped render to the first test only).
"""

from __future__ import annotations

import json
import re

from bellman.experiments import cartpole_study as cs
from bellman.reporting.sections import q7_cartpole
from bellman.reporting.tex import escape
from test_q7_render import STUDY, _fixture


def _body_rows(table: str) -> list[list[str]]:
    lines = table.splitlines()
    body = lines[lines.index("\\midrule") + 1 : lines.index("\\bottomrule")]
    return [ln.removesuffix(r" \\").split(" & ") for ln in body]


def _column_specs(align: str) -> list[str]:
    # one letter per column; p{width} is one column
    return re.findall(r"p\{[^}]*\}|[lcr]", align)


def test_opt_int_prints_whole_episodes_with_thousands_separators():
    # An episode count is an integer (fmt_int: thin-space thousands), never "1234.0".
    assert q7_cartpole._opt_int(1234.0, 2000) == r"1\,234"
    assert q7_cartpole._opt_int(11.0, 150) == "11"
    assert q7_cartpole._opt_int(None, 150) == ">150"


def test_path_table_labels_and_first_median_by_hand():
    table = q7_cartpole.render(_fixture())["q7_path_table.tex"]
    rows = _body_rows(table)
    whats = [what for _, what, _ in cs.path_configs(STUDY)]
    # Row 0 is the assignment's setup itself; every later row adds one change: "+ <change>".
    assert [r[0] for r in rows] == [str(k) for k in range(len(whats))]
    assert rows[0][1] == escape(whats[0]) and not rows[0][1].startswith("+")
    assert [r[1] for r in rows[1:]] == [f"+ {escape(w)}" for w in whats[1:]]
    # "first >= bar (median)" (column 5), from test_q7_render's PATH_DATA (bar 200, budget 150):
    # assignment: seed 0 first >= 200 at episode 2, seed 1 at 4 -> median 3; no epsilon: never
    # -> >150; optimistic: 300 from episode 1 -> 1; constant alpha: episode 1 and, after 20
    # episodes of 10 frames, 21 -> 11; no position bins and mirror: 500 from episode 1 -> 1.
    assert [r[5] for r in rows] == ["$3$", "$>150$", "$1$", "$11$", "$1$", "$1$"]


def test_path_table_alignment_has_one_spec_per_column_numbers_right():
    table = q7_cartpole.render(_fixture())["q7_path_table.tex"]
    align = re.match(r"\\begin\{tabular\}\{(.*)\}$", table.splitlines()[0]).group(1)
    specs = _column_specs(align)
    assert "".join(specs) == align
    lines = table.splitlines()
    header = lines[lines.index("\\toprule") + 1].removesuffix(r" \\").split(" & ")
    rows = _body_rows(table)
    assert len(specs) == len(header) == 9  # index, setup, then _header's seven columns
    assert all(len(r) == len(specs) for r in rows)
    number = re.compile(r"^\$?>?[0-9][0-9.\\,]*\$?$")
    for j, spec in enumerate(specs):
        if all(number.match(r[j]) for r in rows):
            assert spec == "r", (j, spec)  # a column of plain numbers is right-aligned
    assert specs[1].startswith("p{")  # the setup's words wrap


def test_claims_log_records_both_medians_and_both_mirror_counts():
    out = q7_cartpole.render(_fixture())
    rec = {d["name"]: d for d in json.loads(out["claims_q7_cartpole.json"])["claims"]}
    # Ours solve at episodes 100 and 115 (median 107.5). Chan's setup never solves (frames of
    # 10 and 20): no median. Mütsch's solves at 100 on both seeds: median 100.
    assert rec["QSevenOursVsChan"]["numbers"] == {"ours_median": 107.5, "public_median": None}
    assert rec["QSevenOursVsMutsch"]["numbers"] == {"ours_median": 107.5, "public_median": 100.0}
    assert (rec["QSevenOursVsChan"]["holds"], rec["QSevenOursVsMutsch"]["holds"]) == (True, False)
    # Mirrored: both seeds evaluate at 500 in every episode; without the mirror seed 1 has a 400.
    assert rec["QSevenMirrorHelps"]["numbers"] == {"mirrored": 2, "no_mirror": 1}
    assert rec["QSevenMirrorHelps"]["holds"] is True
