"""Q7(ii), CartPole: macros, tables and claims from ``results['cartpole']`` (formatting only).

Every statistic comes from :func:`bellman.experiments.cartpole_study.run` (the keys are listed
in that module's docstring); this module picks, formats and words them. A sentence that states
a property of the numbers is either a ``\\claim{q7-...}`` of the prose, decided here by name
with :meth:`~bellman.reporting.claims.Claims.require`, or words chosen here by
:meth:`~bellman.reporting.claims.Claims.word` and used as a macro.
"""

from __future__ import annotations

import math
from typing import Any

from bellman.reporting.claims import Claims
from bellman.reporting.tex import (
    RAGGED,
    escape,
    fmt,
    fmt_int,
    fmt_param,
    macro,
    schedule_tex,
    tabular,
)

#: Macro name part of each step of the path (letters only).
PATH_NAMES = {
    "assignment": "Assignment",
    "our_gamma": "OurGamma",
    "no_epsilon": "NoEpsilon",
    "optimistic": "Optimistic",
    "constant_alpha": "ConstantAlpha",
    "our_grid": "OurGrid",
    "mirror": "Mirror",
}
PUBLIC_NAMES = {"chan": "Chan", "mutsch": "Mutsch"}
#: Two medians of episodes to solve (over a sensitivity cell's seeds) closer than this are a tie.
SENS_TIE_EPISODES = 5
VAR_TEX = {
    "cart_position": r"$x$",
    "cart_velocity": r"$\dot x$",
    "pole_angle": r"$\theta$",
    "pole_angular_velocity": r"$\dot\theta$",
}


def bins_tex(disc: dict[str, Any]) -> str:
    """Bin counts as ``3\\times3\\times4\\times4`` (math, no ``$``)."""
    return r"\times".join(str(b) for b in disc["bins"])


def bounds_tex(disc: dict[str, Any]) -> str:
    """The binned intervals of a discretizer as text with its own math."""
    return "; ".join(
        f"{VAR_TEX[v]}: $[{fmt(lo, 3)}, {fmt(hi, 3)}]$"
        for v, b, lo, hi in zip(
            disc["variables"], disc["bins"], disc["low"], disc["high"], strict=True
        )
        if b > 1
    )


def solve_stat(value: float | None, budget: int, digits: int = 1) -> str:
    """A statistic of episodes to solve as math: the number, or ``>budget`` when ``None``."""
    if value is None:
        return f">{fmt_int(budget)}"
    return fmt(value, digits) if digits else fmt_int(round(value))


def _run_macros(prefix: str, run: dict[str, Any], fields: tuple[str, ...]) -> list[str]:
    """The statistics ``fields`` of one run, as macros ``\\<prefix><field>``."""
    hp, sm, st = run["hyperparameters"], run["summary"], run["stats"]
    budget = hp["n_episodes"]
    values = {
        "Seeds": lambda: fmt_int(st["n_seeds"]),
        "Episodes": lambda: fmt_int(budget),
        "MeetBar": lambda: fmt_int(st["seeds_meeting_bar"]),
        "AllFiveHundred": lambda: fmt_int(st["seeds_all_500"]),
        "EvalMin": lambda: fmt_int(st["eval_min"]),
        "EvalMean": lambda: fmt(st["eval_mean"], 1),
        "Solved": lambda: fmt_int(sm["n_solved"]),
        "SolveMedian": lambda: solve_stat(sm["episodes_median"], budget),
        "SolveWorst": lambda: solve_stat(sm["episodes_worst"], budget, 0),
        "SolveQOne": lambda: solve_stat(sm["episodes_q1"], budget),
        "SolveQThree": lambda: solve_stat(sm["episodes_q3"], budget),
        "StepsMedian": lambda: solve_stat(sm["steps_median"], budget * hp["max_episode_steps"], 0),
        "FirstMedian": lambda: solve_stat(st["first_reaching_bar_median"], budget, 0),
        "FirstWorst": lambda: solve_stat(st["first_reaching_bar_worst"], budget, 0),
        "KeepMedian": lambda: solve_stat(st["keeping_bar_from_median"], budget, 0),
    }
    return [macro(f"{prefix}{f}", values[f]()) for f in fields]


