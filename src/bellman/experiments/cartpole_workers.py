"""Worker processes for CartPole runs: the seeds of many configs spread over the cores.

:func:`run_many` trains and evaluates every seed of every config
(:func:`bellman.experiments.cartpole.train` and :func:`~bellman.experiments.
cartpole_evaluation.trained_result`), dealing each config's seeds round-robin to ``workers``
shares: the last share runs in this process, every other one in a fresh interpreter started for
it (``python -c`` importing this module, configs in and results out pickled over its standard
streams; not ``multiprocessing``, whose spawned children re-run the caller's ``__main__``
script and whose forked ones copy a Jupyter kernel's threads unsafely). Each seed is its own
run, with its own random streams, so the results are the same bits for any ``workers`` and any
other configs beside it; the split only saves time.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

import bellman
from bellman.experiments.cartpole import CartPoleConfig, CartPoleResult, train
from bellman.experiments.cartpole_evaluation import trained_result
from bellman.validation import as_int, fail

#: Processes a study is dealt out to by default: two where the machine has them.
WORKERS = min(2, os.cpu_count() or 1)
#: Set in a worker process's environment: a worker trains its share itself and starts none.
WORKER_ENV = "BELLMAN_CARTPOLE_WORKER"


def run_local(configs: Sequence[CartPoleConfig]) -> list[CartPoleResult]:
    """Every seed of every config trained and evaluated in this process, in order."""
    return [trained_result(c, [train(c, s) for s in c.seeds]) for c in configs]


def serve() -> None:
    """A worker process's main: configs pickled on stdin, their results pickled on stdout."""
    configs = pickle.load(sys.stdin.buffer)
    pickle.dump(run_local(configs), sys.stdout.buffer)
    sys.stdout.buffer.flush()


def _check_configs(configs: Sequence[CartPoleConfig]) -> list[CartPoleConfig]:
    if isinstance(configs, CartPoleConfig | str | bytes) or not isinstance(configs, Sequence):
        raise fail("configs", "a sequence of CartPoleConfig", configs)
    for j, c in enumerate(configs):
        if not isinstance(c, CartPoleConfig):
            raise fail(f"configs[{j}]", "a CartPoleConfig", c)
    return list(configs)


def run_many(configs: Sequence[CartPoleConfig], workers: int | None = None) -> list[CartPoleResult]:
    """Train and evaluate every seed of every config, spread over ``workers`` processes.

    Parameters
    ----------
    configs
        The runs; ``out[c]`` is the result of ``configs[c]``, its seeds in their order.
    workers
        Processes, a positive integer (default :data:`WORKERS`); 1 runs everything here.

    Raises
    ------
    ValueError
        If ``configs`` is not a sequence of :class:`CartPoleConfig` or ``workers`` not a
        positive integer.
    RuntimeError
        If a worker process fails (its error is printed on this process's stderr).
    """
    configs = _check_configs(configs)
    workers = WORKERS if workers is None else as_int(workers, "workers", minimum=1)
    if workers == 1 or os.environ.get(WORKER_ENV):
        return run_local(configs)
    shares: list[list[CartPoleConfig]] = [[] for _ in range(workers)]
    where: list[list[int]] = [[] for _ in range(workers)]  # the config of each share entry
    for index, c in enumerate(configs):
        for w in range(workers):
            if c.seeds[w::workers]:
                where[w].append(index)
                shares[w].append(c.replace(seeds=c.seeds[w::workers]))
    root = str(Path(bellman.__file__).resolve().parents[1])
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]),
        WORKER_ENV: "1",
    }
    code = "from bellman.experiments.cartpole_workers import serve; serve()"
    procs = []
    for w in range(workers - 1):
        if shares[w]:
            proc = subprocess.Popen(
                [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env
            )
            pickle.dump(shares[w], proc.stdin)
            proc.stdin.close()
            procs.append((w, proc))
    seeds_of: list[list] = [[None] * len(c.seeds) for c in configs]
    try:
        done = [(workers - 1, run_local(shares[-1]))]
        for w, proc in procs:
            data = proc.stdout.read()
            if proc.wait() != 0:
                raise RuntimeError(
                    f"a CartPole worker process ({w + 1} of {workers}) failed with exit code "
                    f"{proc.returncode}; its error is printed above"
                )
            done.append((w, pickle.loads(data)))
    finally:
        for _, proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    for w, results in done:
        for index, result in zip(where[w], results, strict=True):
            seeds_of[index][w::workers] = result.seeds
    return [CartPoleResult(c, seeds) for c, seeds in zip(configs, seeds_of, strict=True)]


__all__ = ["WORKERS", "run_local", "run_many", "serve"]
