"""Shared fixtures of the section renderers' tests: results to render, and readers of LaTeX.

- ``gridworld_results``: the ``gridworld`` section as the Q3 and Q6 studies write it (both
  studies run on the 5 x 5 board in a fraction of a second), JSON round-tripped; each test
  gets its own copy to edit.
- ``scale_results``: a small hand-made ``scale`` section (four board sizes whose costs follow
  the formulas of the appendix), on which every claim of the appendix holds.
- ``macros``, ``printed``, ``table_cells``: read a renderer's output back, so that tests compare
  what the report prints with the data, at the printed precision.
- ``recorded``: a claim's record lists the numbers its predicate compares; ``decisions``: the
  decisions of a render's claims record.
"""

from __future__ import annotations

import copy
import json
import math
import re
from pathlib import Path

import pytest

from bellman.experiments import optimal_gridworld, policy_evaluation
from bellman.experiments.scale import growth_exponent, plateau
from bellman.reporting.claims import prose_claims
from bellman.reporting.io import dumps_json

REPORT = Path(__file__).resolve().parents[3] / "report" / "sections"


def _braced(text: str, start: int) -> tuple[str, int]:
    """The content of the brace group opening at ``text[start]`` and the index after it."""
    depth, i = 0, start
    while True:
        depth += {"{": 1, "}": -1}.get(text[i], 0) if text[i - 1] != "\\" else 0
        i += 1
        if depth == 0:
            return text[start + 1 : i - 1], i


def read_macros(text: str) -> dict[str, str]:
    """``\\newcommand{\\Name}{value}`` definitions of a generated file: name -> value."""
    out = {}
    for m in re.finditer(r"\\newcommand\{\\([A-Za-z]+)\}", text):
        value, _ = _braced(text, m.end())
        assert m.group(1) not in out, f"macro {m.group(1)} defined twice"
        out[m.group(1)] = value
    return out


_SCI = re.compile(r"^(?:(-?\d+(?:\.(\d+))?) \\times )?10\^\{(-?\d+)\}$")
_FIX = re.compile(r"^-?\d+(?:\.(\d+))?$")


def read_number(cell: str) -> tuple[float, float]:
    """A printed number and half the unit of its last digit.

    Reads ``"8.9 \\times 10^{-16}"``, ``"10^{-3}"``, ``"1\\,000"``, ``"$\\mathbf{21.98}$"`` and
    ``"\\textsuperscript{A}\\,$8.8$"``.
    """
    text = re.sub(r"^\\textsuperscript\{[^}]*\}\\,", "", cell.strip())
    text = text.replace("$^\\dagger$", "").strip("$ ")
    text = re.sub(r"^\\mathbf\{(.*)\}$", r"\1", text).replace("\\,", "")
    if m := _SCI.match(text):
        scale = 10.0 ** int(m.group(3))
        return float(m.group(1) or 1) * scale, 0.5 * 10.0 ** -len(m.group(2) or "") * scale
    m = _FIX.match(text)
    assert m, f"not a printed number: {cell!r}"
    return float(text), 0.5 * 10.0 ** -len(m.group(1) or "")


def assert_printed(cell: str, value: float, what: str = "") -> None:
    """``cell`` prints ``value`` at its precision (rounding to nearest, either way on a tie).

    A bare ``0`` is printed for an exact zero only.
    """
    if cell.strip("$ ") == "0":
        assert value == 0, f"{what}: '0' printed for {value!r}"
        return
    shown, half = read_number(cell)
    assert math.isfinite(value), what
    assert abs(shown - value) <= half * (1 + 1e-9) + 1e-300, f"{what}: {cell!r} vs {value!r}"


def _columns(tex: str) -> int:
    """The number of columns of a ``tabular``'s spec (``>{...}`` decorations left out)."""
    spec, _ = _braced(tex, tex.index("{", tex.index("\\begin{tabular}") + 14))
    for deco in re.findall(r">\{((?:[^{}]|\{[^{}]*\})*)\}", spec):
        assert deco == "\\raggedright\\arraybackslash", f"unexpected column decoration {deco!r}"
    spec = re.sub(r"[>@]\{(?:[^{}]|\{[^{}]*\})*\}", "", spec)
    spec = re.sub(r"p\{[^}]*\}", "p", spec)
    assert re.fullmatch(r"[|lrcp]+", spec), f"unexpected column spec {spec!r}"
    return sum(ch in "lrcp" for ch in spec)


