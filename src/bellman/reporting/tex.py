"""Small helpers that turn numbers from results.json into LaTeX source.

Section renderers (:mod:`bellman.reporting.sections`) use these so that every number in the
report is formatted in one place.
"""

from __future__ import annotations

import math
import numbers
import re
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np

_MACRO_NAME = re.compile(r"^[A-Za-z]+$")


class TexValueError(ValueError):
    """A value cannot be typeset as asked.

    ``value`` is the offending value, so the build can name the results key it came from.
    """

    def __init__(self, message: str, value: Any) -> None:
        super().__init__(message)
        self.value = value


def _real(x: Any, what: str = "a number") -> float:
    """``x`` as a finite float; bool, str, None and NaN/inf are refused (``True`` is no 1)."""
    if isinstance(x, bool | np.bool_) or not isinstance(x, numbers.Real):
        raise TexValueError(f"cannot typeset {x!r} ({type(x).__name__}) as {what}", x)
    x = float(x)
    if not math.isfinite(x):
        raise TexValueError(f"cannot typeset a non-finite number: {x}", x)
    return x


def fmt(x: float, digits: int = 2) -> str:
    """Format a number for LaTeX math: fixed ``digits`` decimals, a proper minus sign, no ``-0``."""
    x = _real(x)
    text = f"{x:.{digits}f}"
    if float(text) == 0.0:
        text = text.lstrip("-")
    return text


def fmt_sci(x: float, digits: int = 2) -> str:
    """Format a number as ``m \\times 10^{e}`` for LaTeX math."""
    x = _real(x)
    if x == 0.0:
        return "0"
    mant, exp = f"{x:.{digits}e}".split("e")
    return f"{mant} \\times 10^{{{int(exp)}}}"


def fmt_int(x: float) -> str:
    """Format an integer with thin-space thousands separators (``65\\,000``)."""
    if _real(x, "an integer") != int(x):
        raise TexValueError(f"expected an integer value, got {x}", x)
    return f"{int(x):,}".replace(",", "\\,")


_SITES: list[dict[str, str]] = []


_COMMENT = re.compile(r"(?<!\\)%.*")


def strip_comments(tex: str) -> str:
    """LaTeX text with every comment (an unescaped ``%`` to the end of its line) removed."""
    return "\n".join(_COMMENT.sub("", line) for line in tex.splitlines())


def fmt_param(x: float) -> str:
    """A hyperparameter as short as it is exact enough (``0.5``, ``0.99``, ``25``)."""
    x = float(x)
    return fmt_int(x) if x == int(x) and abs(x) < 1e6 else f"{x:.6g}"


def schedule_tex(spec: dict[str, Any]) -> str:
    """A schedule's ``to_dict`` as LaTeX math (no ``$``) in the episode index ``t``."""
    kind, p = spec["kind"], {k: fmt_param(v) for k, v in spec.items() if k != "kind"}
    if kind == "constant":
        return p["value"]
    if kind == "linear":
        line = rf"{p['start']} + ({p['end']} - {p['start']})\,t/{p['steps']}"
        return rf"\max\bigl({p['end']},\ {line}\bigr)"
    if kind == "logarithmic":
        return (
            rf"\max\bigl({p['minimum']},\ \min\bigl({p['start']},\ "
            rf"1 - \log_{{10}}\tfrac{{t+1}}{{{p['ratio']}}}\bigr)\bigr)"
        )
    if kind == "inverse_time":
        core = rf"{p['start']}/(1 + t/{p['scale']})^{{{p['power']}}}"
        return rf"\max({p['minimum']},\ {core})" if spec.get("minimum") else core
    if kind == "exponential":
        return rf"\max({p['minimum']},\ {p['start']}\cdot {p['rate']}^{{t}})"
    raise ValueError(f"unknown schedule kind {kind!r}")


@contextmanager
def macro_sites() -> Iterator[dict[str, str]]:
    """Within the block, record where each :func:`macro` is made: ``{name: "file.py:line"}``.

    The names made on one line of a renderer (``macro(f"QThree{policy}Max", ...)`` in a loop)
    are one family; the build refuses a family none of whose names the report uses.
    """
    sites: dict[str, str] = {}
    _SITES.append(sites)
    try:
        yield sites
    finally:
        _SITES.remove(sites)


