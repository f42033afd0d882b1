"""``cartpole``: Q7(ii), tabular Q-learning on gymnasium's CartPole-v1."""

from __future__ import annotations

from bellman.schema import Dim, Entry, Section, template

#: The training seeds of one run (the main run: at least 100).
SEEDS = Dim("seeds", "training seeds of one run")
MAIN_SEEDS = Dim("seeds", "training seeds of the main run", minimum=100)
EVAL = 100  # greedy evaluation episodes per seed

_SCHEDULE = [
    Entry("kind", "str", (), "", "the schedule's kind (constant, linear, ...)"),
    Entry("{value,start,end,minimum,ratio,scale,power}", "float", (), "",
          "its parameters, as its kind has them"),
    Entry("steps", "int", (), "episodes", "the episodes over which a linear schedule moves"),
]  # fmt: skip

HYPERPARAMETERS = template("hyperparameters", [
    Entry("env_id", "str", (), "", "the gymnasium environment (CartPole-v1)"),
    Entry("name", "str", (), "", "the configuration's name"),
    Entry("n_episodes", "int", (), "episodes", "training episodes per seed (the budget)"),
    Entry("max_episode_steps", "int", (), "frames", "the environment's frame limit (500)"),
    Entry("gamma", "float", (), "", "the discount"),
    *[Entry(f"{{alpha,epsilon}}.{e.key}", e.kind, e.shape, e.unit,
            "step size and exploration: " + e.meaning) for e in _SCHEDULE],
    Entry("{alpha_formula,epsilon_formula}", "str", (), "", "each as a formula of t, the episode"),
    Entry("q_init", "float", (), "return", "the initial Q of every pair"),
    Entry("mirror", "bool", (), "", "whether each transition is also learned mirrored"),
    Entry("discretizer.variables", "str", (4,), "", "the four observation variables"),
    Entry("discretizer.bins", "int", (4,), "", "bins per variable"),
    Entry("discretizer.{low,high}", "float", (4,), "m, m/s, rad, rad/s",
          "the clipping bounds of each variable"),
    Entry("discretizer.binned", "str", ("*",), "", "the variables with more than one bin"),
    Entry("discretizer.n_states", "int", (), "states", "the number of discrete states"),
    Entry("x_threshold", "float", (), "m", "the cart position that ends an episode"),
    Entry("theta_threshold_degrees", "float", (), "degrees", "the pole angle that ends one"),
    Entry("solved_threshold", "float", (), "frames",
          "solved: the mean of the last solved_window episodes reaches this"),
    Entry("solved_window", "int", (), "episodes", "the window of that mean"),
    Entry("assignment_frames", "int", (), "frames", "the assignment's bar (200)"),
    Entry("eval_episodes", "int", (), "episodes", "greedy evaluation episodes per seed"),
    Entry("eval_seed_base", "int", (), "", "the first evaluation seed"),
    Entry("eval_seeds", "int", (2,), "", "the first and last evaluation seed"),
    Entry("seeds", "int", ("*",), "", "the training seeds"),
    Entry("stop_when_solved", "bool", (), "", "whether a seed stops training once solved"),
])  # fmt: skip

SUMMARY = template("summary", [
    Entry("{n_seeds,n_solved}", "int", (), "seeds", "seeds trained, and seeds solved"),
    Entry("all_solved", "bool", (), "", "every seed solved"),
    Entry("{episodes_best,episodes_q1,episodes_median,episodes_q3,episodes_worst,episodes_mean}",
          "float", (), "episodes", "episodes to solve over the seeds (an unsolved seed counts "
          "as beyond the budget; null where that leaves no number)", nullable=True),
    Entry("{steps_median,steps_worst,steps_mean}", "float", (), "steps",
          "environment steps to solve, the same way", nullable=True),
    Entry("total_training_steps", "int", (), "steps", "environment steps of all seeds"),
    Entry("{eval_mean,eval_min}", "float", (), "frames", "over every evaluation episode"),
    Entry("{eval_mean_per_seed,eval_min_per_seed}", "float", (SEEDS,), "frames",
          "the same per seed"),
    Entry("eval_all_500", "bool", (), "", "every evaluation episode lasts 500 frames"),
    Entry("eval_seeds_all_500", "int", (), "seeds", "seeds whose every evaluation lasts 500"),
    Entry("eval_all_at_least_200", "bool", (), "", "every evaluation episode lasts 200 or more"),
])  # fmt: skip

