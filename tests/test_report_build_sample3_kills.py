"""build: the build date from the last commit, and unchanged generated files kept as they were.

Written against survivors of a third random sample of ``bellman.reporting.build``. The date test
makes a scratch git repository with two commits at committer times set by hand; the rebuild test
runs on the scratch ``build/`` of ``test_report_build_kills.py`` with fake renderers.
"""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest

from bellman import paths
from bellman.reporting import build
from test_report_build_kills import tree  # noqa: F401  (the fixture)


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_source_date_epoch_is_the_last_commits_time(tmp_path, monkeypatch):
    repo = tmp_path / "repo"
    repo.mkdir()
    env = {
        **os.environ,
        "GIT_AUTHOR_NAME": "t",
        "GIT_AUTHOR_EMAIL": "t@example.org",
        "GIT_COMMITTER_NAME": "t",
        "GIT_COMMITTER_EMAIL": "t@example.org",
        "GIT_CONFIG_GLOBAL": os.devnull,
        "GIT_CONFIG_NOSYSTEM": "1",
    }

    def git(*args, **extra):
        subprocess.run(
            ["git", *args], cwd=repo, env={**env, **extra}, check=True, capture_output=True
        )

    git("init", "-q")
    # two commits: the older at 1 000 000 000 s, the newer (the last) at 1 100 000 000 s
    for text, epoch in (("one", 1_000_000_000), ("two", 1_100_000_000)):
        (repo / "f.txt").write_text(text)
        git("add", "f.txt")
        git(
            "commit", "-q", "-m", text,
            GIT_COMMITTER_DATE=f"@{epoch} +0000", GIT_AUTHOR_DATE=f"@{epoch} +0000",
        )  # fmt: skip
    monkeypatch.setattr(paths, "ROOT", repo)
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    monkeypatch.setenv("GIT_CONFIG_GLOBAL", os.devnull)
    assert build.source_date_epoch() == 1_100_000_000


def test_rebuild_keeps_an_unchanged_file_and_its_mtime(tree, monkeypatch):  # noqa: F811
    # Two files; the second build changes only b.tex, so generated/ is rebuilt, a.tex is
    # copied over with its bytes and modification time, b.tex is new.
    content = {"b": "first"}
    renderers = {"s": lambda r: {"a.tex": "same\n", "b.tex": content["b"]}}
    monkeypatch.setattr(build, "section_renderers", lambda package=None: renderers)
    paths.RESULTS.write_text("{}")
    build.build_tex()
    old = paths.GENERATED / "a.tex"
    stamp = 1_000_000_000_000_000_000  # ns, long before now
    os.utime(old, ns=(stamp, stamp))
    content["b"] = "second"
    build.build_tex()
    a, b = paths.GENERATED / "a.tex", paths.GENERATED / "b.tex"
    assert a.read_text(encoding="utf-8") == "same\n"
    assert a.stat().st_mtime_ns == stamp
    assert b.read_text(encoding="utf-8") == "second"
    assert b.stat().st_mtime_ns > stamp
