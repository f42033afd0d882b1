"""``make bench``: speed ratios measured side by side in one run, written to build/bench.json.

Usage (from the repository's root, in the project's venv)::

    python benchmarks/bench.py                 # every benchmark
    python benchmarks/bench.py --only NAME     # one of them (repeatable); --list names them

This file is not part of the installed package and nothing in ``src/`` imports it.

A benchmark is a function registered with :func:`benchmark` returning a :class:`BenchResult`
(measurements, and ratios with their goals). Contenders are timed side by side
(:func:`interleaved`: ``A B A B ...``, so a change in the machine's load hits both); a ratio is
the ratio of the medians. Wall-clock times live only here, never in results.json.

The machine's state goes into bench.json too: BLAS build, thread and OpenBLAS variables,
CPUs, memory, and the load average before and after.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bellman import paths
from bellman.envs.gridworld import Gridworld
from bellman.mdp import uniform_policy
from bellman.planning import policy_iteration
from bellman.planning_fast import (
    BlockedSweep,
    policy_evaluation_sparse,
    value_iteration_deterministic,
)
from bellman.reporting.io import atomic_write_json

BENCH_JSON = paths.BUILD / "bench.json"

#: Discount and sup-norm accuracy of every value-iteration benchmark.
GAMMA = 0.9
TOL = 1e-8


@dataclass(frozen=True)
class Ratio:
    """A measured ratio and its goal: met when ``value >= goal`` (``<=`` with ``at_most``).

    ``goal = None``: reported for reference, with no goal.
    """

    value: float
    goal: float | None
    at_most: bool = False
    meaning: str = ""
    unit: str = "x"
    """How the value prints: ``"x"`` for a ratio, ``"s"`` for seconds."""

    @property
    def met(self) -> bool | None:
        """Whether the goal is met (``None`` without a goal)."""
        if self.goal is None:
            return None
        return self.value <= self.goal if self.at_most else self.value >= self.goal

    @property
    def goal_text(self) -> str:
        """The goal as text, ``">= 2"``, ``"<= 2"`` or ``"-"``."""
        if self.goal is None:
            return "-"
        return f"{'<=' if self.at_most else '>='} {self.goal:g}"

    def to_dict(self) -> dict[str, Any]:
        """The ratio as it is written to bench.json."""
        return {
            "value": self.value,
            "goal": self.goal_text,
            "met": self.met,
            "meaning": self.meaning,
            "unit": self.unit,
        }


@dataclass
class BenchResult:
    """What a benchmark returns: named measurements and named ratios."""

    measurements: dict[str, Any] = field(default_factory=dict)
    ratios: dict[str, Ratio] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


BENCHMARKS: dict[str, Callable[[bool], BenchResult]] = {}


def benchmark(
    name: str,
) -> Callable[[Callable[[bool], BenchResult]], Callable[[bool], BenchResult]]:
    """Register ``fn(quick: bool) -> BenchResult`` under ``name`` (the order of registration)."""

    def register(fn: Callable[[bool], BenchResult]) -> Callable[[bool], BenchResult]:
        if name in BENCHMARKS:
            raise ValueError(f"benchmark {name!r} is registered twice")
        BENCHMARKS[name] = fn
        return fn

    return register


def interleaved(
    contenders: dict[str, Callable[[], Any]], repeats: int, warmup: int = 1
) -> dict[str, list[float]]:
    """Wall-clock seconds of ``repeats`` calls of each contender, taken in turn (ABAB...).

    ``warmup`` untimed rounds first (caches, page faults, lazy imports).
    """
    for _ in range(warmup):
        for fn in contenders.values():
            fn()
    times: dict[str, list[float]] = {name: [] for name in contenders}
    for _ in range(repeats):
        for name, fn in contenders.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return times


def median(xs: list[float]) -> float:
    return float(statistics.median(xs))


def _timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def mem_available() -> int:
    """Bytes of memory available to new processes now (``MemAvailable`` of /proc/meminfo)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


# --- value iteration against pymdptoolbox --------------------------------------------------


