"""Top-down drawings in the world frame W: walls, landmarks, obstacles, the robot, its sensors.

Every function takes a matplotlib ``Axes`` first, draws on it, and returns the artists it added
(so tests and animations can count and update them). Nothing here runs a simulation.

The world can be given as a scenario name (``"aisl_lab"``), a :class:`nao_teach.sim.world.Scenario`,
a scenario ``dict`` in the JSON layout of DESIGN §5, or a live :class:`nao_teach.sim.world.World`
(then movable obstacles are drawn where they are now, from ``world.geometry()``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle, Polygon, Rectangle, Wedge

from nao_teach.geometry import transform_points

__all__ = [
    "COLORS",
    "NAO_HFOV",
    "NAO_VFOV",
    "ROBOT_RADIUS",
    "WorldArtists",
    "world_axes",
    "draw_world",
    "draw_robot",
    "draw_scan",
    "draw_camera_fov",
    "draw_sonar",
    "draw_path",
    "scan_points",
]

#: Colours used throughout the course (landmarks green: recognised; obstacles red: avoided).
COLORS = {
    "wall": "0.15",
    "landmark": "tab:green",
    "obstacle": "tab:red",
    "robot": "tab:blue",
    "truth": "k",
    "odometry": "tab:orange",
    "estimate": "tab:blue",
    "reference": "tab:purple",
    "scan": "tab:cyan",
    "fov": "gold",
    "sonar": "tab:pink",
    "goal": "tab:purple",
}
#: NAO top camera field of view (rad), DESIGN §4.
NAO_HFOV = float(np.deg2rad(60.9))
NAO_VFOV = float(np.deg2rad(47.6))
#: Drawn radius of the robot when the world does not say (m).
ROBOT_RADIUS = 0.15


@dataclass(frozen=True)
class WorldArtists:
    """What :func:`draw_world` added: one list per kind, so tests can count them."""

    walls: list
    landmarks: list
    obstacles: list
    labels: list
    markers: list

    def count(self) -> int:
        """Number of artists added."""
        return sum(
            len(x) for x in (self.walls, self.landmarks, self.obstacles, self.labels, self.markers)
        )


# ----------------------------------------------------------------------------- input plumbing
def _get(obj: Any, name: str, default: Any = None) -> Any:
    if isinstance(obj, Mapping):
        return obj.get(name, default)
    return getattr(obj, name, default)


def _resolve(world: Any) -> tuple[Any, Any]:
    """(scenario, live_world_or_None) for any accepted world argument."""
    if isinstance(world, str):
        from nao_teach.sim.world import load_scenario  # lazy: viz does not need sim to import

        return load_scenario(world), None
    if hasattr(world, "geometry") and callable(world.geometry) and hasattr(world, "scenario"):
        return world.scenario, world
    if _get(world, "walls") is None and _get(world, "landmarks") is None:
        raise TypeError(
            "draw_world: expected a scenario name, Scenario, scenario dict or World, "
            f"got {type(world).__name__}"
        )
    return world, None


def _shape_of(item: Any) -> tuple[str, dict]:
    """Kind (``"circle"``/``"box"``) and fields of a landmark or obstacle entry."""
    shp = _get(item, "shape")
    src = item
    if shp is not None and not isinstance(shp, str):  # a Shape object or dict inside the entry
        src = shp
        shp = _get(shp, "kind") or _get(shp, "type") or _get(shp, "shape")
    if shp is None:
        shp = "circle" if _get(src, "radius") is not None else "box"
    kind = str(shp)
    fields = {k: _get(src, k) for k in ("center", "radius", "size", "angle")}
    if fields["center"] is None:
        raise ValueError(f"draw_world: {type(item).__name__} entry has no 'center'")
    if kind not in ("circle", "box"):
        raise ValueError(f"draw_world: unknown shape {kind!r} (expected 'circle' or 'box')")
    return kind, fields


def _patch(kind: str, f: dict, **style) -> Any:
    c = np.asarray(f["center"], dtype=float)
    if kind == "circle":
        return Circle(tuple(c), float(f["radius"]), **style)
    w, h = (float(v) for v in f["size"])
    ang = float(f["angle"] or 0.0)
    # Rectangle is anchored at a corner; rotate the corner about the centre.
    corner = transform_points([c[0], c[1], ang], np.array([-w / 2, -h / 2]))
    return Rectangle(tuple(corner), w, h, angle=float(np.rad2deg(ang)), **style)


def world_axes(world: Any = None, *, ax: Axes | None = None, figsize=(6, 5), margin=0.2) -> Axes:
    """A new (or the given) Axes set up for a top-down view: equal aspect, metres, grid.

    With ``world`` the limits are the walls' bounding box plus ``margin`` (m).
    """
    if ax is None:
        _, ax = plt.subplots(figsize=figsize)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (world W)")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    if world is not None:
        scen, _ = _resolve(world)
        walls = np.asarray(_get(scen, "walls"), dtype=float).reshape(-1, 2)
        lo, hi = walls.min(axis=0) - margin, walls.max(axis=0) + margin
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    return ax


def draw_world(
    ax: Axes,
    world: Any,
    *,
    show_ids: bool = True,
    show_goal: bool = True,
    show_start: bool = True,
    show_waypoints: bool = True,
    alpha: float = 0.85,
) -> WorldArtists:
    """Draw walls (segments), landmarks (green, with their ids) and obstacles (red; movable ones
    hatched), plus the start, goal and waypoints of the scenario.

    Parameters
    ----------
    ax : Axes
    world : scenario name, Scenario, scenario dict or World (see module doc)

    Returns
    -------
    WorldArtists — one artist per wall *collection* (1), landmark, obstacle, label and marker.
    """
    scen, live = _resolve(world)
    walls = np.asarray(_get(scen, "walls"), dtype=float).reshape(-1, 2, 2)
    wall_art = []
    if len(walls):
        lc = LineCollection(walls, colors=COLORS["wall"], linewidths=2.5, zorder=3)
        ax.add_collection(lc)
        wall_art.append(lc)
    lm_art, ob_art, labels, markers = [], [], [], []
    for lm in _get(scen, "landmarks") or []:
        kind, f = _shape_of(lm)
        face = _rgb(_get(lm, "color"), COLORS["landmark"])
        p = _patch(kind, f, facecolor=face, edgecolor="darkgreen", lw=2, alpha=alpha)
        p.set_zorder(4)
        ax.add_patch(p)
        lm_art.append(p)
        if show_ids and _get(lm, "id") is not None:
            c = np.asarray(f["center"], dtype=float)
            labels.append(
                ax.annotate(
                    f"L{_get(lm, 'id')}",
                    c,
                    xytext=(6, 6),
                    textcoords="offset points",
                    color="darkgreen",
                    fontsize=9,
                    zorder=6,
                )
            )
    obstacles = list(_get(scen, "obstacles") or [])
    if live is not None:
        ob_art += _draw_live_obstacles(ax, live, obstacles, alpha)
    else:
        for ob in obstacles:
            kind, f = _shape_of(ob)
            hatch = "//" if _get(ob, "movable") else None
            face = _rgb(_get(ob, "color"), COLORS["obstacle"])
            p = _patch(kind, f, facecolor=face, edgecolor="darkred", lw=2, hatch=hatch, alpha=alpha)
            p.set_zorder(4)
            ax.add_patch(p)
            ob_art.append(p)
    start = _get(scen, "start")
    if start is None:
        start = _get(_get(scen, "robot", {}) or {}, "start")
    if show_start and start is not None:
        s = np.asarray(start, dtype=float)
        markers.append(ax.plot(s[0], s[1], "o", mfc="none", mec="k", ms=9, zorder=5)[0])
    goal = _get(scen, "goal")
    if show_goal and goal is not None:
        g = np.asarray(goal, dtype=float)
        markers.append(
            ax.plot(g[0], g[1], "*", color=COLORS["goal"], ms=14, zorder=5, label="goal")[0]
        )
    wps = _get(scen, "waypoints")
    if show_waypoints and wps is not None and len(wps):
        w = np.asarray(wps, dtype=float).reshape(-1, 2)
        markers.append(
            ax.plot(w[:, 0], w[:, 1], "x", color=COLORS["goal"], ms=7, zorder=5, label="waypoints")[
                0
            ]
        )
    ax.autoscale_view()
    return WorldArtists(wall_art, lm_art, ob_art, labels, markers)


def _draw_live_obstacles(ax: Axes, world: Any, obstacles: list, alpha: float) -> list:
    """Obstacles where the physics has them now (a movable one may have been pushed)."""
    g = world.geometry()
    arts = []
    circ_owner = list(_get(g, "circ_owner") or [])
    for row, owner in zip(np.asarray(_get(g, "circles")).reshape(-1, 3), circ_owner, strict=False):
        if owner[0] != "obstacle":
            continue
        movable = owner[1] < len(obstacles) and bool(_get(obstacles[owner[1]], "movable"))
        p = Circle(
            (row[0], row[1]),
            row[2],
            facecolor=_rgb(
                _get(obstacles[owner[1]], "color") if owner[1] < len(obstacles) else None, "tab:red"
            ),
            edgecolor="darkred",
            lw=2,
            hatch="//" if movable else None,
            alpha=alpha,
            zorder=4,
        )
        ax.add_patch(p)
        arts.append(p)
    segs = np.asarray(_get(g, "segments")).reshape(-1, 2, 2)
    seg_owner = list(_get(g, "seg_owner") or [])
    by_obstacle: dict[int, list] = {}
    for s, owner in zip(segs, seg_owner, strict=False):
        if owner[0] == "obstacle":
            by_obstacle.setdefault(int(owner[1]), []).append(s[0])
    for k, corners in by_obstacle.items():  # box edges in order -> their start points are corners
        p = Polygon(
            np.asarray(corners),
            closed=True,
            facecolor=_rgb(_get(obstacles[k], "color") if k < len(obstacles) else None, "tab:red"),
            edgecolor="darkred",
            lw=2,
            alpha=alpha,
            zorder=4,
        )
        ax.add_patch(p)
        arts.append(p)
    return arts


def draw_robot(
    ax: Axes,
    X_WR: Sequence[float],
    *,
    radius: float = ROBOT_RADIUS,
    color: str = COLORS["robot"],
    label: str | None = None,
    alpha: float = 0.9,
) -> list:
    """The robot as a disc of ``radius`` (m) with a heading line along R's x-axis.

    Returns ``[disc, heading_line]``.
    """
    X = _pose(X_WR, "draw_robot")
    disc = Circle(
        (X[0], X[1]),
        radius,
        facecolor="none",
        edgecolor=color,
        linewidth=2,
        alpha=alpha,
        zorder=7,
        label=label,
    )
    ax.add_patch(disc)
    tip = X[:2] + 1.6 * radius * np.array([np.cos(X[2]), np.sin(X[2])])
    (line,) = ax.plot([X[0], tip[0]], [X[1], tip[1]], "-", color=color, lw=2, zorder=7)
    return [disc, line]


def scan_points(scan: Any) -> np.ndarray:
    """Laser points in R, (N, 2) m, from (N, 2) points in metres or ``Device/Laser/Value`` rows.

    Rows ``[length_mm, angle_rad, x_mm, y_mm]`` (DESIGN §4) are converted from millimetres and
    the packed ``[0, 0, 0, 0]`` rows dropped. An object with a ``points`` attribute (a scan
    from ``Robot.laser_scan()``) is accepted too.
    """
    if hasattr(scan, "points") and not isinstance(scan, np.ndarray):
        scan = scan.points
    a = np.asarray(scan, dtype=float)
    if a.size == 0:
        return np.zeros((0, 2))
    if a.ndim != 2 or a.shape[1] not in (2, 4):
        raise ValueError(
            f"scan_points: expected (N, 2) points in m or (N, 4) laser rows, got shape {a.shape}"
        )
    if a.shape[1] == 4:
        a = a[a[:, 0] > 0, 2:4] / 1000.0
    return a


def draw_scan(
    ax: Axes,
    X_WR: Sequence[float],
    scan: Any,
    *,
    beams: bool = False,
    color: str = COLORS["scan"],
    size: float = 6.0,
    label: str | None = "laser points",
) -> list:
    """Laser points (given in R) drawn in W from pose ``X_WR``; optionally the beams to them.

    Returns ``[points]`` or ``[points, beams]``.
    """
    X = _pose(X_WR, "draw_scan")
    p_W = transform_points(X, scan_points(scan)).reshape(-1, 2)
    arts = []
    if beams and len(p_W):
        segs = np.stack([np.broadcast_to(X[:2], p_W.shape), p_W], axis=1)
        lc = LineCollection(segs, colors=color, linewidths=0.5, alpha=0.25, zorder=2)
        ax.add_collection(lc)
        arts.append(lc)
    arts.insert(0, ax.scatter(p_W[:, 0], p_W[:, 1], s=size, color=color, zorder=6, label=label))
    return arts


def draw_camera_fov(
    ax: Axes,
    X_WR: Sequence[float],
    *,
    hfov: float = NAO_HFOV,
    range_m: float = 2.0,
    yaw: float = 0.0,
    color: str = COLORS["fov"],
    alpha: float = 0.25,
) -> Wedge:
    """The camera's horizontal field of view ``hfov`` (rad) as a wedge of ``range_m`` (m),
    centred on R's x-axis turned by the head ``yaw`` (rad)."""
    X = _pose(X_WR, "draw_camera_fov")
    if not 0 < hfov < 2 * np.pi or range_m <= 0:
        raise ValueError(
            f"draw_camera_fov: need 0 < hfov < 2π and range_m > 0, got {hfov}, {range_m}"
        )
    mid = np.rad2deg(X[2] + yaw)
    half = np.rad2deg(hfov) / 2
    w = Wedge(
        (X[0], X[1]), range_m, mid - half, mid + half, color=color, alpha=alpha, zorder=1, lw=0
    )
    ax.add_patch(w)
    return w


