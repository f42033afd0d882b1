"""The grader's end of the pipes to the policy's process: framed, length-checked, timed.

A frame is a 4-byte big-endian length and that many bytes. The grader sends a batch of
observations, one per episode still running (16 bytes each: four little-endian float32,
CartPole-v1's own type, at most :data:`MAX_BATCH`), and reads one reply per observation, in
order, each a kind byte and its payload (:mod:`.policy_runner` writes them):

========  ==================================  ========================================
kind      payload                             meaning
========  ==================================  ========================================
``R``     none                                ``policy.py`` imported, ``act`` found
``A``     one byte, 0 or 1                    the action
``I``     text, at most :data:`MAX_TEXT`      ``act`` returned something else
``E``     text                                ``policy.py`` raised (message, line)
``V``     text                                it tried to act outside its folder
========  ==================================  ========================================

Anything else (a longer frame, an unknown kind, an action byte other than 0 or 1, a payload
of the wrong length) is a :class:`ProtocolError`: the student's code shares the process and
may write to the pipe, so nothing read here is trusted beyond its frame.
"""

from __future__ import annotations

import os
import select
import struct
import time

import numpy as np

MAX_TEXT = 1000
MAX_BATCH = 1000
KINDS = {b"R": (0, 0), b"A": (1, 1), b"I": (0, MAX_TEXT), b"E": (0, MAX_TEXT), b"V": (0, MAX_TEXT)}


class ProtocolError(Exception):
    """A reply that is not a frame of the protocol."""


class Timeout(Exception):
    """No whole reply before the deadline."""


class Closed(Exception):
    """The policy's process closed its end (it ended or crashed)."""


def frame(payload: bytes) -> bytes:
    """``payload`` with its length in front."""
    return struct.pack(">I", len(payload)) + payload


def observation_frame(obs: np.ndarray) -> bytes:
    """A request: ``(N, 4)`` observations as little-endian float32, row after row."""
    obs = np.asarray(obs, dtype="<f4")
    if obs.ndim != 2 or obs.shape[1] != 4 or not 1 <= obs.shape[0] <= MAX_BATCH:
        raise ValueError(f"obs must have shape (N, 4) with 1 <= N <= {MAX_BATCH}, got {obs.shape}")
    return frame(obs.tobytes())


class Channel:
    """Send observations on ``write_fd``, read replies from ``read_fd`` before deadlines."""

    def __init__(self, read_fd: int, write_fd: int) -> None:
        self.read_fd, self.write_fd = read_fd, write_fd
        self._buf = b""

    def send(self, obs: np.ndarray) -> None:
        """Send ``(N, 4)`` observations; :class:`Closed` if the process is gone."""
        data = observation_frame(obs)
        try:
            while data:
                data = data[os.write(self.write_fd, data) :]
        except (BrokenPipeError, OSError) as exc:
            raise Closed from exc

    def _fill(self, n: int, deadline: float) -> None:
        while len(self._buf) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                raise Timeout
            ready, _, _ = select.select([self.read_fd], [], [], left)
            if not ready:
                raise Timeout
            chunk = os.read(self.read_fd, 65536)
            if not chunk:
                raise Closed
            self._buf += chunk

    def _take(self, n: int) -> bytes:
        out, self._buf = self._buf[:n], self._buf[n:]
        return out

    def read(self, deadline: float) -> tuple[str, bytes]:
        """The next reply as ``(kind, payload)``, checked against :data:`KINDS`."""
        self._fill(4, deadline)
        (size,) = struct.unpack(">I", self._buf[:4])
        if not 1 <= size <= 1 + MAX_TEXT:
            raise ProtocolError(f"a frame of {size} bytes")
        self._fill(4 + size, deadline)
        self._take(4)
        body = self._take(size)
        kind, payload = body[:1], body[1:]
        if kind not in KINDS:
            raise ProtocolError(f"a frame of unknown kind {kind!r}")
        low, high = KINDS[kind]
        if not low <= len(payload) <= high:
            raise ProtocolError(f"a frame of kind {kind.decode()} with {len(payload)} bytes")
        if kind == b"A" and payload not in (b"\x00", b"\x01"):
            raise ProtocolError(f"the action byte {payload[0]}")
        return kind.decode(), payload
