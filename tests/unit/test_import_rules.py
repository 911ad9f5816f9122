"""The layer rules of DESIGN.md §2, checked on the source (AST) and at import time."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.timeout(120)

PKG = Path(__file__).resolve().parents[2] / "nao_teach"
PURE = ("geometry", "estimation", "perception", "control")
HEAVY = ("matplotlib", "pymunk", "qi", "ipywidgets", "socket")


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def _modules() -> list[Path]:
    return sorted(PKG.rglob("*.py"))


def _layer(path: Path) -> str:
    rel = path.relative_to(PKG)
    return rel.parts[0].removesuffix(".py")


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PKG)))
def test_layer_imports(path: Path) -> None:
    names = _imports(path)
    layer = _layer(path)
    rel = str(path.relative_to(PKG))
    if layer in PURE:
        bad = names & {*HEAVY, "json", "pathlib", "io"}
        assert not bad, f"{rel}: pure-math layer imports {sorted(bad)}"
    if layer != "viz":
        bad = names & {"matplotlib", "ipywidgets"}
        assert not bad, f"{rel}: only nao_teach/viz/ may import {sorted(bad)}"
    if rel not in ("naoqi/server.py", "naoqi/client.py"):
        assert "qi" not in names, f"{rel}: only naoqi/server.py and naoqi/client.py may import qi"
    if layer not in ("sim", "benchmarks"):
        assert "pymunk" not in names, f"{rel}: only nao_teach/sim/ may import pymunk"


def test_qi_is_imported_lazily() -> None:
    """`qi` appears only inside functions of server.py/client.py, never at module level."""
    for rel in ("naoqi/server.py", "naoqi/client.py"):
        tree = ast.parse((PKG / rel).read_text())
        top = {
            a.name.split(".")[0]
            for node in tree.body
            if isinstance(node, ast.Import)
            for a in node.names
        }
        top |= {
            node.module.split(".")[0]
            for node in tree.body
            if isinstance(node, ast.ImportFrom) and node.module
        }
        assert "qi" not in top, f"{rel} imports qi at module level"


def test_pure_layers_import_without_heavy_modules() -> None:
    """Importing the pure layers pulls in none of matplotlib, pymunk, qi, ipywidgets."""
    mods = [f"nao_teach.{m}" for m in PURE if (PKG / m).exists() or (PKG / f"{m}.py").exists()]
    subs = []
    for m in ("estimation", "perception", "control"):
        subs += [f"nao_teach.{m}.{p.stem}" for p in (PKG / m).glob("*.py") if p.stem != "__init__"]
    code = (
        "import importlib, sys\n"
        f"for m in {mods + subs!r}: importlib.import_module(m)\n"
        f"bad = [h for h in {list(HEAVY[:4])!r} if h in sys.modules]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"pure layers imported: {out.stdout.strip()}"


def test_package_imports_without_qi() -> None:
    """`import nao_teach` and the in-process session need no qi (it is an optional extra)."""
    code = "import sys; sys.modules['qi'] = None\nimport nao_teach, nao_teach.cli\nprint('ok')\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


# ------------------------------------------------------- the layer table (issue 12, DESIGN.md §2)
#
# Lowest first. A module may import from its own level and below, never from above. The level
# of a module is that of its top-level name under nao_teach/ ("sim" for nao_teach/sim/world.py,
# "__init__" for nao_teach/__init__.py).
LAYERS: tuple[tuple[str, ...], ...] = (
    ("checks", "environment", "hardware", "geometry", "_geometry_kernels", "kernels"),
    ("estimation", "perception", "control"),
    ("sim",),
    ("naoqi",),
    ("robot",),
    ("mission", "datasets"),
    ("viz", "demo"),
    ("course", "grading", "pytest_plugin"),
    ("cli", "bench", "__init__"),
)
LEVEL = {name: i for i, names in enumerate(LAYERS) for name in names}

# Arrows that run up the table in today's tree, each to be removed by the issue named. The list
# can only shrink: a test fails when an entry no longer exists, so delete it with the arrow.
# (importing module relative to nao_teach/, imported top-level name)
ALLOWED_UPWARD: dict[tuple[str, str], str] = {
}

# Modules under nao_teach/mission* that still reach the robot through ``session.backend``
# (issue 12: the mission talks to the robot only through the NAOqi session).
ALLOWED_BACKEND: dict[str, str] = {
}

# Modules that still read a NAO_TEACH_* variable from os.environ themselves instead of asking
# nao_teach.environment (issue 12: one environment reader; their owners move them).
ALLOWED_ENV_READERS: dict[str, str] = {
}


def _rel(path: Path) -> str:
    return path.relative_to(PKG).as_posix()


def _package_of(path: Path) -> str:
    """Dotted package a relative import in ``path`` starts from (level 1): the folder's, for a
    module and for an ``__init__.py`` alike."""
    return ".".join(["nao_teach", *path.relative_to(PKG).parent.parts])


def _top(dotted: str) -> str | None:
    """Top-level name under nao_teach of a dotted module (None outside the package)."""
    parts = dotted.split(".")
    if parts[0] != "nao_teach":
        return None
    return parts[1] if len(parts) > 1 else "__init__"


def nao_teach_imports(path: Path) -> list[tuple[int, str]]:
    """Every ``(line, top-level name)`` that ``path`` imports from nao_teach.

    All of them: module level and inside functions, ``import x``, ``from x import y``, relative
    imports, and ``importlib.import_module("nao_teach...")`` with a constant name.
    ``from nao_teach import geometry`` imports ``geometry``; ``from nao_teach import Robot``
    the package's ``__init__``.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    out: list[tuple[int, str]] = []

    def add(line: int, dotted: str, names: list[str] = ()) -> None:
        top = _top(dotted)
        if top is None:
            return
        if top != "__init__" or not names:
            out.append((line, top))
            return
        for n in names:  # from nao_teach import X: a top-level module or a name of __init__
            out.append((line, n if n in LEVEL else "__init__"))

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                add(node.lineno, a.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = _package_of(path).split(".")
                base = base[: len(base) - (node.level - 1)]
                dotted = ".".join([*base, *([node.module] if node.module else [])])
            else:
                dotted = node.module or ""
            add(node.lineno, dotted, [a.name for a in node.names])
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, (ast.Attribute, ast.Name))
            and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            add(node.lineno, node.args[0].value)
    return out