STATS = template("stats", [
    Entry("{first_reaching_bar,keeping_bar_from}", "int", (SEEDS,), "episodes",
          "per seed, with bar = study.bar_frames: the first training episode (1-based) with at "
          "least bar frames, and the episode from which every later one has them (null if "
          "none)", nullable=True),
    Entry("{first_reaching_bar_median,keeping_bar_from_median}", "float", (), "episodes",
          "their medians (a null seed counts as beyond the budget)", nullable=True),
    Entry("first_reaching_bar_worst", "int", (), "episodes", "the latest first episode",
          nullable=True),
    Entry("{n_reaching_bar,n_keeping_bar}", "int", (), "seeds", "seeds with a number above"),
    Entry("seeds_meeting_bar", "int", (), "seeds",
          "seeds whose every evaluation episode lasts at least bar frames"),
    Entry("every_seed_meets_bar", "bool", (), "", "all of them do"),
    Entry("failing_seeds", "int", ("*",), "", "the seeds that do not"),
    Entry("seeds_all_500", "int", (), "seeds", "seeds whose every evaluation lasts 500"),
    Entry("{eval_min,eval_mean,eval_median_of_seed_means}", "float", (), "frames",
          "the evaluation's minimum, mean and median of the per-seed means"),
    Entry("n_seeds", "int", (), "seeds", "seeds trained"),
    Entry("{training_steps,training_episodes}", "int", (), "steps, episodes",
          "of all seeds together"),
    Entry("collapses", "object", (), "",
          "a seed collapses when the mean of its last window training episodes, after reaching "
          "bar frames, falls to at most fraction of the highest value it had reached"),
    Entry("collapses.fraction", "float", (), "", "the fall that counts (0.5)"),
    Entry("collapses.window", "int", (), "episodes", "the trailing window (100)"),
    Entry("collapses.per_seed", "records", (), "", "per seed, its deepest fall"),
    Entry("collapses.per_seed[].seed", "int", (), "", "the training seed"),
    Entry("collapses.per_seed[].collapsed", "bool", (), "", "whether it collapses"),
    Entry("collapses.per_seed[].{peak,trough,final}", "float", (), "frames",
          "the trailing mean before the deepest fall, at its bottom, and at the end",
          nullable=True),
    Entry("collapses.per_seed[].{peak_episode,trough_episode}", "int", (), "episodes",
          "where the peak and the bottom are (1-based)"),
    Entry("collapses.{n_collapsed,n_recovered}", "int", (), "seeds",
          "seeds that collapse, and of them those whose final trailing mean is back at bar"),
    Entry("collapses.collapsed_seeds", "int", ("*",), "", "the seeds that collapse"),
    Entry("collapses.largest", "object", (), "",
          "the collapsing seed of the largest fall (peak - trough), its per_seed entry; null "
          "if none", nullable=True),
    Entry("collapses.largest.seed", "int", (), "", "its seed"),
    Entry("collapses.largest.collapsed", "bool", (), "", "true"),
    Entry("collapses.largest.{peak,trough,final}", "float", (), "frames", "as per seed"),
    Entry("collapses.largest.{peak_episode,trough_episode}", "int", (), "episodes",
          "as per seed"),
    Entry("n_collapsed_meeting_bar", "int", (), "seeds",
          "collapsing seeds whose greedy policy still meets the bar"),
])  # fmt: skip

CURVES = template("curves", [
    Entry("{frames_median,frames_q1,frames_q3}", "float", ("episodes",), "frames",
          "per training episode, the median and quartiles over every seed of its frames (a "
          "seed that stopped counts with the mean of its last window episodes)"),
    Entry("{trailing_median,trailing_q1,trailing_q3}", "float", ("episodes",), "frames",
          "the same of each seed's mean over its last window episodes"),
    Entry("n_training", "int", ("episodes",), "seeds", "seeds still training"),
    Entry("window", "int", (), "episodes", "the trailing window (100)"),
])  # fmt: skip


