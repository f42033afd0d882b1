"""``python -m bellman.grading``: grade a submission, a folder of submissions, write a template.

Commands::

    grade <folder> [--out results.json]      one submission (make grade SUBMISSION=...)
    grade-all <dir> [--out-dir build/grade]   every submission folder in <dir> (SUBMISSIONS=...)
    template <folder>                         the submission template (make submission-template)
    ours <folder>                             our own answers as a submission
    autograder [--out zip] [--weights toml]   Gradescope's autograder zip (make autograder)

``grade`` writes a results file whatever the submission holds and exits 0 whatever the
score; a non-zero status means the grader itself failed. It needs the package's runtime
dependencies only.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bellman.paths import BUILD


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
    z = cmd.add_parser("autograder", help="build Gradescope's autograder zip")
    z.add_argument("--out", type=Path, default=BUILD / "grade" / "autograder.zip")
    z.add_argument("--weights", type=Path)
    z.add_argument("--public-seeds", action="store_true", help="allow the published seed_base")
    args = parser.parse_args(argv)
    if args.command == "grade":
        from bellman.grading.session import grade_folder

        return grade_folder(args.folder, args.out, args.weights)
    if args.command == "grade-all":
        from bellman.grading.session import grade_all

        return grade_all(args.folder, args.out_dir, args.weights)
    if args.command == "template":
        from bellman.grading.template import write_template

        print(f"wrote the submission template to {write_template(args.folder)}")
        return 0
    if args.command == "autograder":
        from bellman.grading.autograder import build

        print(f"wrote {build(args.out, args.weights, public_seeds=args.public_seeds)}")
        return 0
    from bellman.grading.ours import write_ours

    print(f"wrote our submission to {write_ours(args.folder)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
