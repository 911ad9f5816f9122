"""The notebooks: stored cleared, up to date with their generator, and executed headless twice —
with ``NAO_TEACH_IMPL=solutions`` (no error, every figure drawn) and with the untouched
``exercises`` (runs to the end, saying in friendly lines what is not written yet).

Each execution is a separate process running nbclient on the venv's ``python3`` kernel with
``NAO_TEACH_FAST=1``; they run two at a time. The graded-tests cell is skipped
(``NAO_TEACH_SKIP_GRADING=1``) because the graded tests run on their own in the suite, except
in one execution (``GRADED_FOR_REAL``), which checks that the cell grades for real headless;
the browser test (``test_e2e_browser.py``) runs 00_welcome's grader cell too.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")

ROOT = Path(__file__).resolve().parents[2]
NB_DIR = ROOT / "notebooks"
NOTEBOOKS = sorted(p.stem for p in NB_DIR.glob("[0-9][0-9]_*.ipynb"))
IMPLS = ("solutions", "exercises")
WORKERS = 2
FRIENDLY = "is not written yet"

pytestmark = pytest.mark.timeout(400)

RUNNER = r"""
import os, sys, nbformat
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient
src, dst, cwd, scratch = sys.argv[1:5]
nb = nbformat.read(src, as_version=4)
# IPC transport: no TCP ports, so parallel kernels cannot race for the same port.
km = KernelManager(kernel_name="python3", transport="ipc")
km.ip = os.path.join(scratch, "kernel-ipc")
km.connection_file = os.path.join(scratch, "kernel.json")
client = NotebookClient(nb, km=km, timeout=120, startup_timeout=120, allow_errors=False,
                        store_widget_state=True, resources={"metadata": {"path": cwd}})
try:
    client.execute()
finally:
    nbformat.write(nb, dst)
