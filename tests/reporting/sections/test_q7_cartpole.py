"""Q7(ii)'s renderer: its macros read back to the study's numbers, its claims flip with them."""

from __future__ import annotations

import copy
import json
import re

import pytest

from bellman import paths
from bellman.experiments import cartpole_study
from bellman.reporting.claims import ClaimError, prose_claims, unmatched
from bellman.reporting.sections import q7_cartpole


@pytest.fixture(scope="module")
def results() -> dict:
    study = cartpole_study.CartPoleStudy(
        seeds=(0, 1, 2, 3),
        path_budget=300,
        ours_episodes=60,
        public_budget=100,
        sensitivity_seeds=(0, 1),
        sensitivity_budget=60,
        workers=1,
        recheck=False,
    )
    return {"cartpole": json.loads(json.dumps(cartpole_study.run(study).to_dict()))}


def prose() -> str:
    tex = (paths.REPORT / "sections" / "q7.tex").read_text()
    return tex[tex.index(r"\subsection{(ii)") :]


def test_q7_every_macro_of_the_prose_is_rendered_and_every_claim_is_named(
    results, macros, decisions
):
    out = q7_cartpole.render(results)
    defined = macros(out["q7_cartpole_macros.tex"])
    whole = (paths.REPORT / "sections" / "q7.tex").read_text()  # the task's statement too
    used = set(re.findall(r"\\(QSeven(?!Chain)[A-Za-z]+)", whole))
    assert used <= set(defined), f"undefined: {sorted(used - set(defined))}"
    decided = decisions(out)
    assert unmatched(decided, prose()) == ([], [])
    assert {n for n in prose_claims(prose())} <= {d["name"] for d in decided}


def test_q7_macros_read_back_to_the_study(results, macros, printed, number, digits):
    results = copy.deepcopy(results)
    cp = results["cartpole"]
    cp["path"]["rows"][1]["change"]["seeds_meeting_bar"] = -2  # a step that loses agents
    sens_seeds = cp["study"]["sensitivity_seeds"] = [5, 6, 7, 8, 9]
    m = macros(q7_cartpole.render(results)["q7_cartpole_macros.tex"])
    seeds = (int(m["QSevenSeedFirst"]), int(m["QSevenSeedLast"]))
    assert seeds == (min(cp["seeds"]), max(cp["seeds"]))  # the prose writes the range
    a = cp["assignment_setup"]
    assert (
        int(m["QSevenAsgEvalMin"])
        == a["stats"]["eval_min"]
        == min(map(min, a["greedy_eval_frames"]))
    )
    assert int(m["QSevenAsgAllFiveHundred"]) == a["stats"]["seeds_all_500"]
    assert float(m["QSevenAsgEvalMean"]) == pytest.approx(a["stats"]["eval_mean"], abs=0.05)
    assert int(m["QSevenSeeds"]) == len(cp["seeds"]) == 4
    assert int(m["QSevenSearchChosen"]) == cp["assignment_search"]["chosen"]
    assert m["QSevenAsgBins"] == r"\times".join(
        map(str, a["hyperparameters"]["discretizer"]["bins"])
    )
    assert float(m["QSevenAsgXEdge"]) == pytest.approx(a["edges"][0][-1], abs=0.05)
    assert digits(m["QSevenAsgXEdge"]) == digits(m["QSevenXThreshold"])  # set side by side
    printed(m["QSevenThetaDeg"], cp["hyperparameters"]["theta_threshold_degrees"], "theta")
    assert digits(m["QSevenThetaDeg"]) == 0  # whole degrees
    assert int(m["QSevenStudyFrames"].replace(r"\,", "")) == cp["frames_total"]["training"]
    printed(m["QSevenXThreshold"], cp["hyperparameters"]["x_threshold"], "x threshold")
    sens = (number(m["QSevenSensSeedFirst"])[0], number(m["QSevenSensSeedLast"])[0])
    assert sens == (min(sens_seeds), max(sens_seeds)) == (5, 9)  # the range, for any count
    assert int(m["QSevenSensSeeds"]) == len(sens_seeds)
    tune = cp["assignment_search"]["tuning_seeds"]
    tuned = (number(m["QSevenTuneSeedFirst"])[0], number(m["QSevenTuneSeedLast"])[0])
    assert tuned == (min(tune), max(tune)) and len(set(tune)) > 1  # the prose writes the range
    for row in cp["path"]["rows"][1:]:
        name = q7_cartpole.PATH_NAMES[row["key"]]
        assert int(m[f"QSevenPath{name}MeetBar"]) == row["stats"]["seeds_meeting_bar"]
        d = row["change"]["seeds_meeting_bar"]
        assert m[f"QSevenPath{name}MeetBarChange"] == (
            "unchanged" if d == 0 else f"{'up' if d > 0 else 'down'} by ${abs(d)}$"
        )


