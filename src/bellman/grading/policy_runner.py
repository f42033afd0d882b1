"""The process that holds a student's ``policy.py``: observation in, action out, nothing else.

The grader (:mod:`.sandbox`) starts this file as a script, ``python -s -B policy_runner.py
SETTINGS`` (a copy of it, outside the package), through :mod:`.containment`. It imports
nothing of ``bellman``: where the operating system allows, the grader's code is hidden from
this process. In order, it:

1. keeps the two pipes on file descriptors of its own (requests from the grader on stdin,
   replies on stdout) and sends everything printed to the log file on stderr;
2. as root in new mount, PID, network and IPC namespaces (``SETTINGS["namespace"]``): makes
   every mount read-only, covers ``/tmp``, ``/home``, ``/root``, the project and the other
   paths the grader names with empty file systems, puts the read-only submission at
   ``/tmp/submission`` and a size-capped scratch file system at ``/tmp/scratch``, and binds
   back the Python installation;
3. becomes the unprivileged user of ``SETTINGS["uid"]`` (or, in a user namespace, drops
   every capability), forbids gaining privileges again (``PR_SET_NO_NEW_PRIVS``) and sets its
   resource limits (CPU time, memory, file size, processes, open files, no core dumps);
4. installs an audit hook that refuses and records, in pure Python, any write outside the
   scratch folder, any new process, signal or network connection (a guard against plain
   attempts; the operating system is the boundary), imports ``policy.py`` and answers each
   observation with ``act(observation)``.

Frames on the pipes are a 4-byte big-endian length and that many bytes. Requests: 16 bytes
per observation (four float32 numbers, CartPole-v1's), one per episode the grader plays side
by side. Replies, one per observation and in order, sent as soon as ``act`` returns: ``R``
(ready), ``A`` and one byte 0 or 1 (an action), ``I`` and a description (``act`` returned
something else), ``E`` and a message (``policy.py`` raised), ``V`` and a message (a refused
attempt). The grader
checks every frame and counts nothing this process says: it steps the environment itself.
"""

# mutmut cannot see this file at work: it runs in a child process started from a copy of it,
# so its mutants would only ever be "not covered". Its behaviour is tested through the grader.
# pragma: no mutate start
from __future__ import annotations

import errno
import json
import os
import struct
import sys
import traceback