def _run() -> list[Entry]:
    """The keys of one run: one configuration trained on many seeds."""
    return [
        Entry("seeds", "int", (SEEDS,), "", "the training seeds"),
        Entry("{episodes_to_solve,env_steps_to_solve}", "int", (SEEDS,), "episodes, steps",
              "per seed, the first episode (environment step) at which the mean of the last "
              "solved_window episodes reaches solved_threshold; null if never", nullable=True),
        Entry("hyperparameters", "object", (), "", "the run's configuration (below)"),
        *HYPERPARAMETERS.at("hyperparameters"),
        Entry("summary", "object", (), "", "what the seeds achieved (below)"),
        *SUMMARY.at("summary"),
        Entry("stats", "object", (), "", "what the report quotes beyond the summary (below)"),
        *STATS.at("stats"),
        Entry("frames_per_episode", "int", (SEEDS, "*"), "frames",
              "frames of every training episode (the performance graph; not kept for every "
              "run)"),
        Entry("greedy_eval_frames", "int", (SEEDS, EVAL), "frames",
              "frames of each greedy evaluation episode after training (not kept for every "
              "run)"),
        Entry("curves", "object", (), "", "learning curves over all seeds (plotted runs only)"),
        *CURVES.at("curves"),
    ]  # fmt: skip


_CONTRACT = ("seeds", "frames_per_episode", "greedy_eval_frames", "hyperparameters")
RUN = template("run", _run())

_MAIN = [
    e.with_(
        shape=tuple(MAIN_SEEDS if d is SEEDS else d for d in e.shape),
        contract=e.key.split(".")[1] in _CONTRACT,
    )
    if e.key.count(".") == 1 else e
    for e in RUN.at("cartpole")
]  # fmt: skip

