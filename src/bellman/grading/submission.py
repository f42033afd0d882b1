"""A student's submission: a folder with ``answers.json`` and, optionally, ``policy.py``.

``answers.json`` uses the answer key's keys, nested as in build/results.json
(``{"gridworld": {"v_star": [[...]]}}``) or flat with dots (``{"gridworld.v_star": ...}``);
any subset may be present. Reading a field never raises a deep traceback at the student:
every problem becomes an :class:`AnswerError` whose message names the field, says what was
expected and what arrived (``gridworld.q_star[3] has 3 entries; expected 4 (north, south,
east, west)``).
"""

from __future__ import annotations

import difflib
import json
import math
import os
import stat
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import Any

import numpy as np

from bellman import schema
from bellman.envs.gridworld import ACTIONS

ANSWERS = "answers.json"
POLICY = "policy.py"
#: The answer key's sections; ``{"gridworld": {...}}`` is read as ``gridworld.<key>``.
SECTIONS = schema.SECTIONS
#: Names a student may use for the four moves (any case).
ACTION_SYNONYMS = {
    **{a: a for a in ACTIONS},
    "n": "north",
    "s": "south",
    "e": "east",
    "w": "west",
    "up": "north",
    "down": "south",
    "right": "east",
    "left": "west",
}
READING_SYNONYMS = {
    "in": "in",
    "main": "in",
    "enter": "enter",
    "alternate": "enter",
    "into": "enter",
}


#: The keys graded, from the results schema (:func:`bellman.schema.graded_keys`).
GRADED = tuple(schema.graded_keys())
#: Keys read but not graded: the declared reading, and the discount (ignored).
KNOWN = (*GRADED, "gridworld.interpretation", "gridworld.gamma")
#: Most decimals a number is taken to have been given with (a float holds about 17).
MAX_DECIMALS = 17


class AnswerError(ValueError):
    """An answer that cannot be graded as given; the message names the field."""


class Given(float):
    """A number read from answers.json, with the number of decimals it was written with."""

    __slots__ = ("decimals",)

    @classmethod
    def parse(cls, text: str) -> Given:
        """``json.loads``'s hook for numbers: huge integers become ``inf``, never an error."""
        out = cls(float(text))
        try:
            exponent = Decimal(text).as_tuple().exponent
        except InvalidOperation:
            exponent = 0
        out.decimals = min(MAX_DECIMALS, max(0, -exponent)) if isinstance(exponent, int) else 0
        return out


def decimals(value: Any) -> int | None:
    """The most decimals any number in ``value`` was written with (``None``: no number read)."""
    most, stack = None, [value]
    while stack:
        v = stack.pop()
        if isinstance(v, list):
            stack.extend(v)
        elif isinstance(v, dict):
            stack.extend(v.values())
        elif isinstance(v, Given) and math.isfinite(v):
            most = v.decimals if most is None else max(most, v.decimals)
    return most


@dataclass
class Submission:
    """What :func:`load` found in a folder."""

    folder: Path
    answers: dict[str, Any] = field(default_factory=dict)
    """Flat ``{"gridworld.v_star": value}``."""
    error: str | None = None
    """Why ``answers.json`` could not be read at all (missing, not JSON, not an object)."""
    notes: list[str] = field(default_factory=list)
    """Remarks that cost nothing (unknown keys)."""

    @property
    def policy(self) -> Path | None:
        """``policy.py`` in the folder, if it is a regular file."""
        p = self.folder / POLICY
        try:
            return p if stat.S_ISREG(os.lstat(p).st_mode) else None
        except OSError:
            return None

    def has(self, name: str) -> bool:
        """Whether ``name`` is answered (present and not the template's ``null``)."""
        return self.answers.get(name) is not None


