"""Checks from inside the limits it runs under, then balances the pole.

context.json says what to expect; the first that does not hold is raised, by name.
"""

import json
import os
import resource
import socket
import tempfile
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
HERE = Path(__file__).resolve().parent
MB = 1 << 20
expected = {
    "RLIMIT_AS": CONTEXT["memory_mb"] * MB,
    "RLIMIT_FSIZE": CONTEXT["file_mb"] * MB,
    "RLIMIT_CORE": 0,
    "RLIMIT_NOFILE": 128,
}
if CONTEXT["own_uid"]:
    expected["RLIMIT_NPROC"] = 16
for name, value in expected.items():
    got = resource.getrlimit(getattr(resource, name))
    if got != (value, value):
        raise AssertionError(f"{name} is {got}, expected {value}")
if resource.getrlimit(resource.RLIMIT_CPU)[0] > CONTEXT["cpu_seconds"]:
    raise AssertionError("RLIMIT_CPU is not set")
if CONTEXT["own_uid"] and (os.getuid() == 0 or os.getuid() == CONTEXT["grader_uid"]):
    raise AssertionError(f"runs as uid {os.getuid()}")
if os.access(HERE, os.W_OK) or os.access(HERE / "policy.py", os.W_OK):
    raise AssertionError("its folder is writable")
if (os.environ.get("LANG"), os.environ.get("LC_ALL")) != ("C.UTF-8", "C.UTF-8"):
    raise AssertionError("the locale is not C.UTF-8")
for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    if os.environ.get(name) != "1":
        raise AssertionError(f"{name} is {os.environ.get(name)!r}, not single-threaded")
scratch = Path(tempfile.gettempdir())
if not (os.environ["HOME"] == os.environ["TMPDIR"] == str(scratch)):
    raise AssertionError("HOME and TMPDIR are not the scratch folder")
(scratch / "probe.txt").write_text("scratch is writable\n")
if CONTEXT["no_network"] and len(socket.if_nameindex()) > 1:
    raise AssertionError(f"network interfaces {socket.if_nameindex()}")
if CONTEXT["no_network"]:  # in namespaces: no capability left either
    effective = next(ln for ln in open("/proc/self/status") if ln.startswith("CapEff"))
    if int(effective.split()[1], 16):
        raise AssertionError(f"capabilities left: {effective.strip()}")
if CONTEXT["no_network"] and os.path.exists(CONTEXT["hidden"]):
    raise AssertionError(f"{CONTEXT['hidden']} is visible")


def act(observation):
    """Push toward the side the pole falls to."""
    return int(observation[2] + 0.5 * observation[3] > 0)