def test_q7_the_assignments_words_record_the_numbers_they_compare(results, recorded):
    a = results["cartpole"]["assignment_setup"]
    k, search = a["stats"]["collapses"]["n_collapsed"], results["cartpole"]["assignment_search"]
    out = q7_cartpole.render(results)
    recorded(out, "QSevenAsgCollapseWords", k)
    recorded(out, "QSevenAsgScheduleWords", k, a["collapses_during_decay"])
    differences = search["summary"]["closest_differences"]
    recorded(out, "q7-search-chosen-differs-in-x", differences)
    recorded(out, "QSevenAsgKeepWords", a["stats"]["n_keeping_bar"], a["stats"]["n_seeds"])
    recorded(out, "QSevenAsgVerdict", a["stats"]["seeds_meeting_bar"])
    cp = results["cartpole"]
    twin = cp["no_mirror"]["stats"]["seeds_all_500"]
    recorded(out, "QSevenMirrorHelps", cp["stats"]["seeds_all_500"], twin)


def test_q7_the_paths_change_words_record_the_change(results, recorded, macros):
    out = q7_cartpole.render(results)
    m = macros(out["q7_cartpole_macros.tex"])
    folds = 0
    for row in results["cartpole"]["path"]["rows"][1:]:
        name = q7_cartpole.PATH_NAMES[row["key"]]
        for what, word in (("seeds_meeting_bar", "MeetBar"), ("seeds_all_500", "AllFiveHundred")):
            recorded(out, f"QSevenPath{name}{word}Change", row["change"][what])
        said = m[f"QSevenPath{name}SolveChange"]
        if said.startswith(("falls", "rises")):  # the fold printed, or "slightly" for 1.0
            fold = "1.0" if said.endswith("slightly") else said.split()[-1].removesuffix("-fold")
            recorded(out, f"QSevenPath{name}SolveChange", row["change"]["solve_median_ratio"], fold)
            folds += 1
    assert folds


def test_q7_tables_show_the_data(results):
    cp = results["cartpole"]
    out = q7_cartpole.render(results)

    def head(table: str) -> list[str]:
        text = out[table].split("\\toprule", 1)[1].split("\\midrule", 1)[0]
        return re.split(r"\s*&\s*", text.strip().removesuffix("\\\\").strip())

    assert head("q7_path_table.tex")[1:] == head("q7_compare_table.tex")  # the same heads
    path_rows = [r for r in out["q7_path_table.tex"].splitlines() if re.match(r"\d+ &", r)]
    assert len(path_rows) == len(cp["path"]["rows"])
    for line, row in zip(path_rows, cp["path"]["rows"], strict=True):
        st = row["stats"]
        assert f"${st['seeds_meeting_bar']}/{st['n_seeds']}$" in line
        assert line.rstrip(" \\").endswith(f"${st['collapses']['n_collapsed']}$")
    search = out["q7_search_table.tex"]
    for k, c in enumerate(cp["assignment_search"]["candidates"]):
        assert re.search(
            rf"^{k} & .* & \${c['seeds_meeting_bar']}/{c['n_seeds']}\$ &", search, re.M
        )
    assert search.count(r"\textbf{(chosen)}") == 1


def test_q7_the_verdict_and_the_failing_seeds_follow_the_evaluation(results, macros):
    r = copy.deepcopy(results)
    st = r["cartpole"]["assignment_setup"]["stats"]
    st.update(seeds_meeting_bar=3, every_seed_meets_bar=False, failing_seeds=[2])
    m = macros(q7_cartpole.render(r)["q7_cartpole_macros.tex"])
    assert m["QSevenAsgMeetWords"] == "$3$ of the $4$ agents"
    assert "$3$ of the $4$ training seeds, not on every one" in m["QSevenAsgVerdict"]
    assert "seeds $2$ fall short" in m["QSevenAsgFailing"]
    good = macros(q7_cartpole.render(results)["q7_cartpole_macros.tex"])
    if results["cartpole"]["assignment_setup"]["stats"]["every_seed_meets_bar"]:
        assert good["QSevenAsgMeetWords"] == "every one of the $4$ agents"
        assert good["QSevenAsgFailing"] == ""


