"""Compiled kernels: numba's ``njit`` with an on-disk cache, and numpy's SFC64 stream in it.

Every compiled function of the package is decorated with :func:`njit` from here, which is
``numba.njit(cache=True)``: the first call in a fresh environment compiles it (a few seconds
for the CartPole trainer) and writes the machine code to ``NUMBA_CACHE_DIR``; later processes
load it. Unless the user set ``NUMBA_CACHE_DIR``, it is a folder of ``numba-cache`` inside
the Python environment (``sys.prefix``, the project's ``.venv``), so that ``make clean`` (which
removes ``build/``) keeps the compiled code, and no cache is written into the source tree; if
that folder cannot be written, of ``~/.cache/bellman/numba``. The folder is named by a hash of
the compiled modules' sources (:func:`source_hash`), so editing any of them compiles afresh.

Random numbers in compiled code. A compiled loop that calls a ``numpy.random.Generator`` pays
a function-pointer call per number; the CartPole trainer draws four per step, so it steps
numpy's SFC64 generator itself (:func:`sfc64_random`): Chris Doty-Humphrey's Small Fast
Chaotic generator, 64-bit words only, the very update and ``next_double`` of numpy's
``numpy.random.SFC64``. :func:`sfc64_state` takes the state out of such a Generator, so a
stream is named by an ordinary ``numpy.random.SeedSequence`` and the test suite checks the
compiled draws against numpy's own.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
from pathlib import Path
from typing import Any

#: Every module of the package that compiles functions with :func:`njit` (a test checks the
#: list). numba keys its cache by each function's own file only, so a cached function would
#: keep a stale copy of a compiled function it calls from another module edited since; the
#: cache folder is therefore named by a hash of all of these files' contents.
COMPILED_MODULES = (
    "compiled.py",
    "envs/cartpole.py",
    "learning/q_learning.py",
    "experiments/cartpole.py",
)
#: Cache folders of other source versions kept beside the current one (the newest first).
KEEP_OLD_CACHES = 4


def source_hash() -> str:
    """A hash of the contents of :data:`COMPILED_MODULES`, naming the cache folder."""
    package = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for name in COMPILED_MODULES:
        digest.update(name.encode() + b"\0" + (package / name).read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def _cache_dir() -> str:
    """``<root>/<source_hash()>``, root in the environment if writable, else the user's cache."""
    for root in (Path(sys.prefix) / "numba-cache", Path.home() / ".cache" / "bellman" / "numba"):
        try:
            root.mkdir(parents=True, exist_ok=True)
            if os.access(root, os.W_OK):
                break
        except OSError:
            continue
    here = root / source_hash()
    old = sorted(
        (p for p in root.iterdir() if p.is_dir() and p != here),
        key=lambda p: p.stat().st_mtime,
        reverse=True,
    )
    for stale in old[KEEP_OLD_CACHES:]:
        shutil.rmtree(stale, ignore_errors=True)
    return str(here)


if not os.environ.get("NUMBA_CACHE_DIR"):
    os.environ["NUMBA_CACHE_DIR"] = _cache_dir()

import numba  # noqa: E402  (after NUMBA_CACHE_DIR: numba reads it when imported)
import numpy as np  # noqa: E402

if not numba.config.CACHE_DIR:  # numba was imported before this module, without a cache dir
    numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]

__all__ = ["njit", "sfc64_random", "sfc64_state", "sfc64_stream"]


def njit(function: Any) -> Any:
    """``numba.njit(cache=True)``: compile ``function`` in nopython mode, cached on disk.

    No fast-math: every floating-point operation is the IEEE operation the Python source
    writes, in its order, so compiled and interpreted code give the same bits.
    """
    return numba.njit(cache=True)(function)


_ONE = np.uint64(1)
_DOUBLE = 1.0 / 9007199254740992.0  # 2**-53


@numba.njit(cache=True, inline="always")
def sfc64_random(state: np.ndarray) -> float:
    """The next double in ``[0, 1)`` of numpy's SFC64 stream held in ``state`` (updated).

    ``state`` is the generator's four 64-bit words ``(a, b, c, counter)``. The output word is
    ``w = a + b + counter``; then ``counter += 1``, ``a = b ^ (b >> 11)``,
    ``b = c + (c << 3)``, ``c = rotl(c, 24) + w``, and the double is ``(w >> 11) * 2**-53``
    (all arithmetic modulo 2**64), exactly as ``numpy.random.SFC64`` and
    ``Generator.random`` compute them.
    """
    a, b, c, counter = state[0], state[1], state[2], state[3]
    w = a + b + counter
    state[3] = counter + _ONE
    state[0] = b ^ (b >> np.uint64(11))
    state[1] = c + (c << np.uint64(3))
    state[2] = ((c << np.uint64(24)) | (c >> np.uint64(40))) + w
    return float(w >> np.uint64(11)) * _DOUBLE


def sfc64_stream(seed: Any) -> np.random.Generator:
    """``numpy.random.Generator(numpy.random.SFC64(seed))``, the kind :func:`sfc64_state` reads."""
    return np.random.Generator(np.random.SFC64(seed))


def sfc64_state(generator: np.random.Generator) -> np.ndarray:
    """A copy of the four state words of an SFC64 ``generator``, for :func:`sfc64_random`.

    Raises
    ------
    ValueError
        If ``generator`` is not a ``numpy.random.Generator`` over ``numpy.random.SFC64``, or
        holds a buffered 32-bit half (only ``random`` draws are transcribed).
    """
    bits = getattr(generator, "bit_generator", None)
    if not isinstance(generator, np.random.Generator) or not isinstance(bits, np.random.SFC64):
        raise ValueError(
            "generator must be a numpy.random.Generator over numpy.random.SFC64, got "
            f"{type(generator).__name__} over {type(bits).__name__}"
        )
    st = bits.state
    if st["has_uint32"]:
        raise ValueError("generator must not hold a buffered 32-bit draw (has_uint32 is set)")
    return np.array(st["state"]["state"], dtype=np.uint64)
