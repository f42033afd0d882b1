"""Build steps after the notebooks: merge ``build/results.json``, then generate the LaTeX.

Usage::

    python -m bellman.reporting.build results NOTEBOOK_STEM ...   # fragments -> results.json
    python -m bellman.reporting.build tex                         # results.json -> generated/

Both write only files whose content changes, so make sees nothing new where nothing is.
"""

from __future__ import annotations

import argparse
import datetime as dt
import importlib
import json
import os
import pkgutil
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from importlib import metadata
from pathlib import Path
from typing import Any

from bellman import paths
from bellman.reporting.claims import ClaimError, prose_claims, unmatched
from bellman.reporting.figures import figure_records
from bellman.reporting.io import atomic_write_json, atomic_write_text, dumps_json
from bellman.reporting.results import (
    MissingResultError,
    ResultsError,
    fragment_token,
    load_json,
    merge_fragments,
    view,
)
from bellman.reporting.sections import renderers
from bellman.reporting.tex import TexValueError, macro_sites, strip_comments

_REQ = re.compile(r"^([A-Za-z0-9_.\-]+)==([^\s;\\]+)")


def _git(*args: str) -> str:
    try:
        out = subprocess.run(
            ["git", *args], cwd=paths.ROOT, capture_output=True, text=True, check=True
        )
    except (OSError, subprocess.CalledProcessError):
        return ""
    return out.stdout.strip()


def source_date_epoch() -> int:
    """The build's date: ``SOURCE_DATE_EPOCH`` if set, else the last commit's time."""
    value = os.environ.get("SOURCE_DATE_EPOCH") or _git("log", "-1", "--format=%ct")
    if not value:
        raise RuntimeError("neither SOURCE_DATE_EPOCH nor a git commit gives the build date")
    return int(value)


def _applies(line: str) -> bool:
    """Whether the environment marker of a line of the lock holds on this machine.

    The lock is universal: ``appnope==1.0.0 ; sys_platform == 'darwin'`` is for macOS only.
    """
    marker = line.split(";", 1)[1].rstrip(" \\") if ";" in line else ""
    if not marker.strip():
        return True
    from packaging.markers import Marker

    return Marker(marker).evaluate()


def locked_packages() -> dict[str, str]:
    """Installed versions of every package pinned in ``requirements.lock``."""
    lock = paths.ROOT / "requirements.lock"
    names = [
        m.group(1)
        for line in lock.read_text().splitlines()
        if (m := _REQ.match(line)) and _applies(line)
    ]
    versions = {}
    for name in sorted(names, key=str.lower):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def _collect_seeds(node: Any, where: str, out: dict[str, Any]) -> None:
    if isinstance(node, dict):
        for key, value in node.items():
            here = f"{where}.{key}" if where else key
            if key in ("seed", "seeds") or key.endswith("_seed") or key.endswith("_seeds"):
                out[here] = value
            else:
                _collect_seeds(value, here, out)


