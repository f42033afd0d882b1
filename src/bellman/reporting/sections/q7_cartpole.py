"""Q7(ii), CartPole: macros and tables from ``results['cartpole']`` (formatting only).

Every statistic comes from :func:`bellman.experiments.cartpole_study.run` (recorded in
results.json); this module picks, formats and words them. Every sentence that states a
property of the numbers takes its words from a :class:`~bellman.reporting.claims.Claims`
decision, recorded in ``claims_q7_cartpole.json``.
"""

from __future__ import annotations

from typing import Any

from bellman.reporting.claims import Claims
from bellman.reporting.sections.q7 import bins_tex, bounds_tex, num, schedule_tex, solve_stat
from bellman.reporting.tex import escape, fmt, fmt_int, macro, tabular

#: Macro name part of each step of the path (letters only).
PATH_NAMES = {
    "assignment": "Assignment",
    "no_position_bins": "NoPositionBins",
    "optimistic": "Optimistic",
    "no_epsilon": "NoEpsilon",
    "constant_alpha": "ConstantAlpha",
    "mirror": "Mirror",
}
PUBLIC_NAMES = {"chan": "Chan", "mutsch": "Mutsch"}


def _opt_int(value: float | None, budget: int) -> str:
    """An episode count, or ``>budget`` when it is beyond the budget (``None``)."""
    return solve_stat(value, budget, 0)


def _run_macros(prefix: str, run: dict[str, Any], fields: tuple[str, ...]) -> list[str]:
    """The statistics ``fields`` of one run, as macros ``\\<prefix><field>``."""
    hp, sm, st = run["hyperparameters"], run["summary"], run["stats"]
    budget = hp["n_episodes"]
    steps_budget = budget * int(hp["max_episode_steps"])
    values = {
        "Seeds": lambda: macro(f"{prefix}Seeds", fmt_int(st["n_seeds"])),
        "Episodes": lambda: macro(f"{prefix}Episodes", fmt_int(budget)),
        "MeetBar": lambda: macro(f"{prefix}MeetBar", fmt_int(st["seeds_meeting_bar"])),
        "AllFiveHundred": lambda: macro(f"{prefix}AllFiveHundred", fmt_int(st["seeds_all_500"])),
        "EvalMin": lambda: macro(f"{prefix}EvalMin", fmt_int(st["eval_min"])),
        "EvalMean": lambda: macro(f"{prefix}EvalMean", fmt(st["eval_mean"], 1)),
        "Solved": lambda: macro(f"{prefix}Solved", fmt_int(sm["n_solved"])),
        "SolveMedian": lambda: macro(
            f"{prefix}SolveMedian", solve_stat(sm["episodes_median"], budget)
        ),
        "SolveWorst": lambda: macro(
            f"{prefix}SolveWorst", solve_stat(sm["episodes_worst"], budget, 0)
        ),
        "SolveQOne": lambda: macro(f"{prefix}SolveQOne", solve_stat(sm["episodes_q1"], budget)),
        "SolveQThree": lambda: macro(f"{prefix}SolveQThree", solve_stat(sm["episodes_q3"], budget)),
        "StepsMedian": lambda: macro(
            f"{prefix}StepsMedian", solve_stat(sm["steps_median"], steps_budget, 0)
        ),
        "FirstMedian": lambda: macro(
            f"{prefix}FirstMedian", _opt_int(st["first_reaching_bar_median"], budget)
        ),
        "FirstWorst": lambda: macro(
            f"{prefix}FirstWorst", _opt_int(st["first_reaching_bar_worst"], budget)
        ),
        "KeepMedian": lambda: macro(
            f"{prefix}KeepMedian", _opt_int(st["keeping_bar_from_median"], budget)
        ),
        "Keep": lambda: macro(f"{prefix}Keep", fmt_int(st["n_keeping_bar"])),
    }
    return [values[f]() for f in fields]


#: Which statistics the report quotes of each run (the rest are in the tables).
OURS_FIELDS = (
    "Seeds",
    "Episodes",
    "MeetBar",
    "AllFiveHundred",
    "EvalMin",
    "Solved",
    "SolveMedian",
    "SolveWorst",
    "SolveQOne",
    "SolveQThree",
    "StepsMedian",
)
ASSIGNMENT_FIELDS = (
    "Seeds",
    "Episodes",
    "AllFiveHundred",
    "EvalMin",
    "EvalMean",
    "Solved",
    "SolveMedian",
    "FirstMedian",
    "FirstWorst",
    "KeepMedian",
    "Keep",
)
PUBLIC_FIELDS = ("Seeds", "MeetBar", "AllFiveHundred", "Solved", "SolveMedian")
PATH_FIELDS = ("MeetBar", "AllFiveHundred", "SolveMedian")