def _pymdptoolbox_arrays(world: Gridworld) -> tuple[np.ndarray, np.ndarray]:
    """The dense model pymdptoolbox takes: transitions ``(A, S, S)`` and rewards ``(S, A)``."""
    nxt, rew = world.tables()
    n_s, n_a = nxt.shape
    P = np.zeros((n_a, n_s, n_s))
    P[np.arange(n_a)[:, None], np.arange(n_s)[None, :], nxt.T] = 1.0
    return P, rew


def _v_star(world: Gridworld) -> np.ndarray:
    """Exact ``v*``: policy iteration with exact sparse solves (not value iteration)."""
    return policy_iteration(world.to_mdp(GAMMA, sparse=True)).values


def _toolbox_bytes(n: int) -> int:
    """Bytes of pymdptoolbox's dense float64 ``(A, S, S)`` transitions for an n x n grid."""
    return 8 * 4 * (n * n) ** 2


@benchmark("vi_over_pymdptoolbox")
def bench_vi_over_pymdptoolbox(quick: bool) -> BenchResult:
    """Our deterministic value iteration against pymdptoolbox's ValueIteration, equal accuracy.

    Both are asked for sup-norm accuracy ``TOL``: ours through the a-posteriori stopping rule,
    pymdptoolbox through ``epsilon`` (its span rule, ``span(V_t - V_{t-1}) < eps (1-g)/g``);
    both answers are then compared with an exact ``v*``. If pymdptoolbox's error exceeded
    ``TOL``, its ``epsilon`` would be halved until it does not (recorded), so neither side
    is timed at a looser accuracy. Timed: the whole solve as a user calls it (pymdptoolbox:
    constructor, which checks the model and bounds the iterations, plus ``run``; ours: the
    function call, with its validation); ``run`` alone is reported as well.
    """
    try:
        import mdptoolbox.mdp as mdpt
    except ImportError:
        res = BenchResult()
        res.notes.append("pymdptoolbox is not installed (pip install -e '.[bench]'): skipped")
        return res
    res = BenchResult()
    # (goal, interleaved repeats); at 50x50 one pymdptoolbox solve takes seconds.
    sizes = {5: (2.0, 30), 50: (50.0, 2 if quick else 3)}
    for n, (goal, repeats) in sizes.items():
        world = Gridworld(size=n)
        nxt, rew = world.tables()
        P, R = _pymdptoolbox_arrays(world)
        v_star = _v_star(world)
        last: list[Any] = []

        def theirs(eps: float, P=P, R=R, last=last) -> None:
            vi = mdpt.ValueIteration(P, R, GAMMA, epsilon=eps, max_iter=100_000)
            vi.run()
            last[:] = [vi]

        eps = TOL
        while True:
            times = interleaved(
                {
                    "ours": lambda nxt=nxt, rew=rew: value_iteration_deterministic(
                        nxt, rew, GAMMA, tol=TOL
                    ),
                    "pymdptoolbox": lambda eps=eps, theirs=theirs: theirs(eps),
                },
                repeats=repeats,
                warmup=3 if n <= 5 else 0,
            )
            vi = last[0]
            # Equal accuracy: pymdptoolbox's span rule must also have met TOL (else tighten).
            if np.max(np.abs(np.asarray(vi.V) - v_star)) <= TOL:
                break
            eps /= 2.0
        mine = value_iteration_deterministic(nxt, rew, GAMMA, tol=TOL)
        _, constructor_t = _timed(
            lambda P=P, R=R, eps=eps: mdpt.ValueIteration(P, R, GAMMA, epsilon=eps)
        )
        ours_t, theirs_t = median(times["ours"]), median(times["pymdptoolbox"])
        res.measurements[f"{n}x{n}"] = {
            "states": n * n,
            "tol": TOL,
            "pymdptoolbox_epsilon": eps,
            "ours_seconds": ours_t,
            "pymdptoolbox_seconds": theirs_t,
            "pymdptoolbox_constructor_seconds_single_run": constructor_t,
            "ours_iterations": mine.iterations,
            "pymdptoolbox_iterations": int(vi.iter),
            "ours_error": float(np.max(np.abs(mine.values - v_star))),
            "pymdptoolbox_error": float(np.max(np.abs(np.asarray(vi.V) - v_star))),
            "repeats": len(times["ours"]),
            "pymdptoolbox_transition_bytes": int(P.nbytes),
        }
        res.ratios[f"vi_over_pymdptoolbox_{n}x{n}"] = Ratio(
            theirs_t / ours_t,
            goal,
            meaning=f"pymdptoolbox time / ours at {n}x{n}, both within tol = {TOL:g} of v*",
        )
        del P, R, vi, last

    # Where pymdptoolbox stops: its (A, S, S) float64 array must fit in available memory.
    # It is run for real only up to 50x50 (200 MB); the limit is computed, never allocated.
    available = mem_available()
    n_limit = 2
    while _toolbox_bytes(n_limit) <= available:
        n_limit += 1
    ours_at_limit = {}
    for n in (n_limit, 1000):
        nxt, rew = Gridworld(size=n).tables()
        r, t = _timed(lambda nxt=nxt, rew=rew: value_iteration_deterministic(nxt, rew, GAMMA, TOL))
        ours_at_limit[f"{n}x{n}"] = {"states": n * n, "seconds": t, "iterations": r.iterations}
    res.measurements["pymdptoolbox_limit"] = {
        "mem_available_bytes": available,
        "first_size_that_cannot_run": n_limit,
        "its_transition_bytes": _toolbox_bytes(n_limit),
        "largest_size_that_fits": n_limit - 1,
        "ours_there_and_at_1000": ours_at_limit,
    }
    res.notes.append(
        f"pymdptoolbox cannot run from {n_limit}x{n_limit} on: its (A, S, S) array needs "
        f"{_toolbox_bytes(n_limit) / 1e9:.1f} GB > {available / 1e9:.1f} GB available "
        f"(run for real up to 50x50, {_toolbox_bytes(50) / 1e9:.2f} GB); ours "
        f"solves {n_limit}x{n_limit} in {ours_at_limit[f'{n_limit}x{n_limit}']['seconds']:.3f} s "
        f"and 1000x1000 in {ours_at_limit['1000x1000']['seconds']:.2f} s"
    )
    return res