def test_q7_collapses_are_described_from_the_data(results, macros):
    r = copy.deepcopy(results)
    a = r["cartpole"]["assignment_setup"]
    big = {"seed": 3, "collapsed": True, "peak": 421.0, "peak_episode": 900}
    big |= {"trough": 127.0, "trough_episode": 1041, "final": 480.0}
    a["stats"]["collapses"].update(n_collapsed=1, largest=big, n_recovered=1)
    words = macros(q7_cartpole.render(r)["q7_cartpole_macros.tex"])["QSevenAsgCollapseWords"]
    assert "Collapses: $1$ of the $4$ agents" in words and "falls from $421$ frames" in words
    assert "(episode $900$) to $127$ (episode $1041$) and ends training at $480$" in words
    a["stats"]["collapses"].update(n_collapsed=0, largest=None)
    words = macros(q7_cartpole.render(r)["q7_cartpole_macros.tex"])["QSevenAsgCollapseWords"]
    assert words == "No agent collapses."
    a["stats"]["collapses"].update(n_collapsed=2, largest=big, collapsed_seeds=[1, 3])
    words = macros(q7_cartpole.render(r)["q7_cartpole_macros.tex"])["QSevenAsgCollapseWords"]
    assert "Collapses: $2$ of the $4$ agents (seeds $1$, $3$)." in words


@pytest.mark.parametrize(
    "spoil, claim",
    [
        (
            lambda cp: cp["assignment_search"]["candidates"][0].update(seeds_meeting_bar=100),
            "q7-search-chosen-is-first",
        ),
        (
            lambda cp: cp["assignment_search"]["summary"].update(closest_differences=["gamma"]),
            "q7-search-chosen-differs-in-x",
        ),
        (
            lambda cp: cp["assignment_search"]["summary"].update(tip_binned=["pole_angle"]),
            "q7-search-tip-first",
        ),
        (lambda cp: cp["assignment_setup"]["frames_per_episode"][1].pop(), "q7-asg-whole-budget"),
        (
            lambda cp: cp["assignment_search"]["summary"].update(tip_meeting=1),
            "q7-asg-tip-falls-short",
        ),
        (
            lambda cp: cp["assignment_search"]["candidates"][0]["hyperparameters"].update(
                alpha={"kind": "constant", "value": 0.5}
            ),
            "q7-search-base-schedules",
        ),
    ],
)
def test_q7_a_claim_the_data_contradict_stops_the_build(results, spoil, claim):
    r = copy.deepcopy(results)
    spoil(r["cartpole"])
    with pytest.raises(ClaimError, match=claim):
        q7_cartpole.render(r)


def test_q7_word_choices_follow_their_data(results, macros):
    def words(ours_median, public_median, twin_all_500):
        r = copy.deepcopy(results)
        cp = r["cartpole"]
        cp["summary"]["episodes_median"] = ours_median
        for key in ("chan", "mutsch"):
            cp["public"][key]["summary"]["episodes_median"] = public_median
        cp["no_mirror"]["stats"]["seeds_all_500"] = twin_all_500
        m = macros(q7_cartpole.render(r)["q7_cartpole_macros.tex"])
        return m["QSevenOursVsChan"], m["QSevenOursVsMutsch"], m["QSevenMirrorHelps"]

    assert words(100.0, 150.0, 0) == ("fewer", "fewer", "fewer")
    assert words(150.0, 100.0, 10**3) == ("no fewer", "no fewer", "no fewer")
    assert words(100.0, None, 0)[:2] == ("fewer", "fewer")  # theirs beyond the budget
    assert words(None, 100.0, 0)[:2] == ("no fewer", "no fewer")
    mirrored = results["cartpole"]["stats"]["seeds_all_500"]
    assert words(100.0, 150.0, mirrored)[2] == "no fewer"  # as many without the mirror
    assert words(100.0, 150.0, mirrored - 1)[2] == "fewer"


