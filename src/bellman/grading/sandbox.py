"""Running a student's ``policy.py`` in a separate, limited process (parent side).

:func:`run_policy` copies the submission folder into a fresh temporary directory, starts
:mod:`bellman.grading.policy_runner` there in its own process group with the memory and CPU
limits of the weights file, waits at most the wall-clock time limit (a policy that sleeps uses
no CPU), kills the whole group on expiry, and turns every outcome into a :class:`PolicyRun`
whose ``reason`` a student can act on. The original folder is never written to.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class PolicyRun:
    """The outcome: ``status`` is ok, error, invalid, refused, timeout or crashed."""

    status: str
    frames: tuple[int, ...] = ()
    reason: str = ""


def run_policy(folder: Path, seeds: list[int], time_limit: float, memory_mb: int) -> PolicyRun:
    """Run ``folder/policy.py``'s ``act`` greedily on CartPole-v1, one episode per seed."""
    with tempfile.TemporaryDirectory(prefix="bellman-grade-") as tmp:
        copy = Path(tmp) / "submission"
        shutil.copytree(folder, copy, symlinks=False, ignore=shutil.ignore_patterns("__pycache__"))
        args = json.dumps(
            {
                "seeds": [int(s) for s in seeds],
                "memory_mb": memory_mb,
                "cpu_seconds": max(1, int(time_limit)),
            }
        )
        env = {
            k: v
            for k, v in os.environ.items()
            if k in ("PATH", "HOME", "LANG", "LC_ALL", "TZ", "SYSTEMROOT")
        }
        env.update(
            OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", PYTHONHASHSEED="0"
        )
        # What the policy prints goes to a file outside the copy, which the child's RLIMIT_FSIZE
        # bounds; the settings (with the seeds) arrive on stdin, not on the command line.
        err_path = Path(tmp) / "stderr.txt"
        with err_path.open("wb") as err_file:
            proc = subprocess.Popen(
                [sys.executable, "-I", "-B", "-m", "bellman.grading.policy_runner"],
                cwd=copy,
                env=env,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=err_file,
                start_new_session=True,
            )
            try:
                out, _ = proc.communicate(args.encode(), timeout=time_limit)
            except subprocess.TimeoutExpired:
                _kill_group(proc)
                proc.communicate()
                return PolicyRun(
                    "timeout",
                    reason=f"policy.py did not finish the episodes within {time_limit:g} s (it "
                    "hangs, sleeps or is far too slow)",
                )
            finally:
                _kill_group(proc)
        with err_path.open("rb") as handle:
            handle.seek(max(0, err_path.stat().st_size - 4096))
            err = handle.read()
    try:
        result = json.loads(out.decode() or "null")
    except (json.JSONDecodeError, UnicodeDecodeError):
        result = None
    if isinstance(result, dict) and result.get("status") == "ok":
        return PolicyRun("ok", tuple(int(f) for f in result["frames"]))
    if isinstance(result, dict):
        return PolicyRun(str(result.get("status")), reason=str(result.get("reason")))
    code = proc.returncode
    if code < 0 and -code == getattr(signal, "SIGXCPU", -1):
        why = f"it used more than {time_limit:g} s of CPU time"
    elif code < 0 and -code == getattr(signal, "SIGXFSZ", -1):
        why = "it wrote more than the 64 MB a file (or its printed output) may hold"
    elif code < 0:
        why = f"it was killed by signal {signal.Signals(-code).name} (memory limit {memory_mb} MB?)"
    else:
        tail = err.decode(errors="replace").strip().splitlines()[-1:] or ["no message"]
        why = f"the process exited with status {code} ({tail[0][:200]})"
    return PolicyRun("crashed", reason=f"policy.py crashed: {why}")


def _kill_group(proc: subprocess.Popen) -> None:
    if proc.poll() is None:  # only a live process group of our own child
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