# --- one sweep against the memory-bandwidth limit ------------------------------------------


@benchmark("vi_sweep_over_copy")
def bench_vi_sweep_over_copy(quick: bool) -> BenchResult:
    """One blocked value-iteration sweep at 1000x1000 against copying the bytes it reads.

    The sweep reads ``next_state`` (int32), ``reward`` (float64) and ``v`` and writes
    ``V_{t+1}``, computing the residual ``||V_{t+1} - V_t||_inf`` on the way; the baseline is
    ``numpy.copyto`` of a buffer of as many bytes as the sweep reads. The plain numpy sweep
    ``(R + gamma v[next]).max(1)`` (with its residual) is timed alongside for reference.
    """
    n = 1000
    nxt, rew = Gridworld(size=n).tables()
    n_s, n_a = nxt.shape
    sweep = BlockedSweep.build(nxt, rew, GAMMA, 16_384)
    v = np.random.default_rng(0).random(n_s)
    out, work, diff = np.empty(n_s), np.empty((n_a, sweep.block)), np.empty(sweep.block)
    nbytes = sweep.next_t.nbytes + sweep.reward_t.nbytes + v.nbytes
    src = np.ones(nbytes, dtype=np.uint8)
    dst = np.empty_like(src)

    def plain() -> float:
        v_new = (rew + GAMMA * v[nxt]).max(axis=1)
        return float(np.max(np.abs(v_new - v)))

    times = interleaved(
        {
            "sweep": lambda: sweep.sweep(v, out, work, diff),
            "copy": lambda: np.copyto(dst, src),
            "plain_numpy_sweep": plain,
        },
        repeats=10 if quick else 25,
        warmup=2,
    )
    t_sweep, t_copy, t_plain = (median(times[k]) for k in ("sweep", "copy", "plain_numpy_sweep"))
    res = BenchResult()
    res.measurements["1000x1000"] = {
        "states": n_s,
        "bytes_read_per_sweep": int(nbytes),
        "sweep_seconds": t_sweep,
        "copy_seconds": t_copy,
        "plain_numpy_sweep_seconds": t_plain,
        "sweep_read_bandwidth_GBps": nbytes / t_sweep / 1e9,
        "copy_bandwidth_GBps": nbytes / t_copy / 1e9,
        "block": sweep.block,
        "repeats": len(times["sweep"]),
    }
    res.ratios["vi_sweep_over_copy"] = Ratio(
        t_sweep / t_copy, 2.0, at_most=True, meaning="one blocked sweep / copying its input bytes"
    )
    res.ratios["plain_sweep_over_copy"] = Ratio(
        t_plain / t_copy,
        None,
        meaning="reference: the plain numpy gather sweep / the same copy",
    )
    return res