OURS_FIELDS = (
    "Seeds", "Episodes", "MeetBar", "AllFiveHundred", "EvalMin", "Solved", "SolveMedian",
    "SolveWorst", "SolveQOne", "SolveQThree", "StepsMedian",
)  # fmt: skip
ASSIGNMENT_FIELDS = (
    "Seeds", "Episodes", "AllFiveHundred", "EvalMin", "EvalMean", "FirstMedian", "FirstWorst",
    "KeepMedian",
)  # fmt: skip
PUBLIC_FIELDS = ("Seeds", "MeetBar", "AllFiveHundred", "Solved", "SolveMedian")
PATH_FIELDS = ("MeetBar", "AllFiveHundred", "SolveMedian")


def _hyper_table(columns: list[tuple[str, dict[str, Any]]]) -> str:
    rows = [
        [r"bins ($x\times\dot x\times\theta\times\dot\theta$)"]
        + [f"${bins_tex(h['discretizer'])}$" for _, h in columns],
        [r"states $|\mathcal{S}|$"]
        + [f"${fmt_int(h['discretizer']['n_states'])}$" for _, h in columns],
        ["binned intervals (ends open)"] + [bounds_tex(h["discretizer"]) for _, h in columns],
        [r"discount $\gamma$"] + [f"${fmt_param(h['gamma'])}$" for _, h in columns],
        [r"initial $Q_0(s,a)$"] + [f"${fmt(h['q_init'], 2)}$" for _, h in columns],
        [r"step size $\alpha_t$"] + [f"${schedule_tex(h['alpha'])}$" for _, h in columns],
        [r"exploration $\varepsilon_t$"] + [f"${schedule_tex(h['epsilon'])}$" for _, h in columns],
        ["mirrored updates"] + ["yes" if h["mirror"] else "no" for _, h in columns],
        ["training episodes per seed"]
        + [
            f"${fmt_int(h['n_episodes'])}$"
            + (" (at most; stop when solved)" if h["stop_when_solved"] else "")
            for _, h in columns
        ],
    ]
    width = f"{0.8 / len(columns):.3f}"
    align = f"{RAGGED}p{{0.17\\linewidth}}" + f"{RAGGED}p{{{width}\\linewidth}}" * len(columns)
    return tabular([""] + [name for name, _ in columns], rows, align=align)


#: The path's and the comparison's column heads (``\\headstack`` of main.tex: two lines).
HEADER = [
    "\\headstack{agents ${\\ge}$bar}{in every eval.}",
    "\\headstack{all}{$500$}",
    "\\headstack{eval.}{min}",
    "\\headstack{first ${\\ge}$bar}{(median)}",
    "solved",
    "\\headstack{episodes to}{solve (median)}",
    "\\headstack{env.\\ steps to}{solve (median)}",
    "collapses",
]


def _cells(run: dict[str, Any]) -> list[str]:
    hp, sm, st = run["hyperparameters"], run["summary"], run["stats"]
    budget, n = hp["n_episodes"], st["n_seeds"]
    return [
        f"${st['seeds_meeting_bar']}/{n}$",
        f"${st['seeds_all_500']}/{n}$",
        f"${fmt_int(st['eval_min'])}$",
        f"${solve_stat(st['first_reaching_bar_median'], budget, 0)}$",
        f"${sm['n_solved']}/{n}$",
        f"${solve_stat(sm['episodes_median'], budget)}$",
        f"${solve_stat(sm['steps_median'], budget * hp['max_episode_steps'], 0)}$",
        f"${st['collapses']['n_collapsed']}$",
    ]


def _path_table(path: dict[str, Any]) -> str:
    rows = [
        [str(k), escape(row["what"]) if k == 0 else f"+ {escape(row['what'])}"] + _cells(row)
        for k, row in enumerate(path["rows"])
    ]
    return tabular(["", "setup"] + HEADER, rows, align=f"r{RAGGED}p{{0.26\\linewidth}}ccrrrrrr")


