"""Run mutmut over src/bellman (or one layer, package or module) and summarise the verdicts.

``python tools/mutation_run.py [MODULE ...]`` (what ``make mutation MODULE=...`` calls):

- no MODULE: every mutant whose verdict is not known yet (mutmut keeps verdicts in ``mutants/``
  and re-tests a function only when its code or its tests changed);
- MODULE = a layer (``algorithms``, ``envs``, ``learning``, ``experiments``, ``reporting``,
  ``other``), a package (``learning``, ``reporting/sections``) or a module (``learning/td``,
  ``learning.td``, ``src/bellman/learning/td.py``, ``mdp``): every mutant of it, re-tested.

``--survivors`` re-tests only the mutants of MODULE (or of all modules) that survived or had no
test: the cheap way to see what new tests kill. ``--summary`` only prints the
summary of the verdicts on record.

The summary (printed, and written to ``build/mutation/summary.md`` and ``summary.json``) gives
per module and per layer the mutants killed, timed out (over the CPU-time limit; counted as
killed, as mutmut does), survived, and not covered by any test, and the kill rate
``(killed + timeout) / (killed + timeout + survived + not covered)``, equivalent mutants left out.
Surviving mutants listed in ``mutation/equivalent.md`` count as equivalent; a listed mutant whose
diff no longer matches the one recorded there is reported as stale (the source moved) and is
counted as a survivor until the list is brought up to date.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from collections import defaultdict
from fnmatch import fnmatch
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "bellman"
#: Equivalent mutants: ``mutation/equivalent.md`` and ``mutation/equivalent-*.md`` (per layer).
EQUIVALENT_FILES = "equivalent*.md"
EQUIVALENT_DIR = ROOT / "mutation"
OUT = ROOT / "build" / "mutation"

#: The layers the kill-rate goal is stated for, each a list of module-name prefixes.
LAYERS: dict[str, tuple[str, ...]] = {
    "algorithms": ("bellman.mdp", "bellman.planning", "bellman.planning_fast"),
    "envs": ("bellman.envs",),
    "learning": ("bellman.learning",),
    "experiments": ("bellman.experiments",),
    "reporting": ("bellman.reporting",),
    "other": ("bellman.validation", "bellman.paths"),
}
GOAL = 0.90

KILLED = {1, 3}  # a failing test, pytest's internal error
TIMEOUT = {36, 24, -24, 152, 255}  # over the CPU-time limit: counted as killed, as mutmut does
SURVIVED = {0}
NOT_COVERED = {33, 5}


def layer_of(module: str) -> str:
    for layer, prefixes in LAYERS.items():
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return layer
    return "other"


def module_globs(selector: str) -> list[str]:
    """The mutmut name patterns selecting ``selector`` (a layer, a package or a module)."""
    if selector in LAYERS:
        return [f"{p}.*" for p in LAYERS[selector]]
    s = selector.strip().removeprefix("src/").removeprefix("bellman/").removeprefix("bellman.")
    s = s.removesuffix(".py").strip("/").replace("/", ".")
    target = PACKAGE.joinpath(*s.split("."))
    if target.is_dir():
        return [f"bellman.{s}.*"]
    if target.with_suffix(".py").is_file():
        return [f"bellman.{s}.x*"]
    raise SystemExit(
        f"MODULE must be a layer ({', '.join(LAYERS)}), a package or a module of src/bellman, "
        f"got {selector!r}"
    )


def source_globs(globs: list[str]) -> list[str]:
    """The source files that mutant-name patterns from :func:`module_globs` come from.

    ``bellman.learning.*`` -> ``src/bellman/learning/*``; ``bellman.mdp.*`` and
    ``bellman.learning.td.x*`` -> the module's file (mutmut's ``only_mutate`` patterns).
    """
    out = []
    for glob in globs:
        rel = "src/" + glob.removesuffix(".*").removesuffix(".x*").replace(".", "/")
        out.append(rel + "/*" if (ROOT / rel).is_dir() else rel + ".py")
    return out


def _drop_unmutated_copies(only: list[str]) -> None:
    """Delete the plain copies, in ``mutants/``, of the source files this run mutates.

    A run restricted to some modules copies every other file unmutated; mutmut takes a copy
    newer than its source for an up-to-date mutated file, so a later run selecting that file
    would find no mutant in it. A mutated copy has its ``.meta`` beside it; a plain one does not,
    and is removed here so that mutmut generates the file's mutants.
    """
    for source in sorted(PACKAGE.rglob("*.py")):
        rel = source.relative_to(ROOT).as_posix()
        copy = ROOT / "mutants" / rel
        if only and not any(fnmatch(rel, g) for g in only):
            continue
        if copy.is_file() and not copy.with_name(copy.name + ".meta").is_file():
            copy.unlink()


#: Runs mutmut with ``only_mutate`` (no command-line option sets it) = argv[1], comma-separated:
#: mutants are generated for the selected modules only (minutes, not the 20 of a whole run).
_LAUNCH = """\
import sys
from mutmut.configuration import config
config().only_mutate[:] = [p for p in sys.argv[1].split(",") if p]
sys.argv = ["mutmut", *sys.argv[2:]]
from mutmut.__main__ import cli
cli()
"""


def mutant_module(name: str) -> str:
    """``bellman.learning.td.x_f__mutmut_3`` -> ``bellman.learning.td``."""
    return name.split(".x", 1)[0] if ".x" in name else name.rsplit(".", 1)[0]


def load_verdicts() -> dict[str, int | None]:
    verdicts: dict[str, int | None] = {}
    for meta in sorted((ROOT / "mutants" / "src").rglob("*.py.meta")):
        verdicts.update(json.loads(meta.read_text(encoding="utf-8"))["exit_code_by_key"])
    return verdicts


_ENTRY = re.compile(r"^- `(?P<name>bellman\.[^`]+__mutmut_\d+)`")
_DIFF = re.compile(r"^\s+`(?P<sign>[-+]) (?P<line>.*)`\s*$")


def load_equivalent() -> dict[str, list[str]]:
    """Mutant name -> the changed lines recorded for it (``- old`` / ``+ new``)."""
    entries: dict[str, list[str]] = {}
    lines = [
        line
        for path in sorted(EQUIVALENT_DIR.glob(EQUIVALENT_FILES))
        for line in [*path.read_text(encoding="utf-8").splitlines(), ""]
    ]
    current = None
    for line in lines:
        m = _ENTRY.match(line)
        if m:
            current = m.group("name")
            entries[current] = []
            continue
        d = _DIFF.match(line)
        if d and current is not None:
            entries[current].append(f"{d.group('sign')} {d.group('line').strip()}")
        elif not line.startswith(" "):
            current = None
    return entries


def changed_lines(name: str) -> list[str]:
    """The lines a mutant removes and adds, stripped (from mutmut's own diff)."""
    out = subprocess.run(
        [sys.executable, "-m", "mutmut", "show", name],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    ).stdout
    lines = []
    for line in out.splitlines():
        if line.startswith(("---", "+++")) or line[:1] not in ("+", "-"):
            continue
        lines.append(f"{line[0]} {line[1:].strip()}")
    return lines


def summarise(verdicts: dict[str, int | None]) -> dict:
    equivalent = load_equivalent()
    per_module: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    survivors, stale = [], []
    for name, code in sorted(verdicts.items()):
        mod = mutant_module(name)
        row = per_module[mod]
        if code is None:
            row["not run"] += 1
        elif code in KILLED:
            row["killed"] += 1
        elif code in TIMEOUT:
            row["timeout"] += 1
        elif code in SURVIVED or code in NOT_COVERED:
            kind = "survived" if code in SURVIVED else "not covered"
            if name in equivalent:
                if changed_lines(name) == equivalent[name]:
                    row["equivalent"] += 1
                    continue
                stale.append(name)
            row[kind] += 1
            survivors.append(name)
        else:
            row["other"] += 1  # suspicious, segfault, skipped
    per_layer: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for mod, row in per_module.items():
        for k, v in row.items():
            per_layer[layer_of(mod)][k] += v

    def rate(row: dict[str, int]) -> float | None:
        killed = row["killed"] + row["timeout"]
        tested = killed + row["survived"] + row["not covered"] + row["other"]
        return killed / tested if tested else None

    return {
        "modules": {m: dict(r, rate=rate(r)) for m, r in sorted(per_module.items())},
        "layers": {ly: dict(per_layer[ly], rate=rate(per_layer[ly])) for ly in LAYERS},
        "survivors": survivors,
        "stale_equivalent": stale,
        "goal": GOAL,
    }


def render(summary: dict) -> str:
    cols = ["killed", "timeout", "survived", "not covered", "equivalent", "other", "not run"]
    lines = [
        "| module | " + " | ".join(cols) + " | killed % |",
        "|---|" + "---:|" * (len(cols) + 1),
    ]

    def fmt(name: str, row: dict) -> str:
        pct = "—" if row["rate"] is None else f"{100 * row['rate']:.1f}"
        return f"| {name} | " + " | ".join(str(row.get(c, 0)) for c in cols) + f" | {pct} |"

    for mod, row in summary["modules"].items():
        lines.append(fmt(f"`{mod}`", row))
    lines += ["", "| layer | " + " | ".join(cols) + " | killed % |", lines[1]]
    for ly, row in summary["layers"].items():
        lines.append(fmt(ly, row))
    judged = {ly: r for ly, r in summary["layers"].items() if ly != "other"}
    below = [ly for ly, r in judged.items() if r["rate"] is not None and r["rate"] < GOAL]
    above = [ly for ly, r in judged.items() if r["rate"] is not None and r["rate"] >= GOAL]
    partial = [ly for ly, r in judged.items() if r.get("not run", 0)]
    lines.append("")
    lines.append(
        f"goal {100 * GOAL:.0f}% killed per layer: met in {', '.join(above) or 'none'}; "
        f"not met in {', '.join(below) or 'none'}"
    )
    if partial:
        lines.append(
            "incomplete (some mutants not run yet, so the rate covers only the rest): "
            + ", ".join(partial)
        )
    if summary["stale_equivalent"]:
        lines.append(
            "stale entries of mutation/equivalent*.md (diff changed): "
            + ", ".join(summary["stale_equivalent"])
        )
    lines.append(f"{len(summary['survivors'])} surviving mutants: `mutmut results` lists them")
    return "\n".join(lines) + "\n"


def _link_venv() -> None:
    """``mutants/.venv`` -> ``../.venv``: under mutmut the project root is ``mutants/``.

    The notebook runner checks that its kernel runs in ``paths.ROOT / ".venv"``; without the
    link the pipeline runner's tests fail on the unmutated code (mutmut's stats run) and no
    mutant is tested.
    """
    link = ROOT / "mutants" / ".venv"
    if (ROOT / ".venv").is_dir() and not (link.exists() or link.is_symlink()):
        link.parent.mkdir(exist_ok=True)
        link.symlink_to(Path("..") / ".venv", target_is_directory=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("module", nargs="*", help="layers, packages or modules (default: all)")
    parser.add_argument("--summary", action="store_true", help="only summarise the verdicts")
    parser.add_argument(
        "--survivors",
        action="store_true",
        help="re-test only the mutants of MODULE that survived or had no test",
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=int(os.environ.get("MUTATION_JOBS", "0")) or os.cpu_count() or 1,
        help="mutants tested at once (default: MUTATION_JOBS, else one per CPU)",
    )
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs must be a positive integer, got {args.jobs}")
    os.chdir(ROOT)
    status = 0
    if not args.summary:
        globs = [g for sel in args.module for g in module_globs(sel)]
        if args.survivors:
            pending = {0, 5, 33}
            globs = [
                name
                for name, code in sorted(load_verdicts().items())
                if code in pending and (not globs or any(fnmatch(name, g) for g in globs))
            ]
            if not globs:
                print("no surviving or pending mutant to re-test")
        _link_venv()
        # Mutants are generated for the selected modules only (all when none is selected, or
        # when re-testing survivors, whose files are generated already).
        only = [] if args.survivors else source_globs(globs)
        _drop_unmutated_copies(only)
        run = ["run", "--max-children", str(args.jobs), *globs]
        cmd = [sys.executable, "-c", _LAUNCH, ",".join(only), *run]
        print(
            f"+ mutmut {' '.join(run[:4])}{' ...' if len(run) > 4 else ''}"
            f" (mutating {', '.join(only) or 'every module'})",
            flush=True,
        )
        if not (args.survivors and not globs):
            status = subprocess.run(cmd, check=False).returncode
    summary = summarise(load_verdicts())
    text = render(summary)
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "summary.md").write_text(text, encoding="utf-8")
    (OUT / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    print(text, end="")
    return status


if __name__ == "__main__":
    sys.exit(main())