def _hyper_table(columns: list[tuple[str, dict[str, Any]]]) -> str:
    rows = []

    def add(name: str, f: Any) -> None:
        rows.append([name] + [str(f(h)) for _, h in columns])

    add(
        r"bins ($x\times\dot x\times\theta\times\dot\theta$)",
        lambda h: f"${bins_tex(h['discretizer'])}$",
    )
    add(r"states $|\mathcal{S}|$", lambda h: f"${fmt_int(h['discretizer']['n_states'])}$")
    add("binned intervals (ends open)", lambda h: bounds_tex(h["discretizer"]))
    add(r"discount $\gamma$", lambda h: f"${num(h['gamma'])}$")
    add(r"initial $Q_0(s,a)$", lambda h: f"${fmt(h['q_init'], 2)}$")
    add(r"step size $\alpha_t$", lambda h: f"${schedule_tex(h['alpha'])}$")
    add(r"exploration $\varepsilon_t$", lambda h: f"${schedule_tex(h['epsilon'])}$")
    add("mirrored updates", lambda h: "yes" if h["mirror"] else "no")
    add(
        "training episodes per seed",
        lambda h: (
            f"${fmt_int(h['n_episodes'])}$"
            + (" (at most; stop when solved)" if h["stop_when_solved"] else "")
        ),
    )
    width = f"{0.8 / len(columns):.3f}"
    return tabular(
        [""] + [name for name, _ in columns],
        rows,
        align="p{0.17\\linewidth}" + f"p{{{width}\\linewidth}}" * len(columns),
    )


def _header(max_frames: int) -> list[str]:
    return [
        "seeds ${\\ge}$bar in every eval.",
        f"all ${fmt_int(max_frames)}$",
        "eval.\\ min",
        "first ${\\ge}$bar (median)",
        "solved",
        "episodes to solve (median)",
        "env.\\ steps to solve (median)",
    ]


def _cells(run: dict[str, Any]) -> list[str]:
    hp, sm, st = run["hyperparameters"], run["summary"], run["stats"]
    budget = hp["n_episodes"]
    n = st["n_seeds"]
    steps_budget = budget * int(hp["max_episode_steps"])
    return [
        f"${st['seeds_meeting_bar']}/{n}$",
        f"${st['seeds_all_500']}/{n}$",
        f"${fmt_int(st['eval_min'])}$",
        f"${_opt_int(st['first_reaching_bar_median'], budget)}$",
        f"${sm['n_solved']}/{n}$",
        f"${solve_stat(sm['episodes_median'], budget)}$",
        f"${solve_stat(sm['steps_median'], steps_budget, 0)}$",
    ]


def _path_table(path: dict[str, Any]) -> str:
    rows = []
    for k, row in enumerate(path["rows"]):
        label = escape(row["what"]) if k == 0 else f"+ {escape(row['what'])}"
        rows.append([f"{k}", label] + _cells(row))
    frames = path["rows"][0]["hyperparameters"]["max_episode_steps"]
    return tabular(["", "setup"] + _header(frames), rows, align="rp{0.26\\linewidth}ccrrrrr")


def _compare_table(cp: dict[str, Any]) -> str:
    rows = [
        ["the assignment's setup"] + _cells(cp["assignment_setup"]),
        ["ours without the mirror"] + _cells(cp["no_mirror"]),
        ["ours"] + _cells(cp),
        ["ours, single-environment driver"] + _cells(cp["scalar"]),
    ]
    for key in cp["public_order"]:
        src = cp["public"][key]["source"]
        rows.append([f"{escape(src['author'])} (re-implemented)"] + _cells(cp["public"][key]))
    frames = cp["hyperparameters"]["max_episode_steps"]
    return tabular(["setup"] + _header(frames), rows, align="p{0.22\\linewidth}ccrrrrr")