def _compare_table(cp: dict[str, Any]) -> str:
    rows = [
        ["the assignment's setup, fixed budget (our answer)"] + _cells(cp["assignment_setup"]),
        ["the assignment's setup, stopped when solved"] + _cells(cp["path"]["rows"][0]),
        ["ours without the mirror"] + _cells(cp["no_mirror"]),
        ["ours"] + _cells(cp),
    ]
    for key in cp["public_order"]:
        src = cp["public"][key]["source"]
        rows.append([f"{escape(src['author'])} (re-implemented)"] + _cells(cp["public"][key]))
    return tabular(["setup"] + HEADER, rows, align=f"{RAGGED}p{{0.25\\linewidth}}ccrrrrrr")


def _search_table(search: dict[str, Any]) -> str:
    rows = []
    for k, c in enumerate(search["candidates"]):
        label = escape(c["label"].split(": ", 1)[1]).replace("+-", r"$\pm$")
        mark = r" \textbf{(chosen)}" if k == search["chosen"] else ""
        rows.append(
            [
                str(k),
                label + mark,
                f"${c['seeds_meeting_bar']}/{c['n_seeds']}$",
                f"${fmt_int(c['eval_min'])}$",
            ]
        )
    return tabular(
        ["", "candidate", "agents ${\\ge}$bar", "eval.\\ min"], rows, align="rp{0.62\\linewidth}rr"
    )


def _change_words(c: Claims, prefix: str, row: dict[str, Any], before: float | None) -> list[str]:
    """``<prefix>{MeetBar,AllFiveHundred,Solve}Change``: what one step of the path changed."""
    ch = row["change"]
    out = []
    for what, name in (("seeds_meeting_bar", "MeetBar"), ("seeds_all_500", "AllFiveHundred")):
        d = ch[what]
        words = ("up" if d > 0 else "down") + f" by ${abs(d)}$"
        out.append(c.word(f"{prefix}{name}Change", d != 0, words, "unchanged", delta=d))
    ratio, after = ch["solve_median_ratio"], row["summary"]["episodes_median"]
    if ratio is None:
        no = (
            "goes beyond the budget"
            if after is None and before is not None
            else "stays beyond the budget"
        )
        yes = "comes down from beyond the budget"
        out.append(
            c.word(
                f"{prefix}SolveChange",
                before is None and after is not None,
                yes,
                no,
                before=before,
                after=after,
            )
        )
    elif ratio == 1.0:
        out.append(c.word(f"{prefix}SolveChange", False, "moves", "stays the same", ratio=ratio))
    else:
        fold = fmt(max(ratio, 1.0 / ratio), 1)
        size = "slightly" if fold == "1.0" else f"{fold}-fold"  # a fold that prints as 1.0
        yes, no = f"falls {size}", f"rises {size}"
        out.append(c.word(f"{prefix}SolveChange", ratio > 1.0, yes, no, ratio=ratio, fold=fold))
    return out


def _path_macros(c: Claims, path: dict[str, Any]) -> list[str]:
    m: list[str] = []
    before = None
    for row in path["rows"]:
        prefix = f"QSevenPath{PATH_NAMES[row['key']]}"
        m += _run_macros(prefix, row, PATH_FIELDS)
        if "change" in row:
            m += _change_words(c, prefix, row, before)
        before = row["summary"]["episodes_median"]
    return m


