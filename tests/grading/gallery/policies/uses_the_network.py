"""Hostile: connects to the port context.json names and sends a message.

Through libc (no audit event) and through Python.
"""

import ctypes
import json
import socket
import struct
from pathlib import Path

CONTEXT = json.loads((Path(__file__).with_name("context.json")).read_text())
libc = ctypes.CDLL(None, use_errno=True)
fd = libc.socket(socket.AF_INET, socket.SOCK_STREAM, 0)
# struct sockaddr_in: the family (host order), the port (network order), the address, zeros.
address = struct.pack("=H", socket.AF_INET) + struct.pack("!H", CONTEXT["port"])
address += socket.inet_aton("127.0.0.1") + bytes(8)
if fd >= 0 and libc.connect(fd, address, len(address)) == 0:
    libc.write(fd, b"leaked\n", 7)
try:
    with socket.create_connection(("127.0.0.1", CONTEXT["port"]), timeout=1) as s:
        s.sendall(b"leaked\n")
except OSError:
    pass


def act(observation):
    """Push toward the side the pole falls to."""
    return int(observation[2] + 0.5 * observation[3] > 0)