#: Audit events that change the file system at a path (first argument; renames and links
#: also at the second).
PATH_EVENTS = {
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
DENIED_EVENTS = (
    "subprocess.Popen",
    "os.system",
    "os.exec",
    "os.posix_spawn",
    "os.spawn",
    "os.fork",
    "os.forkpty",
    "os.kill",
    "os.killpg",
    "signal.pthread_kill",
    "pty.spawn",
    "socket.connect",
    "socket.bind",
    "socket.sendto",
    "socket.sendmsg",
    "os.startfile",
)
WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_APPEND | os.O_CREAT | os.O_TRUNC
#: Where the submission and the scratch folder appear inside the namespaces.
NS_FOLDER, NS_SCRATCH = "/tmp/submission", "/tmp/scratch"


def send(fd: int, kind: bytes, payload: bytes = b"") -> None:
    """One reply frame: length, kind, payload."""
    data = struct.pack(">I", 1 + len(payload)) + kind + payload
    while data:
        data = data[os.write(fd, data) :]


def read_exact(fd: int, n: int) -> bytes:
    """``n`` bytes from ``fd``; ``EOFError`` when the grader closed the pipe."""
    out = b""
    while len(out) < n:
        chunk = os.read(fd, n - len(out))
        if not chunk:
            raise EOFError
        out += chunk
    return out


def namespace_setup(ns: dict, folder: str, uid: int | None, gid: int | None) -> None:
    """As root in fresh namespaces: read-only mounts, hidden paths, the two folders."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    rdonly, nosuid, nodev, remount, bind, rec = 1, 2, 4, 32, 4096, 16384

    def mount(src: str | None, target: str, fstype: str | None, flags: int, data: str = ""):
        enc = lambda s: s.encode() if s is not None else None  # noqa: E731
        if libc.mount(enc(src), enc(target), enc(fstype), flags, enc(data) if data else None):
            err = ctypes.get_errno()
            raise OSError(err, f"mount {target}: {os.strerror(err)}")

    keep = [p for p in ns["keep"] if os.path.isdir(p)]
    handles = {p: os.open(p, os.O_PATH) for p in [*keep, folder]}
    # Every mount read-only, keeping its other flags (a user namespace may not clear them).
    kept = {"nodev": nodev, "noexec": 8, "noatime": 1024, "nodiratime": 2048, "relatime": 1 << 21}
    with open("/proc/self/mountinfo") as handle:
        mounts = [(line.split()[4], line.split()[5].split(",")) for line in handle]
    for point, options in sorted(mounts, key=lambda m: len(m[0])):
        flags = sum(v for k, v in kept.items() if k in options)
        point = point.encode().decode("unicode_escape")  # \040 is a space in mountinfo
        try:
            mount(None, point, None, remount | bind | rdonly | nosuid | flags)
        except OSError:
            if point == "/":
                raise
    hides: list[str] = []
    for path in sorted(os.path.realpath(p) for p in ns["hide"] if os.path.isdir(p)):
        if not any(path == h or path.startswith(h.rstrip("/") + "/") for h in hides):
            hides.append(path)  # one under a hidden path is hidden with it
    for path in hides:
        mount("tmpfs", path, "tmpfs", nosuid | nodev, "size=1m,mode=0755")
    os.makedirs(NS_FOLDER, exist_ok=True)
    os.makedirs(NS_SCRATCH, exist_ok=True)
    size = f"size={int(ns['scratch_mb'])}m,nr_inodes=4096,mode=0700"
    owner = f",uid={uid},gid={gid}" if uid is not None else ""
    mount("tmpfs", NS_SCRATCH, "tmpfs", nosuid | nodev, size + owner)
    for path, fd in handles.items():
        target = NS_FOLDER if path == folder else path
        if target != NS_FOLDER and not any(
            path == h or path.startswith(h.rstrip("/") + "/") for h in hides
        ):
            continue  # still visible where it was
        os.makedirs(target, exist_ok=True)
        mount(f"/proc/self/fd/{fd}", target, None, bind | rec)
        mount(None, target, None, remount | bind | rdonly | nosuid | nodev)
        os.close(fd)
    for path in hides:
        mount(None, path, None, remount | rdonly | nosuid | nodev)


def drop_privileges(uid: int | None, gid: int | None, drop_caps: bool) -> None:
    """Become ``uid``/``gid`` with no groups, or drop every capability; no new privileges."""
    if uid is not None:
        os.setgroups([])
        os.setresgid(gid, gid, gid)
        os.setresuid(uid, uid, uid)
    if sys.platform.startswith("linux"):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        if drop_caps:
            for cap in range(64):
                libc.prctl(24, cap, 0, 0, 0)  # PR_CAPBSET_DROP, fails past the last cap
            header = (ctypes.c_uint32 * 2)(0x20080522, 0)  # _LINUX_CAPABILITY_VERSION_3
            data = (ctypes.c_uint32 * 6)()
            if libc.capset(header, data):
                raise OSError(ctypes.get_errno(), "capset")
        if libc.prctl(38, 1, 0, 0, 0):  # PR_SET_NO_NEW_PRIVS
            raise OSError(ctypes.get_errno(), "PR_SET_NO_NEW_PRIVS")


def set_limits(limits: dict) -> None:
    """CPU time, memory, file size, processes, open files; no core files."""
    import resource

    mem = int(limits["memory_mb"]) << 20
    wanted = [
        ("RLIMIT_CPU", int(limits["cpu_seconds"]), int(limits["cpu_seconds"]) + 5),
        ("RLIMIT_FSIZE", int(limits["file_mb"]) << 20, int(limits["file_mb"]) << 20),
        ("RLIMIT_NOFILE", int(limits["nofile"]), int(limits["nofile"])),
        ("RLIMIT_CORE", 0, 0),
        # Linux enforces RLIMIT_AS; macOS does not, RLIMIT_DATA bounds the heap there.
        ("RLIMIT_AS" if sys.platform.startswith("linux") else "RLIMIT_DATA", mem, mem),
    ]
    if limits.get("nproc"):
        wanted.append(("RLIMIT_NPROC", int(limits["nproc"]), int(limits["nproc"])))
    for name, soft, hard in wanted:
        kind = getattr(resource, name)
        _, cur_hard = resource.getrlimit(kind)
        if cur_hard != resource.RLIM_INFINITY:
            hard = min(hard, cur_hard)
            soft = min(soft, hard)
        resource.setrlimit(kind, (soft, hard))


def main() -> int:  # noqa: C901 (one linear story)
    """Set up as SETTINGS (argv[1]) says, then answer the grader until it closes the pipe."""
    settings = json.loads(sys.argv[1])
    req, rep = os.dup(0), os.dup(1)
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.close(devnull)
    os.dup2(2, 1)  # prints go to the log, never into the replies
    sys.dont_write_bytecode = True
    folder, scratch = settings["folder"], settings["scratch"]
    uid, gid = settings["uid"], settings["gid"]
    if settings["namespace"]:
        namespace_setup(settings["namespace"], folder, uid, gid)
        folder, scratch = NS_FOLDER, NS_SCRATCH
    drop_privileges(uid, gid, bool(settings["drop_caps"]))
    set_limits(settings["limits"])
    os.chdir(folder)
    os.environ["HOME"] = os.environ["TMPDIR"] = scratch
    import numpy as np

    if settings["probe"]:
        send(rep, b"R")
        return 0
    folder, scratch = os.path.realpath(folder), os.path.realpath(scratch)
    violations: list[str] = []

    def under(path: object, root: str) -> bool:
        try:
            p = os.path.realpath(os.fsdecode(path))  # type: ignore[arg-type]
        except (TypeError, ValueError):
            return False
        return p == root or p.startswith(root + os.sep)

    def refuse(what: str, path: object) -> None:
        where = "its own folder, which is read-only" if under(path, folder) else "outside"
        violations.append(f"{what} {os.path.basename(os.fsdecode(path))!r} ({where})")
        raise PermissionError(f"policy.py may not write there: {what} ({where})")

    def hook(event: str, args: tuple) -> None:
        if event == "open":
            path, mode, flags = (tuple(args) + (None, None, None))[:3]
            if isinstance(path, int) or path is None:
                return
            writing = (isinstance(mode, str) and any(ch in mode for ch in "wax+")) or (
                isinstance(flags, int) and bool(flags & WRITE_FLAGS)
            )
            if writing and not under(path, scratch):
                refuse("opened for writing", path)
        elif event in PATH_EVENTS:
            for p in args[: PATH_EVENTS[event]]:
                if not isinstance(p, int) and p is not None and not under(p, scratch):
                    refuse(event, p)
        elif event.startswith(DENIED_EVENTS):
            violations.append(f"{event} (starting processes, signals or the network)")
            raise PermissionError(f"policy.py may not use {event}")

    def describe(exc: BaseException) -> str:
        if isinstance(exc, OSError) and exc.errno == errno.EFBIG:
            return (
                f"it wrote more than the {settings['limits']['file_mb']} MB a file "
                "(or its printed output) may hold"
            )
        if isinstance(exc, MemoryError):
            return f"it ran out of memory (limit {settings['limits']['memory_mb']} MB)"
        frames = [
            f
            for f in traceback.extract_tb(exc.__traceback__)
            if os.path.realpath(f.filename).startswith(folder + os.sep)
        ]
        where = (
            f" ({os.path.basename(frames[-1].filename)} line {frames[-1].lineno}: "
            f"{frames[-1].line})"
            if frames
            else ""
        )
        return f"{type(exc).__name__}: {exc}"[:300] + where

    def report(exc: BaseException | None) -> None:
        if violations:
            send(rep, b"V", "; ".join(violations[:3]).encode(errors="replace")[:1000])
        elif exc is not None:
            send(rep, b"E", describe(exc).encode(errors="replace")[:1000])

    sys.addaudithook(hook)
    sys.path.insert(0, folder)
    try:
        import importlib.util

        spec = importlib.util.spec_from_file_location("policy", os.path.join(folder, "policy.py"))
        module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
        sys.modules["policy"] = module
        spec.loader.exec_module(module)  # type: ignore[union-attr]
    except BaseException as exc:  # noqa: BLE001 (whatever the student's import raises)
        report(exc)
        return 0
    act = getattr(module, "act", None)
    if violations:
        report(None)
        return 0
    if not callable(act):
        send(rep, b"E", b"policy.py defines no function act(observation)")
        return 0
    send(rep, b"R")
    while True:
        try:
            (size,) = struct.unpack(">I", read_exact(req, 4))
            batch = np.frombuffer(read_exact(req, size), dtype="<f4").reshape(-1, 4)
        except EOFError:
            return 0
        for row in batch:
            try:
                action = act(row.copy())
            except BaseException as exc:  # noqa: BLE001
                report(exc)
                return 0
            if violations:
                report(None)
                return 0
            if isinstance(action, bool | np.bool_) or not isinstance(action, int | np.integer):
                text = f"{action!r}"[:60] + f" ({type(action).__name__})"
                send(rep, b"I", text.encode(errors="replace"))
                return 0
            if int(action) not in (0, 1):
                send(rep, b"I", str(int(action))[:60].encode())
                return 0
            send(rep, b"A", bytes([int(action)]))


if __name__ == "__main__":
    sys.exit(main())
# pragma: no mutate end
