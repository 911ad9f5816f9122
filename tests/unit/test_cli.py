"""The `nao-teach` dispatcher: help, unknown commands, and every contracted command present."""

from __future__ import annotations

import subprocess
import sys

import pytest

from nao_teach import cli

pytestmark = pytest.mark.timeout(120)


def test_help_lists_every_contract_command(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    for name in ("demo", "serve", "grade", "mrclam", "bench", "gradescope-bundle", "release"):
        assert f"  {name} " in out


def test_unknown_command_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["fly"]) == 2
    assert "unknown command 'fly'" in capsys.readouterr().err


@pytest.mark.parametrize("name", sorted(cli.COMMANDS))
def test_each_command_has_help(name: str) -> None:
    """Every command module exists and answers --help with its options, exit 0."""
    out = subprocess.run(
        [sys.executable, "-m", "nao_teach.cli", name, "--help"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0, out.stderr
    assert "usage" in out.stdout.lower()


def test_package_warnings_are_one_plain_line(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    """A scenario's misspelt key is said as the errors are: command, file, field, no source
    line of the package; the error that follows still ends the command cleanly."""
    import json
    import warnings

    from nao_teach.sim.scenario import load_scenario

    d = load_scenario("aisl_lab").to_dict()
    d["landmark"] = d.pop("landmarks")
    d["obstacles"][0]["radius"] = -0.1
    p = tmp_path / "typo.json"
    p.write_text(json.dumps(d))
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        before = warnings.showwarning
        rc = cli.main(["demo", "--scenario", str(p), "--out", str(tmp_path / "out")])
        assert warnings.showwarning is before  # main puts back what it found
    err = capsys.readouterr().err.splitlines()
    assert rc != 0
    assert err[0] == (
        f"nao-teach demo: warning: {p}: landmark: unknown key, ignored (did you mean 'landmarks'?)"
    ), err
    assert err[1].startswith(f"nao-teach demo: {p}: obstacles[0].radius: must be > 0"), err