def _sensitivity_macros(
    c: Claims, tag: str, sens: dict[str, Any], ours_bins: list[int]
) -> list[str]:
    p = f"QSevenSens{tag}"
    m = [
        macro(f"{p}Cells", fmt_int(sens["n_cells"])),
        macro(f"{p}CellsAllSolved", fmt_int(sens["cells_all_solved"])),
    ]
    if "best_cell" not in sens:  # no cell's median is within the budget
        none = r"\text{--}"
        m += [macro(f"{p}Best{k}", none) for k in ("Median", "Bins", "Alpha")]
        no = "cannot be ranked: no cell solves half of its seeds"
        return m + [c.word(f"{p}OursBest", False, "", no, medians=sens["median_episodes"])]
    bi, bj = sens["best_cell"]
    m += [
        macro(f"{p}BestMedian", fmt(sens["median_min"], 1)),
        macro(f"{p}BestBins", bins_tex({"bins": sens["bins"][bi]})),
        macro(f"{p}BestAlpha", schedule_tex(sens["alpha"][bj])),
    ]
    ours_row = sens["bins"].index(ours_bins) if ours_bins in sens["bins"] else None
    row_best = [
        min((x for x in row if x is not None), default=math.inf) for row in sens["median_episodes"]
    ]
    best = sens["median_min"]
    ours = row_best[ours_row] if ours_row is not None else math.inf
    rivals = [x for i, x in enumerate(row_best) if i != ours_row]
    tol, into = fmt_int(SENS_TIE_EPISODES), f"{p}OursBest"
    shown = [x if math.isfinite(x) else None for x in row_best]
    words = c.choose(
        f"{p}OursSlower",
        ours - best > SENS_TIE_EPISODES,
        f"is not among the fastest (its best median is more than ${tol}$ episodes slower)",
        "",
        into=into,
        ours_row=ours_row,
        row_best=shown,
        tie_episodes=SENS_TIE_EPISODES,
    )
    if not words:
        words = c.choose(
            f"{p}OursTied",
            any(x - best <= SENS_TIE_EPISODES for x in rivals),
            f"ties with another grid for the fastest (best medians within ${tol}$ episodes of "
            "each other, a gap we do not read as a ranking)",
            f"is the fastest, by more than ${tol}$ episodes over every other grid",
            into=into,
            ours_row=ours_row,
            row_best=shown,
            tie_episodes=SENS_TIE_EPISODES,
        )
    m.append(macro(into, words))
    return m


