"""Playing CartPole against a student's policy: the grader steps, counts and times everything."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from bellman.grading import containment
from bellman.grading.protocol import Closed, ProtocolError, Timeout
from bellman.grading.sandbox import PolicyRun, RunLimits, play, run_policy

LIMITS = RunLimits(time_seconds=20, call_seconds=1, memory_mb=2048)


def make():
    return gym.make("CartPole-v1")


POLICIES = {
    "balances": lambda o: int(o[2] + 0.5 * o[3] > 0),
    "leans": lambda o: int(o[2] > 0.02),
    "left": lambda o: 0,
}


def direct_frames(policy, seeds):
    """Each seed's episode played the plain way, one after the other, in this process."""
    out = []
    for seed in seeds:
        env = gym.make("CartPole-v1")
        obs, _ = env.reset(seed=seed)
        t, done = 0, False
        while not done:
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            t += 1
            done = terminated or truncated
        out.append(t)
    return out


class FakeChannel:
    """A policy's process in this one: ``script`` gives the reply to each call (or raises)."""

    def __init__(self, policy=None, script=None, ready=("R", b"")):
        self.policy, self.script = policy, dict(script or {})
        self.prelude = [("S", b""), ready]
        self.pending, self.calls, self.batches = [], 0, []

    def send(self, obs):
        """Keep the observations to answer."""
        self.batches.append(len(obs))
        self.pending += list(np.asarray(obs, dtype=np.float32))

    def read(self, deadline):
        """The scripted reply to this call, else the policy's action."""
        if self.prelude:
            return self.prelude.pop(0)
        self.calls += 1
        reply = self.script.get(self.calls)
        if isinstance(reply, Exception):
            raise reply
        obs = self.pending.pop(0)
        return reply or ("A", bytes([self.policy(obs) if self.policy else 0]))


@pytest.mark.parametrize("name", sorted(POLICIES))
def test_q7_frames_counted_side_by_side_equal_episodes_played_one_by_one(name):
    seeds = [3, 1, 4, 1, 5]
    run = play(FakeChannel(POLICIES[name]), seeds, LIMITS, make)
    assert run == PolicyRun("ok", tuple(direct_frames(POLICIES[name], seeds)))


def test_q7_each_round_sends_the_episodes_still_running():
    channel = FakeChannel(POLICIES["leans"])
    run = play(channel, [0, 1, 2], LIMITS, make)
    frames = np.asarray(run.frames)
    assert channel.batches == [int(np.sum(frames > t)) for t in range(max(frames))]


@pytest.mark.parametrize(
    ("script", "status", "phrase"),
    [
        ({1: ("I", b"2")}, "invalid", "act returned 2 in episode 1, frame 1; expected the int 0"),
        ({4: ("E", b"ValueError: x")}, "error", "act raised in episode 1, frame 2: ValueError: x"),
        (
            {3: ("V", b"os.kill")},
            "refused",
            "tried to act outside its folder in episode 3, frame 1",
        ),
        ({2: ("R", b"")}, "protocol", "answered 'R' in episode 2, frame 1 out of turn"),
        ({2: ProtocolError("a frame of 9 bytes")}, "protocol", "(a frame of 9 bytes) in episode 2"),
    ],
)
def test_q7_a_reply_other_than_an_action_ends_the_run_with_its_reason(script, status, phrase):
    run = play(FakeChannel(POLICIES["left"], script), [0, 1, 2], LIMITS, make)
    assert run.status == status and phrase in run.reason and run.frames == ()


@pytest.mark.parametrize(
    ("ready", "status", "phrase"),
    [
        (("E", b"ImportError: no numba"), "error", "raised while being imported: ImportError"),
        (("V", b"opened 'x'"), "refused", "outside its folder while policy.py was imported"),
    ],
)
def test_q7_a_policy_that_fails_at_import_says_so(ready, status, phrase):
    run = play(FakeChannel(ready=ready), [0], LIMITS, make)
    assert run.status == status and phrase in run.reason


def test_q7_a_slow_call_and_a_slow_run_are_told_apart():
    """The call's own limit when it ends first, the total limit when that one does."""
    now = [0.0]
    clock = lambda: now[0]  # noqa: E731
    slow_call = FakeChannel(POLICIES["left"], {2: Timeout()})
    run = play(slow_call, [0, 1], LIMITS, make, clock)
    assert run.status == "timeout"
    assert "act did not answer within 1 s in episode 2, frame 1" in run.reason
    late = RunLimits(time_seconds=0.5, call_seconds=1, memory_mb=2048)
    run = play(FakeChannel(POLICIES["left"], {2: Timeout()}), [0, 1], late, make, clock)
    assert "did not finish the 2 episodes within 0.5 s" in run.reason
    assert "stopped in episode 2, frame 1" in run.reason
    with pytest.raises(Closed):
        play(FakeChannel(POLICIES["left"], {1: Closed()}), [0], LIMITS, make)


