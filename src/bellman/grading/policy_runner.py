"""The child process that runs a student's ``policy.py`` on CartPole-v1 (see :mod:`.sandbox`).

Run as ``python -I -B -m bellman.grading.policy_runner`` with its settings (JSON) on stdin and
the working directory a temporary copy of the submission folder. In order, it: reads the
settings and closes stdin; keeps its real stdout for the result and sends everything else
printed to stderr; limits its own memory, CPU time and file sizes (``resource.setrlimit``);
imports gymnasium; installs an audit hook (``sys.addaudithook``) that refuses, and records,
any write, rename or deletion outside the copy, and any new process or network connection;
imports ``policy.py``; runs ``act`` greedily on each seed; and writes one JSON object on the
saved stdout.

The audit hook stops a policy from writing outside its folder by accident or by a plain
``open``; it is not a security boundary against code written to escape it (``ctypes`` can
bypass any in-process hook). Run untrusted submissions inside a container, as Gradescope does.
"""

from __future__ import annotations

import errno
import json
import os
import sys
import traceback

#: Audit events that modify the file system at a path (the path is their first argument; for
#: renames and links both the first and the second are destinations).
_PATH_EVENTS = {
    "os.remove": 1,
    "os.rmdir": 1,
    "os.mkdir": 1,
    "os.chmod": 1,
    "os.chown": 1,
    "os.truncate": 1,
    "os.utime": 1,
    "os.chflags": 1,
    "os.lchflags": 1,
    "os.setxattr": 1,
    "os.removexattr": 1,
    "shutil.rmtree": 1,
    "os.rename": 2,
    "os.link": 2,
    "os.symlink": 2,
    "shutil.copyfile": 2,
    "shutil.copymode": 2,
    "shutil.copystat": 2,
    "shutil.move": 2,
}
_DENIED_EVENTS = (
    "subprocess.Popen",
    "os.system",
    "os.exec",
    "os.posix_spawn",
    "os.spawn",
    "os.fork",
    "os.forkpty",
    "os.kill",
    "os.killpg",
    "pty.spawn",
    "socket.connect",
    "socket.bind",
    "socket.sendto",
    "os.startfile",
)
#: Largest file (and printed output) the policy may write: 64 MB.
FILE_LIMIT = 64 * 1024 * 1024
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_APPEND | os.O_CREAT | os.O_TRUNC


def _limit(memory_mb: int, cpu_seconds: int) -> list[str]:
    """Apply the limits that this platform supports; return those that could not be set."""
    try:
        import resource
    except ImportError:  # Windows: no limits
        return ["resource module unavailable"]
    missing = []
    limits = [
        ("RLIMIT_CPU", cpu_seconds, cpu_seconds + 5),
        ("RLIMIT_FSIZE", FILE_LIMIT, FILE_LIMIT),
    ]
    # RLIMIT_AS bounds the address space on Linux; macOS does not enforce it, RLIMIT_DATA
    # bounds the heap there.
    mem = memory_mb * 1024 * 1024
    limits += [("RLIMIT_AS", mem, mem), ("RLIMIT_DATA", mem, mem)]
    for name, soft, hard in limits:
        kind = getattr(resource, name, None)
        if kind is None:
            missing.append(name)
            continue
        try:
            cur_soft, cur_hard = resource.getrlimit(kind)
            if cur_hard != resource.RLIM_INFINITY:
                hard = min(hard, cur_hard)
                soft = min(soft, hard)
            resource.setrlimit(kind, (soft, hard))
        except (ValueError, OSError):
            missing.append(name)
    return missing