def test_q7_our_grid_is_fastest_only_by_more_than_the_tie_tolerance(results, macros, recorded):
    tol = q7_cartpole.SENS_TIE_EPISODES
    r = copy.deepcopy(results)
    sens = r["cartpole"]["sensitivity"]["mirror"]
    ours = sens["bins"].index(r["cartpole"]["hyperparameters"]["discretizer"]["bins"])

    def word(ours_median, other_median):
        med = [[None, None], [None, None]]
        med[ours][0], med[1 - ours][0] = ours_median, other_median
        best = min(ours_median, other_median)
        sens.update(median_episodes=med, median_min=best, best_cell=[0, 0])
        return macros(q7_cartpole.render(r)["q7_cartpole_macros.tex"])["QSevenSensMirrorOursBest"]

    assert word(100.0, 100.0 + tol + 1).startswith("is the fastest")
    assert word(100.0, 100.0 + tol).startswith("ties")
    assert word(100.0 + tol, 100.0).startswith("ties")
    assert word(100.0 + tol + 1, 100.0).startswith("is not among the fastest")
    word(100.0, 100.0 + tol + 1)
    recorded(q7_cartpole.render(r), "QSevenSensMirrorOursTied", ours, tol)
    sens.pop("best_cell")
    sens.update(median_episodes=[[None, None], [None, None]])
    said = macros(q7_cartpole.render(r)["q7_cartpole_macros.tex"])["QSevenSensMirrorOursBest"]
    assert said.startswith("cannot be ranked")  # no cell solves within the budget


def test_q7_the_tip_falls_short_on_its_own_seeds(results, decisions, recorded):
    r = copy.deepcopy(results)
    search = r["cartpole"]["assignment_search"]
    tip, other = search["candidates"][:2]
    tip.update(seeds_meeting_bar=50, n_seeds=100)
    other.update(seeds_meeting_bar=49, n_seeds=50)  # fewer seeds than the tip, none meeting all
    search["summary"]["tip_meeting"] = 50
    out = q7_cartpole.render(r)
    (claim,) = [d for d in decisions(out) if d["name"] == "q7-asg-tip-falls-short"]
    assert claim["holds"]
    recorded(out, "q7-asg-tip-falls-short", 50, 100)


def test_q7_hyperparameter_formatters():
    disc = {
        "variables": ["cart_position", "cart_velocity", "pole_angle", "pole_angular_velocity"],
        "bins": [1, 1, 6, 3],
        "low": [-2.4, -3.0, -0.21, -2.0],
        "high": [2.4, 3.0, 0.21, 2.0],
    }
    assert q7_cartpole.bins_tex(disc) == r"1\times1\times6\times3"
    assert (
        q7_cartpole.bounds_tex(disc)
        == r"$\theta$: $[-0.210, 0.210]$; $\dot\theta$: $[-2.000, 2.000]$"
    )
    assert q7_cartpole.solve_stat(None, 500) == ">500"
    assert float(q7_cartpole.solve_stat(123.46, 500)) == 123.5
    assert q7_cartpole.solve_stat(123.6, 500, digits=0) == "124"


def test_q7_a_step_beyond_the_budget_says_whether_it_comes_down_goes_or_stays(
    results, macros, recorded
):
    r = copy.deepcopy(results)
    rows = r["cartpole"]["path"]["rows"][:4]
    for row, median in zip(rows, (None, None, 120.0, None), strict=True):
        row["summary"]["episodes_median"] = median
    for row in rows[1:]:
        row["change"]["solve_median_ratio"] = None  # a median beyond the budget on either side
    out = q7_cartpole.render(r)
    m = macros(out["q7_cartpole_macros.tex"])
    for prev, row in zip(rows, rows[1:], strict=False):
        before, after = prev["summary"]["episodes_median"], row["summary"]["episodes_median"]
        name = f"QSevenPath{q7_cartpole.PATH_NAMES[row['key']]}SolveChange"
        word = m[name]
        if before is None and after is None:
            assert word.startswith("stays beyond")
        else:
            assert word.startswith("comes down" if before is None else "goes beyond")
        recorded(out, name, before, after)


def test_q7_a_step_that_keeps_the_median_says_it_stays_the_same(results, macros, recorded):
    r = copy.deepcopy(results)
    before, row = r["cartpole"]["path"]["rows"][:2]
    before["summary"]["episodes_median"] = row["summary"]["episodes_median"] = 120.0
    row["change"]["solve_median_ratio"] = 1.0
    out = q7_cartpole.render(r)
    name = f"QSevenPath{q7_cartpole.PATH_NAMES[row['key']]}SolveChange"
    word = macros(out["q7_cartpole_macros.tex"])[name]
    assert word == "stays the same"  # neither "rises" nor "falls" (by a fold of 1.0)
    recorded(out, name, 1.0)
