"""The report build: survivors of a seventh random mutation sample of ``bellman.reporting.build``.

``_applies`` takes the WHOLE environment marker after a lock line's first ';' (PEP 508 lets a
quoted marker value hold a ';'), and ``build_tex``'s temporary folder is one the next build's
clean-up of leftovers (``build/.generated.*``, also removed by the Makefile's report rule)
removes: a build killed while writing it leaves nothing behind after the next build. Runs on
the scratch ``build/`` of ``test_report_build_kills.py``; each test calls the code itself.
"""

from __future__ import annotations

import fnmatch
import re
from pathlib import Path

import pytest

from bellman import paths
from bellman.reporting import build
from test_report_build_kills import tree  # noqa: F401  (the fixture)


def test_a_marker_whose_quoted_value_holds_a_semicolon_is_read_whole():
    # PEP 508: a marker's quoted string may hold ';' (python_str_c lists it), and the lock's
    # lines are "name==version ; marker \" (requirements.lock). No platform is named 'a;b',
    # so "!=" holds and "==" does not, on every machine.
    assert build._applies("foo==1.0 ; sys_platform != 'a;b' \\")
    assert not build._applies("foo==1.0 ; sys_platform == 'a;b' \\")
    assert build._applies("foo==1.0 ; sys_platform != 'x' and os_name != 'p;q;r'")
    assert not build._applies("foo==1.0 ; os_name != 'x' and sys_platform == ';'")


class _Killed(BaseException):
    """Not an Exception: nothing in the build may catch it."""


def _interrupted_build(monkeypatch, at):
    """A build killed (as by SIGKILL: no clean-up runs) part-way.

    ``at="write"``: while writing its new generated/; ``at="rename"``: between moving the old
    generated/ aside and renaming the new one into place.
    """
    renames = []
    real_rename = build.os.rename

    def killed(*args, **kwargs):
        raise _Killed

    def rename(src, dst):
        renames.append(dst)
        if len(renames) == 2:  # the old generated/ is aside, the new one not yet in place
            raise _Killed
        real_rename(src, dst)

    with monkeypatch.context() as m:
        if at == "write":
            m.setattr(build, "atomic_write_text", killed)
        else:
            m.setattr(build.os, "rename", rename)
        m.setattr(build.shutil, "rmtree", lambda *a, **k: None)  # a killed process cleans nothing
        with pytest.raises(_Killed):
            build.build_tex()


@pytest.mark.parametrize("at", ["write", "rename"])
def test_the_next_build_removes_what_an_interrupted_one_left(tree, monkeypatch, at):  # noqa: F811
    content = {"text": "one\n"}
    monkeypatch.setattr(
        build, "section_renderers", lambda package=None: {"s": lambda r: {"s.tex": content["text"]}}
    )
    paths.RESULTS.write_text("{}")
    if at == "rename":
        build.build_tex()  # a complete generated/, which the killed build moves aside
        content["text"] = "two\n"
    before = {p.name for p in paths.BUILD.iterdir()} - {"generated"}
    _interrupted_build(monkeypatch, at)
    left = {p.name for p in paths.BUILD.iterdir()} - before
    # no generated/ (never made, or moved aside), one or two half-done temporary folders
    assert "generated" not in left and len(left) == (1 if at == "write" else 2), left
    # Each is hidden beside generated/ and matches both clean-ups of leftovers: build_tex's
    # own and the Makefile report rule's "rm -rf ... build/.generated.*".
    makefile = (Path(__file__).resolve().parents[1] / "Makefile").read_text()
    rule = re.search(r"rm -rf build/latex\.new (build/\.generated\.\*)", makefile)
    assert rule
    for name in left:
        assert name.startswith(".")
        assert fnmatch.fnmatchcase(name, ".generated.*")
        assert fnmatch.fnmatchcase(f"build/{name}", rule.group(1))
    # The next build removes them and leaves only a complete generated/ beside the rest.
    assert build.build_tex() == [paths.GENERATED / "s.tex"]
    assert {p.name for p in paths.BUILD.iterdir()} == before | {"generated"}
    assert (paths.GENERATED / "s.tex").read_text(encoding="utf-8") == content["text"]
    assert sorted(p.name for p in paths.GENERATED.iterdir()) == ["manifest.json", "s.tex"]
