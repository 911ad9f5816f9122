"""``nao-teach demo``: metrics.json exactly as DESIGN §6, the paper's PNGs, --scenario FILE, and a
bad scenario reported without a traceback."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from nao_teach.demo import RUNS, main, validate_metrics

pytestmark = pytest.mark.timeout(300)

ROOT = Path(__file__).resolve().parents[2]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FIGURES = [
    "fig02_open_loop.png",
    "fig04_closed_loop.png",
    "fig08_slam_simulation.png",
    "fig09_slam_open_loop.png",
    "fig10_slam_pi.png",
    "fig11_slam_obstacle.png",
    "fig12_slam_obstacle_zoom.png",
]
KEYS = {
    "reached_goal": bool,
    "goal_error_m": float,
    "estimation_rmse_m": float,
    "tracking_rmse_m": float,
    "collisions": int,
    "objects_moved": int,
    "duration_s": float,
    "nees_mean": float,
}


def _check_schema(doc):
    """DESIGN §6, written out independently of nao_teach.demo.validate_metrics."""
    assert set(doc) == {"scenario", "seed", "runs"}
    assert isinstance(doc["scenario"], str) and isinstance(doc["seed"], int)
    assert (
        set(doc["runs"])
        == set(RUNS)
        == {
            "open_loop",
            "slam_open_loop",
            "slam_closed_loop",
            "slam_closed_loop_obstacle",
        }
    )
    for run in doc["runs"].values():
        assert set(run) == set(KEYS)
        for k, t in KEYS.items():
            v = run[k]
            if t is float:
                assert isinstance(v, (int, float)) and not isinstance(v, bool)
                assert math.isfinite(v) and v >= 0
            else:
                assert type(v) is t


@pytest.fixture(scope="module")
def demo_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    assert main(["--out", str(out), "--seed", "0"]) == 0
    return out


def test_demo_writes_valid_metrics(demo_out):
    doc = json.loads((demo_out / "metrics.json").read_text())
    _check_schema(doc)
    validate_metrics(doc)
    assert doc["scenario"] == "aisl_lab" and doc["seed"] == 0
    runs = doc["runs"]
    # The paper's story: the PI closes the gap, the obstacle is avoided.
    assert runs["slam_closed_loop"]["reached_goal"]
    assert runs["open_loop"]["goal_error_m"] >= 3 * runs["slam_closed_loop"]["goal_error_m"]
    assert runs["slam_open_loop"]["estimation_rmse_m"] < runs["open_loop"]["estimation_rmse_m"]
    assert runs["slam_closed_loop_obstacle"]["collisions"] == 0


def test_demo_writes_one_png_per_paper_figure(demo_out):
    for name in FIGURES + ["avoidance_comparison.png"]:
        p = demo_out / name
        assert p.exists(), name
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 20_000, name
    comp = json.loads((demo_out / "avoidance_comparison.json").read_text())
    assert set(comp) == {"reflex", "vfh"}
    for c in comp.values():
        assert {"path_length_m", "duration_s", "min_clearance_m", "collisions"} <= set(c)
        assert 0.0 < c["min_clearance_m"] < 1.0


def test_validate_metrics_rejects_bad_documents(demo_out):
    doc = json.loads((demo_out / "metrics.json").read_text())
    bad = json.loads(json.dumps(doc))
    del bad["runs"]["open_loop"]["nees_mean"]
    with pytest.raises(ValueError, match="open_loop"):
        validate_metrics(bad)
    bad = json.loads(json.dumps(doc))
    bad["runs"]["slam_closed_loop"]["collisions"] = 1.5
    with pytest.raises(ValueError, match="collisions"):
        validate_metrics(bad)
    bad = json.loads(json.dumps(doc))
    bad["extra"] = 1
    with pytest.raises(ValueError, match="top-level"):
        validate_metrics(bad)


def test_demo_on_a_scenario_file(tmp_path):
    scen = {
        "name": "tiny_room",
        "walls": [
            [[0.0, -1.0], [2.5, -1.0]],
            [[2.5, -1.0], [2.5, 1.0]],
            [[2.5, 1.0], [0.0, 1.0]],
            [[0.0, 1.0], [0.0, -1.0]],
        ],
        "landmarks": [
            {"id": 1, "shape": "circle", "center": [1.0, 0.5], "radius": 0.06},
            {"id": 2, "shape": "circle", "center": [1.6, -0.5], "radius": 0.06},
        ],
        "obstacles": [{"shape": "circle", "center": [1.2, 0.1], "radius": 0.1}],
        "robot": {"start": [0.3, 0.0, 0.0]},
        "goal": [2.0, 0.0, 0.0],
        "waypoints": [[1.2, -0.3], [2.0, 0.0]],
    }
    f = tmp_path / "tiny_room.json"
    f.write_text(json.dumps(scen))
    out = tmp_path / "out"
    assert main(["--scenario", str(f), "--out", str(out), "--seed", "3"]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    # the clearance is measured in the file's world too (it was -1, "unknown", for a file)
    comp = json.loads((out / "avoidance_comparison.json").read_text())
    for c in comp.values():
        assert 0.0 < c["min_clearance_m"] < 1.0, comp
    _check_schema(doc)
    assert doc["scenario"] == "tiny_room" and doc["seed"] == 3
    for name in FIGURES:
        assert (out / name).exists()


def test_bad_scenario_gives_the_message_and_no_traceback(tmp_path):
    f = tmp_path / "broken.json"
    f.write_text(
        json.dumps(
            {
                "name": "broken",
                "walls": [],
                "landmarks": [],
                "obstacles": [{"shape": "circle", "center": [1.0, 0.0], "radius": -0.1}],
                "robot": {"start": [0.0, 0.0, 0.0]},
                "goal": [2.0, 0.0, 0.0],
            }
        )
    )
    env = dict(os.environ, QI_LOG_LEVEL="error", MPLBACKEND="Agg")
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "nao_teach.cli",
            "demo",
            "--scenario",
            str(f),
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=120,
    )
    assert p.returncode != 0
    assert "broken.json" in p.stderr and "radius" in p.stderr
    assert "Traceback" not in p.stderr and "Traceback" not in p.stdout
    missing = subprocess.run(
        [sys.executable, "-m", "nao_teach.cli", "demo", "--scenario", "no_such_room"],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=120,
    )
    assert missing.returncode != 0 and "no_such_room" in missing.stderr
    assert "Traceback" not in missing.stderr


@pytest.mark.parametrize("seed", ["-1", "abc", "1.5"])
def test_bad_seed_is_an_argparse_error_naming_seed(seed, capsys, tmp_path):
    # Before: --seed -1 reached numpy and printed "expected non-negative integer" without
    # saying which argument; now argparse rejects it before any run (exit status 2).
    with pytest.raises(SystemExit) as exc:
        main(["--seed", seed, "--out", str(tmp_path / "o"), "--no-compare"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--seed" in err and seed in err and "non-negative integer" in err
    assert not (tmp_path / "o").exists()
