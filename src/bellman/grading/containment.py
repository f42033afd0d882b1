"""How the operating system contains the process that runs a student's ``policy.py``.

Four levels, the strongest the platform allows (:func:`choose` starts the runner once at each,
strongest first, and keeps the first that works):

``namespaces`` (root on Linux, ``unshare`` available and allowed; Gradescope runs as root)
    An unprivileged user of its own (a free uid of 59000-59999, locked for the run), new
    mount, PID, network and IPC namespaces: every mount read-only, ``/tmp``, ``/var/tmp``,
    ``/dev/shm``, ``/run``, ``/home``, ``/root``, ``/mnt``, ``/opt``, ``/srv``, ``/media``
    and the grader's project hidden behind empty file systems (the Python installation bound
    back, read-only), the submission read-only, a size-capped scratch file system, no
    network interface; resource limits; no new privileges. When it ends, the namespace and
    every process of that uid are killed.
``user-namespaces`` (not root, Linux with unprivileged user namespaces)
    The same namespaces and mounts, run by the grader's own user with every capability
    dropped; the namespace's processes are killed at the end.
``unprivileged-user`` (root where namespaces are refused, e.g. a container without
    ``CAP_SYS_ADMIN``)
    The uid of its own, resource limits, no new privileges; every process of that uid is
    killed and every file it left in ``/tmp``, ``/var/tmp`` and ``/dev/shm`` is removed at the
    end. Not contained: the network, and reading what other users may read.
``process-group`` (anything else: a TA's laptop, macOS)
    Resource limits and a session of its own, killed at the end (with, on Linux, every
    orphan it left, which the grader adopts as a child subreaper); the submission is a
    read-only temporary copy. Not contained: the network, reading and writing what the
    grader's user may (an audit hook refuses plain attempts, it is no boundary).

As root, when neither of the first two levels works, the policy is not run at all.
``BELLMAN_GRADING_CONTAINMENT=<level>`` asks for one level (and fails if it does not work).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import pwd
import select
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from bellman.paths import ROOT

LEVELS = ("namespaces", "user-namespaces", "unprivileged-user", "process-group")
#: What each level contains, in the words of the staff's note.
CONTAINED = {
    "namespaces": "an unprivileged user in its own mount, PID, network and IPC namespaces "
    "(file systems read-only, no network)",
    "user-namespaces": "its own mount, PID, network and IPC namespaces, without capabilities "
    "(file systems read-only, no network)",
    "unprivileged-user": "an unprivileged user without namespaces (the network is not contained)",
    "process-group": "its own session with resource limits only (the network and the files "
    "of the grader's user are not contained)",
}
ENV_LEVEL = "BELLMAN_GRADING_CONTAINMENT"
RUNNER = Path(__file__).with_name("policy_runner.py")
#: The uids a run may take (each locked while in use; one with a passwd entry is skipped).
UIDS = range(59000, 60000)
HIDDEN = ("/tmp", "/var/tmp", "/dev/shm", "/run", "/home", "/root", "/mnt", "/media", "/opt")
HIDDEN += ("/srv",)
#: Where an ``unprivileged-user`` run may have left files (the world-writable places).
SHARED_TMP = ("/tmp", "/var/tmp", "/dev/shm")
LINUX = sys.platform.startswith("linux")


@dataclass(frozen=True)
class Limits:
    """The child's resource limits."""

    cpu_seconds: int
    memory_mb: int
    file_mb: int = 64
    scratch_mb: int = 64
    nofile: int = 128
    nproc: int = 16


def is_root() -> bool:
    """Whether the grader runs as root."""
    return os.geteuid() == 0


def _procs() -> list[tuple[int, int, int, int, int]]:
    """Every live process (Linux): (pid, ppid, pgid, sid, uid); zombies left out."""
    out = []
    for name in os.listdir("/proc") if LINUX else ():
        if not name.isdigit():
            continue
        try:
            uid = os.stat(f"/proc/{name}").st_uid
            with open(f"/proc/{name}/stat", "rb") as handle:
                stat = handle.read().decode(errors="replace")
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        if fields[0] in "ZX":
            continue
        ppid, pgid, sid = int(fields[1]), int(fields[2]), int(fields[3])
        out.append((int(name), ppid, pgid, sid, uid))
    return out