"""


#: the one execution whose last cell really grades (the others skip it to save time)
GRADED_FOR_REAL = ("01_motion_and_odometry", "solutions")


def _env(name: str, impl: str) -> dict[str, str]:
    env = dict(os.environ)
    env.pop("NAO_TEACH_SKIP_GRADING", None)
    if (name, impl) != GRADED_FOR_REAL:
        env["NAO_TEACH_SKIP_GRADING"] = "1"
    env.update(
        NAO_TEACH_FAST="1",
        NAO_TEACH_IMPL=impl,
        MPLBACKEND="Agg",
        QI_LOG_LEVEL="error",
        PYDEVD_DISABLE_FILE_VALIDATION="1",
    )
    return env


def _execute(name: str, impl: str, out_dir: Path) -> dict:
    dst = out_dir / f"{name}.{impl}.ipynb"
    scratch = out_dir / f"{name}.{impl}.kernel"
    scratch.mkdir()
    t0 = time.perf_counter()
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            RUNNER,
            str(NB_DIR / f"{name}.ipynb"),
            str(dst),
            str(NB_DIR),
            str(scratch),
        ],
        env=_env(name, impl),
        capture_output=True,
        text=True,
        timeout=300,
    )
    return {
        "rc": proc.returncode,
        "stderr": proc.stderr[-4000:],
        "nb": nbformat.read(dst, as_version=4) if dst.exists() else None,
        "seconds": time.perf_counter() - t0,
    }


@pytest.fixture(scope="module")
def executed(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("executed_notebooks")
    jobs = [(n, i) for n in NOTEBOOKS for i in IMPLS]
    t0 = time.perf_counter()
    with ThreadPoolExecutor(WORKERS) as pool:
        results = dict(zip(jobs, pool.map(lambda j: _execute(*j, out), jobs), strict=True))
    total = time.perf_counter() - t0
    lines = [f"{n:28s} {i:10s} {r['seconds']:6.1f} s" for (n, i), r in results.items()]
    print(f"\nnotebook executions ({WORKERS} workers): {total:.1f} s\n" + "\n".join(lines))
    return results


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 2, f"no notebooks in {NB_DIR}"


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_stored_with_outputs_cleared(name):
    nb = nbformat.read(NB_DIR / f"{name}.ipynb", as_version=4)
    dirty = [
        i
        for i, c in enumerate(nb.cells)
        if c.cell_type == "code" and (c.outputs or c.execution_count is not None)
    ]
    assert not dirty, f"{name}: cells {dirty} have outputs; run tools/clear_notebooks.py"
    assert "widgets" not in nb.metadata, f"{name}: widget state stored"
    assert nb.cells[0].cell_type == "markdown" and "Objectives" in nb.cells[0].source


def test_notebooks_match_their_generator():
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "build_notebooks.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_notebooks_define_no_library_code():
    for name in NOTEBOOKS:
        nb = nbformat.read(NB_DIR / f"{name}.ipynb", as_version=4)
        for c in nb.cells:
            if c.cell_type == "code":
                assert "\ndef " not in "\n" + c.source and "\nclass " not in "\n" + c.source, (
                    f"{name}: a code cell defines a function or class:\n{c.source}"
                )


def _outputs(cell) -> list:
    return cell.get("outputs", []) if cell.cell_type == "code" else []


def _text(cell) -> str:
    parts = []
    for o in _outputs(cell):
        if o.output_type == "stream":
            parts.append(o.text)
        elif "data" in o and "text/plain" in o.data:
            parts.append(o.data["text/plain"])
    return "".join(parts)


def _widget_images(nb) -> int:
    """Number of Output widgets (the insides of ``interactive``) that hold a PNG."""
    state = nb.metadata.get("widgets", {}).get("application/vnd.jupyter.widget-state+json", {})
    n = 0
    for model in state.get("state", {}).values():
        outs = model.get("state", {}).get("outputs", [])
        if any("image/png" in o.get("data", {}) for o in outs):
            n += 1
    return n


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_runs(executed, name, impl):
    r = executed[(name, impl)]
    assert r["rc"] == 0, f"{name} with {impl} failed:\n{r['stderr']}"
    nb = r["nb"]
    errors = [o for c in nb.cells for o in _outputs(c) if o.output_type == "error"]
    assert not errors, f"{name}: error outputs {errors}"
    stderr = "".join(o.text for c in nb.cells for o in _outputs(c) if o.get("name") == "stderr")
    assert "Traceback" not in stderr, f"{name} ({impl}) wrote a traceback:\n{stderr}"
    shows = [
        i
        for i, c in enumerate(nb.cells)
        if c.cell_type == "code" and "plt.show()" in c.source and "lambda" not in c.source
    ]
    for i in shows if impl == "solutions" else []:  # exercises may skip a figure
        assert any("image/png" in o.get("data", {}) for o in _outputs(nb.cells[i])), (
            f"{name} ({impl}): cell {i} draws no figure"
        )
    interactive = [
        c
        for c in nb.cells
        if c.cell_type == "code" and ("interactive_plot" in c.source or "explorer(" in c.source)
    ]
    assert interactive, f"{name}: no ipywidgets control"
    for c in interactive:
        assert any(
            "application/vnd.jupyter.widget-view+json" in o.get("data", {}) for o in _outputs(c)
        ), f"{name} ({impl}): a widget cell displayed no widget"
    assert _widget_images(nb) >= len(interactive), f"{name} ({impl}): a widget drew no figure"
    for c in nb.cells:
        if c.cell_type == "code" and "va.show(" in c.source:
            html = "".join(o.get("data", {}).get("text/html", "") for o in _outputs(c))
            assert "<script" in html, f"{name} ({impl}): the animation was not embedded"
    images = sum("image/png" in o.get("data", {}) for c in nb.cells for o in _outputs(c))
    assert images + _widget_images(nb) >= 1, f"{name} ({impl}): no figure at all"
    friendly = sum(_text(c).count(FRIENDLY) for c in nb.cells)
    uses_exercise = any(
        "vwid.load_exercise(" in c.source for c in nb.cells if c.cell_type == "code"
    )
    if impl == "solutions":
        assert friendly == 0, f"{name}: the solutions are reported as not written"
    elif uses_exercise:
        assert friendly >= 1, f"{name}: nothing says the exercise is not attempted yet"
    last = _text(nb.cells[-1])
    if (name, impl) == GRADED_FOR_REAL:
        assert "100 %" in last and "well done" in last, f"{name}: grader cell printed {last!r}"
    else:
        assert "graded tests" in last, f"{name}: the last cell is not the grader"


def test_clear_tool_clears_an_executed_notebook(executed, tmp_path):
    nb = executed[("00_welcome", "solutions")]["nb"]
    path = tmp_path / "executed.ipynb"
    nbformat.write(nb, path)
    check = [sys.executable, str(ROOT / "tools" / "clear_notebooks.py"), "--check", str(path)]
    assert subprocess.run(check, capture_output=True, timeout=60).returncode == 1
    subprocess.run(check[:2] + [str(path)], check=True, capture_output=True, timeout=60)
    assert subprocess.run(check, capture_output=True, timeout=60).returncode == 0
    cleared = nbformat.read(path, as_version=4)
    assert [c.source for c in cleared.cells] == [c.source for c in nb.cells]
