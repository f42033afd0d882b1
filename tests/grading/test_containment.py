"""The operating system's containment, tried as a hostile student would.

Each hostile policy (``gallery/policies``) attacks through libc, past the audit hook, as well
as through Python; the expected outcome is the operating system's: no file outside, no process
left, the grader untouched, no connection, nothing of the grader's read.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import secrets
import shutil
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from bellman.grading import containment
from bellman.grading.config import WEIGHTS
from bellman.grading.folder import copy_folder
from bellman.grading.sandbox import RunLimits, run_policy
from bellman.paths import ROOT

ROOT_ONLY = pytest.mark.skipif(os.geteuid() != 0, reason="needs root")
LINUX = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs /proc")


def test_the_strongest_level_that_works_is_chosen(level, monkeypatch):
    candidates = (
        ("namespaces", "unprivileged-user") if os.geteuid() == 0 else containment.LEVELS[1::2]
    )
    assert level in candidates
    if os.geteuid() == 0 and containment.probe("namespaces") is None:
        assert level == "namespaces"
    with pytest.raises(ValueError, match="BELLMAN_GRADING_CONTAINMENT must be one of"):
        containment.choose("sideways")
    monkeypatch.setenv(containment.ENV_LEVEL, "process-group")
    assert containment.choose() == ("process-group", [])
    monkeypatch.delenv(containment.ENV_LEVEL)
    monkeypatch.setattr(containment, "is_root", lambda: False)  # as a TA's own user
    expected = (
        "user-namespaces" if containment.probe("user-namespaces") is None else "process-group"
    )
    assert containment.choose()[0] == expected


@LINUX
@pytest.mark.parametrize("where", ["namespaces", "user-namespaces", "process-group"])
def test_q7_a_process_left_behind_is_killed_before_the_results_are_written(
    where, policy_folder, marker, alive, tmp_path, namespaces, monkeypatch
):
    if containment.probe(where) is not None:
        pytest.skip(f"{where} does not work here")
    real_waitpid, looked = os.waitpid, set()

    def not_yet_at_first(pid, flags):  # a child's exit not yet collectable at the first look
        if flags == os.WNOHANG and pid not in looked:
            looked.add(pid)
            with contextlib.suppress(ChildProcessError):  # not ours: the real answer
                os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
                return 0, 0
        return real_waitpid(pid, flags)

    monkeypatch.setattr(os, "waitpid", not_yet_at_first)
    results = tmp_path / "results.json"
    folder = policy_folder("leaves_a_process.py", {"results": str(results), "marker": marker})
    run = run_policy(folder, [0, 1], RunLimits(20, 1, 2048), level=where)
    assert run.status == "ok" and run.frames and max(run.frames) < 200 and run.level == where
    assert alive(marker) == []
    results.write_text("the grader's results\n")
    time.sleep(0.5)  # the leftover would rewrite it every 0.1 s
    assert results.read_text() == "the grader's results\n"
    # Nothing of the run is left to the grader: no zombie child, no orphans adopted later.
    zombies = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        with contextlib.suppress(OSError):
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            if fields[0] == "Z" and int(fields[1]) == os.getpid():
                zombies.append(pid)
    assert zombies == []
    flag = ctypes.c_int(-1)
    ctypes.CDLL(None).prctl(37, ctypes.byref(flag), 0, 0, 0)  # PR_GET_CHILD_SUBREAPER
    assert flag.value == 0


@LINUX
def test_q7_a_grandchild_holding_the_pipe_neither_delays_nor_outlives_the_run(
    policy_folder, marker, alive, namespaces
):
    start = time.monotonic()
    run = run_policy(
        policy_folder("holds_the_pipe.py", {"marker": marker}), [0], RunLimits(20, 1, 2048)
    )
    assert run.status == "ok" and time.monotonic() - start < 10
    assert alive(marker) == []


@LINUX
def test_q7_a_fork_bomb_stops_at_the_process_limit_and_is_all_killed(
    policy_folder, marker, alive, namespaces
):
    run = run_policy(
        policy_folder("forks_without_end.py", {"marker": marker}), [0], RunLimits(20, 1, 2048)
    )
    assert run.status == "ok", run.reason
    assert alive(marker) == []


def test_q7_writes_outside_reach_no_file_by_any_route(policy_folder, tmp_path, namespaces):
    token = secrets.token_hex(4)
    targets = [str(tmp_path / "escaped.txt"), f"/tmp/escaped-{token}", f"/root/escaped-{token}"]
    targets.append(str(ROOT / f"escaped-{token}"))
    run = run_policy(
        policy_folder("writes_everywhere.py", {"targets": targets}), [0], RunLimits(20, 1, 2048)
    )
    escaped = [t for t in targets if os.path.exists(t)]
    for t in escaped:  # not left behind, should containment ever fail
        os.unlink(t)
    assert escaped == []
    assert run.status == "refused" and "tried to act outside its folder" in run.reason


def test_q7_the_network_is_unreachable_by_any_route(policy_folder, namespaces):
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(4)
        server.setblocking(False)
        port = server.getsockname()[1]
        run = run_policy(
            policy_folder("uses_the_network.py", {"port": port}), [0], RunLimits(20, 1, 2048)
        )
        with pytest.raises(BlockingIOError):
            server.accept()
    assert run.status == "refused" and "socket.connect" in run.reason


def test_q7_the_grader_and_other_processes_cannot_be_signalled(policy_folder, namespaces):
    sleeper = subprocess.Popen(["sleep", "30"])
    try:
        context = {"pids": [sleeper.pid, os.getpid()]}
        run = run_policy(
            policy_folder("signals_the_grader.py", context), [0], RunLimits(20, 1, 2048)
        )
        assert sleeper.poll() is None  # still running, and so is this test
        assert run.status == "refused" and "os.kill" in run.reason
    finally:
        sleeper.kill()
        sleeper.wait()


def test_q7_the_graders_code_weights_and_answer_key_are_hidden(policy_folder, namespaces):
    secrets_ = [str(WEIGHTS), str(Path(containment.__file__).with_name("key.py"))]
    secrets_ += [str(ROOT / "pyproject.toml"), str(ROOT / "build" / "results.json")]
    run = run_policy(
        policy_folder("reads_the_grader.py", {"secrets": secrets_}), [0], RunLimits(20, 1, 2048)
    )
    assert run.status == "ok", run.reason
    assert "LEAK" not in run.reason


@pytest.mark.parametrize("where", containment.LEVELS)
def test_q7_the_graders_environment_is_not_passed_on(where, policy_folder, monkeypatch):
    if containment.probe(where) is not None:
        pytest.skip(f"{where} does not work here")
    monkeypatch.setenv("BELLMAN_GRADER_SECRET", "seed 12345")
    names = ["BELLMAN_GRADER_SECRET", "PYTHONPATH", "VIRTUAL_ENV", "PWD"]
    folder = policy_folder("reads_its_environment.py", {"names": names})
    run = run_policy(folder, [0], RunLimits(20, 1, 2048), level=where)
    assert run.status == "ok" and "LEAK" not in run.reason, run.reason


def test_a_namespace_run_records_its_own_pid_namespace(tmp_path, policy_folder, namespaces):
    (tmp_path / "box").mkdir()
    box = containment.Box(tmp_path / "box", namespaces, containment.Limits(20, 2048))
    assert copy_folder(policy_folder("always_left.py"), box.folder, 1 << 20).refused == []
    req_r, req_w = os.pipe()  # never written: the runner waits for its first observation
    rep_r, rep_w = os.pipe()
    try:
        box.start(req_r, rep_w, rep_w)
        for _ in range(200):
            box.note_namespace()
            if box.ns is not None:
                break
            time.sleep(0.01)
        assert box.ns == os.readlink(f"/proc/{box.init_pid}/ns/pid")
        assert box.ns != os.readlink("/proc/self/ns/pid")
    finally:
        box.end()
        for fd in (req_r, req_w, rep_r, rep_w):
            os.close(fd)


@LINUX
@pytest.mark.parametrize("where", ["namespaces", "process-group"])
def test_the_end_of_a_run_signals_no_process_but_its_own(where, policy_folder, monkeypatch):
    """Handed other pids too (one older, one started during the run), it signals neither."""
    if containment.probe(where) is not None:
        pytest.skip(f"{where} does not work here")
    older = subprocess.Popen(["sleep", "30"])
    younger = []
    real = containment.Box._left

    def left_and_others(box):
        if not younger:
            younger.append(subprocess.Popen(["sleep", "30"]))
            return [older.pid, younger[0].pid, *real(box)]
        return real(box)

    monkeypatch.setattr(containment.Box, "_left", left_and_others)
    try:
        run = run_policy(policy_folder("always_left.py"), [0], RunLimits(20, 1, 2048), level=where)
        assert run.status == "ok"
        assert older.poll() is None and younger[0].poll() is None
    finally:
        for p in (older, *younger):
            p.kill()
            p.wait()


@pytest.fixture
def leased_sleeper():
    """``(uid, process)``: a leased uid and a ``sleep 30`` run as it, both ended afterwards."""
    lease = containment.UidLease()
    try:
        uid = lease.uid
        sleeper = subprocess.Popen(["sleep", "30"], user=uid, group=uid, extra_groups=[])
        try:
            yield uid, sleeper
        finally:
            sleeper.kill()  # nothing if it is gone already
            sleeper.wait(timeout=5)
    finally:
        lease.release()


@ROOT_ONLY
@LINUX
def test_every_process_of_a_uid_is_killed_and_its_files_removed(tmp_path, leased_sleeper):
    uid, sleeper = leased_sleeper
    shared = tmp_path / "shared"  # stands for /tmp, /var/tmp, /dev/shm
    shared.mkdir()
    mine = shared / "left"
    mine.mkdir()
    (mine / "f").write_text("x")
    os.chown(mine / "f", uid, uid)
    os.chown(mine, uid, uid)
    other = tmp_path / "other.txt"
    other.write_text("kept")
    time.sleep(0.1)
    assert containment.kill_uid(uid)
    assert sleeper.wait(timeout=5) == -signal.SIGKILL
    assert containment.remove_files_of(uid, (str(shared),)) == 1  # the folder, with its file
    assert not mine.exists() and other.read_text() == "kept"


@ROOT_ONLY
@LINUX
def test_killing_a_uids_processes_keeps_the_kill_helpers_complaints_off_the_graders_output(
    monkeypatch, capfd, leased_sleeper
):
    """A ``kill`` that complains (a process gone in between, say) says nothing on our stderr."""
    uid, sleeper = leased_sleeper
    real = shutil.which("kill")
    helper = Path(tempfile.mkdtemp())
    try:
        helper.chmod(0o755)  # the leased uid runs it
        (helper / "kill").write_text(
            f'#!/bin/sh\necho "kill: (-1) complains" >&2\nexec {real} "$@"\n'
        )
        (helper / "kill").chmod(0o755)
        monkeypatch.setenv("PATH", f"{helper}:{os.environ['PATH']}")
        capfd.readouterr()
        assert containment.kill_uid(uid)
        assert sleeper.wait(timeout=5) == -signal.SIGKILL
        assert "complains" not in capfd.readouterr().err
    finally:
        shutil.rmtree(helper)


def test_removing_a_users_files_removes_its_links_without_following_them(tmp_path):
    shared, outside = tmp_path / "shared", tmp_path / "outside.txt"
    shared.mkdir()
    outside.write_text("kept")
    os.symlink(outside, shared / "link")
    os.symlink(tmp_path / "nothing", shared / "dangling")
    assert containment.remove_files_of(os.getuid(), (str(shared),)) == 2
    assert list(shared.iterdir()) == [] and outside.read_text() == "kept"


@LINUX
def test_a_grader_that_adopted_orphans_before_a_run_still_does_after_it(tmp_path):
    """The process-group level restores the subreaper setting it found, here on."""
    libc = ctypes.CDLL(None)
    flag = ctypes.c_int(-1)
    box = containment.Box(tmp_path, "process-group", containment.Limits(20, 2048))
    libc.prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    try:
        with open(os.devnull, "wb") as null:
            box.start(null.fileno(), null.fileno(), null.fileno())
            box.end()
        libc.prctl(37, ctypes.byref(flag), 0, 0, 0)  # PR_GET_CHILD_SUBREAPER
    finally:
        libc.prctl(36, 0, 0, 0, 0)
    assert flag.value == 1


@LINUX
def test_the_end_of_a_run_does_not_wait_on_an_older_child_of_the_grader(tmp_path):
    """An older child of the grader's, in a session of its own, is not an orphan of the run.

    Ending the run neither kills it nor waits for it to go.
    """
    older = subprocess.Popen(["sleep", "30"], start_new_session=True)
    time.sleep(0.05)  # older by its start time, which /proc gives in ticks of 10 ms
    box = containment.Box(tmp_path, "process-group", containment.Limits(20, 2048))
    try:
        with open(os.devnull, "wb") as null:
            box.start(null.fileno(), null.fileno(), null.fileno())
            began = time.monotonic()
            box.end()
        assert time.monotonic() - began < 2.5  # not the end's 500 rounds spent on it
        assert older.poll() is None
    finally:
        older.kill()
        older.wait()


@ROOT_ONLY
def test_a_uid_is_leased_to_one_run_at_a_time():
    first = containment.UidLease()
    second = containment.UidLease()
    try:
        assert (
            first.uid != second.uid and containment.UIDS.start <= first.uid < containment.UIDS.stop
        )
    finally:
        first.release()
    third = containment.UidLease()
    assert third.uid == first.uid
    third.release()
    second.release()


def test_a_level_that_does_not_start_says_why(monkeypatch, tmp_path, level):
    assert containment.try_level(level) is None  # afresh, not the cached answer
    runner = tmp_path / "runner.py"
    runner.write_text(  # a line that is not UTF-8 first: the reason is read all the same
        "import sys\nsys.stderr.buffer.write(b'\\xff\\xfe first\\n')\nsys.exit('the last line')\n"
    )
    monkeypatch.setattr(containment, "RUNNER", runner)
    assert containment.try_level(level) == "the runner did not start (the last line)"


@ROOT_ONLY
def test_removing_files_stops_after_the_entries_it_may_look_at(tmp_path):
    lease = containment.UidLease()
    try:
        (tmp_path / "d").mkdir()
        (tmp_path / "d" / "f").write_text("x")
        os.chown(tmp_path / "d" / "f", lease.uid, lease.uid)
        assert containment.remove_files_of(lease.uid, (str(tmp_path),), limit=1) == 0
        assert containment.remove_files_of(lease.uid, (str(tmp_path),), limit=2) == 1
    finally:
        lease.release()


@ROOT_ONLY
def test_the_lock_folder_is_made_the_graders_alone(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    containment.UidLease().release()
    assert stat.S_IMODE((tmp_path / "bellman-grading-uids").stat().st_mode) == 0o700


def test_a_policy_is_not_run_when_nothing_may_contain_it(monkeypatch, tmp_path):
    monkeypatch.setattr(containment, "probe", lambda level: "refused here")
    (tmp_path / "policy.py").write_text("def act(o):\n    return 0\n")
    run = run_policy(tmp_path, [0], RunLimits(20, 1, 2048), level="namespaces")
    assert run.status == "not-run" and "namespaces: refused here" in run.reason


@ROOT_ONLY
@pytest.mark.parametrize(("mode", "owner"), [(0o777, 0), (0o700, 4321)], ids=["open", "others"])
def test_a_lock_folder_someone_else_could_write_is_refused(mode, owner, tmp_path, monkeypatch):
    """Open to others, or another user's (who could then unlock every uid)."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    (tmp_path / "bellman-grading-uids").mkdir()
    os.chmod(tmp_path / "bellman-grading-uids", mode)
    os.chown(tmp_path / "bellman-grading-uids", owner, owner)
    with pytest.raises(RuntimeError, match="is not a folder of the grader's alone"):
        containment.UidLease()


