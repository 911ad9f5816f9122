"""Fixtures for the integration tests: a ``nao-teach serve`` subprocess on a free loopback port.

Every server started here is killed in a ``finally`` (the fixture's teardown), whatever the test
did.  Tests that need libqi skip when it is not installed.
"""

from __future__ import annotations

import os
import select
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (closed again before returning)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Server:
    """A running ``nao-teach serve`` subprocess."""

    proc: subprocess.Popen
    url: str
    port: int

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 5.0) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        return self.proc.returncode

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(5)


def start_server(*args: str, ready_timeout: float = 30.0) -> Server:
    """Start ``python -m nao_teach.cli serve --port <free> ARGS`` and wait for its line."""
    port = free_port()
    env = dict(os.environ, QI_LOG_LEVEL="error", MPLBACKEND="Agg")
    proc = subprocess.Popen(
        [sys.executable, "-m", "nao_teach.cli", "serve", "--port", str(port), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=REPO,
        env=env,
        text=True,
    )
    deadline = time.monotonic() + ready_timeout
    line = ""
    try:
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                raise RuntimeError(f"nao-teach serve exited early: {proc.stderr.read()}")
            ready, _, _ = select.select([proc.stdout], [], [], 0.2)
            if ready:
                line = proc.stdout.readline().strip()
                break
        expected = f"listening on tcp://127.0.0.1:{port}"
        if line != expected:
            raise RuntimeError(f"nao-teach serve: expected {expected!r}, got {line!r}")
    except BaseException:
        proc.kill()
        proc.wait(5)
        raise
    return Server(proc=proc, url=f"tcp://127.0.0.1:{port}", port=port)


@pytest.fixture(name="free_port")
def free_port_fixture() -> Callable[[], int]:
    return free_port


@pytest.fixture
def qi_mod():
    return pytest.importorskip("qi")


@pytest.fixture
def serve(qi_mod) -> Iterator[Callable[..., Server]]:
    """``serve(*args) -> Server``; every server started is killed at teardown."""
    started: list[Server] = []

    def _start(*args: str) -> Server:
        srv = start_server(*args)
        started.append(srv)
        return srv

    try:
        yield _start
    finally:
        for srv in started:
            srv.kill()


@pytest.fixture(scope="module")
def shared_server() -> Iterator[Server]:
    """One fast server (10x real time) shared by the read-only tests of a module."""
    pytest.importorskip("qi")
    srv = start_server("--speed", "10", "--seed", "1")
    try:
        yield srv
    finally:
        srv.kill()


@pytest.fixture
def raw_client(qi_mod, shared_server: Server):
    """A plain ``qi.Session`` connected to the shared server."""
    s = qi_mod.Session()
    s.connect(shared_server.url)
    try:
        yield s
    finally:
        s.close()