def test_q7_a_reply_before_the_runner_is_set_up_is_refused():
    channel = FakeChannel(POLICIES["left"])
    channel.prelude = [("R", b"")]
    run = play(channel, [0], LIMITS, make)
    assert run.status == "protocol" and "before the runner was set up" in run.reason


@pytest.mark.parametrize("failures", [1, 2])
def test_q7_a_runner_that_fails_before_it_is_set_up_is_tried_once_more(
    failures, tmp_path, monkeypatch
):
    """Not the student's fault (no line of theirs ran yet): once more, then the grader's."""
    assert containment.probe("process-group") is None  # known before the runner is swapped
    real = containment.RUNNER
    flaky = tmp_path / "flaky_runner.py"
    count = tmp_path / "count"
    flaky.write_text(
        "import os, runpy, sys\n"
        f"count = {str(count)!r}\n"
        "n = len(open(count).read()) if os.path.exists(count) else 0\n"
        "open(count, 'a').write('x')\n"
        f"if n < {failures}:\n"
        "    sys.stderr.buffer.write(b'\\xff\\xfe not UTF-8\\n')\n"  # read all the same
        "    sys.stderr.flush()\n"
        "    sys.exit('unshare: sigprocmask unblock failed: Invalid argument')\n"
        f"sys.argv = [{str(real)!r}, *sys.argv[1:]]\n"
        f"runpy.run_path({str(real)!r}, run_name='__main__')\n"
    )
    monkeypatch.setattr(containment, "RUNNER", flaky)
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "policy.py").write_text("def act(o):\n    return 0\n")
    run = run_policy(folder, [0], LIMITS, level="process-group")
    if failures == 1:
        assert run.status == "ok" and run.frames and count.read_text() == "xx"
    else:
        assert run.status == "not-run" and "sigprocmask unblock failed" in run.reason


def test_q7_a_contained_run_counts_the_same_frames_as_a_direct_run(tmp_path, run):
    (tmp_path / "policy.py").write_text("def act(o):\n    return int(o[2] > 0.02)\n")
    result = run(tmp_path, episodes=4)
    assert result.status == "ok", result.reason
    assert result.frames == tuple(direct_frames(POLICIES["leans"], range(4)))
    assert (tmp_path / "policy.py").read_text().startswith("def act")  # the original untouched


@pytest.mark.parametrize(
    ("code", "seconds", "phrase"),
    [
        ("import os\ndef act(o):\n    os._exit(3)\n", 20, "the process exited with status 3"),
        (  # the last line printed, cut to 200 characters
            "import os\ndef act(o):\n    print('y' * 500, flush=True)\n    os._exit(3)\n",
            20,
            "(" + "y" * 200 + ")",
        ),
        ("import ctypes\ndef act(o):\n    ctypes.string_at(0)\n", 20, "killed by signal SIGSEGV"),
        (  # last words that are not UTF-8: read all the same
            "import os\ndef act(o):\n    os.write(2, b'\\xff last\\n')\n    os._exit(3)\n",
            20,
            "status 3 (\ufffd last)",
        ),
        pytest.param(
            "import time\ndef act(o):\n    time.sleep(0.4)\n    return 0\n",
            1.5,
            "within 1.5 s",
            marks=pytest.mark.slow,
        ),
        ("x = 1\n", 20, "defines no function act(observation)"),
    ],
)
def test_q7_a_crash_or_an_overrun_gives_its_reason(tmp_path, run, code, seconds, phrase):
    (tmp_path / "policy.py").write_text(code)
    result = run(tmp_path, episodes=2, time_seconds=seconds)
    assert phrase in result.reason and result.frames == ()


def test_q7_a_policy_that_closes_its_pipes_has_stopped_answering(tmp_path):
    if containment.probe("process-group") is not None:  # namespaces: unshare holds the pipes
        pytest.skip("the process-group level does not work here")
    code = "import os, time\ndef act(o):\n    os.closerange(3, 4096)\n    time.sleep(30)\n"
    (tmp_path / "policy.py").write_text(code)
    result = run_policy(tmp_path, [0], RunLimits(20, 5, 2048), level="process-group")
    assert result.status == "crashed" and "stopped answering" in result.reason, result.reason


def test_q7_a_folder_too_large_is_not_run(tmp_path, run):
    (tmp_path / "policy.py").write_text("def act(o):\n    return 0\n")
    (tmp_path / "weights.bin").write_bytes(bytes(3 << 20))
    result = run(tmp_path, folder_mb=2)
    assert result.status == "folder" and "more than 2 MB" in result.reason


def test_q7_a_reason_with_bytes_that_are_not_utf8_is_still_reported():
    run = play(FakeChannel(ready=("E", b"ValueError: \xff\xfe")), [0], LIMITS, make)
    assert run.status == "error" and "ValueError: \ufffd" in run.reason
