"""Run mutmut over src/bellman (or one layer, package or module) and summarise the verdicts.

``python tools/mutation_run.py [MODULE ...]`` (what ``make mutation MODULE=...`` calls):

- no MODULE: every mutant whose verdict is not known yet (mutmut keeps verdicts in ``mutants/``
  and re-tests a function only when its code or its tests changed);
- MODULE = a layer (``algorithms``, ``envs``, ``learning``, ``experiments``, ``reporting``
  (with ``schema``), ``grading``, ``other``), a package (``learning``, ``reporting/sections``)
  or a module (``learning/td``, ``learning.td``, ``src/bellman/learning/td.py``, ``mdp``):
  every mutant of it, re-tested.

``--survivors`` re-tests only the mutants of MODULE (or of all modules) that survived or had no
test: the cheap way to see what new tests kill. ``--summary`` only prints the
summary of the verdicts on record.

``--sample N [--seed S]`` tests a simple random sample of N mutants of each MODULE (each layer
when none is given; every mutant of a MODULE that has N or fewer) instead of all of them: a
full run of the package's ~25,000 mutants takes many hours on two cores, a sample of a few
hundred per layer under an hour, and its kill rate estimates the layer's with a 95% Wilson
interval (scipy's ``binomtest``). The mutants are generated first, the sample is drawn from
their sorted names with ``random.Random(S)`` (so one seed on one source gives one sample) and
recorded in ``build/mutation/sample.json`` (a later draw replaces the record of its selectors
only, so layers can be drawn one run at a time); the summary then adds the sample's table.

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
import random
import re
import shutil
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
    "reporting": ("bellman.reporting", "bellman.schema"),
    "grading": ("bellman.grading",),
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


def drop_unmutated_copies(only: list[str]) -> None:
    """Delete the plain copies, in ``mutants/``, of the source files this run mutates.

    A run restricted to some modules copies every other file unmutated, over a mutated copy
    made by an earlier run too (whose ``.meta`` stays). mutmut takes a copy newer than its
    source for an up-to-date mutated file, so a later run selecting that file would find no
    mutant in it and every mutant of it would survive. A plain copy has no ``.meta`` beside it,
    or the same bytes as its source (a mutated one holds mutmut's trampolines): it is removed
    here so that mutmut generates the file's mutants again (the verdicts in ``.meta`` are kept
    for the functions whose code did not change).

    The record of which test calls which function (``mutmut-stats.json``) is removed too when a
    copy is: it was taken while that file ran unmutated, so it holds no call into the file, and
    mutmut, which re-records only for tests it has not seen, would find no test for its mutants.
    """
    dropped = False
    for source in sorted(PACKAGE.rglob("*.py")):
        rel = source.relative_to(ROOT).as_posix()
        copy = ROOT / "mutants" / rel
        if only and not any(fnmatch(rel, g) for g in only):
            continue
        if not copy.is_file():
            continue
        meta = copy.with_name(copy.name + ".meta")
        if not meta.is_file() or copy.read_bytes() == source.read_bytes():
            copy.unlink()
            dropped = True
    if dropped:
        (ROOT / "mutants" / "mutmut-stats.json").unlink(missing_ok=True)


#: Sets mutmut's ``only_mutate`` (no command-line option does) to argv[1], comma-separated, so
#: mutants are generated for the selected modules only (minutes, not the 20 of a whole run), and
#: keeps the mutated copy of a file not selected when its source has not changed since (mutmut
#: would copy the plain source over it, and a later check or ``mutmut show`` of that file's
#: mutants would find none); its mutants are off unless named, so the tests run its plain code.
#: It also links what a shared fixture computes to each test using it (mutmut_fixture_links.py).
_PRELUDE = """\
import os
import sys
from pathlib import Path
sys.path.insert(0, os.path.abspath("tools"))
import mutmut_fixture_links
mutmut_fixture_links.install()
from mutmut.configuration import config
config().only_mutate[:] = [p for p in sys.argv[1].split(",") if p]
import mutmut.__main__ as mm
_create_file_mutants = mm.create_file_mutants
def _keep_mutated_copy(path):
    out = Path("mutants") / path
    meta = out.with_name(out.name + ".meta")
    if (not config().should_mutate(path) and out.is_file() and meta.is_file()
            and os.path.getmtime(path) < os.path.getmtime(out)):
        return mm.FileMutationResult(ignored=True)
    return _create_file_mutants(path)
mm.create_file_mutants = _keep_mutated_copy
"""

#: Runs ``mutmut`` with the rest of argv after :data:`_PRELUDE`.
_LAUNCH = (
    _PRELUDE
    + """\
