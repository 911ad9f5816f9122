"""Scenario files (DESIGN.md §5): the schema, its parser and :class:`ScenarioError`.

A scenario is one JSON file (or a dict of the same shape), metres and radians in the world
frame W:

=============  ===========================================================================
field          meaning
=============  ===========================================================================
``name``       optional non-empty string (default: the file's stem)
``walls``      list of segments ``[[x0, y0], [x1, y1]]`` (may be empty)
``landmarks``  optional list of recognised objects: ``id`` (int, unique), a shape, optional
               ``color`` ``[r, g, b]`` (0-255) and ``height`` [m]
``obstacles``  optional list of unrecognised objects: a shape, optional ``movable`` (bool),
               ``color``, ``height`` [m] and ``mass`` [kg]
``robot``      ``{"start": [x, y, theta]}``: the robot's start pose X_WR
``goal``       ``[x, y, theta]``
``waypoints``  optional list of ``[x, y]``
=============  ===========================================================================

A shape is ``{"shape": "circle", "center": [x, y], "radius": r}`` or
``{"shape": "box", "center": [x, y], "size": [w, h], "angle": a}`` (``angle`` optional).

:func:`load_scenario` checks every field and raises :class:`ScenarioError` naming the file
and the field (``aisl_lab.json: obstacles[0].radius: must be > 0, got -0.1``), never a
traceback from deep inside. The checks of numbers and vectors are :mod:`nao_teach.checks`'s,
called with the name ``"FILE: FIELD"``. Beyond the types, the robot's footprint (a circle of
radius :data:`ROBOT_RADIUS`) must start clear of every object and wall, the goal must not lie
inside an object, and start, goal and waypoints must lie inside the walls' bounding box.

This module knows nothing of pymunk: :class:`nao_teach.sim.world.World` builds the physics
from a :class:`Scenario`.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from importlib.abc import Traversable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nao_teach.checks import finite_real, finite_vector

__all__ = [
    "ROBOT_RADIUS",
    "LANDMARK_PALETTE",
    "OBSTACLE_PALETTE",
    "WALL_COLOR",
    "WALL_HEIGHT",
    "DEFAULT_LANDMARK_HEIGHT",
    "DEFAULT_OBSTACLE_HEIGHT",
    "DEFAULT_OBSTACLE_MASS",
    "ScenarioError",
    "ScenarioWarning",
    "Shape",
    "Landmark",
    "Obstacle",
    "Scenario",
    "landmark_color",
    "load_scenario",
    "scenario_names",
]

Array = NDArray[np.float64]

#: Robot footprint radius [m]. NAO v4 is 0.275 m wide at the shoulders and ≈ 0.3 m across with
#: its arms hanging; a circle of radius 0.15 m centred on the torso covers the feet and arms
#: while walking. The parser keeps the start pose this far from every object and wall.
ROBOT_RADIUS = 0.15

#: Default landmark colours, indexed by ``id % len``: saturated, far apart in hue (RGB 0–255).
LANDMARK_PALETTE: tuple[tuple[int, int, int], ...] = (
    (230, 25, 75),  # red
    (40, 190, 60),  # green
    (0, 90, 230),  # blue
    (255, 200, 0),  # yellow
    (145, 30, 200),  # purple
    (0, 200, 220),  # cyan
    (240, 50, 230),  # magenta
    (255, 120, 0),  # orange
)
#: Default obstacle colours, indexed by obstacle position: dull greys and browns (low
#: saturation), never in :data:`LANDMARK_PALETTE`.
OBSTACLE_PALETTE: tuple[tuple[int, int, int], ...] = (
    (110, 100, 90),  # dark taupe
    (140, 115, 85),  # brown
    (95, 95, 95),  # grey
    (125, 110, 100),  # greyish brown
    (80, 70, 60),  # dark brown
)
#: Wall colour (a pale, unsaturated beige); walls carry no colour field in the file.
WALL_COLOR: tuple[int, int, int] = (205, 200, 185)
#: Wall height [m] (the camera sees walls up to it).
WALL_HEIGHT = 1.2
#: Default heights [m] of a landmark and an obstacle without a ``height`` field.
DEFAULT_LANDMARK_HEIGHT = 0.45
DEFAULT_OBSTACLE_HEIGHT = 0.35
#: Default mass [kg] of a movable obstacle without a ``mass`` field.
DEFAULT_OBSTACLE_MASS = 1.0

_SHAPES = ("circle", "box")


class ScenarioWarning(UserWarning):
    """A scenario file has a key the format does not know (ignored; likely a typo).

    Example: ``my_room.json: landmark: unknown key, ignored (did you mean 'landmarks'?)``.
    """


class ScenarioError(ValueError):
    """A scenario file is malformed; the message names the file and the field.

    Example: ``aisl_lab.json: obstacles[0].radius: must be > 0, got -0.1``.
    """


def landmark_color(landmark_id: int) -> tuple[int, int, int]:
    """Default colour of landmark ``landmark_id``: ``LANDMARK_PALETTE[id % len]``."""
    return LANDMARK_PALETTE[int(landmark_id) % len(LANDMARK_PALETTE)]


# --------------------------------------------------------------------------- shapes and scenario


@dataclass(frozen=True)
class Shape:
    """A circle (``center``, ``radius``) or a box (``center``, ``size = [w, h]``, ``angle``) in W.

    ``size[0]`` is along the box's own x-axis, which is rotated by ``angle`` [rad] from W's.
    """

    kind: str
    center: tuple[float, float]
    radius: float = 0.0
    size: tuple[float, float] = (0.0, 0.0)
    angle: float = 0.0

    @property
    def diameter(self) -> float:
        """Width [m]: ``2 r`` for circles, ``max(w, h)`` for boxes (the landmark's known size)."""
        return 2.0 * self.radius if self.kind == "circle" else float(max(self.size))

    def corners(self) -> Array:
        """(4, 2) box corners in W, counter-clockwise (boxes only)."""
        w, h = self.size[0] / 2.0, self.size[1] / 2.0
        c, s = math.cos(self.angle), math.sin(self.angle)
        local = np.array([[-w, -h], [w, -h], [w, h], [-w, h]])
        return local @ np.array([[c, s], [-s, c]]) + np.asarray(self.center)

    def distance(self, p: Any) -> float:
        """Signed distance [m] from point ``p`` (2,) in W to the shape's boundary (< 0 inside)."""
        p = np.asarray(p, dtype=float) - np.asarray(self.center)
        if self.kind == "circle":
            return float(np.hypot(*p) - self.radius)
        c, s = math.cos(self.angle), math.sin(self.angle)
        q = np.abs(np.array([c * p[0] + s * p[1], -s * p[0] + c * p[1]]))
        q = q - np.asarray(self.size) / 2.0
        outside = float(np.hypot(*np.maximum(q, 0.0)))
        return outside + min(max(q[0], q[1]), 0.0)


@dataclass(frozen=True)
class Landmark:
    """A recognisable object: ``id`` (the camera's mark ID), its shape, colour (RGB) and height."""

    id: int
    shape: Shape
    color: tuple[int, int, int] = (0, 0, 0)
    height: float = DEFAULT_LANDMARK_HEIGHT


@dataclass(frozen=True)
class Obstacle:
    """An unrecognised object; ``movable`` ones are pushed by collisions (mass in kg)."""

    shape: Shape
    movable: bool = False
    color: tuple[int, int, int] = OBSTACLE_PALETTE[0]
    height: float = DEFAULT_OBSTACLE_HEIGHT
    mass: float = DEFAULT_OBSTACLE_MASS


@dataclass(frozen=True, eq=False)
class Scenario:
    """A parsed, checked scenario (DESIGN.md §5). Metres and radians in W.

    Attributes
    ----------
    name : str
    walls : (m, 2, 2) ndarray
        Wall segments ``[[x0, y0], [x1, y1]]``.
    landmarks : tuple of Landmark
    obstacles : tuple of Obstacle
    start : (3,) ndarray
        Robot start pose X_WR.
    goal : (3,) ndarray
        Goal pose.
    waypoints : (K, 2) ndarray or None
    source : str
        Where it came from (file name, path or ``"<dict>"``), used in error messages.

    Notes
    -----
    The arrays are read-only (a scenario is shared by everything built from it); compare
    scenarios with :meth:`to_dict`.
    """

    name: str
    walls: Array
    landmarks: tuple[Landmark, ...]
    obstacles: tuple[Obstacle, ...]
    start: Array
    goal: Array
    waypoints: Array | None = None
    source: str = "<dict>"

    def without_obstacles(self) -> Scenario:
        """The same room with no obstacles (name gets ``_no_obstacle``)."""
        return dataclasses.replace(self, name=f"{self.name}_no_obstacle", obstacles=())

    def landmark(self, landmark_id: int) -> Landmark:
        """The landmark with this ``id`` (KeyError if none)."""
        for lm in self.landmarks:
            if lm.id == landmark_id:
                return lm
        raise KeyError(f"{self.name}: no landmark with id {landmark_id}")

    def to_dict(self) -> dict:
        """The scenario as a JSON-able dict of the file format (round-trips through load)."""
        out: dict = {
            "name": self.name,
            "walls": self.walls.tolist(),
            "landmarks": [
                {"id": lm.id, **_shape_dict(lm.shape), "color": list(lm.color), "height": lm.height}
                for lm in self.landmarks
            ],
            "obstacles": [
                {
                    **_shape_dict(ob.shape),
                    "movable": ob.movable,
                    "color": list(ob.color),
                    "height": ob.height,
                    "mass": ob.mass,
                }
                for ob in self.obstacles
            ],
            "robot": {"start": self.start.tolist()},
            "goal": self.goal.tolist(),
        }
        if self.waypoints is not None:
            out["waypoints"] = self.waypoints.tolist()
        return out


def _shape_dict(s: Shape) -> dict:
    """A :class:`Shape` as the file's shape fields."""
    d: dict = {"shape": s.kind, "center": list(s.center)}
    if s.kind == "circle":
        d["radius"] = s.radius
    else:
        d["size"] = list(s.size)
        d["angle"] = s.angle
    return d


# ------------------------------------------------------------------------- field checks
#
# Each takes ``src`` (the file) and ``where`` (the field) and names both on error; numbers and
# vectors go through nao_teach.checks with the name "FILE: FIELD".


def _fail(src: str, where: str, msg: str) -> ScenarioError:
    return ScenarioError(f"{src}: {where}: {msg}")


def _get(d: Mapping, key: str, src: str, where: str, default: Any = ...) -> Any:
    """``d[key]``; a missing key is an error naming ``where + key`` unless a default is given."""
    if key in d:
        return d[key]
    if default is ...:
        raise _fail(src, f"{where}{key}", "missing field")
    return default


def _number(v: Any, src: str, where: str, *, positive: bool = False) -> float:
    return finite_real(v, f"{src}: {where}", positive=positive, exc=ScenarioError)


def _point(v: Any, n: int, src: str, where: str) -> tuple[float, ...]:
    return tuple(finite_vector(v, f"{src}: {where}", n, exc=ScenarioError).tolist())


def _list(v: Any, src: str, where: str, what: str) -> list:
    if not isinstance(v, list):
        raise _fail(src, where, f"must be a list{what}, got {type(v).__name__}")
    return v


def _color(v: Any, src: str, where: str) -> tuple[int, int, int]:
    ok = (
        isinstance(v, (list, tuple))
        and len(v) == 3
        and all(isinstance(x, int) and not isinstance(x, bool) and 0 <= x <= 255 for x in v)
    )
    if not ok:
        raise _fail(src, where, f"must be [r, g, b] with integers 0..255, got {v!r}")
    return (int(v[0]), int(v[1]), int(v[2]))


def _height(d: Mapping, default: float, src: str, where: str) -> float:
    if "height" not in d:
        return default
    return _number(d["height"], src, f"{where}.height", positive=True)


# ------------------------------------------------------------------------------ parser phases

#: the keys of the file format (DESIGN §5), per object; any other is warned about, not refused:
#: a file of this shape with more in it must still load
_KEYS = {
    "": ("name", "description", "walls", "landmarks", "obstacles", "robot", "goal", "waypoints"),
    "robot": ("start",),
    "landmarks": ("id", "shape", "center", "radius", "size", "angle", "color", "height"),
    "obstacles": (
        "shape",
        "center",
        "radius",
        "size",
        "angle",
        "movable",
        "color",
        "mass",
        "height",
    ),
}


def _warn_unknown_keys(d: Mapping, src: str, where: str, kind: str) -> None:
    """Warn (:class:`ScenarioWarning`) about each key of ``d`` the format does not know: a
    misspelt ``"landmark"`` would otherwise leave a room without landmarks, silently."""
    known = _KEYS[kind]
    for key in d:
        if key in known:
            continue
        close = difflib.get_close_matches(str(key), known, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        field = f"{where}.{key}" if where else str(key)
        warnings.warn(f"{src}: {field}: unknown key, ignored{hint}", ScenarioWarning, stacklevel=4)


def _parse_shape(d: Any, src: str, where: str) -> Shape:
    if not isinstance(d, Mapping):
        raise _fail(src, where, f"must be an object, got {type(d).__name__}")
    kind = _get(d, "shape", src, where + ".")
    if kind not in _SHAPES:
        raise _fail(src, f"{where}.shape", f"unknown shape {kind!r} (expected 'circle' or 'box')")
    center = _point(_get(d, "center", src, where + "."), 2, src, f"{where}.center")
    if kind == "circle":
        r = _number(_get(d, "radius", src, where + "."), src, f"{where}.radius", positive=True)
        return Shape("circle", center, radius=r)
    size = _point(_get(d, "size", src, where + "."), 2, src, f"{where}.size")
    if min(size) <= 0:
        raise _fail(src, f"{where}.size", f"must be > 0, got {list(size)!r}")
    angle = _number(d.get("angle", 0.0), src, f"{where}.angle")
    return Shape("box", center, size=(size[0], size[1]), angle=angle)


def _parse_name(d: Mapping, src: str) -> str:
    name = d.get("name", Path(src).stem if src != "<dict>" else "scenario")
    if not isinstance(name, str) or not name:
        raise _fail(src, "name", f"must be a non-empty string, got {name!r}")
    return name


def _parse_walls(d: Mapping, src: str) -> Array:
    """(m, 2, 2) wall segments, each of non-zero length."""
    walls = []
    for i, w in enumerate(_list(_get(d, "walls", src, ""), src, "walls", " of segments")):
        if not (isinstance(w, (list, tuple)) and len(w) == 2):
            raise _fail(src, f"walls[{i}]", f"must be [[x0, y0], [x1, y1]], got {w!r}")
        a = _point(w[0], 2, src, f"walls[{i}][0]")
        b = _point(w[1], 2, src, f"walls[{i}][1]")
        if math.dist(a, b) < 1e-9:
            raise _fail(src, f"walls[{i}]", "has zero length")
        walls.append([a, b])
    return np.asarray(walls, dtype=float).reshape(-1, 2, 2)


def _parse_landmarks(d: Mapping, src: str) -> list[Landmark]:
    landmarks = []
    seen: dict[int, int] = {}
    for i, lm in enumerate(_list(d.get("landmarks", []), src, "landmarks", "")):
        where = f"landmarks[{i}]"
        sh = _parse_shape(lm, src, where)
        _warn_unknown_keys(lm, src, where, "landmarks")
        lid = _get(lm, "id", src, where + ".")
        if not isinstance(lid, int) or isinstance(lid, bool):
            raise _fail(src, f"{where}.id", f"must be an integer, got {lid!r}")
        if lid in seen:
            raise _fail(src, f"{where}.id", f"duplicate landmark id {lid} (landmarks[{seen[lid]}])")
        seen[lid] = i
        color = _color(lm["color"], src, f"{where}.color") if "color" in lm else landmark_color(lid)
        landmarks.append(Landmark(lid, sh, color, _height(lm, DEFAULT_LANDMARK_HEIGHT, src, where)))
    return landmarks


def _parse_obstacles(d: Mapping, src: str) -> list[Obstacle]:
    obstacles = []
    for i, ob in enumerate(_list(d.get("obstacles", []), src, "obstacles", "")):
        where = f"obstacles[{i}]"
        sh = _parse_shape(ob, src, where)
        _warn_unknown_keys(ob, src, where, "obstacles")
        movable = ob.get("movable", False)
        if not isinstance(movable, bool):
            raise _fail(src, f"{where}.movable", f"must be true or false, got {movable!r}")
        if "color" in ob:
            color = _color(ob["color"], src, f"{where}.color")
        else:
            color = OBSTACLE_PALETTE[i % len(OBSTACLE_PALETTE)]
        mass = DEFAULT_OBSTACLE_MASS
        if "mass" in ob:
            mass = _number(ob["mass"], src, f"{where}.mass", positive=True)
        height = _height(ob, DEFAULT_OBSTACLE_HEIGHT, src, where)
        obstacles.append(Obstacle(sh, movable, color, height, mass))
    return obstacles


def _parse_poses(d: Mapping, src: str) -> tuple[Array, Array, Array | None]:
    """The robot's start pose (3,), the goal (3,) and the waypoints (K, 2) or None."""
    robot = _get(d, "robot", src, "")
    if not isinstance(robot, Mapping):
        raise _fail(src, "robot", f"must be an object with a 'start' pose, got {robot!r}")
    _warn_unknown_keys(robot, src, "robot", "robot")
    start = np.array(_point(_get(robot, "start", src, "robot."), 3, src, "robot.start"))
    goal = np.array(_point(_get(d, "goal", src, ""), 3, src, "goal"))
    waypoints = None
    if d.get("waypoints") is not None:
        wps = d["waypoints"]
        if not isinstance(wps, list):
            raise _fail(src, "waypoints", f"must be a list of [x, y], got {wps!r}")
        waypoints = np.array(
            [_point(p, 2, src, f"waypoints[{k}]") for k, p in enumerate(wps)], dtype=float
        ).reshape(-1, 2)
    return start, goal, waypoints


def _check_clearance(
    src: str, walls: Array, objects: list[tuple[str, Shape]], start: Array, goal: Array
) -> None:
    """The robot's footprint starts clear of every object and wall; the goal is in no object."""
    for where, sh in objects:
        if sh.distance(start[:2]) < ROBOT_RADIUS:
            raise _fail(
                src,
                "robot.start",
                f"robot footprint (radius {ROBOT_RADIUS} m) at {start[:2].tolist()} "
                f"overlaps {where}",
            )
        if sh.distance(goal[:2]) < 0:
            raise _fail(src, "goal", f"{goal[:2].tolist()} is inside {where}")
    for i, (a, b) in enumerate(walls):
        if _point_segment_distance(start[:2], a, b) < ROBOT_RADIUS:
            raise _fail(
                src,
                "robot.start",
                f"robot footprint (radius {ROBOT_RADIUS} m) at {start[:2].tolist()} "
                f"overlaps walls[{i}]",
            )


def _check_inside_walls(src: str, walls: Array, points: list[tuple[str, Array]]) -> None:
    """Every point lies inside the walls' bounding box (when there are walls).

    A point outside can never be reached: say so now rather than let the mission walk into a
    wall until its budget runs out.
    """
    if not len(walls):
        return
    lo, hi = walls.reshape(-1, 2).min(axis=0), walls.reshape(-1, 2).max(axis=0)
    for where, p in points:
        if np.any(p < lo - 1e-9) or np.any(p > hi + 1e-9):
            raise _fail(
                src,
                where,
                f"{np.asarray(p).tolist()} is outside the walls' bounding box "
                f"x [{lo[0]:g}, {hi[0]:g}], y [{lo[1]:g}, {hi[1]:g}] m",
            )


def _point_segment_distance(p: Array, a: Array, b: Array) -> float:
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.hypot(*(p - (a + t * ab))))


def _parse(d: Any, src: str) -> Scenario:
    """Check and build a :class:`Scenario` from a decoded file ``d`` (``src`` names it)."""
    if not isinstance(d, Mapping):
        raise _fail(src, "<top level>", f"must be a JSON object, got {type(d).__name__}")
    _warn_unknown_keys(d, src, "", "")
    name = _parse_name(d, src)
    walls = _parse_walls(d, src)
    landmarks = _parse_landmarks(d, src)
    obstacles = _parse_obstacles(d, src)
    start, goal, waypoints = _parse_poses(d, src)

    objects = [(f"landmarks[{i}]", lm.shape) for i, lm in enumerate(landmarks)]
    objects += [(f"obstacles[{i}]", ob.shape) for i, ob in enumerate(obstacles)]
    _check_clearance(src, walls, objects, start, goal)
    points = [("robot.start", start[:2]), ("goal", goal[:2])]
    points += [(f"waypoints[{k}]", p) for k, p in enumerate([] if waypoints is None else waypoints)]
    _check_inside_walls(src, walls, points)

    for arr in (walls, start, goal) + (() if waypoints is None else (waypoints,)):
        arr.flags.writeable = False
    return Scenario(
        name=name,
        walls=walls,
        landmarks=tuple(landmarks),
        obstacles=tuple(obstacles),
        start=start,
        goal=goal,
        waypoints=waypoints,
        source=src,
    )


# ------------------------------------------------------------------------------------- loading


def _scenario_dir() -> Traversable:
    return resources.files("nao_teach.sim") / "scenarios"


def scenario_names() -> list[str]:
    """Names of the shipped scenarios (``aisl_lab``, ``aisl_lab_no_obstacle``, ``office``, ...)."""
    return sorted(
        p.name[: -len(".json")] for p in _scenario_dir().iterdir() if p.name.endswith(".json")
    )


def _read_text(scenario: str | Path) -> tuple[str, str]:
    """``(text, source)`` of a shipped name or a path; a path that does not exist but names a
    shipped file (``aisl_lab.json``) reads the shipped one."""
    s = str(scenario)
    if isinstance(scenario, str) and "/" not in s and "\\" not in s and not s.endswith(".json"):
        res = _scenario_dir() / f"{s}.json"
        if not res.is_file():
            raise ScenarioError(
                f"{s}: unknown scenario name (shipped: {', '.join(scenario_names())}; "
                "or give a path to a .json file)"
            )
        return res.read_text(encoding="utf-8"), f"{s}.json"
    path = Path(scenario)
    if not path.is_file():
        shipped = _scenario_dir() / path.name
        if path.parent == Path(".") and shipped.is_file():
            path = Path(str(shipped))
        else:
            raise ScenarioError(f"{s}: no such scenario file")
    return path.read_text(encoding="utf-8"), s


def load_scenario(scenario: str | Path | Mapping | Scenario) -> Scenario:
    """Load and check a scenario: a shipped name, a path to a JSON file, or a dict.

    Parameters
    ----------
    scenario : str, Path, Mapping or Scenario
        A shipped name (see :func:`scenario_names`), a path to a ``.json`` file, a dict of the
        file's shape, or an already loaded :class:`Scenario` (returned as is).

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        naming the file and the field (missing/mistyped field, non-positive radius or size,
        unknown shape, duplicate landmark id, start inside an object, start/goal/waypoint
        outside the walls' bounding box when there are walls, JSON syntax error with its line
        and column, unknown name or missing file).
    """
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Mapping):
        return _parse(scenario, "<dict>")
    if not isinstance(scenario, (str, Path)):
        raise ScenarioError(
            f"<scenario>: expected a name, a path or a dict, got {type(scenario).__name__}"
        )
    text, src = _read_text(scenario)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise ScenarioError(
            f"{src}: line {e.lineno} column {e.colno}: invalid JSON: {e.msg}"
        ) from None
    return _parse(data, src)