def _stat(pid: int) -> tuple[int, int, int, int, int] | None:
    """``(ppid, pgid, sid, uid, start)`` of a live process (Linux); ``None`` if gone or a zombie.

    ``start`` is its start time, in clock ticks since boot.
    """
    try:
        uid = os.stat(f"/proc/{pid}").st_uid
        with open(f"/proc/{pid}/stat", "rb") as handle:
            text = handle.read().decode(errors="replace")
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()
    if fields[0] in "ZX":
        return None
    return int(fields[1]), int(fields[2]), int(fields[3]), uid, int(fields[19])


def _lineage(pid: int) -> list[int]:
    """``pid``, its parent, its parent's parent, ... up to the first process."""
    out = [pid]
    while out[-1] > 1 and len(out) < 4096:
        info = _stat(out[-1])
        if info is None:
            break
        out.append(info[0])
    return out


def _reap(pids: set[int], seconds: float = 5.0) -> None:
    """Collect the exit of each of ``pids`` that is a child of ours (killed ones)."""
    end = time.monotonic() + seconds
    for pid in sorted(pids):
        while time.monotonic() < end:
            try:
                done, _ = os.waitpid(pid, os.WNOHANG)
            except ChildProcessError:
                break  # not ours, or already collected
            if done:
                break
            time.sleep(0.005)


def kill_uid(uid: int, rounds: int = 200) -> bool:
    """Kill every process of ``uid``: ``kill -KILL -1`` run as that uid, round after round.

    ``kill(-1)`` signals every process the caller may signal but itself: run as ``uid``, that
    is every process of ``uid``. The helper is ``kill(1)`` started by ``subprocess`` (fork and
    exec in C), not a forked Python: the grader has threads (numpy's), and a forked copy of a
    threaded Python may deadlock. Returns whether none is left (always ``True`` where ``/proc``
    cannot tell). Only a uid of :data:`UIDS` is accepted: ``kill -1`` as any other (root's,
    a user's) would end processes that are not a student's.
    """
    if isinstance(uid, bool) or not isinstance(uid, int) or uid not in UIDS:
        raise ValueError(f"uid must be one of the leased uids {UIDS[0]}-{UIDS[-1]}, got {uid!r}")
    kill = shutil.which("kill")
    if kill is None:
        raise RuntimeError("containment needs kill(1) on PATH to end a uid's processes")
    for _ in range(rounds):
        if LINUX and not any(p[4] == uid for p in _procs()):
            return True
        subprocess.run(
            [kill, "-KILL", "-1"],  # procps' kill takes no "--", nor "-s" before "-1"
            user=uid,
            group=uid,
            extra_groups=[],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            check=False,
        )
        if not LINUX:
            return True
        time.sleep(0.01)
    return not any(p[4] == uid for p in _procs())


def _descendants(roots: set[int], procs: list) -> set[int]:
    """``roots`` and every process below them."""
    out, grew = set(roots), True
    while grew:
        more = {p[0] for p in procs if p[1] in out} - out
        out |= more
        grew = bool(more)
    return out


def remove_files_of(uid: int, roots: tuple[str, ...] = SHARED_TMP, limit: int = 200_000) -> int:
    """Remove every file and folder owned by ``uid`` under ``roots``; return how many."""
    removed, seen = 0, 0
    stack = [r for r in roots if os.path.isdir(r)]
    while stack and seen < limit:
        top = stack.pop()
        try:
            entries = list(os.scandir(top))
        except OSError:
            continue
        for entry in entries:
            seen += 1
            try:
                st = entry.stat(follow_symlinks=False)
            except OSError:
                continue
            is_dir = entry.is_dir(follow_symlinks=False)
            if st.st_uid == uid:
                with contextlib.suppress(OSError):
                    shutil.rmtree(entry.path) if is_dir else os.unlink(entry.path)
                    removed += 1
            elif is_dir:
                stack.append(entry.path)
    return removed


