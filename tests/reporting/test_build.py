"""The build steps after the notebooks (bellman.reporting.build), on a scratch project."""

from __future__ import annotations

import json
import os
import platform
import re
import subprocess
import textwrap
import uuid
from importlib import metadata

import pytest

from bellman import paths, schema
from bellman.reporting import build
from bellman.reporting.build import check_claims_named
from bellman.reporting.claims import ClaimError, Claims
from bellman.reporting.results import RUN_TOKEN_KEY, ResultsError


def _logs(*claims: Claims) -> dict[str, str]:
    return {f"claims_{c.section}.json": c.record() for c in claims}


def test_the_build_accepts_prose_and_renderers_that_name_the_same_claims():
    c = Claims("q3")
    c.require("q3-worst-corner", True)
    check_claims_named(_logs(c), "\\claim{q3-worst-corner}{The worst cell is a corner}")


def test_the_build_refuses_a_claim_of_the_prose_that_no_renderer_decides():
    with pytest.raises(ResultsError, match="no renderer decides: q3-worst-corner"):
        check_claims_named(_logs(Claims("q3")), "\\claim{q3-worst-corner}{a corner}")


def test_the_build_refuses_a_decided_claim_the_prose_does_not_name():
    c = Claims("ec")
    c.require("ec-rms-falls", True)
    with pytest.raises(ResultsError, match="prose does not name: ec-rms-falls"):
        check_claims_named(_logs(c), "The error falls.")


def test_the_build_date_is_the_environments_else_the_last_commits(monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1600000000")
    assert build.source_date_epoch() == 1600000000
    monkeypatch.delenv("SOURCE_DATE_EPOCH")
    last = subprocess.run(["git", "log", "-1", "--format=%ct"], cwd=paths.ROOT, text=True,
                          capture_output=True, check=True).stdout  # fmt: skip
    assert build.source_date_epoch() == int(last)


def test_without_a_date_or_a_commit_the_build_date_is_an_error(project, monkeypatch):
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(project.parent))
    with pytest.raises(RuntimeError, match="neither SOURCE_DATE_EPOCH nor a git commit"):
        build.source_date_epoch()


def test_locked_packages_are_the_lines_whose_markers_hold_with_their_installed_versions(project):
    (project / "requirements.lock").write_text(
        "numpy==0.0.1 \\\n    --hash=sha256:00\n"
        "appnope==1.0.0 ; sys_platform == 'nosuchos' \\\n"
        "no-such-package==1.0 ; python_version >= '3' and sys_platform != 'x;y'\n"
        "# numpy==9 in a comment\n"
    )
    assert build.locked_packages() == {
        "no-such-package": "not installed",
        "numpy": metadata.version("numpy"),
    }


def test_provenance_records_every_seed_key_and_the_commit_time(project, monkeypatch):
    (project / "requirements.lock").write_text("")
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "86400")
    merged = {"chain": {"config": {"seed": 3}, "eval_seeds": [5, 6]}, "rows": [{"seed": 9}]}
    record = build.provenance(merged)
    assert record["seed"] == {"chain.config.seed": 3, "chain.eval_seeds": [5, 6]}
    assert record["built_at"] == "1970-01-02T00:00:00Z" and record["source_date_epoch"] == 86400
    assert record["python"] == platform.python_version() and record["figures"] == {}
    declared = {e.key.split(".")[1] for e in schema.entries() if e.key.startswith("provenance.")}
    assert set(record) == declared  # every key the schema declares, and no other


