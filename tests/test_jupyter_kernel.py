"""The `bellman` kernel as a plain Jupyter sees it: served, listed, started, running this checkout.

A Jupyter server is started on a free local port (loopback only, a random token, its own
config/data/runtime directories, so nothing of the user's Jupyter set-up is read or written);
the test lists its kernelspecs over the REST API, starts the ``bellman`` kernel, runs
``import bellman; print(bellman.__file__)`` through the kernel's websocket, checks that the file
is this checkout's ``src/bellman/__init__.py``, and stops the kernel and the server.
"""

from __future__ import annotations

import asyncio
import json
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
import uuid
from pathlib import Path

import pytest

from bellman import paths

KERNEL = "bellman"
DISPLAY = "Python 3 (bellman)"
STARTUP_SECONDS = 90
EXECUTE_SECONDS = 60


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Server:
    def __init__(self, tmp: Path) -> None:
        self.port = _free_port()
        self.token = secrets.token_hex(16)
        self.base = f"http://127.0.0.1:{self.port}"
        env = dict(os.environ)
        env.update(
            JUPYTER_PATH=str(Path(sys.prefix) / "share" / "jupyter"),
            JUPYTER_CONFIG_DIR=str(tmp / "config"),
            JUPYTER_DATA_DIR=str(tmp / "data"),
            JUPYTER_RUNTIME_DIR=str(tmp / "runtime"),
            JUPYTER_PLATFORM_DIRS="1",
        )
        root = tmp / "root"
        root.mkdir()
        args = [
            sys.executable,
            "-m",
            "jupyter_server",
            "--no-browser",
            "--ServerApp.ip=127.0.0.1",
            f"--ServerApp.port={self.port}",
            "--ServerApp.port_retries=0",
            f"--IdentityProvider.token={self.token}",
            f"--ServerApp.root_dir={root}",
        ]
        if hasattr(os, "getuid") and os.getuid() == 0:
            args.append("--allow-root")
        self.log = (tmp / "server.log").open("w")
        self.proc = subprocess.Popen(args, env=env, stdout=self.log, stderr=subprocess.STDOUT)

    def request(self, method: str, path: str, body: dict | None = None) -> tuple[int, dict]:
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(
            self.base + path,
            data=data,
            method=method,
            headers={"Authorization": f"token {self.token}", "Content-Type": "application/json"},
        )
        with urllib.request.urlopen(req, timeout=30) as resp:
            raw = resp.read()
            return resp.status, (json.loads(raw) if raw else {})

    def wait_ready(self) -> None:
        deadline = time.monotonic() + STARTUP_SECONDS
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                pytest.fail(f"jupyter server exited with {self.proc.returncode}: {self.output()}")
            try:
                if self.request("GET", "/api/status")[0] == 200:
                    return
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                time.sleep(0.3)
        pytest.fail(f"jupyter server not up after {STARTUP_SECONDS} s: {self.output()}")

    def output(self) -> str:
        self.log.flush()
        return Path(self.log.name).read_text()[-3000:]

    def stop(self) -> None:
        try:
            self.request("POST", "/api/shutdown")
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            pass
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self.log.close()


async def _run_code(server: _Server, kernel_id: str, code: str) -> tuple[str, list[dict]]:
    """Execute ``code`` on the kernel's websocket; return its stdout and any error messages."""
    from tornado.httpclient import HTTPRequest
    from tornado.websocket import websocket_connect

    url = f"ws://127.0.0.1:{server.port}/api/kernels/{kernel_id}/channels"
    request = HTTPRequest(url, headers={"Authorization": f"token {server.token}"})
    ws = await asyncio.wait_for(websocket_connect(request), timeout=30)
    msg_id = uuid.uuid4().hex
    ws.write_message(
        json.dumps(
            {
                "header": {
                    "msg_id": msg_id,
                    "username": "test",
                    "session": uuid.uuid4().hex,
                    "msg_type": "execute_request",
                    "version": "5.3",
                },
                "parent_header": {},
                "metadata": {},
                "content": {
                    "code": code,
                    "silent": False,
                    "store_history": False,
                    "user_expressions": {},
                    "allow_stdin": False,
                },
                "channel": "shell",
            }
        )
    )
    stdout, errors = [], []
    deadline = time.monotonic() + EXECUTE_SECONDS
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"no idle status from the kernel within {EXECUTE_SECONDS} s")
            raw = await asyncio.wait_for(ws.read_message(), timeout=left)
            if raw is None:
                raise ConnectionError("the kernel's websocket closed")
            msg = json.loads(raw)
            if msg.get("parent_header", {}).get("msg_id") != msg_id:
                continue
            kind = msg["header"]["msg_type"]
            if kind == "stream" and msg["content"]["name"] == "stdout":
                stdout.append(msg["content"]["text"])
            elif kind == "error" or (kind == "stream" and msg["content"]["name"] == "stderr"):
                errors.append(msg["content"])
            elif kind == "status" and msg["content"]["execution_state"] == "idle":
                return "".join(stdout), errors
    finally:
        ws.close()


def test_bellman_kernel_through_a_plain_jupyter_server(tmp_path):
    spec = Path(sys.prefix) / "share" / "jupyter" / "kernels" / KERNEL / "kernel.json"
    assert spec.is_file(), (
        f"no {KERNEL!r} kernelspec in this environment ({spec}): `make venv` installs it, or "
        f'`python -m ipykernel install --sys-prefix --name {KERNEL} --display-name "{DISPLAY}"`'
    )
    server = _Server(tmp_path)
    try:
        server.wait_ready()
        status, specs = server.request("GET", "/api/kernelspecs")
        assert status == 200
        assert KERNEL in specs["kernelspecs"], sorted(specs["kernelspecs"])
        assert specs["kernelspecs"][KERNEL]["spec"]["display_name"] == DISPLAY

        status, kernel = server.request("POST", "/api/kernels", {"name": KERNEL})
        assert status == 201
        assert kernel["name"] == KERNEL
        try:
            out, errors = asyncio.run(
                _run_code(server, kernel["id"], "import bellman; print(bellman.__file__)")
            )
        finally:
            server.request("DELETE", f"/api/kernels/{kernel['id']}")
        assert errors == []
        expected = (paths.ROOT / "src" / "bellman" / "__init__.py").resolve()
        assert Path(out.strip()).resolve() == expected
    finally:
        server.stop()
    assert server.proc.returncode is not None