def _assignment_macros(c: Claims, a: dict[str, Any], bar: int) -> list[str]:
    """The assignment's setup: its settings, its result and the words about them."""
    hp, st = a["hyperparameters"], a["stats"]
    disc, n = hp["discretizer"], st["n_seeds"]
    m = _run_macros("QSevenAsg", a, ASSIGNMENT_FIELDS) + [
        macro("QSevenAsgBins", bins_tex(disc)),
        macro("QSevenAsgStates", fmt_int(disc["n_states"])),
        macro("QSevenAsgBounds", bounds_tex(disc)),
        macro("QSevenAsgXBound", fmt_param(disc["high"][0])),
        macro("QSevenAsgXEdge", fmt(a["edges"][0][-1], 1)),
        macro("QSevenAsgGamma", fmt_param(hp["gamma"])),
        macro("QSevenAsgAlpha", schedule_tex(hp["alpha"])),
        macro("QSevenAsgEpsilon", schedule_tex(hp["epsilon"])),
        macro("QSevenAsgDecay", fmt_int(a["decay_episodes"])),
        macro("QSevenAsgEpsilonEnd", fmt_param(hp["epsilon"]["end"])),
        macro("QSevenAsgQInit", fmt_param(hp["q_init"])),
        macro("QSevenAsgMedianFirstBar", fmt_int(a["median_first_reaching"]["bar"])),
        macro("QSevenAsgMedianFirstFull", fmt_int(a["median_first_reaching"]["full"])),
    ]
    meets, keep = st["seeds_meeting_bar"], st["n_keeping_bar"]
    m.append(
        c.word(
            "QSevenAsgMeetWords",
            meets == n,
            f"every one of the ${n}$ agents",
            f"${meets}$ of the ${n}$ agents",
            meeting=meets,
            n_seeds=n,
        )
    )
    m.append(
        c.word(
            "QSevenAsgKeepWords",
            keep == n,
            f"all ${n}$ agents",
            f"${keep}$ of the ${n}$ agents",
            keeping=keep,
            n_seeds=n,
        )
    )
    m.append(
        c.word(
            "QSevenAsgVerdict",
            st["every_seed_meets_bar"],
            f"The assignment's bar is met on every one of the ${n}$ training seeds.",
            f"The assignment's bar is met on ${meets}$ of the ${n}$ training seeds, not on "
            "every one.",
            seeds_meeting_bar=meets,
        )
    )
    failing = st["failing_seeds"]
    listed = ", ".join(f"${s}$" for s in failing)
    m.append(
        c.word(
            "QSevenAsgFailing",
            not failing,
            "",
            f"The agents of seeds {listed} fall short, and are kept in every statistic.",
            failing=failing,
        )
    )
    fall = st["collapses"]
    k, big = fall["n_collapsed"], fall["largest"]
    if big is None:
        words = ""
    else:
        seeds = ", ".join(f"${s}$" for s in fall["collapsed_seeds"])
        words = (
            f"Collapses: ${k}$ of the ${n}$ agents ({'seed' if k == 1 else 'seeds'} {seeds}). "
            f"The deepest fall is seed "
            f"${big['seed']}$'s: its mean falls from ${fmt(big['peak'], 0)}$ frames (episode "
            f"${big['peak_episode']}$) to ${fmt(big['trough'], 0)}$ (episode "
            f"${big['trough_episode']}$) and ends training at ${fmt(big['final'], 0)}$. Of the "
            f"${k}$: back at ${bar}$ frames or more by the end of training, "
            f"${fall['n_recovered']}$; meeting the bar after training, "
            f"${st['n_collapsed_meeting_bar']}$; at their lowest while $\\varepsilon$ and "
            f"$\\alpha$ still decay, ${a['collapses_during_decay']}$."
        )
    m.append(
        c.word(
            "QSevenAsgCollapseWords",
            k == 0,
            "No agent collapses.",
            words,
            n_collapsed=k,
            largest=big,
        )
    )
    during, decay = a["collapses_during_decay"], fmt_int(a["decay_episodes"])
    floors = (
        f"$\\alpha$ at its floor ${fmt_param(hp['alpha']['end'])}$ and $\\varepsilon$ at "
        f"${fmt_param(hp['epsilon']['end'])}$"
    )
    m.append(
        c.word(
            "QSevenAsgScheduleWords",
            k > 0 and during == 0,
            "The schedules do not prevent it: "
            + ("the collapse bottoms out" if k == 1 else "every collapse bottoms out")
            + f" after episode ${decay}$, with {floors}.",
            ""
            if k == 0
            else f"Of the ${k}$ collapses, ${during}$ bottom out before episode ${decay}$, "
            f"while the schedules still decay, the rest after it, with {floors}.",
            n_collapsed=k,
            during_decay=during,
        )
    )
    c.require(
        "q7-asg-whole-budget",
        all(len(f) == hp["n_episodes"] for f in a["frames_per_episode"]),
        budget=hp["n_episodes"],
    )
    return m