# --- exact evaluation and value iteration at a million states ---------------------------------


@benchmark("planning_at_scale")
def bench_planning_at_scale(quick: bool) -> BenchResult:
    """Wall-clock of building and solving the 1000x1000 gridworld (one run each).

    Sparse model build, value iteration (blocked, deterministic tables), exact evaluation of
    the uniform policy by sparse LU and by GMRES. The deterministic cost measures of the same
    solves are in the report's appendix (``notebooks/appendix_scale.ipynb``).
    """
    n = 300 if quick else 1000
    world = Gridworld(size=n)
    res = BenchResult()
    m: dict[str, Any] = {"size": n, "states": n * n}
    (nxt, rew), m["tables_seconds"] = _timed(world.tables)
    vi, m["value_iteration_seconds"] = _timed(
        lambda: value_iteration_deterministic(nxt, rew, GAMMA, TOL)
    )
    m["value_iteration_sweeps"] = vi.iterations
    mdp, m["sparse_mdp_build_seconds"] = _timed(lambda: world.to_mdp(GAMMA, sparse=True))
    pi = uniform_policy(mdp)
    kr, m["gmres_seconds"] = _timed(lambda: policy_evaluation_sparse(mdp, pi, "gmres", TOL))
    lu, m["splu_seconds"] = _timed(lambda: policy_evaluation_sparse(mdp, pi, "splu", TOL))
    m["gmres_matvecs"], m["gmres_error_bound"] = kr.matvecs, kr.error_bound
    m["splu_factor_nnz"], m["splu_error_bound"] = lu.factor_nnz, lu.error_bound
    m["splu_vs_gmres_max_difference"] = float(np.max(np.abs(lu.values - kr.values)))
    res.measurements[f"{n}x{n}"] = m
    return res


# --- CartPole: the compiled Q-learning trainer ---------------------------------------------

#: Sub-environments of gymnasium's raw vector env in the comparison (the issue's baseline).
RAW_VEC_ENVS = 1000
#: The trainer's workload: ``ours_config`` seeds and episodes (about 450 frames per episode),
#: about the size of the Q7 study (~1.6e8 frames), so that the worker processes' start-up
#: (numba's import and its cache, ~2-3 s on a loaded machine) weighs as it does there.
BENCH_SEEDS = 1000
BENCH_EPISODES = 200
#: Vector steps of the raw env per timed run (its speed is steady from the first hundred).
RAW_VECTOR_STEPS = 10_000