sys.argv = ["mutmut", *sys.argv[2:]]
mm.cli()
"""
)


def contained(cmd: list[str]) -> list[str]:
    """``cmd`` in a PID namespace of its own when run as root on Linux, else ``cmd``.

    The grader's containment code runs as root under its tests, and so do its mutants: one
    that drops ``user=uid`` from ``kill_uid`` runs ``kill -KILL -1`` as root, which ends every
    process on the machine (it did, twice, before this). In a PID namespace of its own
    (``unshare --pid --fork --mount-proc``) ``kill -1`` reaches only the run's own processes.
    Its exit status is ``cmd``'s.
    """
    unshare = shutil.which("unshare")
    if not sys.platform.startswith("linux") or os.geteuid() != 0 or unshare is None:
        return cmd
    # sh, not mutmut, is the namespace's first process, which adopts its orphans: mutmut's
    # wait for its workers must not reap them (it stops on a pid it did not start).
    shell = ["sh", "-c", '"$@"; exit $?', "sh"]
    return [unshare, "--pid", "--fork", "--mount-proc", "--kill-child", *shell, *cmd]


def mutant_module(name: str) -> str:
    """``bellman.learning.td.x_f__mutmut_3`` -> ``bellman.learning.td``."""
    return name.split(".x", 1)[0] if ".x" in name else name.rsplit(".", 1)[0]


#: Generates the mutants of the modules in argv[1] (comma-separated ``only_mutate`` patterns)
#: with argv[2] processes, as ``mutmut run`` does before it tests them, and stops there: the
#: sample is drawn from the names this writes into the ``.meta`` files.
_GENERATE = (
    _PRELUDE
    + """\
