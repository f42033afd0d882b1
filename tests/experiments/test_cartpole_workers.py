"""Q7(ii): CartPole runs spread over worker processes, each seed its own run."""

from __future__ import annotations

import io
import re
import sys
import traceback
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from bellman.experiments import cartpole, cartpole_workers
from bellman.experiments.cartpole import ours_config


def test_q7_a_seed_is_its_own_run_whatever_runs_beside_it():
    config = ours_config(n_episodes=40, seeds=(4, 7), eval_episodes=5)
    alone = [cartpole.train(config, s) for s in (7, 4)]
    neighbours = config.replace(seeds=(1, 7, 9, 4), mirror=False)
    results = cartpole_workers.run_local([neighbours, config, config])
    for res in results[1:]:  # twice in one call: the same bits again
        for s, a in zip(res.seeds, alone[::-1], strict=True):
            assert s.seed == a.seed and s.q.tobytes() == a.q.tobytes()
            assert_array_equal(s.frames, a.frames)
    assert not np.array_equal(results[0].seeds[1].frames, alone[0].frames)  # mirror=False differs


@pytest.mark.slow  # three processes that each import the package and numba: about 3 s
def test_q7_worker_processes_run_each_seed_alone_on_the_callers_bellman(tmp_path, monkeypatch):
    shadow = tmp_path / "bellman"  # another bellman first on the path must not be the workers'
    shadow.mkdir()
    (shadow / "__init__.py").write_text("raise ImportError('a stale copy')\n")
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    configs = [
        ours_config(n_episodes=8, seeds=(3, 0, 5), eval_episodes=2),
        ours_config(seeds=(2,), n_episodes=4, eval_episodes=1),
    ]
    for config, res in zip(configs, cartpole_workers.run_many(configs, 3), strict=True):
        assert res.config == config
        for s, seed in zip(res.seeds, config.seeds, strict=True):
            (alone,) = cartpole_workers.run_local([config.replace(seeds=(seed,))])[0].seeds
            assert s.seed == seed and s.q.tobytes() == alone.q.tobytes()
            assert_array_equal(s.eval_frames, alone.eval_frames)


@pytest.mark.slow
def test_q7_two_worker_processes_give_the_same_bits_as_one():
    configs = [ours_config(n_episodes=60, seeds=tuple(range(5))), ours_config(seeds=(3,))]
    one, two = cartpole_workers.run_many(configs, 1), cartpole_workers.run_many(configs, 2)
    for a, b in zip(one, two, strict=True):
        for x, y in zip(a.seeds, b.seeds, strict=True):
            assert x.seed == y.seed and x.q.tobytes() == y.q.tobytes()
            assert_array_equal(x.eval_frames, y.eval_frames)


class InProcessWorker:
    """A stand-in for ``subprocess.Popen``: the worker's ``python -c`` code run in this process.

    Its standard input is the bytes written before ``stdin.close()``, its output ``stdout``.
    """

    def __init__(self, args, stdin, stdout, env):
        assert args[:2] == [sys.executable, "-c"] and env[cartpole_workers.WORKER_ENV] == "1"
        self.code, self.returncode, self.stdout = args[2], None, io.BytesIO()
        self.written = io.BytesIO()
        self.stdin = SimpleNamespace(write=self.written.write, close=self._run)

    def _run(self):
        saved = sys.stdin, sys.stdout
        sys.stdin = SimpleNamespace(buffer=io.BytesIO(self.written.getvalue()))
        sys.stdout = SimpleNamespace(buffer=self.stdout)
        try:
            exec(self.code, {})
            self.returncode = 0
        except Exception:
            traceback.print_exc()
            self.returncode = 1  # as an interpreter dying of the error would
        finally:
            sys.stdin, sys.stdout = saved
        self.stdout.seek(0)

    def wait(self):
        """The exit code (the code has run by now)."""
        return self.returncode

    poll = wait


def test_q7_run_many_deals_the_seeds_out_and_gathers_each_in_its_place(monkeypatch):
    monkeypatch.setattr(cartpole_workers.subprocess, "Popen", InProcessWorker)
    configs = [
        ours_config(n_episodes=4, seeds=(3, 0, 5, 8), eval_episodes=2),
        ours_config(seeds=(2,), n_episodes=3, eval_episodes=1),
    ]
    want = cartpole_workers.run_local(configs)
    for workers in (2, 3):
        got = cartpole_workers.run_many(configs, workers)
        for a, b in zip(want, got, strict=True):
            assert b.config == a.config and len(b.seeds) == len(a.seeds)
            for x, y in zip(a.seeds, b.seeds, strict=True):
                assert x.seed == y.seed and x.q.tobytes() == y.q.tobytes()
                assert_array_equal(x.eval_frames, y.eval_frames)


@pytest.mark.parametrize(
    "configs, workers, name",
    [("ours", 1, "configs"), ([ours_config()], 0, "workers"), ([ours_config(), 3], 1, "configs")],
)
def test_q7_run_many_refuses_bad_arguments_by_name(configs, workers, name):
    with pytest.raises(ValueError, match=f"^{re.escape(name)}"):
        cartpole_workers.run_many(configs, workers=workers)


def test_q7_a_failing_worker_process_is_named_in_the_error(tmp_path, monkeypatch):
    broken = tmp_path / "python"  # reads its share, then fails as a crashed worker would
    broken.write_text("#!/bin/sh\ncat > /dev/null\nexit 3\n")
    broken.chmod(0o755)
    monkeypatch.setattr(cartpole_workers.sys, "executable", str(broken))
    config = ours_config(n_episodes=4, seeds=(0, 1), eval_episodes=1)
    with pytest.raises(RuntimeError, match=r"worker process \(1 of 2\).*exit code 3"):
        cartpole_workers.run_many([config], 2)