#: Modules whose calls of :func:`macro` are made for a caller (``Claims.word``), this one, and
#: the mutation tool whose wrapper runs around every function it mutates: the site of a macro is
#: the first frame outside them.
_HELPERS = ("bellman.reporting.tex", "bellman.reporting.claims")
_WRAPPERS = ("mutmut",)


def _is_helper(frame: FrameType) -> bool:
    module = frame.f_globals.get("__name__", "")
    return module in _HELPERS or module.partition(".")[0] in _WRAPPERS


def macro(name: str, value: str) -> str:
    """Return ``\\newcommand{\\name}{value}``; names are letters only (a LaTeX constraint)."""
    if not isinstance(value, str):
        raise TexValueError(f"the value of macro {name!r} must be LaTeX text (str)", value)
    if not isinstance(name, str) or not _MACRO_NAME.match(name):
        raise ValueError(f"LaTeX macro names must be letters only, got {name!r}")
    if _SITES:
        caller = sys._getframe(1)
        while caller.f_back is not None and _is_helper(caller):
            caller = caller.f_back
        _SITES[-1][name] = f"{Path(caller.f_code.co_filename).name}:{caller.f_lineno}"
    return f"\\newcommand{{\\{name}}}{{{value}}}\n"


def escape(text: str) -> str:
    """Escape LaTeX's special characters in plain text (a string or a number, never None)."""
    if text is None or isinstance(text, bool | np.bool_):
        raise TexValueError(f"cannot typeset {text!r} as text", text)
    repl = {
        "\\": r"\textbackslash{}",
        "&": r"\&",
        "%": r"\%",
        "$": r"\$",
        "#": r"\#",
        "_": r"\_",
        "{": r"\{",
        "}": r"\}",
        "~": r"\textasciitilde{}",
        "^": r"\textasciicircum{}",
    }
    return "".join(repl.get(ch, ch) for ch in str(text))


#: The column-spec prefix of a text column set ragged right (``>{...}p{width}``): a justified
#: narrow column stretches its spaces.
RAGGED = r">{\raggedright\arraybackslash}"


def tabular(
    header: Sequence[str] | None,
    rows: Sequence[Sequence[Any]],
    align: str | None = None,
) -> str:
    """A booktabs ``tabular`` from already-formatted cells (strings are inserted verbatim)."""
    if isinstance(rows, str) or not all(
        isinstance(r, list | tuple) for r in (rows if isinstance(rows, list | tuple) else [rows])
    ):
        raise TexValueError("rows must be a list of rows, each a list of cells", rows)
    ncol = len(rows[0]) if rows else len(header or [])
    if any(len(r) != ncol for r in rows) or (header is not None and len(header) != ncol):
        raise ValueError("every row of a table must have the same number of cells")
    align = align or ("l" + "r" * (ncol - 1))
    lines = [f"\\begin{{tabular}}{{{align}}}", "\\toprule"]
    if header is not None:
        lines += [" & ".join(header) + r" \\", "\\midrule"]
    lines += [" & ".join(str(c) for c in r) + r" \\" for r in rows]
    lines += ["\\bottomrule", "\\end{tabular}", ""]
    return "\n".join(lines)


def grid_tabular(
    values: Any, digits: int = 1, marks: dict[tuple[int, int], str] | None = None
) -> str:
    """A value grid as a boxed ``tabular`` (``[row][col]``, row 0 at the top), like Figure 2.

    ``marks`` optionally prefixes cells with a label, e.g. ``{(0, 1): "A"}``.
    """
    raw = np.asarray(values)
    if raw.dtype.kind not in "iuf":
        raise TexValueError(f"a value grid must hold numbers, got dtype {raw.dtype}", values)
    arr = raw.astype(float)
    if arr.ndim != 2:
        raise ValueError(f"a value grid must be 2-D, got shape {arr.shape}")
    marks = marks or {}
    nrow, ncol = arr.shape
    lines = ["\\begin{tabular}{|" + "r|" * ncol + "}", "\\hline"]
    for r in range(nrow):
        cells = []
        for c in range(ncol):
            cell = f"${fmt(arr[r, c], digits)}$"
            if (r, c) in marks:
                cell = f"\\textsuperscript{{{marks[(r, c)]}}}\\,{cell}"
            cells.append(cell)
        lines.append(" & ".join(cells) + r" \\ \hline")
    lines += ["\\end{tabular}", ""]
    return "\n".join(lines)