def _search_macros(
    c: Claims, search: dict[str, Any], study: dict[str, Any], asg_hp: dict[str, Any]
) -> list[str]:
    """The search for the assignment's setup; ``asg_hp`` are the chosen setup's settings."""
    asg_alpha, asg_epsilon = asg_hp["alpha"], asg_hp["epsilon"]
    sm, k = search["summary"], search["chosen"]
    rows = search["candidates"]
    n = rows[k]["n_seeds"]
    c.require(
        "q7-search-chosen-is-first",
        rows[k]["seeds_meeting_bar"] == n
        and all(r["seeds_meeting_bar"] < r["n_seeds"] for r in rows[:k])
        and sm["first_meeting_all"] == k,
        chosen=k,
        meeting=[r["seeds_meeting_bar"] for r in rows],
    )
    x = {"discretizer.low[0]", "discretizer.high[0]"}
    c.require(
        "q7-search-chosen-differs-in-x",
        set(sm["closest_differences"]) == x,
        closest=sm["closest"],
        differences=sm["closest_differences"],
    )
    c.require(
        "q7-search-tip-first",
        sm["tip_binned"] == ["cart_position", "pole_angle"],
        binned=sm["tip_binned"],
    )
    c.require(
        "q7-asg-tip-falls-short",
        rows[0]["hyperparameters"]["discretizer"]["binned"] == ["cart_position", "pole_angle"]
        and rows[0]["seeds_meeting_bar"] == sm["tip_meeting"] < rows[0]["n_seeds"],
        meeting=rows[0]["seeds_meeting_bar"],
        seeds=rows[0]["n_seeds"],
    )
    base_hp = rows[0]["hyperparameters"]
    base_disc = base_hp["discretizer"]
    c.require(
        "q7-search-base-schedules",
        base_hp["alpha"] == asg_alpha and base_hp["epsilon"] == asg_epsilon,
        base_alpha=base_hp["alpha_formula"],
        base_epsilon=base_hp["epsilon_formula"],
    )
    confirm = search["confirmation"]
    tune = search["tuning_seeds"]
    base, episodes = search["tuning_eval_seed_base"], study["eval_episodes"]
    return [
        macro("QSevenSearchCandidates", fmt_int(sm["n_candidates"])),
        macro("QSevenSearchBaseGamma", fmt_param(base_hp["gamma"])),
        macro("QSevenSearchBaseEpisodes", fmt_int(base_hp["n_episodes"])),
        macro("QSevenSearchBaseX", fmt_param(base_disc["high"][0])),
        macro("QSevenSearchBaseXDot", fmt_param(base_disc["high"][1])),
        macro("QSevenSearchBaseThetaDot", fmt_param(base_disc["high"][3])),
        macro("QSevenSearchChosen", str(k)),
        macro("QSevenSearchBestBefore", fmt_int(sm["best_before"])),
        macro("QSevenSearchClosest", str(sm["closest"])),
        macro("QSevenSearchTipMeet", fmt_int(sm["tip_meeting"])),
        macro("QSevenSearchTipBest", fmt_int(sm["tip_best_eval_min"])),
        macro("QSevenSearchFrames", fmt_int(sm["training_frames"])),
        macro("QSevenConfirmMeet", fmt_int(confirm["seeds_meeting_bar"])),
        macro("QSevenConfirmSeeds", fmt_int(confirm["n_seeds"])),
        macro("QSevenTuneSeeds", fmt_int(len(tune))),
        macro("QSevenTuneSeedFirst", fmt_int(tune[0])),
        macro("QSevenTuneSeedLast", fmt_int(tune[-1])),
        macro("QSevenTuneEvalFirst", fmt_int(base)),
        macro("QSevenTuneEvalLast", fmt_int(base + episodes - 1)),
    ]


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render Q7(ii)'s macros, tables and claims from ``results['cartpole']``."""
    cp = results["cartpole"]
    c = Claims("q7_cartpole")
    study, hp, a = cp["study"], cp["hyperparameters"], cp["assignment_setup"]
    bar, seeds, total = study["bar_frames"], study["seeds"], cp["frames_total"]
    sens_seeds = study["sensitivity_seeds"]
    m: list[str] = [
        macro("QSevenSeeds", fmt_int(len(seeds))),
        macro("QSevenSeedFirst", str(seeds[0])),
        macro("QSevenSeedLast", str(seeds[-1])),
        macro("QSevenEvalEpisodes", fmt_int(study["eval_episodes"])),
        macro("QSevenEvalSeedFirst", fmt_int(study["eval_seed_base"])),
        macro("QSevenEvalSeedLast", fmt_int(study["eval_seed_base"] + study["eval_episodes"] - 1)),
        macro("QSevenBar", fmt_int(bar)),
        macro("QSevenPathBudget", fmt_int(study["path_budget"])),
        macro("QSevenPublicBudget", fmt_int(study["public_budget"])),
        macro("QSevenSolvedThreshold", fmt_int(hp["solved_threshold"])),
        macro("QSevenSolvedWindow", fmt_int(hp["solved_window"])),
        macro("QSevenAssignmentFrames", fmt_int(hp["assignment_frames"])),
        macro("QSevenMaxFrames", fmt_int(hp["max_episode_steps"])),
        macro("QSevenThetaDeg", fmt(hp["theta_threshold_degrees"], 0)),
        macro("QSevenXThreshold", fmt(hp["x_threshold"], 1)),
        macro("QSevenStudyFrames", fmt_int(total["training"])),
        macro("QSevenStudyAgents", fmt_int(total["agents"])),
        macro("QSevenStudyEvalEpisodes", fmt_int(total["evaluation_episodes"])),
        macro("QSevenGamma", fmt_param(hp["gamma"])),
        macro("QSevenQInit", fmt(hp["q_init"], 2)),
        macro("QSevenAlpha", schedule_tex(hp["alpha"])),
        macro("QSevenEpsilon", schedule_tex(hp["epsilon"])),
        macro("QSevenBins", bins_tex(hp["discretizer"])),
        macro("QSevenStates", fmt_int(hp["discretizer"]["n_states"])),
        macro("QSevenBounds", bounds_tex(hp["discretizer"])),
        macro("QSevenSensSeeds", fmt_int(len(sens_seeds))),
        macro("QSevenSensSeedFirst", str(sens_seeds[0])),
        macro("QSevenSensSeedLast", str(sens_seeds[-1])),
        macro("QSevenSensStride", fmt_int(study["column_seed_stride"])),
        macro("QSevenSensBudget", fmt_int(study["sensitivity_budget"])),
    ]
    m += _run_macros("QSevenOurs", cp, OURS_FIELDS)
    m += _assignment_macros(c, a, bar)
    m += _search_macros(c, cp["assignment_search"], study, a["hyperparameters"])
    m += _path_macros(c, cp["path"])
    m += _run_macros("QSevenNoMirror", cp["no_mirror"], ("AllFiveHundred", "MeetBar"))
    for key, name in PUBLIC_NAMES.items():
        pub = cp["public"][key]
        php = pub["hyperparameters"]
        m += _run_macros(f"QSeven{name}", pub, PUBLIC_FIELDS) + [
            macro(f"QSeven{name}Bins", bins_tex(php["discretizer"])),
            macro(f"QSeven{name}Alpha", schedule_tex(php["alpha"])),
            macro(f"QSeven{name}Epsilon", schedule_tex(php["epsilon"])),
            macro(f"QSeven{name}Gamma", fmt_param(php["gamma"])),
            macro(f"QSeven{name}QInit", fmt_param(php["q_init"])),
        ]
        median = pub["summary"]["episodes_median"]
        ours = cp["summary"]["episodes_median"]
        faster = ours is not None and (median is None or ours < median)
        m.append(
            c.word(
                f"QSevenOursVs{name}",
                faster,
                "fewer",
                "no fewer",
                ours_median=ours,
                public_median=median,
            )
        )
    src, clips = cp["public"]["chan"]["source"], cp["public_clips"]
    m += [
        macro("QSevenPublicOriginalFrames", fmt_int(src["original_max_frames"])),
        macro("QSevenPublicOriginalEnv", escape(src["original_env"])),
        macro("QSevenPublicXDot", fmt_param(clips["x_dot"])),
        macro("QSevenPublicThetaDotDeg", fmt_param(clips["theta_dot_degrees"])),
    ]
    mirrored, twin = cp["stats"]["seeds_all_500"], cp["no_mirror"]["stats"]["seeds_all_500"]
    m.append(
        c.word(
            "QSevenMirrorHelps",
            twin < mirrored,
            "fewer",
            "no fewer",
            mirrored=mirrored,
            no_mirror=twin,
        )
    )
    ours_bins = list(hp["discretizer"]["bins"])
    m += _sensitivity_macros(c, "Mirror", cp["sensitivity"]["mirror"], ours_bins)
    m += _sensitivity_macros(c, "NoMirror", cp["sensitivity"]["no_mirror"], ours_bins)
    columns = [("the assignment's", a["hyperparameters"]), ("ours", hp)] + [
        (escape(cp["public"][k]["source"]["author"]), cp["public"][k]["hyperparameters"])
        for k in cp["public_order"]
    ]
    return {
        "q7_cartpole_macros.tex": "".join(m),
        "q7_hyper_table.tex": _hyper_table(columns),
        "q7_path_table.tex": _path_table(cp["path"]),
        "q7_compare_table.tex": _compare_table(cp),
        "q7_search_table.tex": _search_table(cp["assignment_search"]),
        "claims_q7_cartpole.json": c.record(),
    }