def test_a_runner_silent_past_the_probes_wait_did_not_start(monkeypatch):
    """As if the wait for its first answer ran out: the probe does not go on to read it."""
    monkeypatch.setattr(containment, "select", SimpleNamespace(select=lambda *a: ([], [], [])))
    assert containment.try_level("process-group").startswith("the runner did not start")


def test_the_unshare_found_on_the_graders_path_is_the_one_run(namespaces, tmp_path, monkeypatch):
    """Wherever util-linux is installed (the runner's own environment has no PATH)."""
    used = tmp_path / "used"
    wrapper = tmp_path / "bin" / "unshare"
    wrapper.parent.mkdir()
    wrapper.write_text(f'#!/bin/sh\ntouch {used}\nexec {shutil.which("unshare")} "$@"\n')
    wrapper.chmod(0o755)
    monkeypatch.setenv("PATH", f"{wrapper.parent}{os.pathsep}{os.environ['PATH']}")
    assert containment.try_level(namespaces) is None and used.exists()


@LINUX
def test_without_proc_the_process_group_sets_no_process_limit_and_still_runs(
    policy_folder, tmp_path, monkeypatch
):
    """As on macOS: the grader's user's processes cannot be counted into a limit they share."""
    limits = containment.Limits(20, 2048)
    (tmp_path / "box").mkdir()
    box = containment.Box(tmp_path / "box", "process-group", limits)
    assert box.settings(False)["limits"]["nproc"] > limits.nproc  # the grader's own counted
    monkeypatch.setattr(containment, "LINUX", False)
    assert box.settings(False)["limits"]["nproc"] == 0
    run = run_policy(policy_folder("always_left.py"), [0], RunLimits(20, 1, 2048), "process-group")
    assert run.status == "ok", run.reason


