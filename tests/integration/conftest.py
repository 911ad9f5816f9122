"""Fixtures for the integration tests: a ``nao-teach serve`` subprocess on a free loopback port.

Every server started here is killed in a ``finally`` (the fixture's teardown), whatever the test
did.  Tests that need libqi skip when it is not installed.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import pytest

from nao_teach.naoqi.server import spawn_server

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
    """Start ``nao-teach serve --port <free> ARGS`` (:func:`spawn_server`) and wait for its line."""
    proc, url = spawn_server(*args, port=free_port(), ready_timeout=ready_timeout, cwd=REPO)
    return Server(proc=proc, url=url, port=int(url.rsplit(":", 1)[1]))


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