def table_cells(tex: str, header: bool = False) -> list[list[str]]:
    """The body cells of a generated ``tabular`` (booktabs rows, or the boxed grid's rows).

    Every row must have one cell per column of the spec; ``header=True`` returns the header
    row first.
    """
    if "\\midrule" in tex:
        top, body = tex.split("\\midrule", 1)
        body = body.split("\\bottomrule", 1)[0]
    else:
        top, body = "", tex.split("\\hline", 1)[1].split("\\end{tabular}", 1)[0]
    rows = []
    if header:
        head = top.split("\\toprule", 1)[1].split("\\\\")[0]
        rows.append([c.strip() for c in re.split(r"(?<!\\)&", head)])
    for line in body.split("\\\\"):
        line = line.replace("\\hline", "").replace("\\midrule", "").strip()
        if line:
            rows.append([c.strip() for c in re.split(r"(?<!\\)&", line)])
    n = _columns(tex)
    assert all(len(r) == n for r in rows), (
        f"rows of {sorted({len(r) for r in rows})} cells, {n} columns"
    )
    for col, letter in enumerate(_letters(tex)):
        text = [r[col] for r in rows[int(header) :] if r[col] and not _is_number(r[col])]
        assert not (text and letter == "r"), f"text column {col} is right-aligned: {text[0]!r}"
    return rows


def _letters(tex: str) -> str:
    spec, _ = _braced(tex, tex.index("{", tex.index("\\begin{tabular}") + 14))
    spec = re.sub(r"[>@]\{(?:[^{}]|\{[^{}]*\})*\}", "", spec)
    return re.sub(r"[^lrcp]", "", re.sub(r"p\{[^}]*\}", "p", spec))


def _is_number(cell: str) -> bool:
    if cell == "--":
        return True
    try:
        read_number(cell)
    except AssertionError:
        return False
    return True


def decimals(cell: str) -> int:
    """Digits after the point of a printed number (its mantissa's, in scientific form)."""
    m = re.search(r"\d+(?:\.(\d+))?", re.sub(r"^\\textsuperscript\{[^}]*\}", "", cell))
    assert m, f"not a printed number: {cell!r}"
    return len(m.group(1) or "")


def assert_tables(
    out: dict[str, str],
    tables: dict[str, tuple[list[str], dict[int, int]]],
    uniform: dict[str, int],
) -> None:
    """Check each table's header and the precision of its numbers.

    Each table of ``tables`` has its header, and each listed column one precision in every row;
    each table of ``uniform`` prints every cell with the one precision given.
    """
    for file, (header, precision) in tables.items():
        rows = table_cells(out[file], header=True)
        assert rows[0] == header, file
        for row in rows[1:]:
            for col, d in precision.items():
                if row[col]:
                    assert decimals(row[col]) == d, (file, row)
    for file, d in uniform.items():
        assert {decimals(c) for row in table_cells(out[file]) for c in row} == {d}, file


@pytest.fixture(scope="session")
def tables_printed():
    return assert_tables


@pytest.fixture(scope="session")
def macros():
    return read_macros


@pytest.fixture(scope="session")
def printed():
    return assert_printed


@pytest.fixture(scope="session")
def number():
    return read_number


@pytest.fixture(scope="session")
def cells():
    return table_cells


@pytest.fixture(scope="session")
def digits():
    return decimals


def assert_recorded(out: dict[str, str], name: str, *values) -> None:
    """The decision ``name`` of a render's claims record lists each of ``values`` as a number.

    A value listed twice must be recorded twice: a claim records the numbers its predicate
    compares, not only one of two equal ones.
    """
    (numbers,) = [d["numbers"] for d in claim_decisions(out) if d["name"] == name]
    left = list(numbers.values())
    for v in values:
        assert v in left, f"{name}: {v!r} not among the numbers recorded, {numbers}"
        left.remove(v)