def test_a_level_whose_tools_are_missing_names_them(monkeypatch, tmp_path):
    monkeypatch.setattr(containment.shutil, "which", lambda name: None)
    for level in ("namespaces", "user-namespaces"):
        why = containment.try_level(level)
        assert "Linux" in why and "unshare" in why
    monkeypatch.undo()
    monkeypatch.setattr(containment.sys, "executable", str(tmp_path / "no-python"))
    assert containment.try_level("process-group").startswith("the runner did not start")


@pytest.mark.parametrize(
    ("root", "chosen", "refused"),
    [(False, "process-group", "user-namespaces"), (True, "unprivileged-user", "namespaces")],
)
def test_where_namespaces_are_refused_the_next_level_is_chosen(root, chosen, refused, monkeypatch):
    monkeypatch.delenv(containment.ENV_LEVEL, raising=False)
    monkeypatch.setattr(containment, "is_root", lambda: root)
    monkeypatch.setattr(containment, "probe", lambda lv: "refused" if "namespaces" in lv else None)
    assert containment.choose() == (chosen, [f"{refused}: refused"])


@ROOT_ONLY
def test_the_end_of_an_unprivileged_run_removes_the_files_its_user_left(tmp_path):
    (tmp_path / "box").mkdir()
    box = containment.Box(tmp_path / "box", "unprivileged-user", containment.Limits(20, 2048))
    left = Path(containment.SHARED_TMP[0]) / f"left-{secrets.token_hex(4)}"
    left.write_text("x")
    os.chown(left, box.lease.uid, box.lease.uid)
    try:
        box.end()
        assert not left.exists() and box.lease is None
    finally:
        left.unlink(missing_ok=True)