def _upward_arrows() -> dict[tuple[str, str], list[int]]:
    arrows: dict[tuple[str, str], list[int]] = {}
    for path in _modules():
        me = _layer(path)
        for line, target in nao_teach_imports(path):
            if target in LEVEL and me in LEVEL and LEVEL[target] > LEVEL[me]:
                arrows.setdefault((_rel(path), target), []).append(line)
    return arrows


def test_the_import_reader_sees_every_form(tmp_path: Path) -> None:
    pkg = tmp_path / "nao_teach"
    (pkg / "sim").mkdir(parents=True)
    src = pkg / "sim" / "world.py"
    src.write_text(
        "import nao_teach.geometry\n"
        "from nao_teach.sim.scenario import load_scenario\n"
        "from nao_teach import robot, Robot\n"
        "from .. import viz\n"
        "from ..checks import real\n"
        "from . import sensors\n"
        "def f():\n"
        "    from nao_teach.mission import run_mission\n"
        "    import importlib\n"
        "    return importlib.import_module('nao_teach.demo')\n"
        "import numpy\n"
    )
    global PKG
    saved, PKG = PKG, pkg
    try:
        got = nao_teach_imports(src)
    finally:
        PKG = saved
    assert got == [
        (1, "geometry"),
        (2, "sim"),
        (3, "robot"),
        (3, "__init__"),
        (4, "viz"),
        (5, "checks"),
        (6, "sim"),
        (8, "mission"),
        (10, "demo"),
    ], got


def test_every_module_has_a_layer() -> None:
    tops = {_layer(p) for p in _modules()}
    missing = tops - set(LEVEL)
    assert not missing, f"nao_teach/{sorted(missing)} not in the layer table of this test"


def test_no_import_runs_up_the_layers() -> None:
    bad = {arrow: lines for arrow, lines in _upward_arrows().items() if arrow not in ALLOWED_UPWARD}
    msg = "; ".join(
        f"{mod} (level {LEVEL[_layer(PKG / mod)]}) imports {target} (level {LEVEL[target]}) "
        f"at line(s) {lines}"
        for (mod, target), lines in sorted(bad.items())
    )
    assert not bad, f"imports up the layer table (DESIGN.md §2): {msg}"


def test_allowed_upward_arrows_still_exist() -> None:
    stale = set(ALLOWED_UPWARD) - set(_upward_arrows())
    assert not stale, f"fixed: delete {sorted(stale)} from ALLOWED_UPWARD"


