"""tools/mutation_run.py (``make mutation``): layers, the random sample and its interval.

The tool lives in tools/ (it is not part of the package); it is loaded from its file.
"""

from __future__ import annotations

import importlib.util
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

_PATH = Path(__file__).resolve().parents[2] / "tools" / "mutation_run.py"
_spec = importlib.util.spec_from_file_location("mutation_run", _PATH)
mutation_run = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mutation_run)

_NAMES = [f"bellman.mdp.x_f__mutmut_{i}" for i in range(1, 51)] + [
    f"bellman.learning.td.x_g__mutmut_{i}" for i in range(1, 8)
]


def test_every_module_of_the_package_falls_in_one_layer():
    modules = [
        ".".join(p.relative_to(_PATH.parents[1] / "src").with_suffix("").parts)
        for p in sorted((_PATH.parents[1] / "src" / "bellman").rglob("*.py"))
    ]
    layers = {m: mutation_run.layer_of(m) for m in modules if not m.endswith("__init__")}
    some = ("reporting.build", "schema.cartpole", "grading.parts")
    assert [layers[f"bellman.{m}"] for m in some] == ["reporting", "reporting", "grading"]
    assert set(layers.values()) <= set(mutation_run.LAYERS)


def test_sample_is_drawn_per_selector_and_is_the_same_for_one_seed():
    a = mutation_run.draw_sample(_NAMES, ["algorithms", "learning"], 10, seed=3)
    assert set(a) == {"algorithms", "learning"}
    assert len(a["algorithms"]) == 10 and len(set(a["algorithms"])) == 10
    assert all(n.startswith("bellman.mdp.") for n in a["algorithms"])
    # a selector with N or fewer mutants is taken whole
    assert a["learning"] == sorted(n for n in _NAMES if ".learning." in n)
    # the order the names arrive in does not matter, the seed does
    assert mutation_run.draw_sample(_NAMES[::-1], ["algorithms", "learning"], 10, 3) == a
    others = {tuple(mutation_run.draw_sample(_NAMES, ["algorithms"], 10, s)["algorithms"])
              for s in range(4, 9)}  # fmt: skip
    assert len(others | {tuple(a["algorithms"])}) > 1


def test_sample_refuses_a_size_below_one_and_an_empty_selector():
    with pytest.raises(ValueError, match="positive integer, got 0"):
        mutation_run.draw_sample(_NAMES, ["algorithms"], 0, 1)
    with pytest.raises(SystemExit, match="no mutant of 'envs'"):
        mutation_run.draw_sample(_NAMES, ["envs"], 5, 1)


def test_wilson_interval_of_nine_kills_in_ten_is_the_score_interval():
    # (p + z^2/2n +- z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n), z the 97.5% normal quantile
    z, n, p = 1.959963984540054, 10, 0.9
    half, centre = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)), p + z * z / (2 * n)
    expected = [(centre + s * half) / (1 + z * z / n) for s in (-1, 1)]
    np.testing.assert_allclose(mutation_run.wilson(9, 10), expected, rtol=1e-9)


def test_sample_table_counts_the_sampled_verdicts_and_leaves_equivalents_out(monkeypatch):
    monkeypatch.setattr(mutation_run, "load_equivalent", lambda: {})
    names = [f"bellman.mdp.x_f__mutmut_{i}" for i in range(1, 6)]
    verdicts = dict.fromkeys(names, 1) | {names[4]: 0, "bellman.mdp.x_f__mutmut_9": None}
    draw = {"seed": 1, "n": 5, "population": 6, "names": names}
    sample = {"selectors": {"algorithms": draw}}
    row = mutation_run.summarise(verdicts, sample)["sample"]["algorithms"]
    assert (row["killed"], row["survived"], row["size"], row["population"]) == (4, 1, 5, 6)
    assert row["rate"] == 0.8
    assert row["interval"] == mutation_run.wilson(4, 5)
    text = "\n".join(mutation_run.render_sample(mutation_run.summarise(verdicts, sample)["sample"]))
    assert "| algorithms: 5 | 1 | 6 | 4 | 0 | 1 |" in text
    assert "lower end is below it for algorithms" in text


def test_plain_copies_of_selected_files_are_dropped_mutated_ones_kept(monkeypatch, tmp_path):
    src = tmp_path / "src" / "bellman"
    copies = tmp_path / "mutants" / "src" / "bellman"
    src.mkdir(parents=True)
    copies.mkdir(parents=True)
    for name in ("plain_with_meta", "plain_no_meta", "mutated", "not_selected"):
        (src / f"{name}.py").write_text("def f():\n    return 1\n", encoding="utf-8")
        text = "def f():\n    return 1\n" if name != "mutated" else "# trampolines\n"
        (copies / f"{name}.py").write_text(text, encoding="utf-8")
        if name != "plain_no_meta":
            (copies / f"{name}.py.meta").write_text("{}", encoding="utf-8")
    monkeypatch.setattr(mutation_run, "ROOT", tmp_path)
    monkeypatch.setattr(mutation_run, "PACKAGE", tmp_path / "src" / "bellman")
    stats = tmp_path / "mutants" / "mutmut-stats.json"
    stats.write_text("{}", encoding="utf-8")
    mutation_run.drop_unmutated_copies(["src/bellman/mutated.py"])
    assert stats.is_file()  # nothing dropped: the calls on record stay valid
    selected = [f"src/bellman/{n}.py" for n in ("plain_with_meta", "plain_no_meta", "mutated")]
    mutation_run.drop_unmutated_copies(selected)
    left = sorted(p.name for p in copies.glob("*.py"))
    assert left == ["mutated.py", "not_selected.py"]
    # the verdicts beside a dropped copy stay: mutmut keeps them for unchanged functions
    assert (copies / "plain_with_meta.py.meta").is_file()
    assert not stats.exists()  # recorded while those files ran plain: no call into them


def test_a_mutation_run_as_root_has_a_pid_namespace_of_its_own():
    """As root a mutant's ``kill -1`` must reach only the run's own processes, not the machine's."""
    cmd = [sys.executable, "-c", "import os, sys; print(os.getppid()); sys.exit(3)"]
    wrapped = mutation_run.contained(cmd)
    linux_root = sys.platform.startswith("linux") and os.geteuid() == 0
    if not (linux_root and shutil.which("unshare")):
        assert wrapped == cmd
        return
    done = subprocess.run(wrapped, capture_output=True, text=True)
    assert done.stdout.split() == ["1"]  # a child of a new PID namespace's first process
    assert done.returncode == 3  # the command's own status
