"""``python -m bellman.grading``: grade a submission, a folder of submissions, write a template.

Commands::

    grade <folder> [--out results.json]    one submission (make grade SUBMISSION=...)
    grade-all <dir> [--out-dir build/grade] every submission folder in <dir> (SUBMISSIONS=...)
    template <folder>                       the submission template (make submission-template)
    ours <folder>                           our own answers as a submission

``grade`` exits 0 whatever the score; a non-zero status means the grading itself failed.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from pathlib import Path

from bellman.grading import ours, template
from bellman.paths import BUILD

SUITE = Path(__file__).with_name("suite.py")


def grade(folder: Path, out: Path, weights: Path | None = None) -> int:
    """Run the grading suite on ``folder``; write Gradescope's results.json to ``out``."""
    import pytest

    # The suite as its own session: the project's pytest options off, quiet, no tracebacks (the
    # feedback is in the table), no cache written.
    options = "-p no:cacheprovider -o addopts= -q --tb=no -rN --no-header --assert=plain"
    args = [str(SUITE), "-p", "bellman.grading.plugin", *options.split()]
    args += [f"--submission={folder}", f"--grade-out={out}"]
    if weights is not None:
        args.append(f"--weights={weights}")
    code = pytest.main(args)
    return 0 if code in (0, 1) else int(code)


def grade_all(folder: Path, out_dir: Path, weights: Path | None = None) -> int:
    """Grade every sub-folder of ``folder`` into ``<out_dir>/<name>/results.json``, scores.csv."""
    import json

    subs = sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith("."))
    if not subs:
        print(f"ERROR: {folder} holds no submission folders", file=sys.stderr)
        return 2
    rows = []
    for sub in subs:
        out = out_dir / sub.name / "results.json"
        code = grade(sub, out, weights)
        if code:
            return code
        data = json.loads(out.read_text())
        most = sum(t["max_score"] for t in data["tests"])
        rows.append((sub.name, data["score"], most))
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(["submission", "score", "max_score"])
    writer.writerows(rows)
    (out_dir / "scores.csv").write_text(text.getvalue())
    print(text.getvalue(), end="")
    print(f"wrote {out_dir / 'scores.csv'}")
    return 0


def main(argv: list[str] | None = None) -> int:  # noqa: D103
    parser = argparse.ArgumentParser(prog="python -m bellman.grading", description=__doc__)
    cmd = parser.add_subparsers(dest="command", required=True)
    g = cmd.add_parser("grade", help="grade one submission folder")
    g.add_argument("folder", type=Path)
    g.add_argument("--out", type=Path, default=BUILD / "grade" / "results.json")
    g.add_argument("--weights", type=Path)
    a = cmd.add_parser("grade-all", help="grade every submission folder in a directory")
    a.add_argument("folder", type=Path)
    a.add_argument("--out-dir", type=Path, default=BUILD / "grade")
    a.add_argument("--weights", type=Path)
    t = cmd.add_parser("template", help="write the submission template")
    t.add_argument("folder", type=Path)
    o = cmd.add_parser("ours", help="write our own answers as a submission")
    o.add_argument("folder", type=Path)
    args = parser.parse_args(argv)
    if args.command == "grade":
        return grade(args.folder, args.out, args.weights)
    if args.command == "grade-all":
        return grade_all(args.folder, args.out_dir, args.weights)
    if args.command == "template":
        print(f"wrote the submission template to {template.write_template(args.folder)}")
        return 0
    print(f"wrote our submission to {ours.write_ours(args.folder)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