def _backend_uses(path: Path) -> list[int]:
    """Lines where ``path`` touches a ``backend`` attribute (``session.backend``,
    ``getattr(session, "backend")``)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr == "backend":
            lines.append(node.lineno)
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("getattr", "hasattr", "setattr")
            and len(node.args) >= 2
            and isinstance(node.args[1], ast.Constant)
            and node.args[1].value == "backend"
        ):
            lines.append(node.lineno)
    return lines


def _mission_modules() -> list[Path]:
    return [p for p in _modules() if _rel(p).startswith("mission")]


def test_mission_reaches_the_robot_only_through_the_session() -> None:
    assert _mission_modules(), "no nao_teach/mission* module found"
    bad = {
        _rel(p): lines
        for p in _mission_modules()
        if (lines := _backend_uses(p)) and _rel(p) not in ALLOWED_BACKEND
    }
    assert not bad, f"the mission touches session.backend (use the NAOqi session): {bad}"


def test_allowed_backend_uses_still_exist() -> None:
    uses = {_rel(p) for p in _mission_modules() if _backend_uses(p)}
    stale = set(ALLOWED_BACKEND) - uses
    assert not stale, f"fixed: delete {sorted(stale)} from ALLOWED_BACKEND"


def _is_environ(node: ast.AST) -> bool:
    """``os.environ`` or a bare ``environ``."""
    return (isinstance(node, ast.Attribute) and node.attr == "environ") or (
        isinstance(node, ast.Name) and node.id == "environ"
    )


def _env_reads(path: Path) -> list[tuple[int, str]]:
    """``(line, NAME)`` of every read of a ``NAO_TEACH_*`` variable from the process
    environment: ``os.environ[...]``, ``os.environ.get/pop/setdefault(...)``,
    ``os.getenv(...)``, ``... in os.environ``; the name a constant or a module-level constant."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    consts = {
        t.id: node.value.value
        for node in tree.body
        if isinstance(node, ast.Assign)
        and isinstance(node.value, ast.Constant)
        and isinstance(node.value.value, str)
        for t in node.targets
        if isinstance(t, ast.Name)
    }

    def name_of(node: ast.AST) -> str | None:
        v = node.value if isinstance(node, ast.Constant) else consts.get(getattr(node, "id", ""))
        return v if isinstance(v, str) and v.startswith("NAO_TEACH_") else None

    reads = []
    for node in ast.walk(tree):
        key = None
        if isinstance(node, ast.Subscript) and _is_environ(node.value):
            if isinstance(node.ctx, ast.Load):
                key = name_of(node.slice)
        elif isinstance(node, ast.Call) and node.args and isinstance(node.func, ast.Attribute):
            f = node.func
            if (f.attr in ("get", "pop", "setdefault") and _is_environ(f.value)) or (
                f.attr == "getenv"
            ):
                key = name_of(node.args[0])
        elif isinstance(node, ast.Call) and node.args and isinstance(node.func, ast.Name):
            if node.func.id == "getenv":
                key = name_of(node.args[0])
        elif isinstance(node, ast.Compare) and any(_is_environ(c) for c in node.comparators):
            key = name_of(node.left)
        if key:
            reads.append((node.lineno, key))
    return reads


def test_env_reader_sees_the_forms(tmp_path: Path) -> None:
    src = tmp_path / "m.py"
    src.write_text(
        "import os\nfrom os import environ, getenv\nVAR = 'NAO_TEACH_IMPL'\n"
        "a = os.environ['NAO_TEACH_FAST']\nb = os.environ.get('NAO_TEACH_DATA', '')\n"
        "c = os.getenv(VAR)\nd = 'NAO_TEACH_ROOT' in os.environ\ne = getenv('NAO_TEACH_X')\n"
        "os.environ['NAO_TEACH_SET'] = '1'\nf = os.environ.get('HOME')\n"
        "g = environ['NAO_TEACH_Y']\n"
    )
    assert _env_reads(src) == [
        (4, "NAO_TEACH_FAST"),
        (5, "NAO_TEACH_DATA"),
        (6, "NAO_TEACH_IMPL"),
        (7, "NAO_TEACH_ROOT"),
        (8, "NAO_TEACH_X"),
        (11, "NAO_TEACH_Y"),
    ]


def test_only_environment_py_reads_nao_teach_variables() -> None:
    bad = {
        _rel(p): reads
        for p in _modules()
        if (reads := _env_reads(p)) and _rel(p) not in ("environment.py", *ALLOWED_ENV_READERS)
    }
    assert not bad, f"read NAO_TEACH_* through nao_teach.environment.settings(): {bad}"


def test_allowed_env_readers_still_read() -> None:
    stale = {rel for rel in ALLOWED_ENV_READERS if not _env_reads(PKG / rel)}
    assert not stale, f"fixed: delete {sorted(stale)} from ALLOWED_ENV_READERS"


def test_no_private_numpy_imports() -> None:
    """``numpy._core`` and friends change without notice between numpy releases."""
    bad = []
    for path in _modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            mods = []
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                mods = [node.module]
            for m in mods:
                parts = m.split(".")
                if parts[0] == "numpy" and any(p.startswith("_") for p in parts[1:]):
                    bad.append(f"{_rel(path)}:{node.lineno} imports {m}")
    assert not bad, bad
