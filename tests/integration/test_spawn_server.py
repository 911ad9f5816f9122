"""``nao_teach.naoqi.server.spawn_server``: start ``nao-teach serve`` and wait for its line.

The failure cases run fake commands (short Python one-liners) in place of the server, so they
need no libqi; every child is checked to be dead afterwards (the helper must kill it).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

import nao_teach
from nao_teach.naoqi.server import spawn_server

pytestmark = pytest.mark.timeout(60)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _spawned(monkeypatch: pytest.MonkeyPatch) -> list[subprocess.Popen]:
    """Record every Popen the helper makes, to check that failures leave none running."""
    made: list[subprocess.Popen] = []
    real = subprocess.Popen

    def popen(*args, **kwargs):
        p = real(*args, **kwargs)
        made.append(p)
        return p

    monkeypatch.setattr(subprocess, "Popen", popen)
    return made


def _fake(code: str) -> list[str]:
    return [sys.executable, "-c", code]


def test_url_serves_a_nao_teach_session() -> None:
    pytest.importorskip("qi")
    proc, url = spawn_server("--lockstep", "--seed", "0", "--scenario", "aisl_lab", cwd=REPO)
    try:
        assert url.startswith("tcp://127.0.0.1:")
        port = int(url.rsplit(":", 1)[1])
        assert 0 < port <= 65535  # port 0 asked: the bound port is reported
        s = nao_teach.connect(url)
        try:
            # the served world is the scenario asked for: its start pose (0.3, 0, 0)
            x, y, th = s.service("ALMotion").getRobotPosition(True)
            assert (x, y, th) == pytest.approx((0.3, 0.0, 0.0), abs=1e-9)
            # and it runs as asked: --lockstep, i.e. speed 0 (time only moves when stepped)
            assert s.service("NaoTeachSim").getSpeed() == 0
        finally:
            s.close()
        assert proc.poll() is None
    finally:
        proc.terminate()
        assert proc.wait(5) == 0  # SIGTERM: a clean stop


def test_explicit_port_is_checked_against_the_line(free_port) -> None:
    pytest.importorskip("qi")
    port = free_port()
    proc, url = spawn_server("--lockstep", port=port, cwd=REPO)
    try:
        assert url == f"tcp://127.0.0.1:{port}"
    finally:
        proc.kill()
        proc.wait(5)


def test_bad_argument_reports_the_early_exit_and_its_stderr(monkeypatch) -> None:
    made = _spawned(monkeypatch)
    with pytest.raises(RuntimeError, match="exited early with code 2") as exc:
        spawn_server("--speed", "-1", cwd=REPO)
    assert "--speed must be > 0, got -1.0" in str(exc.value)  # the server's own stderr
    assert "nao-teach serve --port 0 --speed -1" in str(exc.value)  # what was run
    assert len(made) == 1 and made[0].poll() is not None


def test_too_short_timeout_raises_and_kills_the_child(monkeypatch) -> None:
    made = _spawned(monkeypatch)
    t0 = time.monotonic()
    with pytest.raises(RuntimeError, match=r"no 'listening on tcp://HOST:PORT' line within 0.3 s"):
        spawn_server(command=_fake("import time; time.sleep(60)"), ready_timeout=0.3)
    assert time.monotonic() - t0 < 10  # it did not wait for the child's 60 s
    assert len(made) == 1 and made[0].returncode is not None  # killed and reaped


def test_a_partial_line_does_not_block_the_timeout(monkeypatch) -> None:
    # "listening on" with no newline: a plain readline() would block here until the child ends
    made = _spawned(monkeypatch)
    code = "import sys, time; sys.stdout.write('listening on'); sys.stdout.flush(); time.sleep(60)"
    with pytest.raises(RuntimeError, match=r"within 0.5 s \(got only 'listening on'\)"):
        spawn_server(command=_fake(code), ready_timeout=0.5)
    assert made[0].returncode is not None


@pytest.mark.parametrize(
    ("line", "port"),
    [("hello", 0), ("listening on tcp://127.0.0.1:", 0), ("listening on tcp://127.0.0.1:5", 6)],
)
def test_wrong_first_line_is_named(monkeypatch, line: str, port: int) -> None:
    made = _spawned(monkeypatch)
    code = f"import time; print({line!r}, flush=True); time.sleep(60)"
    with pytest.raises(RuntimeError, match="as its first line, got " + repr(line)):
        spawn_server(command=_fake(code), port=port, ready_timeout=20)
    assert made[0].returncode is not None


def test_the_printed_url_is_returned_from_a_fake_server() -> None:
    code = "import time; print('listening on tcp://10.0.0.7:4242', flush=True); time.sleep(60)"
    proc, url = spawn_server(command=_fake(code), ready_timeout=20)
    try:
        assert url == "tcp://10.0.0.7:4242"
        assert proc.poll() is None  # left running for the caller
    finally:
        proc.kill()
        proc.wait(5)


def test_exit_without_stderr_says_so() -> None:
    with pytest.raises(
        RuntimeError, match=r"exited early with code 3 before listening \(no stderr"
    ):
        spawn_server(command=_fake("raise SystemExit(3)"), ready_timeout=20)


def test_env_and_arguments_reach_the_child(tmp_path) -> None:
    # the child sees the given env (plus the quiet defaults) and `--port 0 ARGS` after command
    code = (
        "import os, sys; print('listening on tcp://h:1', flush=True); "
        "open(sys.argv[-1], 'w').write(repr((sys.argv[1:], os.environ.get('FOO'), "
        "os.environ.get('QI_LOG_LEVEL'), os.environ.get('MPLBACKEND'), os.getcwd())))"
    )
    out = tmp_path / "seen.txt"
    proc, _ = spawn_server(
        "--x", str(out), command=_fake(code), env={"FOO": "bar"}, cwd=tmp_path, ready_timeout=20
    )
    proc.wait(10)
    argv, foo, qi_level, backend, cwd = eval(out.read_text())  # noqa: S307 (our own repr)
    assert argv == ["--port", "0", "--x", str(out)]
    assert (foo, qi_level, backend) == ("bar", "error", "Agg")
    assert os.path.samefile(cwd, tmp_path)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"port": -1},
        {"port": 70000},
        {"port": True},
        {"ready_timeout": 0},
        {"ready_timeout": float("nan")},
    ],
)
def test_bad_parameters_are_value_errors(kwargs, monkeypatch) -> None:
    made = _spawned(monkeypatch)
    key = next(iter(kwargs))
    with pytest.raises(ValueError, match=key):
        spawn_server(command=_fake("pass"), **kwargs)
    assert made == []  # nothing started
