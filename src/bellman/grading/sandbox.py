"""Running a student's CartPole-v1 agent: the grader steps the environment, the student acts.

:func:`run_policy` copies the submission (:mod:`.folder`), starts the student's
``policy.py`` in a contained process (:mod:`.containment`, :mod:`.policy_runner`) and plays
the episodes itself: its own ``gymnasium.make("CartPole-v1")``, reset from each seed, sends
each observation over a pipe and reads back one action (:mod:`.protocol`), within a time
limit per call and in total. The frames are counted here; nothing the student's process
writes is taken as a result. Every outcome becomes a :class:`PolicyRun` whose ``reason`` a
student can act on. When the run ends, every process of it is killed before this returns.
"""

from __future__ import annotations

import os
import signal
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bellman.grading import containment
from bellman.grading.folder import copy_folder
from bellman.grading.protocol import Channel, Closed, ProtocolError, Timeout

CARTPOLE = "CartPole-v1"


@dataclass(frozen=True)
class RunLimits:
    """Limits of one run: wall-clock time in total and per call, memory, sizes."""

    time_seconds: float
    call_seconds: float
    memory_mb: int
    folder_mb: float = 64
    file_mb: int = 64


@dataclass(frozen=True)
class PolicyRun:
    """The outcome of a run and how it was contained.

    ``status`` is ok, error, invalid, refused, timeout, crashed, protocol, folder or not-run;
    ``frames`` (when ok) one count per seed; ``level`` the containment level.
    """

    status: str
    frames: tuple[int, ...] = ()
    reason: str = ""
    level: str = ""


def make_cartpole() -> Any:
    """The grader's own environment."""
    import gymnasium as gym

    return gym.make(CARTPOLE)


def _text(payload: bytes) -> str:
    return payload.decode("utf-8", errors="replace")


def play(
    channel: Channel,
    seeds: Sequence[int],
    limits: RunLimits,
    make_env: Callable[[], Any],
    clock: Callable[[], float] = time.monotonic,
) -> PolicyRun:
    """Wait for the policy to be ready, then play one episode per seed; count the frames.

    The episodes are played side by side, each in its own ``make_env()`` reset from its
    seed: every round sends the observations of the episodes still running and reads one
    action per observation, in order, stepping each episode's environment. ``channel``
    reaches the policy's process. The total deadline counts from the call (the import
    included); each ``act`` has ``limits.call_seconds`` from the reply before it.
    """
    deadline = clock() + limits.time_seconds
    where = "while policy.py was imported"
    try:
        kind, payload = channel.read(deadline)
        if kind != "R":
            return _answer(kind, payload, where, "imported")
        envs = [make_env() for _ in seeds]
        obs = [env.reset(seed=int(seed))[0] for env, seed in zip(envs, seeds, strict=True)]
        frames = [0] * len(seeds)
        running = list(range(len(seeds)))
        while running:
            channel.send(np.stack([obs[j] for j in running]))
            for j in running:
                where = f"in episode {j + 1}, frame {frames[j] + 1}"
                call_deadline = min(deadline, clock() + limits.call_seconds)
                try:
                    kind, payload = channel.read(call_deadline)
                except Timeout:
                    if call_deadline < deadline:
                        return PolicyRun(
                            "timeout",
                            reason=f"act did not answer within {limits.call_seconds:g} s {where} "
                            f"(each call may take at most {limits.call_seconds:g} s)",
                        )
                    raise
                if kind != "A":
                    return _answer(kind, payload, where, "running")
                obs[j], _, terminated, truncated, _ = envs[j].step(payload[0])
                frames[j] += 1
                if terminated or truncated:
                    obs[j] = None
            running = [j for j in running if obs[j] is not None]
    except Timeout:
        return PolicyRun(
            "timeout",
            reason=f"policy.py did not finish the {len(seeds)} episodes within "
            f"{limits.time_seconds:g} s (it hangs, sleeps or is far too slow; stopped {where})",
        )
    except ProtocolError as exc:
        return PolicyRun(
            "protocol",
            reason=f"its process wrote to the grader's pipe something that is not the "
            f"grader's protocol ({exc}) {where}; print to stdout or stderr instead",
        )
    return PolicyRun("ok", tuple(frames))