class UidLease:
    """A uid of :data:`UIDS` no other run holds (an ``flock`` in a root-only folder)."""

    def __init__(self) -> None:
        locks = Path(tempfile.gettempdir()) / "bellman-grading-uids"
        locks.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(locks)
        if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.geteuid() or st.st_mode & 0o077:
            raise RuntimeError(f"{locks} is not a folder of the grader's alone: remove it")
        for uid in UIDS:
            try:
                pwd.getpwuid(uid)
                continue  # a real account: never ours
            except KeyError:
                pass
            fd = os.open(locks / str(uid), os.O_CREAT | os.O_RDWR | os.O_NOFOLLOW, 0o600)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            self.uid, self._fd = uid, fd
            kill_uid(uid)  # what a grader killed before it could clean up may have left
            return
        raise RuntimeError(f"every uid of {UIDS.start}-{UIDS.stop - 1} is in use")

    def release(self) -> None:
        """Let another run take the uid."""
        os.close(self._fd)


@dataclass
class Box:
    """One run's working directory, child process and what ending it takes.

    ``tmp`` holds ``runner.py`` (a copy of :data:`RUNNER`), ``submission/`` (the caller's
    read-only copy) and ``scratch/``; in the namespaces the child sees them at
    ``/tmp/submission`` and ``/tmp/scratch``.
    """

    tmp: Path
    level: str
    limits: Limits
    lease: UidLease | None = None
    proc: subprocess.Popen | None = None
    init_pid: int | None = None
    ns: str | None = None
    _killed: set[int] = field(default_factory=set)
    _t0: int | None = None
    _was_subreaper: bool | None = None

    def __post_init__(self) -> None:
        if self.level in ("namespaces", "unprivileged-user"):
            self.lease = UidLease()
        self.tmp.chmod(0o711)  # the child's user may pass through, not list
        shutil.copyfile(RUNNER, self.tmp / "runner.py")
        (self.tmp / "runner.py").chmod(0o444)
        (self.tmp / "scratch").mkdir(mode=0o700)
        if self.lease is not None:
            os.chown(self.tmp / "scratch", self.lease.uid, self.lease.uid)

    @property
    def folder(self) -> Path:
        """Where the caller puts the read-only copy of the submission."""
        return self.tmp / "submission"

    def settings(self, probe: bool) -> dict:
        """What the runner is told (nothing secret: no seed, no key)."""
        uid = self.lease.uid if self.lease else None
        ns = self.level in ("namespaces", "user-namespaces")
        keep = sorted({os.path.realpath(sys.prefix), os.path.realpath(sys.base_prefix)})
        nproc = self.limits.nproc
        if self.lease is None:  # shared with the grader's own user: count what it runs now
            own = [p for p in _procs() if p[4] == os.getuid()]
            nproc = len(own) + self.limits.nproc if own else 0
        return {
            "folder": str(self.folder),
            "scratch": str(self.tmp / "scratch"),
            "namespace": {
                "hide": [*HIDDEN, str(ROOT)],
                "keep": keep,
                "scratch_mb": self.limits.scratch_mb,
            }
            if ns
            else None,
            "uid": uid,
            "gid": uid,
            "drop_caps": self.level == "user-namespaces",
            "limits": {
                "cpu_seconds": self.limits.cpu_seconds,
                "memory_mb": self.limits.memory_mb,
                "file_mb": self.limits.file_mb,
                "nofile": self.limits.nofile,
                "nproc": nproc,
            },
            "probe": probe,
        }

    def start(self, stdin: int, stdout: int, stderr: int, probe: bool = False) -> None:
        """Start the runner, contained as :attr:`level` says."""
        scratch = "/tmp/scratch" if self.level.endswith("namespaces") else str(self.tmp / "scratch")
        env = {
            "LANG": "C.UTF-8",
            "LC_ALL": "C.UTF-8",
            "HOME": scratch,
            "TMPDIR": scratch,
            "PYTHONHASHSEED": "0",
            "PYTHONDONTWRITEBYTECODE": "1",
            "OPENBLAS_NUM_THREADS": "1",
            "OMP_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1",
        }
        cmd = [sys.executable, "-s", "-B", str(self.tmp / "runner.py")]
        cmd.append(json.dumps(self.settings(probe)))
        if self.level.endswith("namespaces"):
            ns = ["--mount", "--net", "--pid", "--ipc", "--fork", "--kill-child", "--mount-proc"]
            if self.level == "user-namespaces":
                ns = ["--user", "--map-root-user", *ns]
            cmd = [shutil.which("unshare") or "unshare", *ns, *cmd]
        elif LINUX and self.level == "process-group":
            self._was_subreaper = _subreaper(True)
        self.proc = subprocess.Popen(
            cmd,
            cwd=self.tmp,
            env=env,
            stdin=stdin,
            stdout=stdout,
            stderr=stderr,
            start_new_session=True,
            close_fds=True,
        )
        first = _stat(self.proc.pid) if LINUX else None
        self._t0 = first[4] if first else None

    def note_namespace(self) -> None:
        """Record the namespace's first process (the runner) and its PID namespace."""
        if self.ns or not (LINUX and self.level.endswith("namespaces") and self.proc):
            return
        with contextlib.suppress(OSError, ValueError, IndexError):
            path = f"/proc/{self.proc.pid}/task/{self.proc.pid}/children"
            self.init_pid = int(Path(path).read_text().split()[0])
            self.ns = os.readlink(f"/proc/{self.init_pid}/ns/pid")

    def exit_status(self, wait: float) -> int | None:
        """The child's own exit status, if it ends within ``wait`` seconds."""
        if self.proc is None:
            return None
        with contextlib.suppress(subprocess.TimeoutExpired):
            return self.proc.wait(timeout=wait)
        return None

    def end(self) -> None:
        """Kill everything the run started and wait until nothing of it is left."""
        self.note_namespace()
        if self.proc is not None:
            with contextlib.suppress(OSError):
                os.killpg(self.proc.pid, signal.SIGKILL)
            if self.init_pid:
                self._signal([self.init_pid])
            for _ in range(500):
                left = self._left()
                if not left:
                    break
                self._signal(left)
                time.sleep(0.01)
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.proc.wait(timeout=10)
            _reap(self._killed - {self.proc.pid})  # the orphans we adopted
        if self._was_subreaper is not None:
            _subreaper(self._was_subreaper)  # as it was: no orphan of others comes to us
            self._was_subreaper = None
        if self.lease is not None:
            kill_uid(self.lease.uid)
            if self.level == "unprivileged-user":
                remove_files_of(self.lease.uid)
            self.lease.release()
            self.lease = None

    def _belongs(self, pid: int) -> bool:
        """Whether ``pid`` is of this run, re-read from ``/proc`` just before it is signalled.

        Independent of :meth:`_left`'s scan, so that neither a reused pid nor a fault in
        the scan can make root signal a process of anyone else: never the grader or its
        ancestors, never a process older than the run; then one of the run's own uid, of
        its PID namespace, or below its first process (or adopted from it).
        """
        info = _stat(pid)
        if self.proc is None or self._t0 is None or info is None or pid <= 1:
            return False
        if pid in _lineage(os.getpid()) or info[4] < self._t0:
            return False
        if self.lease is not None and info[3] == self.lease.uid:
            return True
        with contextlib.suppress(OSError):
            if self.ns is not None and os.readlink(f"/proc/{pid}/ns/pid") == self.ns:
                return True
        up = _lineage(pid)
        # An orphan of the run that we adopted: our child now, outside our session.
        adopted = self.level == "process-group" and up[1:2] == [os.getpid()]
        adopted = adopted and info[2] != os.getsid(0)
        return self.proc.pid in up or self.proc.pid in info[1:3] or adopted

    def _signal(self, pids: list[int]) -> None:
        """SIGKILL each of ``pids`` that :meth:`_belongs` to the run."""
        for pid in pids:
            if self._belongs(pid):
                with contextlib.suppress(OSError):
                    os.kill(pid, signal.SIGKILL)
                self._killed.add(pid)

    def _left(self) -> list[int]:
        """The run's processes still alive (Linux; elsewhere the process group only)."""
        if not LINUX or self.proc is None:
            return []
        procs = _procs()
        pid = self.proc.pid
        roots = {p[0] for p in procs if pid in (p[2], p[3])} | {pid}
        if self.ns:
            for p in procs:
                with contextlib.suppress(OSError):
                    if os.readlink(f"/proc/{p[0]}/ns/pid") == self.ns:
                        roots.add(p[0])
        if self.level == "process-group":  # orphans adopted by us since the start
            mine, session = os.getpid(), os.getsid(0)
            roots |= {
                p[0] for p in procs if p[1] == mine and p[3] != session and _younger(p[0], self)
            }
        alive = {p[0] for p in procs}
        return sorted(_descendants(roots, procs) & alive)