def _path_macros(c: Claims, path: dict[str, Any]) -> list[str]:
    m: list[str] = []
    prev_median = None
    for row in path["rows"]:
        name = PATH_NAMES[row["key"]]
        before, prev_median = prev_median, row["summary"]["episodes_median"]
        prefix = f"QSevenPath{name}"
        ch = row.get("change")
        if ch is None:  # row 0, the assignment's setup, is quoted as \\QSevenAsg...
            continue
        m += _run_macros(prefix, row, PATH_FIELDS)
        ratio = ch["solve_median_ratio"]
        if ratio is None:
            after = row["summary"]["episodes_median"]
            words = c.choose(
                f"{prefix}SolveBeyond",
                before is None and after is not None,
                "comes down from beyond the budget",
                "goes beyond the budget"
                if after is None and before is not None
                else "stays beyond the budget",
                before=before,
                after=after,
            )
            m.append(macro(f"{prefix}SolveChange", words))
        else:
            moved = c.choose(
                f"{prefix}SolveMoves", ratio != 1.0, "moves", "stays the same", ratio=ratio
            )
            if moved == "moves":
                moved = c.choose(
                    f"{prefix}SolveChange",
                    ratio > 1.0,
                    f"falls {fmt(ratio, 1)}-fold",
                    f"rises {fmt(1.0 / ratio, 1)}-fold",
                    ratio=ratio,
                )
            m.append(macro(f"{prefix}SolveChange", moved))
        for what in ("seeds_meeting_bar", "seeds_all_500"):
            delta = ch[what]
            word = c.choose(
                f"{prefix}{what}",
                delta != 0,
                ("rises" if delta > 0 else "falls") + f" by ${abs(delta)}$",
                "stays the same",
                delta=delta,
            )
            if what == "seeds_meeting_bar":
                m.append(macro(f"{prefix}MeetBarChange", word))
            else:
                m.append(macro(f"{prefix}AllFiveHundredChange", word))
    return m


def _sensitivity_macros(c: Claims, tag: str, sens: dict[str, Any], ours_bins: list[int]) -> list:
    med = sens["median_episodes"]
    p = f"QSevenSens{tag}"
    m = [
        macro(f"{p}Cells", fmt_int(sens["n_cells"])),
        macro(f"{p}CellsAllSolved", fmt_int(sens["cells_all_solved"])),
    ]
    if "best_cell" in sens:
        bi, bj = sens["best_cell"]
        m += [
            macro(f"{p}BestMedian", fmt(med[bi][bj], 1)),
            macro(f"{p}BestBins", bins_tex({"bins": sens["bins"][bi]})),
            macro(f"{p}BestAlpha", schedule_tex(sens["alpha"][bj])),
        ]
        ours_row = sens["bins"].index(ours_bins) if ours_bins in sens["bins"] else None
        m.append(
            c.word(
                f"{p}OursBest",
                ours_row == bi,
                "is the fastest cell of the grid",
                "is not the fastest cell of the grid",
                ours_row=ours_row,
                best_cell=[bi, bj],
            )
        )
    return m