def draw_sonar(
    ax: Axes,
    X_WR: Sequence[float],
    left_m: float,
    right_m: float,
    *,
    aim: float = float(np.deg2rad(25.0)),
    cone: float = float(np.deg2rad(60.0)),
    color: str = COLORS["sonar"],
    alpha: float = 0.25,
) -> list:
    """Left and right sonar cones (``cone`` wide, aimed ±``aim`` rad) out to their echoes (m).

    Returns ``[left_wedge, right_wedge]``.
    """
    X = _pose(X_WR, "draw_sonar")
    arts = []
    for side, r in ((+1, left_m), (-1, right_m)):
        r = float(r)
        if not np.isfinite(r) or r <= 0:
            raise ValueError(f"draw_sonar: echo distances must be finite and > 0 m, got {r}")
        mid = np.rad2deg(X[2] + side * aim)
        half = np.rad2deg(cone) / 2
        w = Wedge((X[0], X[1]), r, mid - half, mid + half, color=color, alpha=alpha, zorder=1)
        ax.add_patch(w)
        arts.append(w)
    return arts


def draw_path(
    ax: Axes, poses: Any, *, color: str = COLORS["truth"], label: str | None = None, **kw
) -> Any:
    """A path through ``poses`` (N, 2) or (N, 3), as one line. Returns the Line2D."""
    P = np.asarray(poses, dtype=float)
    if P.ndim != 2 or P.shape[1] < 2:
        raise ValueError(f"draw_path: expected (N, 2) or (N, 3) poses, got shape {P.shape}")
    (line,) = ax.plot(P[:, 0], P[:, 1], color=color, label=label, **kw)
    return line


def _rgb(color: Any, default: str) -> Any:
    """A scenario colour [r, g, b] (0–255) as matplotlib RGB, else ``default``."""
    if color is None:
        return default
    c = np.asarray(color, dtype=float).reshape(-1)
    return tuple(c[:3] / 255.0) if c.size >= 3 else default


def _pose(X: Any, who: str) -> np.ndarray:
    a = np.asarray(X, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{who}: expected a finite pose [x, y, theta] (3,), got {X!r}")
    return a
