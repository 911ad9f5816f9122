"""The compiled kernels' switch (:mod:`nao_teach.kernels`): off by default, scoped, and a
clear error where numba is missing."""

from __future__ import annotations

import subprocess
import sys

import pytest

from nao_teach import cli, kernels


def test_off_by_default_and_numba_not_imported() -> None:
    code = (
        "import sys, nao_teach.mission, nao_teach.kernels as k; "
        "print(k.enabled(), 'numba' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_context_restores_the_previous_state() -> None:
    if not kernels.available():
        pytest.skip("numba is not installed")
    assert not kernels.enabled()
    with kernels.compiled():
        assert kernels.enabled()
        with kernels.compiled(False):
            assert not kernels.enabled()
        assert kernels.enabled()
    assert not kernels.enabled()


def test_without_numba_the_error_says_how_to_install(monkeypatch) -> None:
    monkeypatch.setattr(kernels, "available", lambda: False)
    with pytest.raises(ImportError, match=r"pip install 'nao_teach\[fast\]'"):
        kernels.use_compiled()
    assert not kernels.enabled()
    kernels.use_compiled(False)  # turning them off never needs numba


def test_cli_names_a_bad_setting(monkeypatch, capsys) -> None:
    monkeypatch.setenv("NAO_TEACH_COMPILED", "maybe")
    assert cli.main(["bench", "-k", "nothing"]) == 2
    assert "NAO_TEACH_COMPILED" in capsys.readouterr().err
    assert not kernels.enabled()


def test_njit_compiles_in_memory_where_no_cache_can_be_written(monkeypatch) -> None:
    numba = pytest.importorskip("numba")
    real = numba.njit

    def no_locator(*args, **kw):
        if kw.get("cache"):
            raise RuntimeError("cannot cache function 'f': no locator available for file 'f.py'")
        return real(*args, **kw)

    monkeypatch.setattr(numba, "njit", no_locator)

    def add(a, b):
        return a + b

    f = kernels.njit(add)
    assert f(1.5, 2.0) == 3.5
    assert hasattr(f, "py_func")  # a numba dispatcher, not the Python function