def main() -> int:
    """Run the policy as the JSON on stdin says; the result goes to the saved stdout."""
    args = json.loads(sys.stdin.buffer.read())
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)  # the policy cannot read the settings (the unseen seeds)
    os.close(devnull)
    result_fd = os.dup(1)
    os.dup2(2, 1)  # the student's prints go to stderr, never into the result
    sys.stdout = sys.stderr
    sys.dont_write_bytecode = True

    def finish(result: dict) -> int:
        os.write(result_fd, json.dumps(result).encode())
        os.close(result_fd)
        return 0

    folder = os.path.realpath(os.getcwd())
    _limit(int(args["memory_mb"]), int(args["cpu_seconds"]))

    import gymnasium as gym
    import numpy as np

    env = gym.make("CartPole-v1")
    env.reset(seed=0)  # warm up before the hook: gymnasium's own lazy imports happen here
    violations: list[str] = []

    def inside(path: object) -> bool:
        try:
            p = os.path.realpath(os.fsdecode(path))  # type: ignore[arg-type]
        except (TypeError, ValueError):
            return False
        return p == folder or p.startswith(folder + os.sep)

    def hook(event: str, hook_args: tuple) -> None:
        if event == "open":
            path, mode, flags = (tuple(hook_args) + (None, None, None))[:3]
            if isinstance(path, int) or path is None:
                return
            writing = (isinstance(mode, str) and any(ch in mode for ch in "wax+")) or (
                isinstance(flags, int) and bool(flags & _WRITE_FLAGS)
            )
            if writing and not inside(path):
                violations.append(f"opened {os.fsdecode(path)!r} for writing")
                raise PermissionError(f"policy.py may not write outside its folder: {path}")
        elif event in _PATH_EVENTS:
            for p in hook_args[: _PATH_EVENTS[event]]:
                if not isinstance(p, int) and p is not None and not inside(p):
                    violations.append(f"{event} on {os.fsdecode(p)!r}")
                    raise PermissionError(f"policy.py may not change files outside its folder: {p}")
        elif event.startswith(_DENIED_EVENTS):
            violations.append(f"{event} (starting processes or using the network)")
            raise PermissionError(f"policy.py may not use {event}")

    def refused(stage: str) -> int:
        return finish(
            {
                "status": "refused",
                "reason": f"{stage}: it tried to act outside its "
                f"folder ({'; '.join(violations[:3])})",
            }
        )

    def student_error(stage: str, exc: BaseException) -> int:
        if violations:
            return refused(stage)
        if isinstance(exc, OSError) and exc.errno == errno.EFBIG:
            return finish(
                {
                    "status": "error",
                    "reason": f"{stage}: it wrote more than the {FILE_LIMIT // 2**20} MB a "
                    "file (or its printed output) may hold",
                }
            )
        if isinstance(exc, MemoryError):
            return finish(
                {
                    "status": "error",
                    "reason": f"{stage}: it ran out of memory (limit {args['memory_mb']} MB)",
                }
            )
        frames = [
            f
            for f in traceback.extract_tb(exc.__traceback__)
            if os.path.realpath(f.filename).startswith(folder + os.sep)
        ]
        where = f" (policy.py line {frames[-1].lineno}: {frames[-1].line})" if frames else ""
        text = f"{type(exc).__name__}: {exc}"[:300]
        return finish({"status": "error", "reason": f"{stage}: {text}{where}"})

    sys.addaudithook(hook)
    sys.path.insert(0, folder)
    try:
        import importlib.util

        spec = importlib.util.spec_from_file_location("policy", os.path.join(folder, "policy.py"))
        module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
        sys.modules["policy"] = module
        spec.loader.exec_module(module)  # type: ignore[union-attr]
    except BaseException as exc:  # noqa: BLE001 (anything the student's import raises)
        return student_error("policy.py raised while being imported", exc)
    if violations:
        return refused("while being imported")
    act = getattr(module, "act", None)
    if not callable(act):
        return finish(
            {"status": "error", "reason": "policy.py defines no function act(observation)"}
        )

    frames_per_episode = []
    for j, seed in enumerate(args["seeds"]):
        obs, _ = env.reset(seed=int(seed))
        t = 0
        while True:
            try:
                action = act(np.array(obs, copy=True))
            except BaseException as exc:  # noqa: BLE001
                return student_error(f"act raised in episode {j + 1}, frame {t + 1}", exc)
            if violations:
                return refused(f"in episode {j + 1}")
            if isinstance(action, bool | np.bool_) or not isinstance(action, int | np.integer):
                return finish(
                    {
                        "status": "invalid",
                        "reason": f"act returned {action!r} "
                        f"({type(action).__name__}) in episode {j + 1}, frame {t + 1}; "
                        "expected the int 0 (push left) or 1 (push right)",
                    }
                )
            if int(action) not in (0, 1):
                return finish(
                    {
                        "status": "invalid",
                        "reason": f"act returned {int(action)} in "
                        f"episode {j + 1}, frame {t + 1}; CartPole-v1's actions are 0 "
                        "(push left) and 1 (push right)",
                    }
                )
            obs, _, terminated, truncated, _ = env.step(int(action))
            t += 1
            if terminated or truncated:
                break
        frames_per_episode.append(t)
    if violations:
        return refused("while running")
    return finish({"status": "ok", "frames": frames_per_episode})


if __name__ == "__main__":
    sys.exit(main())
