"""The grader's end of the pipes: frames are checked, timed and never trusted further."""

from __future__ import annotations

import os
import struct
import threading
import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bellman.grading.protocol import (
    MAX_BATCH,
    MAX_TEXT,
    Channel,
    Closed,
    ProtocolError,
    Timeout,
    frame,
    observation_frame,
)


@pytest.fixture
def pipes():
    """A channel whose replies the test writes (``reply``) and whose requests it reads."""
    rep_r, rep_w = os.pipe()
    req_r, req_w = os.pipe()
    yield Channel(rep_r, req_w), rep_w, req_r
    for fd in (rep_r, rep_w, req_r, req_w):
        try:
            os.close(fd)
        except OSError:
            pass


def soon(seconds=0.5):
    return time.monotonic() + seconds


@given(
    replies=st.lists(
        st.one_of(
            st.just(b"R"),
            st.sampled_from([b"A\x00", b"A\x01"]),
            st.tuples(st.sampled_from(b"IEV"), st.binary(max_size=MAX_TEXT)).map(
                lambda t: bytes([t[0]]) + t[1]
            ),
        ),
        min_size=1,
        max_size=8,
    )
)
def test_valid_replies_are_read_back_in_order_however_they_are_split(replies):
    rep_r, rep_w = os.pipe()
    try:
        channel = Channel(rep_r, -1)
        data = b"".join(frame(r) for r in replies)
        for i in range(0, len(data), 7):  # written in small pieces
            os.write(rep_w, data[i : i + 7])
        for count, r in enumerate(replies, start=1):
            assert channel.read(soon()) == (chr(r[0]), r[1:])
            assert channel.frames == count  # the replies read so far
    finally:
        os.close(rep_r)
        os.close(rep_w)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b'{"status": "ok", "frames": [20000]}', "a frame of"),
        (struct.pack(">I", 0), "a frame of 0 bytes"),
        (
            struct.pack(">I", 2 + MAX_TEXT),
            f"a frame of {2 + MAX_TEXT} bytes",
        ),  # on its length alone
        (frame(b"Z"), "unknown kind"),
        (frame(b"A\x02"), "the action byte 2"),
        (frame(b"A"), "kind A with 0 bytes"),
        (frame(b"A\x01\x01"), "kind A with 2 bytes"),
        (frame(b"Rx"), "kind R with 1 bytes"),
    ],
)
def test_anything_but_a_frame_of_the_protocol_is_refused(pipes, data, message):
    channel, rep_w, _ = pipes
    os.write(rep_w, data)
    with pytest.raises(ProtocolError, match=message):
        channel.read(soon())


def test_a_reason_of_the_longest_length_is_read_whole(pipes):
    channel, rep_w, _ = pipes
    os.write(rep_w, frame(b"E" + b"x" * MAX_TEXT))
    assert channel.read(soon()) == ("E", b"x" * MAX_TEXT)


@pytest.mark.parametrize("cut", [3, 5, 20])  # inside the length, inside the body
def test_a_frame_arriving_in_pieces_is_read_whole(pipes, cut):
    channel, rep_w, _ = pipes
    data = frame(b"E" + b"x" * 40)
    writer = threading.Thread(
        target=lambda: [os.write(rep_w, data[:cut]), time.sleep(0.05), os.write(rep_w, data[cut:])]
    )
    writer.start()
    assert channel.read(soon(2)) == ("E", b"x" * 40)
    writer.join()


def test_a_partial_frame_times_out_and_a_closed_pipe_is_closed(pipes):
    channel, rep_w, _ = pipes
    os.write(rep_w, frame(b"A\x01")[:3])
    start = time.monotonic()
    with pytest.raises(Timeout):
        channel.read(start + 0.2)
    assert 0.15 < time.monotonic() - start < 2
    with pytest.raises(Timeout):
        channel.read(start - 1)  # a deadline already past
    os.close(rep_w)
    with pytest.raises(Closed):
        channel.read(soon())


def test_observations_are_sent_as_float32_rows(pipes):
    channel, _, req_r = pipes
    obs = np.array([[0.1, -2.0, 0.03, 1e-7], [1, 2, 3, 4]])
    channel.send(obs)
    data = os.read(req_r, 1000)
    assert data == struct.pack(">I", 32) + obs.astype("<f4").tobytes()
    for bad in (np.zeros(4), np.zeros((1, 3)), np.zeros((MAX_BATCH + 1, 4)), np.zeros((0, 4))):
        with pytest.raises(ValueError, match="obs must have shape"):
            observation_frame(bad)
    os.close(req_r)
    with pytest.raises(Closed):
        channel.send(obs)