@pytest.fixture(scope="session")
def recorded():
    return assert_recorded


def claim_decisions(out: dict[str, str]) -> list[dict]:
    """The decisions of a render's one claims record (``claims_<section>.json``), in order."""
    (record,) = [json.loads(t) for f, t in out.items() if f.startswith("claims_")]
    return record["claims"]


@pytest.fixture(scope="session")
def decisions():
    return claim_decisions


@pytest.fixture(scope="session")
def prose():
    """The ``\\claim`` names of a section's .tex (``prose("q3")``) and its whole text."""

    def read(section: str) -> tuple[set[str], str]:
        text = (REPORT / f"{section}.tex").read_text(encoding="utf-8")
        return set(prose_claims(text)), text

    return read


@pytest.fixture(scope="session")
def _gridworld_section() -> dict:
    q3 = json.loads(dumps_json(policy_evaluation.run()))
    q6 = json.loads(dumps_json(optimal_gridworld.run().fragment()))
    assert not set(q3) & set(q6), "the two studies must write disjoint keys"
    return {"gridworld": {**q3, **q6}}


@pytest.fixture
def gridworld_results(_gridworld_section) -> dict:
    return copy.deepcopy(_gridworld_section)


def _scale_rows() -> list[dict]:
    """Rows whose costs follow the appendix's formulas (VI: T S A; dense: (S-1) S (2S-1) / 6)."""
    rows = []
    v_uniform = [8.79, 9.79, 9.84, 9.84]
    for i, n in enumerate((5, 10, 20, 40)):
        s = n * n
        nnz = int(7 * s * (1 + 0.1 * i))  # fill a little faster than S
        work = int(8 * s**1.5)  # LU work ~ S^(3/2)
        row = {
            "size": n,
            "states": s,
            "vi_sweeps": 219,
            "vi_work": 219 * s * 4,
            "vi_storage": 2 * s * 4 + 2 * s,
            "v_star_at_a": 24.419428094899438,
            "splu_work": work,
            "splu_factor_nnz": nnz,
            "splu_matrix_nnz": 5 * s,
            "splu_error_bound": 3e-15 * (1 + i),
            "v_uniform_at_a": v_uniform[i],
            "dense_work": (s - 1) * s * (2 * s - 1) // 6,
            "dense_storage": s * s,
            "dense_run": n <= 10,
            "splu_factor_nnz_per_state": nnz / s,
            "splu_over_vi_work": work / (219 * s * 4),
            "dense_over_splu_work": (s - 1) * s * (2 * s - 1) // 6 / work,
        }
        if row["dense_run"]:
            row["dense_vs_splu_max_difference"] = 1e-15
        if n <= 20:
            row["gmres_matvecs"] = 49 + i
            row["gmres_work"] = row["gmres_matvecs"] * 5 * s
            row["gmres_error_bound"] = 5e-9
            row["gmres_vs_splu_max_difference"] = 2e-9
        rows.append(row)
    return rows


@pytest.fixture
def scale_results() -> dict:
    rows = _scale_rows()
    fit = [r for r in rows if r["size"] >= 10]
    measures = ("vi_work", "vi_storage", "splu_work", "splu_factor_nnz", "gmres_work")
    exponents = {
        k: growth_exponent([r["states"] for r in fit if k in r], [r[k] for r in fit if k in r])
        for k in (*measures, "dense_work", "dense_storage")
    }
    config = {
        "sizes": [r["size"] for r in rows],
        "gamma": 0.9,
        "tol": 1e-8,
        "dense_max_size": 10,
        "krylov_max_size": 20,
        "fit_min_size": 10,
    }
    flat = plateau([r["size"] for r in rows], [r["v_uniform_at_a"] for r in rows])
    scale = {
        "config": config,
        "rows": rows,
        "growth_exponents": exponents,
        "v_uniform_at_a_plateau": flat,
    }
    return json.loads(dumps_json({"scale": scale}))