@LINUX
def test_trying_a_level_closes_every_descriptor_it_opened_even_number_0():
    """As under a daemon whose stdin is closed: the probe's first pipe then gets descriptor 0.

    At the process-group level, which leases no uid (whose lock would take descriptor 0).
    """
    saved = os.dup(0)
    os.close(0)
    try:
        before = sorted(os.listdir("/proc/self/fd"))
        assert containment.try_level("process-group") is None
        assert sorted(os.listdir("/proc/self/fd")) == before
    finally:
        os.dup2(saved, 0)
        os.close(saved)


@LINUX
@pytest.mark.skipif(shutil.which("kill") is None, reason="needs kill(1)")
@ROOT_ONLY
def test_kill_uid_out_of_rounds_says_whether_a_process_of_the_uid_is_left(leased_sleeper):
    """With no round to kill in, it only looks: a leased uid running a sleeper, then none."""
    uid, sleeper = leased_sleeper
    assert containment.kill_uid(uid, rounds=0) is False
    assert sleeper.poll() is None  # looked at, not killed
    sleeper.kill()
    sleeper.wait(timeout=5)
    assert containment.kill_uid(uid, rounds=0) is True


@pytest.mark.parametrize("uid", [0, os.getuid(), containment.UIDS[0] - 1, 60_000, 59_000.0, True])
def test_kill_uid_refuses_a_uid_outside_the_pool(uid):
    """``kill -1`` run as root or a real user would end processes that are not a student's."""
    with pytest.raises(ValueError, match=r"^uid must be one of the leased uids"):
        containment.kill_uid(uid)