@benchmark("trainer_over_raw_vec")
def bench_trainer_over_raw_vec(quick: bool) -> BenchResult:
    """Learned frames per second of the compiled trainer over gymnasium's raw vector env.

    The trainer: :func:`bellman.experiments.cartpole_workers.run_many` training
    ``BENCH_SEEDS`` seeds of ``ours_config`` (mirrored updates) for ``BENCH_EPISODES``
    episodes, no evaluation, on the default worker processes (their start-up included) and,
    for reference, in this process alone. The limit: ``gymnasium.make_vec("CartPole-v1",
    num_envs=RAW_VEC_ENVS)`` stepped with uniformly random actions and nothing else,
    ``RAW_VECTOR_STEPS`` vector steps. Timed in turn (ABAB...), in wall-clock seconds and, for
    the two single-process contenders, in CPU seconds too (which a loaded machine moves less).
    """
    import gymnasium as gym

    from bellman.experiments.cartpole import ours_config
    from bellman.experiments.cartpole_workers import WORKERS, run_many

    n_seeds, n_episodes = (40, 50) if quick else (BENCH_SEEDS, BENCH_EPISODES)
    cfg = ours_config(seeds=tuple(range(n_seeds)), n_episodes=n_episodes, eval_episodes=0)
    trained = run_many([cfg], workers=1)[0]  # untimed: compiles (or loads) and counts frames
    n_frames = sum(int(s.frames.sum()) for s in trained.seeds)
    n_raw = 500 if quick else RAW_VECTOR_STEPS
    cpu: dict[str, list[float]] = {"one": [], "raw": []}

    def raw() -> None:
        t0 = time.process_time()
        env = gym.make_vec(
            "CartPole-v1", num_envs=RAW_VEC_ENVS, vectorization_mode="vector_entry_point"
        )
        rng = np.random.default_rng(0)
        env.reset(seed=0)
        for _ in range(n_raw):
            env.step(rng.integers(0, 2, size=RAW_VEC_ENVS))
        env.close()
        cpu["raw"].append(time.process_time() - t0)

    def one() -> None:
        t0 = time.process_time()
        run_many([cfg], workers=1)
        cpu["one"].append(time.process_time() - t0)

    contenders = {"trainer": lambda: run_many([cfg]), "trainer_one_process": one, "raw": raw}
    times = interleaved(contenders, repeats=2 if quick else 3, warmup=0)
    tt, t1, tr = (median(times[k]) for k in contenders)
    speed, speed1, speed_raw = n_frames / tt, n_frames / t1, n_raw * RAW_VEC_ENVS / tr
    cpu_ratio = (median(cpu["raw"]) / (n_raw * RAW_VEC_ENVS)) / (median(cpu["one"]) / n_frames)
    res = BenchResult()
    res.measurements["cartpole"] = {
        **dict(seeds=n_seeds, episodes_per_seed=n_episodes, workers=WORKERS),
        **dict(learned_frames=n_frames, raw_vec_envs=RAW_VEC_ENVS, raw_vector_steps=n_raw),
        **dict(trainer_seconds=tt, trainer_one_process_seconds=t1, raw_seconds=tr),
        "trainer_frames_per_second": speed,
        "trainer_one_process_frames_per_second": speed1,
        "raw_steps_per_second": speed_raw,
        "repeats": len(times["trainer"]),
    }
    res.ratios["trainer_over_raw_vec"] = Ratio(
        speed / speed_raw,
        3.0,
        meaning=f"learned frames per second of the trainer ({WORKERS} processes) / steps per "
        f"second of gymnasium's raw vector env ({RAW_VEC_ENVS} sub-envs, random actions)",
    )
    res.ratios["trainer_one_process_over_raw_vec"] = Ratio(
        speed1 / speed_raw, None, meaning="reference: the same with the trainer on one process"
    )
    res.ratios["trainer_one_process_cpu_over_raw_vec"] = Ratio(
        cpu_ratio, None, meaning="reference: the same per CPU-second of each (one process each)"
    )
    return res


@benchmark("q7_notebook_and_report")
def bench_q7_notebook_and_report(quick: bool) -> BenchResult:
    """Seconds of the Q7 notebook (cold and warm) and of ``make report`` from a built venv.

    In a fresh clone of HEAD (in a temporary folder; its venv built first, untimed, from the
    lock): ``make build/notebooks/q7_q_learning.ipynb`` twice, the first run compiling the
    trainer (the cold run: numba's cache in the new venv is empty) and the second loading it;
    then ``build/`` removed and ``make report`` (every notebook, ``JOBS`` at a time,
    results.json, the LaTeX run). Goals: 30 s for the Q7 notebook, 90 s for the report.
    Uncommitted changes are not in the clone; ``--quick`` or no ``latexmk`` skips it.
    """
    import shutil
    import subprocess
    import tempfile

    res = BenchResult()
    if quick or shutil.which("latexmk") is None:
        res.notes.append("skipped: --quick" if quick else "skipped: latexmk is not installed")
        return res
    with tempfile.TemporaryDirectory(prefix="bellman-bench-") as tmp:
        clone = f"{tmp}/clone"
        subprocess.run(["git", "clone", "--quiet", str(paths.ROOT), clone], check=True)

        def make(*targets: str) -> float:
            start = time.perf_counter()
            quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            subprocess.run(["make", "-C", clone, *targets], check=True, **quiet)
            return time.perf_counter() - start

        make("venv")
        notebook = "build/notebooks/q7_q_learning.ipynb"
        cold = make(notebook)
        Path(clone, notebook).unlink()
        q7 = make(notebook)
        shutil.rmtree(f"{clone}/build")
        report = make("report")
    res.measurements["q7_notebook_and_report"] = dict(
        q7_notebook_cold_seconds=cold, q7_notebook_seconds=q7, report_seconds=report
    )
    for name, value, goal, meaning in [
        ("q7_notebook_seconds", q7, 30.0, "the Q7 notebook alone (compiled code cached)"),
        ("q7_notebook_cold_seconds", cold, None, "reference: its first run in a new venv"),
        ("report_seconds", report, 90.0, "make report from a built venv, no build/"),
    ]:
        res.ratios[name] = Ratio(value, goal, at_most=True, meaning=meaning, unit="s")
    return res