def _bar_verdict(c: Claims, prefix: str, run: dict[str, Any], bar: int) -> list[str]:
    """``<prefix>Verdict`` and ``<prefix>Failing``: does every seed meet the bar, and why not.

    A seed that fails is named, and the words say whether the failing seeds met the solved
    bar in training (then their greedy policies fail some evaluation starts) or not (then each
    was evaluated after all its training episodes).
    """
    st = run["stats"]
    every = st["every_seed_meets_bar"]
    n = st["n_seeds"]
    episodes = run["hyperparameters"]["n_episodes"]
    m = [
        c.word(
            f"{prefix}Verdict",
            every,
            f"the greedy policy of every one of the ${n}$ seeds lasts at least ${bar}$ frames "
            "in every evaluation episode: the assignment's bar is met on every seed",
            f"the greedy policy of ${st['seeds_meeting_bar']}$ of the ${n}$ seeds lasts at "
            f"least ${bar}$ frames in every evaluation episode; the assignment's bar is not "
            "met on every seed",
            seeds_meeting_bar=st["seeds_meeting_bar"],
            n_seeds=n,
        )
    ]
    failing = st["failing_seeds"]
    solved_of = dict(zip(run["seeds"], run["episodes_to_solve"], strict=True))
    unsolved_failing = [s for s in failing if solved_of[s] is None]
    m.append(
        macro(
            f"{prefix}Failing",
            c.choose(
                f"{prefix}Failing",
                not failing,
                "",
                "The seeds that fail the assignment's bar ("
                + ", ".join(f"${s}$" for s in failing)
                + ") are kept in every statistic; "
                + c.choose(
                    f"{prefix}FailingUnsolved",
                    len(unsolved_failing) == len(failing),
                    "none of them met CartPole-v1's solved bar within the budget, so each was "
                    f"evaluated after all ${fmt_int(episodes)}$ of its training "
                    "episodes: its greedy policy had not settled",
                    f"${len(failing) - len(unsolved_failing)}$ of them met the solved bar in "
                    "training yet their greedy policies fail some evaluation starts, and "
                    f"${len(unsolved_failing)}$ did not meet it within the budget",
                    failing=failing,
                    unsolved_failing=unsolved_failing,
                )
                + ".",
                failing=failing,
            ),
        )
    )
    return m


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render Q7(ii)'s macros, tables and claims from ``results['cartpole']``."""
    cp = results["cartpole"]
    c = Claims("q7_cartpole")
    study = cp["study"]
    hp = cp["hyperparameters"]
    a = cp["assignment_setup"]
    bar = study["bar_frames"]
    m: list[str] = [
        macro("QSevenSeeds", fmt_int(len(study["seeds"]))),
        macro("QSevenSeedFirst", str(study["seeds"][0])),
        macro("QSevenSeedLast", str(study["seeds"][-1])),
        macro("QSevenEvalEpisodes", fmt_int(study["eval_episodes"])),
        macro("QSevenEvalSeedFirst", fmt_int(study["eval_seed_base"])),
        macro("QSevenEvalSeedLast", fmt_int(study["eval_seed_base"] + study["eval_episodes"] - 1)),
        macro("QSevenBar", fmt_int(bar)),
        macro("QSevenTuneSeedFirst", fmt_int(study["tuning_seeds"][0])),
        macro("QSevenTuneSeedLast", fmt_int(study["tuning_seeds"][-1])),
        macro("QSevenTuneEvalFirst", fmt_int(study["tuning_eval_seed_base"])),
        macro(
            "QSevenTuneEvalLast",
            fmt_int(study["tuning_eval_seed_base"] + study["eval_episodes"] - 1),
        ),
        macro("QSevenTuneCandidates", fmt_int(study["n_candidates"])),
        macro("QSevenPathBudget", fmt_int(study["path_budget"])),
        macro("QSevenPublicBudget", fmt_int(study["public_budget"])),
        macro("QSevenSolvedThreshold", fmt_int(hp["solved_threshold"])),
        macro("QSevenSolvedWindow", fmt_int(hp["solved_window"])),
        macro("QSevenAssignmentFrames", fmt_int(hp["assignment_frames"])),
        macro("QSevenMaxFrames", fmt_int(hp["max_episode_steps"])),
        macro("QSevenThetaDeg", fmt(hp["theta_threshold_degrees"], 0)),
        macro("QSevenXThreshold", fmt(hp["x_threshold"], 1)),
        # ours
        macro("QSevenGamma", num(hp["gamma"])),
        macro("QSevenQInit", fmt(hp["q_init"], 2)),
        macro("QSevenAlpha", schedule_tex(hp["alpha"])),
        macro("QSevenEpsilon", schedule_tex(hp["epsilon"])),
        macro("QSevenBins", bins_tex(hp["discretizer"])),
        macro("QSevenStates", fmt_int(hp["discretizer"]["n_states"])),
        macro("QSevenBounds", bounds_tex(hp["discretizer"])),
    ]
    m += _run_macros("QSevenOurs", cp, OURS_FIELDS)
    m += [
        macro("QSevenScalarSeedFirst", str(cp["scalar"]["seeds"][0])),
        macro("QSevenScalarSeedLast", str(cp["scalar"]["seeds"][-1])),
    ]
    # the assignment's setup
    ahp = a["hyperparameters"]
    m += _run_macros("QSevenAsg", a, ASSIGNMENT_FIELDS)
    m += [
        macro("QSevenAsgBins", bins_tex(ahp["discretizer"])),
        macro("QSevenAsgStates", fmt_int(ahp["discretizer"]["n_states"])),
        macro("QSevenAsgBounds", bounds_tex(ahp["discretizer"])),
        macro("QSevenAsgGamma", num(ahp["gamma"])),
        macro("QSevenAsgAlpha", schedule_tex(ahp["alpha"])),
        macro("QSevenAsgEpsilon", schedule_tex(ahp["epsilon"])),
        macro("QSevenAsgDecay", fmt_int(ahp["epsilon"]["steps"])),
        macro("QSevenAsgEpsilonEnd", num(ahp["epsilon"]["end"])),
        macro("QSevenAsgEpsilonStart", num(ahp["epsilon"]["start"])),
        macro("QSevenAsgQInit", num(ahp["q_init"])),
    ]
    m += _bar_verdict(c, "QSevenAsg", a, bar)
    wide = cp.get("assignment_setup_wide")
    if wide is not None:
        wst = wide["stats"]
        by_seed = dict(zip(wide["seeds"], wide["summary"]["eval_min_per_seed"], strict=True))
        c.require(
            "assignment_wide_holds_the_study_seeds",
            "the assignment's setup on the wide seeds holds the study's agents unchanged",
            set(a["seeds"]) <= set(by_seed)
            and all(
                by_seed[k] == v
                for k, v in zip(a["seeds"], a["summary"]["eval_min_per_seed"], strict=True)
            ),
            study_seeds=a["seeds"],
        )
        m += [
            macro("QSevenAsgWideSeeds", fmt_int(wst["n_seeds"])),
            macro("QSevenAsgWideSeedFirst", str(wide["seeds"][0])),
            macro("QSevenAsgWideSeedLast", str(wide["seeds"][-1])),
            macro("QSevenAsgWideEvalMin", fmt_int(wst["eval_min"])),
            macro("QSevenAsgWideSolved", fmt_int(wide["summary"]["n_solved"])),
        ]
        m += _bar_verdict(c, "QSevenAsgWide", wide, bar)
    m += _path_macros(c, cp["path"])
    m += _run_macros("QSevenNoMirror", cp["no_mirror"], ("AllFiveHundred",))
    for key, name in PUBLIC_NAMES.items():
        pub = cp["public"][key]
        php = pub["hyperparameters"]
        m += _run_macros(f"QSeven{name}", pub, PUBLIC_FIELDS)
        m += [
            macro(f"QSeven{name}Bins", bins_tex(php["discretizer"])),
            macro(f"QSeven{name}Alpha", schedule_tex(php["alpha"])),
            macro(f"QSeven{name}Epsilon", schedule_tex(php["epsilon"])),
            macro(f"QSeven{name}Gamma", num(php["gamma"])),
            macro(f"QSeven{name}QInit", num(php["q_init"])),
        ]
    chan = cp["public"]["chan"]["source"]
    m += [
        macro("QSevenPublicOriginalFrames", fmt_int(chan["original_max_frames"])),
        macro("QSevenPublicOriginalEnv", escape(chan["original_env"])),
    ]
    clips = cp["public_clips"]
    m += [
        macro("QSevenPublicXDot", num(clips["x_dot"])),
        macro("QSevenPublicThetaDotDeg", num(clips["theta_dot_degrees"])),
    ]
    # ours against the re-implemented public setups, at the median of episodes to solve
    ours_med = cp["summary"]["episodes_median"]
    for key, name in PUBLIC_NAMES.items():
        pm = cp["public"][key]["summary"]["episodes_median"]
        faster = ours_med is not None and (pm is None or ours_med < pm)
        m.append(
            c.word(
                f"QSevenOursVs{name}",
                faster,
                "fewer",
                "no fewer",
                ours_median=ours_med,
                public_median=pm,
            )
        )
    # the mirror's own row beside the mirrored one
    nm = cp["no_mirror"]["stats"]
    m.append(
        c.word(
            "QSevenMirrorHelps",
            cp["stats"]["seeds_all_500"] >= nm["seeds_all_500"],
            "no more",
            "more",
            mirrored=cp["stats"]["seeds_all_500"],
            no_mirror=nm["seeds_all_500"],
        )
    )
    ours_bins = list(hp["discretizer"]["bins"])
    m += [
        macro("QSevenSensSeeds", fmt_int(len(cp["sensitivity"]["mirror"]["seeds"]))),
        macro("QSevenSensBudget", fmt_int(cp["sensitivity"]["mirror"]["n_episodes"])),
    ]
    m += _sensitivity_macros(c, "Mirror", cp["sensitivity"]["mirror"], ours_bins)
    m += _sensitivity_macros(c, "NoMirror", cp["sensitivity"]["no_mirror"], ours_bins)
    columns = [("the assignment's", ahp), ("ours", hp)] + [
        (f"{escape(cp['public'][k]['source']['author'])}", cp["public"][k]["hyperparameters"])
        for k in cp["public_order"]
    ]
    return {
        "q7_cartpole_macros.tex": "".join(m),
        "q7_hyper_table.tex": _hyper_table(columns),
        "q7_path_table.tex": _path_table(cp["path"]),
        "q7_compare_table.tex": _compare_table(cp),
        "claims_q7_cartpole.json": c.record(),
    }