def provenance(merged_without_provenance: dict[str, Any]) -> dict[str, Any]:
    """Commit, cleanliness, interpreter, package versions, seeds and build date."""
    status = _git("status", "--porcelain", "--untracked-files=no")
    seeds: dict[str, Any] = {}
    _collect_seeds(merged_without_provenance, "", seeds)
    epoch = source_date_epoch()
    return {
        "git_commit": _git("rev-parse", "HEAD") or "unknown",
        "dirty": bool(status),
        "python": platform.python_version(),
        "packages": locked_packages(),
        "seed": seeds,
        "built_at": dt.datetime.fromtimestamp(epoch, tz=dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "source_date_epoch": epoch,
        "figures": figure_records(),
    }


def build_results(stems: list[str], schema: str | None = None) -> Path:
    """Merge the fragments of the named notebooks into ``build/results.json``.

    ``schema`` names the package declaring the keys (``"bellman.schema"``, the command line's
    default); the merged results must then match it, an undeclared key included. ``None``
    skips the check (the pipeline tests' tiny fake project has keys of its own).
    """
    files = []
    for stem in stems:
        f = paths.FRAGMENTS / f"{stem}.json"
        if not f.is_file():
            raise ResultsError(f"{f}: missing; notebook {stem}.ipynb has saved no fragment")
        _check_run_token(stem, f)
        files.append(f)
    merged = merge_fragments(files, {})
    merged.pop("provenance")
    merged["provenance"] = provenance(merged)
    if schema:
        importlib.import_module(schema).check(merged, origin=str(paths.RESULTS))
    atomic_write_json(paths.RESULTS, merged)
    return paths.RESULTS


def _check_run_token(stem: str, fragment: Path) -> None:
    """Refuse a fragment that the last run of its notebook did not write.

    The runner records each run's token in ``build/notebooks/<stem>.token``; a fragment with
    another token (rewritten since, e.g. by running the notebook by hand) or none is stale.
    The executed copy, make's witness, is then removed so that the next build re-runs it.
    """
    token_file = paths.BUILD / "notebooks" / f"{stem}.token"
    expected = token_file.read_text(encoding="utf-8").strip() if token_file.is_file() else None
    found = fragment_token(fragment)
    if expected is None or found != expected:
        (paths.BUILD / "notebooks" / f"{stem}.ipynb").unlink(missing_ok=True)
        raise ResultsError(
            f"{fragment}: key '_run_token' is {found!r}, but the last run of notebook "
            f"{stem}.ipynb recorded {expected!r} in {token_file}: the fragment was not written "
            "by that run (stale or rewritten by hand); run the build again to re-execute it"
        )


def _key_of(err: Exception, log: list[tuple[str, Any]]) -> str | None:
    """The results key an error is about: the last key read whose value is the bad value."""
    if isinstance(err, TexValueError):
        bad = err.value
        for key, value in reversed(log):
            if value is bad or (type(value) is type(bad) and value == bad):
                return key
    return log[-1][0] if log else None


def section_renderers(package: str | None = None) -> dict[str, Any]:
    """The renderers of :mod:`bellman.reporting.sections`, or of another package of sections.

    Another package (``--sections``) serves the pipeline tests, which build a tiny fake
    project through the real Makefile rules.
    """
    if package is None or package == "bellman.reporting.sections":
        return renderers()
    module = importlib.import_module(package)
    found = {}
    for info in sorted(pkgutil.iter_modules(module.__path__), key=lambda m: m.name):
        sub = importlib.import_module(f"{package}.{info.name}")
        found[info.name] = sub.render
    return found


def render_all(
    results: dict[str, Any],
    origin: str,
    sections: str | None = None,
    sites: dict[str, str] | None = None,
) -> tuple[dict[str, str], dict[str, str]]:
    """Every section's files, by name, and which section wrote each (sorted).

    ``sites``, when given, receives where each macro was made (:func:`tex.macro_sites`).

    A renderer's error is re-raised as :class:`ResultsError` naming the file and the key it
    is about (a claim refused by the data stays a :class:`ClaimError`).
    """
    written: dict[str, str] = {}
    files: dict[str, str] = {}
    for section, render in section_renderers(sections).items():
        log: list[tuple[str, Any]] = []
        try:
            with macro_sites() as made:
                out = render(view(results, origin, log))
            if sites is not None:
                sites.update(made)
        except ClaimError as err:
            said = prose_claims(report_tex()).get(err.claim)
            if said is None:
                raise
            raise ClaimError(f"{err} (the report says: '{said}')", err.claim, err.section) from err
        except (ResultsError, KeyError, TypeError, ValueError, IndexError) as err:
            if isinstance(err, MissingResultError | ResultsError) and origin in str(err):
                raise ResultsError(f"{err} (in section renderer {section})") from err
            key = _key_of(err, log)
            about = f"key {key!r}" if key else "no key read yet"
            raise ResultsError(
                f"{origin}: section renderer {section} failed at {about}: "
                f"{type(err).__name__}: {err}"
            ) from err
        for name, text in out.items():
            if (
                not isinstance(name, str)
                or "/" in name
                or not (
                    name.endswith(".tex") or (name.startswith("claims_") and name.endswith(".json"))
                )
            ):
                raise ValueError(f"section {section} returned a bad file name {name!r}")
            if name in written:
                raise ValueError(f"{name} is generated by both {written[name]} and {section}")
            if not isinstance(text, str):
                raise ValueError(f"section {section} returned {type(text).__name__} for {name}")
            written[name] = section
            files[name] = text
    return dict(sorted(written.items())), files


def report_tex() -> str:
    """The whole report's LaTeX: every ``.tex`` under ``report/``, in a stable order."""
    files = sorted(paths.REPORT.rglob("*.tex")) if paths.REPORT.is_dir() else []
    return "\n".join(f.read_text(encoding="utf-8") for f in files)


def check_claims_named(files: dict[str, str], tex: str) -> None:
    """Refuse a build whose prose and renderers disagree on the claims.

    Every ``\\claim{name}{...}`` of the prose must be decided by a renderer (in one of the
    ``claims_<section>.json`` logs in ``files``), and every decision must be named by the prose.
    """
    decisions = [
        d for name, text in files.items()
        if name.startswith("claims_")
        for d in json.loads(text)["claims"]
    ]  # fmt: skip
    try:
        undecided, unnamed = unmatched(decisions, tex)
    except ValueError as err:
        raise ResultsError(f"{paths.REPORT}: {err}") from err
    problems = []
    if undecided:
        problems.append("the prose names claims no renderer decides: " + ", ".join(undecided))
    if unnamed:
        problems.append("renderers decide claims the prose does not name: " + ", ".join(unnamed))
    if problems:
        raise ResultsError("; ".join(problems))


#: The prefixes of generated macro names, one per section (``\\QThreeGamma``, ``\\ProvCommit``).
GENERATED_PREFIXES = ("QThree", "QSix", "QSeven", "EC", "Scale", "Prov", "Glance", "Conv")
_NEWCOMMAND = re.compile(r"\\newcommand\{\\([A-Za-z]+)\}")
_USE = re.compile(r"\\([A-Za-z]+)")


def check_macros_used(files: dict[str, str], tex: str, sites: dict[str, str] | None = None) -> None:
    """Refuse a generated macro family that nothing uses, and a used macro nothing generates.

    ``files`` are the generated files by name and ``tex`` the report's LaTeX. The macros a
    renderer defines (``\\newcommand{\\Name}``) on one line of its source (``sites``, from
    :func:`bellman.reporting.tex.macro_sites`; without it each name is its own family) are a
    family, of which the prose or a generated file (a table citing it) must use at least one;
    a macro with a section's prefix (:data:`GENERATED_PREFIXES`) that the prose uses must be
    generated.
    """
    sites = sites or {}
    generated = {
        n: f for f, t in files.items() if f.endswith(".tex") for n in _NEWCOMMAND.findall(t)
    }
    prose = strip_comments(tex)
    in_prose = set(_USE.findall(prose))
    in_files = {n for t in files.values() for n in _USE.findall(_NEWCOMMAND.sub("", t))}
    families: dict[str, list[str]] = {}
    for name in generated:
        families.setdefault(sites.get(name, name), []).append(name)
    used = in_prose | in_files
    unused = sorted(
        f"{', '.join(sorted(names))} ({site if site in sites.values() else generated[names[0]]})"
        for site, names in families.items()
        if not any(n in used for n in names)
    )
    undefined = sorted(
        n for n in in_prose if n.startswith(GENERATED_PREFIXES) and n not in generated
    )
    problems = []
    if undefined:
        problems.append("the report uses macros no renderer generates: " + ", ".join(undefined))
    if unused:
        problems.append("renderers generate macro families nothing uses: " + "; ".join(unused))
    if problems:
        raise ResultsError("; ".join(problems))


def build_tex(sections: str | None = None) -> list[Path]:
    """Run every section renderer on results.json; replace build/generated/ all at once.

    Every file is rendered in memory first (a failing renderer leaves generated/ untouched),
    then written into a temporary folder beside it, which replaces generated/ by renames.
    Unchanged files keep their modification time and, when nothing changed, generated/ is
    left as it is, so make sees nothing new where nothing is.
    """
    origin = str(paths.RESULTS.relative_to(paths.ROOT)) if paths.RESULTS.is_relative_to(
        paths.ROOT) else str(paths.RESULTS)  # fmt: skip
    results = load_json(paths.RESULTS)
    sites: dict[str, str] = {}
    written, files = render_all(results, origin, sections, sites)
    tex = report_tex()
    check_claims_named(files, tex)
    check_macros_used(files, tex, sites)
    manifest_text = dumps_json(written)
    target = paths.GENERATED
    parent = target.parent
    parent.mkdir(parents=True, exist_ok=True)
    for leftover in parent.glob(".generated.*"):  # from an interrupted earlier build
        shutil.rmtree(leftover, ignore_errors=True)
    expected = {**files, "manifest.json": manifest_text}
    if target.is_dir():
        present = {p.name for p in target.iterdir()}
        same = present == set(expected) and all(
            (target / n).read_text(encoding="utf-8") == t for n, t in expected.items()
        )
        if same:
            return [target / n for n in written]
    tmp = Path(tempfile.mkdtemp(dir=parent, prefix=".generated.new."))
    try:
        os.chmod(tmp, 0o755)
        for name, text in files.items():
            old = target / name
            if old.is_file() and old.read_text(encoding="utf-8") == text:
                shutil.copy2(old, tmp / name)  # same bytes, same mtime
            else:
                atomic_write_text(tmp / name, text)
        # The manifest is make's witness for the whole directory: written new (so newer than
        # results.json) whenever anything in generated/ changed.
        atomic_write_text(tmp / "manifest.json", manifest_text)
        if target.exists():
            old_dir = Path(tempfile.mkdtemp(dir=parent, prefix=".generated.old."))
            os.rename(target, old_dir / "generated")
            os.rename(tmp, target)
            shutil.rmtree(old_dir, ignore_errors=True)
        else:
            os.rename(tmp, target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return [target / n for n in written]


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="step", required=True)
    res = sub.add_parser("results", help="merge fragments into build/results.json")
    res.add_argument("stems", nargs="+", help="notebook stems whose fragments to merge")
    res.add_argument(
        "--schema", default="bellman.schema", help="package declaring the keys ('' for none)"
    )
    tex = sub.add_parser("tex", help="generate LaTeX macros and tables from build/results.json")
    tex.add_argument("--sections", default=None, help="package of section renderers")
    args = parser.parse_args(argv)
    try:
        if args.step == "results":
            written = build_results(args.stems, args.schema or None)
            print(f"wrote {written.relative_to(paths.ROOT)}")
        else:
            files = build_tex(args.sections)
            where = paths.GENERATED.relative_to(paths.ROOT)
            print(f"generated {len(files)} LaTeX files in {where}")
    except (ResultsError, ClaimError) as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