_SENS = "cartpole.sensitivity.{mirror,no_mirror}"
_SEARCH = "cartpole.assignment_search"
_CANDIDATE = template("candidate", [
    Entry("hyperparameters", "object", (), "", "the candidate's configuration, as a run's"),
    *HYPERPARAMETERS.at("hyperparameters"),
    Entry("n_seeds", "int", (), "seeds", "tuning seeds it was trained on"),
    Entry("{seeds_meeting_bar,seeds_all_500}", "int", (), "seeds",
          "seeds whose greedy policy lasts at least bar_frames (all 500) frames in every "
          "evaluation episode"),
    Entry("eval_min", "int", (), "frames", "the shortest evaluation episode"),
    Entry("eval_min_per_seed", "int", ("*",), "frames", "per seed"),
    Entry("training_frames", "int", (), "frames", "frames of all its training"),
])  # fmt: skip
_OTHER = [
    Entry("cartpole.assignment_setup", "object", (), "",
          "the assignment's own setup (x, x_dot, theta, theta_dot binned, Q0 = 0, epsilon from 1 "
          "decayed linearly, alpha decayed, no mirror, hyperparameters.stop_when_solved false: a "
          "fixed budget), chosen on tuning seeds by the search: a run with curves",
          contract=True),
    Entry("cartpole.no_mirror", "object", (), "",
          "the main configuration without the mirrored updates, same seeds and episodes: a run "
          "without the frames"),
    *RUN.at("cartpole.{assignment_setup,no_mirror}"),
    Entry("cartpole.assignment_setup.median_first_reaching.{bar,full}", "int", (), "episodes",
          "the first episode whose median frames reach study.bar_frames, and 500", nullable=True),
    Entry("cartpole.assignment_setup.edges", "float", (4, "*"), "m, m/s, rad, rad/s",
          "each variable's interior bin edges"),
    Entry("cartpole.assignment_setup.decay_episodes", "int", (), "episodes",
          "the episodes over which alpha and epsilon decay"),
    Entry("cartpole.assignment_setup.collapses_during_decay", "int", (), "seeds",
          "collapses whose lowest point comes within decay_episodes"),
    Entry(_SEARCH, "object", (), "",
          "the search that chose the assignment's setup (experiments/cartpole_search.py), every "
          "candidate on the tuning seeds"),
    Entry(f"{_SEARCH}.tuning_seeds", "int", ("*",), "", "the tuning seeds"),
    Entry(f"{_SEARCH}.{{tuning_eval_seed_base,bar_frames}}", "int", (), "",
          "the first evaluation seed of the search, and its bar (frames)"),
    Entry(f"{_SEARCH}.selection_rule", "str", (), "", "how the setup was chosen"),
    Entry(f"{_SEARCH}.candidates", "records", (), "", "every candidate, in the order tried"),
    Entry(f"{_SEARCH}.candidates[].label", "str", (), "", "what it tried"),
    *_CANDIDATE.at(f"{_SEARCH}.candidates[]"),
    Entry(f"{_SEARCH}.chosen", "int", (), "", "the index of the chosen candidate"),
    Entry(f"{_SEARCH}.confirmation", "object", (), "",
          "the chosen candidate on further tuning seeds (a check that chose nothing)"),
    *_CANDIDATE.at(f"{_SEARCH}.confirmation"),
    Entry(f"{_SEARCH}.rechecked", "bool", (), "",
          "the study re-ran the chosen candidate and got the recorded numbers"),
    Entry(f"{_SEARCH}.summary.{{n_candidates,first_meeting_all,closest,tip_meeting,"
          "tip_best_eval_min,training_frames}", "int", (), "",
          "candidates; the rule applied again; the latest earlier candidate closest to the "
          "chosen one; the first candidate's seeds meeting the bar and its longest per-seed "
          "shortest evaluation; frames of the whole search"),
    Entry(f"{_SEARCH}.summary.best_before", "int", (), "seeds",
          "the most seeds meeting the bar of a candidate before the chosen one", nullable=True),
    Entry(f"{_SEARCH}.summary.closest_differences", "str", ("*",), "",
          "the hyperparameters in which the closest candidate differs"),
    Entry(f"{_SEARCH}.summary.tip_binned", "str", ("*",), "",
          "the variables the first candidate bins"),
    Entry("cartpole.frames_total.{training,evaluation_episodes,runs,agents}", "int", (), "",
          "of the whole study: training frames, evaluation episodes, runs, agents"),
    Entry("cartpole.public.<setup>", "object", (), "",
          "Matthew Chan's (chan) and Ferdinand Muetsch's (mutsch) tabular setups as "
          "re-implemented and measured here, same seeds and evaluation, each seed until solved "
          "or for study.public_budget episodes: a run without the frames, and its source"),
    *RUN.at("cartpole.public.<setup>"),
    Entry("cartpole.public.<setup>.source.{author,title,url,original_env}", "str", (), "",
          "where the setup comes from"),
    Entry("cartpole.public.<setup>.source.original_max_frames", "int", (), "frames",
          "the frame limit of the environment it was written for"),
    Entry("cartpole.public_order", "str", ("*",), "", "the public setups, in report order"),
    Entry("cartpole.public_clips.x_dot", "float", (), "m/s", "their cart-velocity clip"),
    Entry("cartpole.public_clips.theta_dot_degrees", "float", (), "degrees/s",
          "their pole angular-velocity clip"),
    Entry("cartpole.trainer", "str", (), "", "which trainer trained the runs (compiled)"),
    Entry("cartpole.path", "object", (), "",
          "from the assignment's setup to ours, one change per row"),
    Entry("cartpole.path.order", "str", ("*",), "", "the keys of the rows, in order"),
    Entry("cartpole.path.rows[].{key,what}", "str", (), "",
          "the row's key and what changed"),
    Entry("cartpole.path.rows[].episodes_to_solve", "int", (SEEDS,), "episodes",
          "per seed, as in a run", nullable=True),
    *HYPERPARAMETERS.at("cartpole.path.rows[].hyperparameters"),
    *SUMMARY.at("cartpole.path.rows[].summary"),
    *STATS.at("cartpole.path.rows[].stats"),
    Entry("cartpole.path.rows[].change.{seeds_meeting_bar,seeds_all_500,n_solved}", "int", (),
          "seeds", "after row 0: the difference from the previous row"),
    Entry("cartpole.path.rows[].change.{solve_median_ratio,steps_median_ratio,"
          "first_reaching_bar_median_ratio}", "float", (), "",
          "previous / this of the median episodes, steps and first episode reaching the bar; "
          "null when beyond the budget", nullable=True),
    Entry(_SENS, "object", (), "",
          "a bins x alpha grid of the main configuration, with and without the mirror"),
    Entry(f"{_SENS}.bins", "int", ("rows", 4), "", "the bins of each row"),
    Entry(f"{_SENS}.alpha[].kind", "str", (), "", "the step-size schedule of each column"),
    Entry(f"{_SENS}.alpha[].value", "float", (), "", "its value"),
    Entry(f"{_SENS}.alpha_formula", "str", ("columns",), "", "each column's alpha as text"),
    Entry(f"{_SENS}.n_episodes", "int", (), "episodes", "the budget per seed"),
    Entry(f"{_SENS}.seeds", "int", (SEEDS,), "",
          "the seeds of column 0 (column j: + j study.column_seed_stride)"),
    Entry(f"{_SENS}.n_seeds", "int", (), "seeds", "seeds per cell"),
    Entry(f"{_SENS}.episodes_to_solve", "int", ("rows", "columns", SEEDS), "episodes",
          "per cell and seed, null if never", nullable=True),
    Entry(f"{_SENS}.median_episodes", "float", ("rows", "columns"), "episodes",
          "per cell, null if most seeds never solve", nullable=True),
    Entry(f"{_SENS}.{{n_solved,training_steps}}", "int", ("rows", "columns"), "seeds, steps",
          "per cell: seeds solved, environment steps"),
    Entry(f"{_SENS}.{{cells_all_solved,n_cells}}", "int", (), "cells",
          "cells where every seed solved, and cells"),
    Entry(f"{_SENS}.best_cell", "int", (2,), "", "(row, column) of the smallest median"),
    Entry(f"{_SENS}.{{median_min,median_max}}", "float", (), "episodes",
          "the smallest and largest median"),
    Entry("cartpole.study", "object", (), "", "the study's configuration"),
    Entry("cartpole.study.{seeds,sensitivity_seeds,tuning_seeds}", "int", ("*",), "",
          "the seeds of each part (the search that chose the assignment's setup used only "
          "tuning_seeds)"),
    Entry("cartpole.study.sensitivity_bins", "int", ("rows", 4), "", "the grid's rows"),
    Entry("cartpole.study.{eval_episodes,eval_seed_base,tuning_eval_seed_base,"
          "column_seed_stride}", "int", (), "",
          "evaluation episodes, first evaluation seeds, the seed offset between the "
          "sensitivity grid's columns"),
    Entry("cartpole.study.bar_frames", "int", (), "frames", "the bar of the stats"),
    Entry("cartpole.study.recheck", "bool", (), "",
          "whether the study re-ran the search's chosen candidate"),
    Entry("cartpole.study.{path_budget,ours_episodes,public_budget,sensitivity_budget}", "int",
          (), "episodes", "the training budget of each part"),
]  # fmt: skip

SECTION = Section(
    name="cartpole",
    title="Q7(ii): Q-learning on CartPole",
    intro=(
        'Notebook `q7_q_learning`. `gymnasium.make("CartPole-v1")` from gymnasium itself; '
        "episodes are cut at 500 frames. A **frame** is one time step (reward +1); episodes "
        "count training episodes. Keeping the pole up for 200 frames after training is judged "
        "on the greedy policy (epsilon = 0, no learning) over 100 fresh evaluation episodes, "
        "with seeds that training never used, for every training seed. A **run** is one "
        "configuration trained on many seeds; the main run's keys sit at the top of the "
        "section, other runs under their own keys."
    ),
    entries=tuple(_MAIN + _OTHER),
)