from os import makedirs
from mutmut.__main__ import create_mutants, store_lines_covered_by_tests
from mutmut.mutation.trampoline import set_mutant_under_test
from mutmut.utils.file_utils import copy_also_copy_files, copy_src_dir, setup_source_paths
set_mutant_under_test("mutant_generation")
makedirs("mutants", exist_ok=True)
copy_src_dir()
copy_also_copy_files()
setup_source_paths()
store_lines_covered_by_tests()
stats = create_mutants(int(sys.argv[2]))
print(f"generated: {stats.mutated} files mutated, {stats.unmodified} unmodified")
"""
)

SAMPLE_FILE = OUT / "sample.json"


def draw_sample(names: list[str], selectors: list[str], n: int, seed: int) -> dict[str, list[str]]:
    """A simple random sample of ``n`` of each selector's mutant names (all of them if fewer).

    Drawn from the sorted names with one ``random.Random(seed)``, selector after selector in the
    order given, so the same names, selectors, ``n`` and seed always give the same sample.
    """
    if n < 1:
        raise ValueError(f"the sample size must be a positive integer, got {n}")
    rng = random.Random(seed)
    out: dict[str, list[str]] = {}
    for sel in selectors:
        globs = module_globs(sel)
        pool = sorted(x for x in names if any(fnmatch(x, g) for g in globs))
        if not pool:
            raise SystemExit(f"no mutant of {sel!r} was generated (nothing there to mutate?)")
        out[sel] = sorted(pool) if len(pool) <= n else sorted(rng.sample(pool, n))
    return out


def wilson(k: int, n: int) -> tuple[float, float]:
    """The 95% Wilson score interval for ``k`` kills of ``n`` (scipy.stats.binomtest)."""
    from scipy.stats import binomtest  # here, not at import: scipy.stats takes ~1.5 s to load

    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return float(ci.low), float(ci.high)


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


def summarise(verdicts: dict[str, int | None], sample: dict | None = None) -> dict:
    """Counts per module and per layer; with ``sample`` (``sample.json``), per selector of it."""
    equivalent = load_equivalent()
    per_module: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    kind_of: dict[str, str] = {}
    survivors, stale = [], []
    for name, code in sorted(verdicts.items()):
        if code is None:
            kind = "not run"
        elif code in KILLED:
            kind = "killed"
        elif code in TIMEOUT:
            kind = "timeout"
        elif code in SURVIVED or code in NOT_COVERED:
            kind = "survived" if code in SURVIVED else "not covered"
            if name in equivalent and changed_lines(name) == equivalent[name]:
                kind = "equivalent"
            else:
                if name in equivalent:
                    stale.append(name)
                survivors.append(name)
        else:
            kind = "other"  # suspicious, segfault, skipped
        kind_of[name] = kind
        per_module[mutant_module(name)][kind] += 1
    per_layer: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for mod, row in per_module.items():
        for k, v in row.items():
            per_layer[layer_of(mod)][k] += v

    def rate(row: dict[str, int]) -> float | None:
        killed = row["killed"] + row["timeout"]
        tested = killed + row["survived"] + row["not covered"] + row["other"]
        return killed / tested if tested else None

    sampled = {}
    for sel, draw in (sample or {}).get("selectors", {}).items():
        row: dict[str, int] = defaultdict(int)
        for name in draw["names"]:
            row[kind_of.get(name, "missing")] += 1
        tested = sum(row[k] for k in ("killed", "timeout", "survived", "not covered", "other"))
        k = row["killed"] + row["timeout"]
        sampled[sel] = dict(
            row,
            seed=draw["seed"],
            size=len(draw["names"]),
            population=draw["population"],
            rate=rate(row),
            interval=wilson(k, tested) if tested else None,
        )
    return {
        "modules": {m: dict(r, rate=rate(r)) for m, r in sorted(per_module.items())},
        "layers": {ly: dict(per_layer[ly], rate=rate(per_layer[ly])) for ly in LAYERS},
        "sample": sampled,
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
    if summary["sample"]:
        lines += render_sample(summary["sample"])
    return "\n".join(lines) + "\n"


def render_sample(sample: dict) -> list[str]:
    """The sample's table: per selector, its verdicts, the kill rate and its 95% interval."""
    cols = ["killed", "timeout", "survived", "not covered", "equivalent", "other", "not run"]
    lines = [
        "",
        "Random samples (the rate estimates the selector's, equivalent mutants left out):",
        "",
        "| sampled | seed | of | " + " | ".join(cols) + " | killed % | 95% interval |",
        "|---|" + "---:|" * (len(cols) + 4),
    ]
    for sel, row in sample.items():
        pct = "—" if row["rate"] is None else f"{100 * row['rate']:.1f}"
        iv = row["interval"]
        ci = "—" if iv is None else f"{100 * iv[0]:.1f}–{100 * iv[1]:.1f}"
        counts = " | ".join(str(row.get(c, 0)) for c in cols)
        lines.append(
            f"| {sel}: {row['size']} | {row['seed']} | {row['population']} | {counts} "
            f"| {pct} | {ci} |"
        )
    missing = sum(r.get("missing", 0) for r in sample.values())
    if missing:
        lines.append(f"{missing} sampled mutants are no longer generated (source changed): redraw")
    low = [s for s, r in sample.items() if r["interval"] and r["interval"][0] < GOAL]
    lines.append(
        f"goal {100 * GOAL:.0f}%: the interval's lower end is below it for "
        f"{', '.join(low) or 'no selector'}"
    )
    return lines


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
    parser.add_argument(
        "--sample",
        type=int,
        metavar="N",
        help="test a random sample of N mutants of each MODULE (each layer if none is given)",
    )
    parser.add_argument("--seed", type=int, default=0, help="the sample's seed (default 0)")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs must be a positive integer, got {args.jobs}")
    if args.sample is not None and args.sample < 1:
        parser.error(f"--sample must be a positive integer, got {args.sample}")
    if args.sample is not None and args.survivors:
        parser.error("--sample draws new mutants; --survivors re-tests those on record: choose one")
    os.chdir(ROOT)
    status = 0
    if args.sample is not None and not args.summary:
        selectors = args.module or [ly for ly in LAYERS]
        globs = [g for sel in selectors for g in module_globs(sel)]
        only = source_globs(globs)
        _link_venv()
        drop_unmutated_copies(only)
        print(f"+ generating the mutants of {', '.join(only)}", flush=True)
        gen = [sys.executable, "-c", _GENERATE, ",".join(only), str(args.jobs)]
        subprocess.run(gen, check=True)
        names = sorted(load_verdicts())
        drawn = draw_sample(names, selectors, args.sample, args.seed)
        population = {
            sel: sum(any(fnmatch(x, g) for g in module_globs(sel)) for x in names)
            for sel in selectors
        }
        record = {"selectors": {}}
        if SAMPLE_FILE.is_file():
            record = json.loads(SAMPLE_FILE.read_text(encoding="utf-8"))
        for sel, chosen_names in drawn.items():
            record["selectors"][sel] = {
                "seed": args.seed,
                "n": args.sample,
                "population": population[sel],
                "names": chosen_names,
            }
        OUT.mkdir(parents=True, exist_ok=True)
        SAMPLE_FILE.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
        chosen = sorted({x for v in drawn.values() for x in v})
        print(f"+ mutmut run --max-children {args.jobs} <{len(chosen)} sampled>", flush=True)
        run = ["run", "--max-children", str(args.jobs), *chosen]
        status = subprocess.run(
            contained([sys.executable, "-c", _LAUNCH, ",".join(only), *run])
        ).returncode
    elif not args.summary:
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
        drop_unmutated_copies(only)
        run = ["run", "--max-children", str(args.jobs), *globs]
        cmd = [sys.executable, "-c", _LAUNCH, ",".join(only), *run]
        print(
            f"+ mutmut {' '.join(run[:4])}{' ...' if len(run) > 4 else ''}"
            f" (mutating {', '.join(only) or 'every module'})",
            flush=True,
        )
        if not (args.survivors and not globs):
            status = subprocess.run(contained(cmd), check=False).returncode
    sample = json.loads(SAMPLE_FILE.read_text(encoding="utf-8")) if SAMPLE_FILE.is_file() else None
    summary = summarise(load_verdicts(), sample)
    text = render(summary)
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "summary.md").write_text(text, encoding="utf-8")
    (OUT / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    print(text, end="")
    return status


if __name__ == "__main__":
    sys.exit(main())