# --- the machine ---------------------------------------------------------------------------------

_ENV_PREFIXES = ("OPENBLAS", "OMP_", "MKL_", "BLIS_", "GOTO", "NUMEXPR", "VECLIB", "NPY_")


def machine() -> dict[str, Any]:
    """What the timings depend on: CPUs, memory, BLAS build, thread variables, load."""
    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]
    except Exception as exc:  # noqa: BLE001 (numpy's config format is not an API promise)
        blas = {"error": repr(exc)}
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = None
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
        "processor": platform.processor(),
        "cpu_count": os.cpu_count(),
        "cpus_usable": affinity,
        "mem_available_bytes": mem_available(),
        "blas": blas,
        "environment": {k: v for k, v in sorted(os.environ.items()) if k.startswith(_ENV_PREFIXES)},
        "load_average": list(os.getloadavg()),
    }


def _table(results: dict[str, BenchResult]) -> str:
    lines = [f"{'ratio':<44} {'value':>9}  {'goal':>8}  met", "-" * 70]
    for res in results.values():
        for name, r in res.ratios.items():
            met = {None: "-", True: "yes", False: "NO"}[r.met]
            lines.append(f"{name:<44} {r.value:>8.2f}{r.unit:<2} {r.goal_text:>8}  {met}")
    for name, res in results.items():
        for note in res.notes:
            lines.append(f"[{name}] {note}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks, print the table, write ``build/bench.json`` atomically."""
    parser = argparse.ArgumentParser(prog="python benchmarks/bench.py", description=__doc__)
    parser.add_argument("--only", action="append", choices=list(BENCHMARKS), help="run only")
    parser.add_argument("--quick", action="store_true", help="smaller sizes, fewer repeats")
    parser.add_argument("--list", action="store_true", help="list the benchmarks and exit")
    args = parser.parse_args(argv)
    if args.list:
        print("\n".join(BENCHMARKS))
        return 0
    names = args.only or list(BENCHMARKS)
    before = machine()
    results: dict[str, BenchResult] = {}
    seconds: dict[str, float] = {}
    for name in names:
        print(f"running {name} ...", file=sys.stderr, flush=True)
        results[name], seconds[name] = _timed(lambda name=name: BENCHMARKS[name](args.quick))
    out = {
        "machine": before,
        "load_average_after": list(os.getloadavg()),
        "quick": bool(args.quick),
        "timing": "medians of interleaved repetitions (ABAB...); ratios are ratios of medians",
        "benchmarks": {
            name: {
                "measurements": res.measurements,
                "ratios": {k: r.to_dict() for k, r in res.ratios.items()},
                "notes": res.notes,
                "wall_seconds": seconds[name],
            }
            for name, res in results.items()
        },
    }
    out = _finite(out)
    atomic_write_json(BENCH_JSON, out)
    print(_table(results))
    print(f"wrote {BENCH_JSON}")
    return 0


def _finite(obj: Any) -> Any:
    """JSON has no infinity: goals of reference-only ratios become ``None``."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


if __name__ == "__main__":
    raise SystemExit(main())