def read_text(path: Path, max_bytes: int) -> str:
    """A regular file's text (UTF-8, BOM allowed), refusing links, devices and big files.

    Raises
    ------
    AnswerError
        Saying what is wrong with the file.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError as exc:
        raise AnswerError(f"{path.name} cannot be read ({exc.strerror})") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise AnswerError(f"{path.name} is not a regular file")
        data = b""
        while len(data) <= max_bytes and (chunk := os.read(fd, 1 << 20)):
            data += chunk
    finally:
        os.close(fd)
    if len(data) > max_bytes:
        raise AnswerError(f"{path.name} is larger than {max_bytes / 2**20:g} MB")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise AnswerError(
            f"{path.name} is not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from None


def parse_json(text: str) -> Any:
    """``text`` as JSON, numbers as :class:`Given`; any failure is an :class:`AnswerError`."""
    try:
        return json.loads(text, parse_float=Given.parse, parse_int=Given.parse)
    except json.JSONDecodeError as exc:
        raise AnswerError(
            f"{ANSWERS} is not valid JSON: {exc.msg} at line {exc.lineno}, column {exc.colno}"
        ) from None
    except RecursionError:
        raise AnswerError(f"{ANSWERS} nests lists or objects too deeply to be read") from None
    except (ValueError, OverflowError, MemoryError) as exc:
        raise AnswerError(f"{ANSWERS} could not be read ({type(exc).__name__})") from None


def _hint(name: str) -> str:
    close = difflib.get_close_matches(name, KNOWN, n=1, cutoff=0.85)
    if not close:
        inner = {k.split(".", 1)[1]: k for k in KNOWN}
        close = [inner[c] for c in difflib.get_close_matches(name, inner, n=1, cutoff=0.85)]
    return f" (did you mean {close[0]}?)" if close else ""


def load(folder: Path | str, max_bytes: int = 5 * 2**20) -> Submission:
    """Read ``folder/answers.json`` into a :class:`Submission`.

    Every problem is recorded in the result (``error``, ``notes``), never raised.
    """
    folder = Path(folder)
    sub = Submission(folder)
    if not folder.is_dir():
        sub.error = f"the submission folder {folder.name!r} does not exist"
        return sub
    path = folder / ANSWERS
    if not os.path.lexists(path):
        sub.error = f"{ANSWERS} is missing from the submission (only {POLICY} can be graded)"
        return sub
    try:
        data = parse_json(read_text(path, max_bytes))
    except AnswerError as exc:
        sub.error = str(exc)
        return sub
    if not isinstance(data, dict):
        sub.error = f"{ANSWERS} must hold a JSON object {{...}}, got {_kind(data)}"
        return sub
    for key, value in data.items():
        if key.startswith("_"):  # the template's help entries
            continue
        if "." in key:
            sub.answers[key] = value
            if key not in KNOWN and (hint := _hint(key)):
                sub.notes.append(f"key {key!r} is not graded and was ignored{hint}")
        elif key in SECTIONS and isinstance(value, dict):
            for inner, v in value.items():
                if inner.startswith("_"):
                    continue
                sub.answers[f"{key}.{inner}"] = v
                name = f"{key}.{inner}"
                if name not in KNOWN and (hint := _hint(name)):
                    sub.notes.append(f"key {name!r} is not graded and was ignored{hint}")
        elif key in SECTIONS:
            sub.notes.append(
                f"{key} must be an object {{...}} holding its answers, got {_kind(value)}; "
                "its answers were not read"
            )
        else:
            home = [f"{sec}.{key}" for sec in SECTIONS if f"{sec}.{key}" in KNOWN]
            hint = f" (did you mean {home[0]}?)" if home else _hint(key)
            sub.notes.append(f"key {key[:60]!r} is not graded and was ignored{hint}")
    return sub


# --- reading fields --------------------------------------------------------------------------


def _path(name: str, index: tuple[int, ...]) -> str:
    return name + "".join(f"[{i}]" for i in index)


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"the boolean {json.dumps(value)}"
    if isinstance(value, str):
        return f"the string {value!r}" if len(value) < 30 else "a string"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "an object {...}"
    if isinstance(value, float) and math.isinf(value):
        return "too large for a floating-point number (inf)"
    if isinstance(value, float):
        return f"{float(value)!r}"
    return repr(value)[:40]


def _shape_of(value: Any) -> tuple[int, ...]:
    shape = []
    while isinstance(value, list):
        shape.append(len(value))
        if not value:
            break
        value = value[0]
    return tuple(shape)


def numbers(
    value: Any, name: str, shape: tuple[int, ...], what: str, hint: dict | None = None
) -> np.ndarray:
    """``value`` as a float array of exactly ``shape``, every entry a finite number.

    Parameters
    ----------
    value
        The parsed JSON value.
    name
        The field's key, used in messages (``gridworld.v_star``).
    shape
        The expected shape, e.g. ``(5, 5)``.
    what
        What the axes are, for the messages (``"rows north to south, columns west to east"``).
    hint
        ``{wrong shape: advice}`` for shapes students are known to send.

    Raises
    ------
    AnswerError
        Naming the first offending entry (``gridworld.v_star[2][4] is NaN``).
    """
    dims = "x".join(map(str, shape))
    got = _shape_of(value)
    if value is None:
        raise AnswerError(f"{name} is null (the template's placeholder): not answered")
    if got != shape and hint and got in hint:
        raise AnswerError(f"{name} has shape {'x'.join(map(str, got))}; {hint[got]}")

    def walk(v: Any, index: tuple[int, ...]) -> None:
        depth = len(index)
        if depth == len(shape):
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise AnswerError(
                    f"{_path(name, index)} is {_kind(v)}; expected a number"
                    + (" (the template's placeholder: not answered)" if v is None else "")
                )
            if not math.isfinite(v):
                raise AnswerError(f"{_path(name, index)} is {_kind(v)}; expected a finite number")
            return
        if not isinstance(v, list):
            raise AnswerError(
                f"{_path(name, index)} is {_kind(v)}; expected a list of "
                f"{shape[depth]} ({name} is {dims}: {what})"
            )
        if len(v) != shape[depth]:
            raise AnswerError(
                f"{_path(name, index)} has {len(v)} entries; expected "
                f"{shape[depth]} ({name} is {dims}: {what})"
            )
        for i, item in enumerate(v):
            walk(item, (*index, i))

    walk(value, ())
    return np.asarray(value, dtype=float)


def action_sets(value: Any, name: str) -> list[list[frozenset[str]]]:
    """A 5x5 grid whose cells are an action name or a list of them (ties), as frozensets."""
    if value is None:
        raise AnswerError(f"{name} is null (the template's placeholder): not answered")
    if not isinstance(value, list) or len(value) != 5:
        raise AnswerError(
            f"{name} is {_kind(value)}; expected 5 rows (north to south) of 5 cells, each a "
            f"list of the optimal actions' names ({', '.join(ACTIONS)})"
        )
    grid = []
    for r, row in enumerate(value):
        if not isinstance(row, list) or len(row) != 5:
            raise AnswerError(f"{name}[{r}] is {_kind(row)}; expected 5 cells (west to east)")
        cells = []
        for c, cell in enumerate(row):
            items = [cell] if isinstance(cell, str) else cell
            if not isinstance(items, list) or not items:
                raise AnswerError(
                    f"{name}[{r}][{c}] is {_kind(cell)}; expected a non-empty list of action "
                    f"names from {', '.join(ACTIONS)}"
                )
            names = set()
            for item in items:
                if item is None:
                    raise AnswerError(
                        f"{name}[{r}][{c}] holds null (the template's placeholder): not answered"
                    )
                key = item.strip().lower() if isinstance(item, str) else None
                if key not in ACTION_SYNONYMS:
                    raise AnswerError(
                        f"{name}[{r}][{c}] holds {_kind(item)}; expected an action name "
                        f"({', '.join(ACTIONS)})"
                    )
                names.add(ACTION_SYNONYMS[key])
            cells.append(frozenset(names))
        grid.append(cells)
    return grid


def rms_table(value: Any, name: str, param: str) -> dict[str, dict[str, float]]:
    """``{param: {alpha: rms}}``, keys normalised as the answer key writes them (``f"{x:g}"``)."""
    if value is None:
        raise AnswerError(f"{name} is null (the template's placeholder): not answered")
    if not isinstance(value, dict) or not value:
        raise AnswerError(
            f"{name} is {_kind(value)}; expected an object {{{param}: {{alpha: rms}}}}"
        )
    out: dict[str, dict[str, float]] = {}
    for p, row in value.items():
        pk = _number_key(p, f"{name} key {p!r}", param)
        if not isinstance(row, dict) or not row:
            raise AnswerError(f"{name}[{p!r}] is {_kind(row)}; expected an object {{alpha: rms}}")
        out[pk] = {}
        for a, v in row.items():
            ak = _number_key(a, f"{name}[{p!r}] key {a!r}", "alpha")
            if v is None or isinstance(v, bool) or not isinstance(v, int | float):
                raise AnswerError(f"{name}[{p!r}][{a!r}] is {_kind(v)}; expected a number")
            if not math.isfinite(v):
                raise AnswerError(f"{name}[{p!r}][{a!r}] is {_kind(v)}; expected a finite number")
            out[pk][ak] = float(v)
    return out


def _number_key(text: str, where: str, what: str) -> str:
    try:
        x = float(text)
    except ValueError:
        raise AnswerError(
            f"{where} is not a number; expected {what} as a string such as '0.1'"
        ) from None
    if not math.isfinite(x):
        raise AnswerError(f"{where} is not finite; expected {what} as a string such as '0.1'")
    return f"{x:g}"


def reading(value: Any, name: str) -> str | None:
    """The declared gridworld reading, ``"in"`` or ``"enter"`` (``None`` when not declared)."""
    if value is None:
        return None
    key = value.strip().lower() if isinstance(value, str) else None
    if key not in READING_SYNONYMS:
        raise AnswerError(
            f'{name} is {_kind(value)}; expected "in" (an action taken in A or B jumps) or '
            '"enter" (a move into A or B jumps)'
        )
    return READING_SYNONYMS[key]