def _younger(pid: int, box: Box) -> bool:
    """Whether ``pid`` started after ``box``'s first process."""
    info = _stat(pid)
    return info is not None and box._t0 is not None and info[4] >= box._t0


def _subreaper(on: bool) -> bool:
    """Adopt (or stop adopting) the orphans of our children; return whether we did before.

    ``PR_SET_CHILD_SUBREAPER``: while a ``process-group`` run lasts, an orphan its process
    leaves (after ``setsid`` and a double fork, say) becomes our child, so that none escapes.
    """
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    before = ctypes.c_int(0)
    with contextlib.suppress(OSError, AttributeError):
        libc.prctl(37, ctypes.byref(before), 0, 0, 0)  # PR_GET_CHILD_SUBREAPER
        libc.prctl(36, int(on), 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    return bool(before.value)


def try_level(level: str) -> str | None:
    """``None`` if the runner starts and answers at ``level`` here, else why it does not."""
    if level.endswith("namespaces") and not (LINUX and shutil.which("unshare")):
        return "needs Linux and unshare (util-linux)"
    if level in ("namespaces", "unprivileged-user") and not is_root():
        return "needs root"
    with tempfile.TemporaryDirectory(prefix="bellman-probe-") as tmp:
        try:
            box = Box(Path(tmp), level, Limits(cpu_seconds=60, memory_mb=2048))
        except (OSError, RuntimeError) as exc:
            return str(exc)
        box.folder.mkdir(mode=0o555)
        req_r, req_w = os.pipe()
        rep_r, rep_w = os.pipe()
        log = (Path(tmp) / "log").open("wb")
        try:
            box.start(req_r, rep_w, log.fileno(), probe=True)
            os.close(rep_w)
            rep_w = -1
            ready, _, _ = select.select([rep_r], [], [], 60)
            answer = os.read(rep_r, 10) if ready else b""
        except OSError as exc:
            answer = str(exc).encode()
        finally:
            box.end()
            log.close()
            for fd in (req_r, req_w, rep_r, rep_w):
                if fd >= 0:
                    os.close(fd)
        if answer.startswith(b"\x00\x00\x00\x01S"):
            return None
        tail = (Path(tmp) / "log").read_bytes()[-300:].decode(errors="replace").strip()
        return f"the runner did not start ({tail.splitlines()[-1] if tail else 'no message'})"


#: :func:`try_level`, once per level and process.
probe = cache(try_level)


def choose(requested: str | None = None) -> tuple[str | None, list[str]]:
    """The strongest level that works here (or ``requested``), and why stronger ones did not.

    ``None`` when nothing works that may run a student's code (as root: only an unprivileged
    user or the namespaces).
    """
    requested = requested or os.environ.get(ENV_LEVEL) or None
    if requested is not None and requested not in LEVELS:
        raise ValueError(f"{ENV_LEVEL} must be one of {', '.join(LEVELS)}, got {requested!r}")
    if requested:
        candidates = [requested]
    elif is_root():
        candidates = ["namespaces", "unprivileged-user"]
    else:
        candidates = ["user-namespaces", "process-group"]
    notes = []
    for level in candidates:
        why = probe(level)
        if why is None:
            return level, notes
        notes.append(f"{level}: {why}")
    return None, notes