def _answer(kind: str, payload: bytes, where: str, stage: str) -> PolicyRun:
    """A reply other than an action, as the student reads it."""
    text = _text(payload)
    if kind == "V":
        return PolicyRun("refused", reason=f"it tried to act outside its folder {where} ({text})")
    if kind == "E" and stage == "imported":
        return PolicyRun("error", reason=f"policy.py raised while being imported: {text}")
    if kind == "E":
        return PolicyRun("error", reason=f"act raised {where}: {text}")
    if kind == "I":
        return PolicyRun(
            "invalid",
            reason=f"act returned {text} {where}; expected the int 0 (push left) or 1 "
            "(push right), CartPole-v1's two actions",
        )
    return PolicyRun("protocol", reason=f"its process answered {kind!r} {where} out of turn")


def _crash(status: int | None, log: bytes, limits: RunLimits) -> str:
    """Why the process ended, from its exit status and the end of what it printed."""
    if status is None:
        return "policy.py stopped answering (its process closed the pipe)"
    if status < 0 and -status == signal.SIGXCPU:
        why = f"it used more than {limits.time_seconds:g} s of CPU time"
    elif status < 0:
        name = signal.Signals(-status).name if -status in signal.valid_signals() else -status
        why = f"it was killed by signal {name} (memory limit {limits.memory_mb} MB?)"
    else:
        tail = log.decode(errors="replace").strip().splitlines()[-1:] or ["no message"]
        why = f"the process exited with status {status} ({tail[0][:200]})"
    return f"policy.py crashed: {why}"


def run_policy(
    folder: Path,
    seeds: Sequence[int],
    limits: RunLimits,
    level: str | None = None,
    make_env: Callable[[], Any] = make_cartpole,
) -> PolicyRun:
    """Run ``folder/policy.py``'s ``act`` on one CartPole-v1 episode per seed, contained.

    ``make_env`` makes one environment per episode (gymnasium's own CartPole-v1).

    ``level`` asks for a containment level (:data:`.containment.LEVELS`); by default the
    strongest that works here. As root with none that works, the policy is not run
    (status ``not-run``, a failure of the grader's, not the student's).
    """
    chosen, why = containment.choose(level)
    if chosen is None:
        return PolicyRun(
            "not-run",
            reason="the grader cannot run policy.py contained on this machine ("
            + "; ".join(why)
            + ")",
        )
    with tempfile.TemporaryDirectory(prefix="bellman-grade-") as tmp:
        box = containment.Box(
            Path(tmp),
            chosen,
            containment.Limits(
                cpu_seconds=max(1, int(limits.time_seconds)),
                memory_mb=limits.memory_mb,
                file_mb=limits.file_mb,
                scratch_mb=limits.file_mb,
            ),
        )
        try:
            copy = copy_folder(folder, box.folder, int(limits.folder_mb * 2**20))
            if copy.incomplete:
                return PolicyRun("folder", reason=f"the folder was not run: {copy.incomplete}")
            log_path = Path(tmp) / "log"
            req_r, req_w = os.pipe()
            rep_r, rep_w = os.pipe()
            with log_path.open("wb") as log:
                try:
                    box.start(req_r, rep_w, log.fileno())
                finally:
                    os.close(req_r)
                    os.close(rep_w)
            channel = Channel(rep_r, req_w)
            try:
                run = play(channel, seeds, limits, make_env)
            except Closed:
                status = box.exit_status(wait=2.0)
                with log_path.open("rb") as handle:
                    handle.seek(max(0, log_path.stat().st_size - 4096))
                    run = PolicyRun("crashed", reason=_crash(status, handle.read(), limits))
            finally:
                os.close(rep_r)
                os.close(req_w)
        finally:
            box.end()
    return PolicyRun(run.status, run.frames, run.reason, chosen)
