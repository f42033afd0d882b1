"""The weights file: every entry checked, named when wrong; later entries default."""

from __future__ import annotations

import math
import tomllib

import pytest

from bellman.grading.config import PARTS, WEIGHTS, load_weights


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("q6_v_star = 10", "q6_v_star = -1", r"points.q6_v_star must lie in \[0"),
        ("gamma = 0.5 ", "gamma = 2.0 ", r"credit.gamma must lie in \[0, 1\]"),
        ("atol = 0.0051", "atol = true", "tolerance.atol must be a number"),
        ("atol = 0.0051", "atol = 1.01", r"tolerance.atol must lie in \[0, 1\]"),
        ("episodes = 100", "", "cartpole.episodes is missing"),
        ("q3_v_up = 10", "q3_v_up = 10\nq9 = 1", "points.*unknown parts"),
        ("[credit]", "credit = 1\n[x]", "must have a .credit. table"),
        ("precision_deduction = 0.0", "precision_deduction = 1.5", "precision_deduction must lie"),
        ("seed_base = 271_828_182", f"seed_base = {2**31 + 1}", r"seed_base must lie in \[0, "),
        ("rms_graded_below = ", "rms_graded_below = 100.5 #", r"rms_graded_below must lie in"),
    ],
)
def test_a_wrong_weights_entry_is_named(tmp_path, old, new, message):
    text = WEIGHTS.read_text()
    assert old in text
    bad = tmp_path / "w.toml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(ValueError, match=message):
        load_weights(bad)


def test_entries_added_later_take_their_defaults(tmp_path):
    text = WEIGHTS.read_text()
    for line in (
        "precision_deduction = 0.0",
        "coarsest_decimals = 1",
        "call_time_limit_seconds = 1",
    ):
        text = text.replace(line + "\n", "")
    old = tmp_path / "old.toml"
    old.write_text(text.split("[limits]")[0])
    w = load_weights(old)
    assert (w.precision_deduction, w.coarsest_decimals, w.call_time_limit_seconds) == (0, 1, 1)
    assert (w.answers_mb, w.folder_mb) == (5, 64)
    assert w.total == sum(w.points[p] for p in PARTS) == 80


def _set(section, name, text):
    """The shipped weights with ``[section] name`` set to ``text`` (TOML)."""
    lines, where = WEIGHTS.read_text().splitlines(), None
    for i, line in enumerate(lines):
        if line.startswith("["):
            where = line.strip("[] ")
        elif where == section and line.split("=")[0].strip() == name:
            lines[i] = f"{name} = {text}"
    return "\n".join(lines) + "\n"


def _entries():
    table = tomllib.loads(WEIGHTS.read_text())
    return [(s, k) for s, keys in table.items() for k, v in keys.items() if not isinstance(v, dict)]


@pytest.mark.parametrize(("section", "name"), _entries())
def test_every_entry_that_is_not_a_number_is_named_with_its_section(section, name, tmp_path):
    bad = tmp_path / "w.toml"
    bad.write_text(_set(section, name, "true"))
    with pytest.raises(ValueError, match=rf"^{section}\.{name} must be a number"):
        load_weights(bad)


def _documented_ranges():
    """``(section, name, low, high)`` of each ``# allowed: low to high`` of the shipped file."""
    out, where = [], None
    for line in WEIGHTS.read_text().splitlines():
        if line.startswith("["):
            where = line.strip("[] ")
        elif "# allowed:" in line:
            ends = line.split("# allowed:")[1].replace("_", "").split("to")
            low, high = (float(x) if "." in x else int(x) for x in ends)
            out.append((where, line.split("=")[0].strip(), low, high))
    return out


@pytest.mark.parametrize(("section", "name", "low", "high"), _documented_ranges())
def test_a_limit_is_accepted_at_its_bounds_and_refused_just_past_them(
    tmp_path, section, name, low, high
):
    path = tmp_path / "w.toml"
    for ok in (low, high):
        path.write_text(_set(section, name, repr(ok)))
        assert getattr(load_weights(path), name) == ok
    for bad in (math.nextafter(low, -math.inf), math.nextafter(high, math.inf)):
        path.write_text(_set(section, name, repr(bad)))
        with pytest.raises(ValueError, match=rf"^{section}\.{name} must lie in"):
            load_weights(path)