def test_provenance_is_dirty_exactly_when_a_tracked_file_has_changes(project, monkeypatch):
    (project / "requirements.lock").write_text("")
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(project.parent))

    def git(*args):
        ident = ["-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
        return subprocess.run(["git", *ident, *args], cwd=project, check=True, text=True,
                              capture_output=True).stdout.strip()  # fmt: skip

    git("init", "-q")
    git("add", "requirements.lock")
    git("commit", "-q", "-m", "x")
    (project / "untracked.txt").write_text("not tracked\n")
    record = build.provenance({})
    assert record["git_commit"] == git("rev-parse", "HEAD") and not record["dirty"]
    (project / "requirements.lock").write_text("# edited\n")
    assert build.provenance({})["dirty"]


def _fragment(project, stem: str, data: dict, token: str | None = "t1") -> None:
    payload = {**data, **({RUN_TOKEN_KEY: token} if token else {})}
    (project / "build" / "fragments" / f"{stem}.json").write_text(json.dumps(payload))
    (project / "build" / "notebooks" / f"{stem}.ipynb").write_text("{}")
    (project / "build" / "notebooks" / f"{stem}.token").write_text("t1\n")


def test_build_results_merges_the_fragments_of_the_last_runs(project, monkeypatch):
    (project / "requirements.lock").write_text("")
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    _fragment(project, "a", {"x": {"seed": 1}})
    _fragment(project, "b", {"y": [2]})
    written = build.build_results(["a", "b"])
    data = json.loads(written.read_text())
    assert {k: data[k] for k in ("x", "y")} == {"x": {"seed": 1}, "y": [2]}
    assert data["provenance"]["seed"] == {"x.seed": 1}


@pytest.mark.parametrize("token", ["t2", None])
def test_a_fragment_the_last_run_did_not_write_is_refused_and_its_notebook_rerun(project, token):
    _fragment(project, "a", {"x": 1}, token)
    with pytest.raises(ResultsError, match=f"'_run_token' is {token!r}, but the last run .*'t1'"):
        build.build_results(["a"])
    assert not (project / "build" / "notebooks" / "a.ipynb").exists()  # make's witness is gone
    with pytest.raises(ResultsError, match="missing; notebook b.ipynb has saved no fragment"):
        build.build_results(["b"])


def test_build_results_is_checked_against_the_schema_unless_told_none(project, monkeypatch, capsys):
    (project / "requirements.lock").write_text("")
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    _fragment(project, "a", {"gridworld": {"v_sideways": 1.0}})
    assert build.main(["results", "a"]) == 1  # the command line's default: bellman.schema
    assert re.search(r"gridworld\.v_sideways: not declared", capsys.readouterr().err)
    assert not paths.RESULTS.exists()
    assert build.main(["results", "a", "--schema", ""]) == 0
    assert json.loads(paths.RESULTS.read_text())["gridworld"] == {"v_sideways": 1.0}


@pytest.fixture
def sections(tmp_path, monkeypatch):
    """Write a package of section renderers ``{module: source}``; returns its name."""

    def make(**modules: str) -> str:
        # A fresh name each time: a name reused in one process (mutmut runs several pytest
        # sessions in one) would import the package cached from a folder since deleted.
        name = f"fake_sections_{uuid.uuid4().hex}"
        pkg = tmp_path / "pkgs" / name
        pkg.mkdir(parents=True)
        (pkg / "__init__.py").write_text("")
        for module, source in modules.items():
            (pkg / f"{module}.py").write_text(
                "from bellman.reporting.tex import fmt, macro\n\n" + textwrap.dedent(source)
            )
        monkeypatch.syspath_prepend(str(tmp_path / "pkgs"))
        return name

    return make


_GOOD = """
    def render(results):
        g = results["g"]
        words = [macro(f"QThreeFam{w}", fmt(g[w.lower()])) for w in ("A", "B")]
        return {"q3_macros.tex": "".join(words) + macro("QThreeSolo", "1")}
"""


def test_build_tex_writes_every_file_and_keeps_an_unchanged_ones_mtime(project, sections):
    paths.RESULTS.write_text(json.dumps({"g": {"a": 1.0, "b": 2.0}}))
    (project / "report" / "main.tex").write_text("$\\QThreeFamA$ and $\\QThreeSolo$")
    package = sections(q3=_GOOD)
    build.build_tex(package)
    out, manifest = paths.GENERATED / "q3_macros.tex", paths.GENERATED / "manifest.json"
    assert "\\newcommand{\\QThreeFamB}{2.00}" in out.read_text()
    assert json.loads(manifest.read_text()) == {"q3_macros.tex": "q3"}
    for f in (out, manifest):
        os.utime(f, (1, 1))
    (paths.GENERATED.parent / ".generated.new.left").mkdir()  # from an interrupted build
    build.build_tex(package)
    assert out.stat().st_mtime == 1 and manifest.stat().st_mtime == 1  # nothing changed
    (paths.GENERATED / "claims_old.json").write_text("{}")  # stale files of an earlier build
    (paths.GENERATED / "old.tex").write_text("")
    build.build_tex(package)
    assert sorted(p.name for p in paths.GENERATED.iterdir()) == ["manifest.json", "q3_macros.tex"]
    assert out.stat().st_mtime == 1 and manifest.stat().st_mtime > 1  # the manifest is new
    assert sorted(p.name for p in paths.BUILD.iterdir()) == ["fragments", "generated", "notebooks",
                                                            "results.json"]  # fmt: skip


def test_build_tex_clears_what_a_build_interrupted_after_the_swap_left(
    project, sections, monkeypatch
):
    (project / "report" / "main.tex").write_text("$\\QThreeFamA$ and $\\QThreeSolo$")
    package = sections(q3=_GOOD)

    def interrupted(*_, **__):
        raise KeyboardInterrupt

    for a in (1.0, 2.0, 3.0):
        paths.RESULTS.write_text(json.dumps({"g": {"a": a, "b": 2.0}}))
        with monkeypatch.context() as m:
            if a == 2.0:  # interrupted once the new generated/ is in place
                m.setattr(build.shutil, "rmtree", interrupted)
            try:
                build.build_tex(package)
            except KeyboardInterrupt:
                pass
    assert sorted(p.name for p in paths.BUILD.iterdir()) == ["fragments", "generated", "notebooks",
                                                            "results.json"]  # fmt: skip
    assert "{3.00}" in (paths.GENERATED / "q3_macros.tex").read_text()


@pytest.mark.parametrize(
    ("prose", "phrase"),
    [
        ("$\\QThreeSolo$", r"generate macro families nothing uses: QThreeFamA, QThreeFamB"),
        ("$\\QThreeFamB$", "generate macro families nothing uses: QThreeSolo"),
        ("$\\QThreeFamA\\QThreeSolo\\QThreeFamC$", "uses macros no renderer generates: QThreeFamC"),
    ],
)
def test_build_tex_refuses_an_unused_family_or_an_undefined_macro(project, sections, prose, phrase):
    paths.RESULTS.write_text(json.dumps({"g": {"a": 1.0, "b": 2.0}}))
    (project / "report" / "main.tex").write_text(prose + "\n% \\QThreeFamA in a comment\n")
    with pytest.raises(ResultsError, match=phrase):
        build.build_tex(sections(q3=_GOOD))
    assert not paths.GENERATED.exists()


def test_an_unused_macro_family_is_named_with_its_site_else_the_file_defining_it():
    files = {"q3.tex": "\\newcommand{\\QThreeA}{1}", "q6.tex": "\\newcommand{\\QSixB}{2}"}
    with pytest.raises(ResultsError, match="nothing uses") as err:
        build.check_macros_used(files, "no macros here")
    assert "QThreeA (q3.tex)" in str(err.value) and "QSixB (q6.tex)" in str(err.value)
    with pytest.raises(ResultsError, match=r"QThreeA \(q3\.py:7\)") as err:
        build.check_macros_used(files, "$\\QSixB$", {"QThreeA": "q3.py:7"})
    assert "QSixB" not in str(err.value)


def test_a_renderer_error_names_the_file_and_the_key_it_read(project, sections):
    paths.RESULTS.write_text(json.dumps({"g": {"a": 1.0, "b": True}}))
    with pytest.raises(ResultsError, match=r"results\.json: section renderer q3 failed at key "
                       r"'g\.b': TexValueError"):  # fmt: skip
        build.build_tex(sections(q3=_GOOD))
    with pytest.raises(ResultsError, match="missing key 'g.c'"):
        build.render_all({"g": {}}, "r.json", sections(q3="def render(r):\n    return r['g']['c']"))


@pytest.mark.parametrize(
    ("out", "phrase"),
    [
        ("{'x.txt': ''}", "section s returned a bad file name 'x.txt'"),
        ("{'a/x.tex': ''}", "section s returned a bad file name 'a/x.tex'"),
        ("{'x.json': ''}", "section s returned a bad file name 'x.json'"),
        ("{'claims_x.txt': ''}", "section s returned a bad file name 'claims_x.txt'"),
        ("{'x.tex': 1}", "section s returned int for x.tex"),
    ],
)
def test_render_all_refuses_bad_output_naming_the_section(sections, out, phrase):
    with pytest.raises(ValueError, match=phrase):
        build.render_all({}, "r.json", sections(s=f"def render(r):\n    return {out}"))


def test_render_all_returns_each_tex_and_claims_file_and_the_section_that_wrote_it(sections):
    pkg = sections(
        b="def render(r):\n    return {'claims_b.json': '{}', 'b.tex': 'B'}",
        a="def render(r):\n    return {'a.tex': 'A'}",
    )
    written, files = build.render_all({}, "r.json", pkg)
    assert list(written.items()) == [("a.tex", "a"), ("b.tex", "b"), ("claims_b.json", "b")]
    assert files == {"a.tex": "A", "b.tex": "B", "claims_b.json": "{}"}


def test_a_refused_claim_quotes_the_reports_sentence_if_the_prose_has_it(project, sections):
    refuse = "from bellman.reporting.claims import Claims\n\ndef render(r):\n"
    refuse += "    Claims('q3').require('q3-worst-corner', False, worst=1)\n"
    (project / "report" / "main.tex").write_text("\\claim{q3-worst-corner}{A corner is worst}")
    with pytest.raises(ClaimError, match="q3-worst-corner.*A corner is worst") as err:
        build.render_all({}, "r.json", sections(q3=refuse))
    assert (err.value.claim, err.value.section) == ("q3-worst-corner", "q3")
    (project / "report" / "main.tex").write_text("No claim here.")
    with pytest.raises(ClaimError) as err:
        build.render_all({}, "r.json", sections(q3=refuse))
    assert "report says" not in str(err.value)


def test_two_sections_writing_one_file_are_refused(sections):
    pkg = sections(
        a="def render(r):\n    return {'x.tex': ''}", b="def render(r):\n    return {'x.tex': ''}"
    )
    with pytest.raises(ValueError, match="x.tex is generated by both a and b"):
        build.render_all({}, "r.json", pkg)


def test_main_reports_a_refused_build_and_returns_one(project, capsys):
    paths.RESULTS.write_text("{")
    assert build.main(["tex"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: ") and "not valid JSON" in err


def test_the_default_renderers_are_every_section_module_in_name_order():
    names = list(build.section_renderers())
    assert names == sorted(names) and {"figures", "provenance", "q3"} <= set(names)
    assert build.section_renderers("bellman.reporting.sections").keys() == set(names)
