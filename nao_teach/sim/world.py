"""The pymunk world built from a scenario (:mod:`nao_teach.sim.scenario` holds the file schema).

:class:`World` turns a :class:`~nao_teach.sim.scenario.Scenario` into a top-down pymunk
``Space`` stepped with a fixed time step, and answers the ground-truth queries the sensors and
the metrics need (true pose, outlines for ray casting, collisions, moved obstacles).

Physics (top-down, no gravity):

* walls are static segments, landmarks and non-movable obstacles static circles/boxes;
* movable obstacles are dynamic bodies held to the floor by "top-down friction": a pivot joint
  and a gear joint to the static body with ``max_bias = 0`` and a ``max_force`` equal to the
  Coulomb friction force (torque), as in pymunk's ``tank.py`` example;
* the robot is a dynamic circle (radius :data:`ROBOT_RADIUS`) steered through a pivot + gear
  joint pair by a kinematic *control body* whose velocity is the commanded true body velocity.
  The joints' finite ``max_force`` lets static objects stop the robot while the robot still
  pushes movable obstacles.

The scenario names (``Scenario``, ``load_scenario``, ``ScenarioError``, ...) stay importable from
here as well, as they were before the schema moved to :mod:`nao_teach.sim.scenario`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import pymunk
from numpy.typing import NDArray

from nao_teach.checks import finite_vector, is_finite_real
from nao_teach.geometry import wrap_angle_scalar

# Every name of the schema stays importable from here, as before it moved to sim/scenario.py
# (``X as X`` marks a re-export; the plain import holds those the world itself uses too).
from .scenario import DEFAULT_LANDMARK_HEIGHT as DEFAULT_LANDMARK_HEIGHT
from .scenario import DEFAULT_OBSTACLE_HEIGHT as DEFAULT_OBSTACLE_HEIGHT
from .scenario import DEFAULT_OBSTACLE_MASS as DEFAULT_OBSTACLE_MASS
from .scenario import LANDMARK_PALETTE as LANDMARK_PALETTE
from .scenario import OBSTACLE_PALETTE as OBSTACLE_PALETTE
from .scenario import ROBOT_RADIUS, WALL_COLOR, WALL_HEIGHT, Shape, load_scenario
from .scenario import Landmark as Landmark
from .scenario import Obstacle as Obstacle
from .scenario import Scenario as Scenario
from .scenario import ScenarioError as ScenarioError
from .scenario import ScenarioWarning as ScenarioWarning
from .scenario import landmark_color as landmark_color
from .scenario import scenario_names as scenario_names

__all__ = ["ROBOT_HEIGHT", "MAX_STEP_DURATION", "Geometry", "World"]

Array = NDArray[np.float64]

#: NAO v4 height [m] (paper §2.2: 0.57 m).
ROBOT_HEIGHT = 0.573
#: Mass of the simulated robot body [kg] (NAO v4 ≈ 5.2 kg; 5.4 with the laser head).
ROBOT_MASS = 5.4
#: Floor friction coefficient of a movable obstacle (top-down friction, see the module doc).
FLOOR_FRICTION = 0.5
_G = 9.81

_ROBOT_TYPE = 1  # pymunk collision type of the robot shape
_ROBOT_CATEGORY = 0b1  # shape-filter category of the robot (so ray queries can skip it)


#: Most simulated time [s] one :meth:`World.step` call advances (step longer spans in chunks).
MAX_STEP_DURATION = 3600.0


# ------------------------------------------------------------------------------------- world

_MISSING = object()  # static_memo's "not computed yet"
# Body.velocity's setter itself: ``body.velocity = v`` first goes through pymunk's Python-level
# ``__setattr__`` (a typing mixin), which costs more than the write.
_set_velocity = pymunk.Body.velocity.fset


@dataclass(frozen=True)
class Geometry:
    """The world's outlines for ray casting (the robot excluded), at one instant.

    Attributes
    ----------
    segments : (m, 2, 2) walls, then box edges (4 per box, counter-clockwise) [m, W]
    circles : (k, 3) rows ``[cx, cy, r]`` [m, W]
    seg_owner, circ_owner : per primitive ``("wall", -1)``, ``("landmark", id)`` or
        ``("obstacle", index)``
    seg_color, circ_color : (m, 3), (k, 3) uint8 colours; seg_height, circ_height : (m,), (k,) [m]
    """

    segments: Array
    circles: Array
    seg_owner: tuple[tuple[str, int], ...]
    circ_owner: tuple[tuple[str, int], ...]
    seg_color: NDArray[np.uint8] = field(default_factory=lambda: np.zeros((0, 3), np.uint8))
    circ_color: NDArray[np.uint8] = field(default_factory=lambda: np.zeros((0, 3), np.uint8))
    seg_height: Array = field(default_factory=lambda: np.zeros(0))
    circ_height: Array = field(default_factory=lambda: np.zeros(0))

    @property
    def owners(self) -> tuple[tuple[str, int], ...]:
        """Owners indexed as :func:`nao_teach.geometry.ray_cast`'s ``hit`` (segments first)."""
        return self.seg_owner + self.circ_owner

    # Derived arrays, computed once per Geometry (the static one lives as long as the world;
    # with movable obstacles a new one is built only when one of them moved). Read-only.

    @cached_property
    def points(self) -> Array:
        """(2m + k, 2) segment start points, segment end points, circle centres [m, W].

        The layout of :meth:`nao_teach.geometry.RayFan.cast_points` (one transform per cast).
        """
        s = self.segments.reshape(-1, 2, 2)
        out = np.concatenate([s[:, 0], s[:, 1], self.circles[:, :2].reshape(-1, 2)])
        out.flags.writeable = False
        return out

    @cached_property
    def radii(self) -> Array:
        """(k,) circle radii [m] (a contiguous copy of ``circles[:, 2]``)."""
        out = np.ascontiguousarray(self.circles[:, 2])
        out.flags.writeable = False
        return out

    @cached_property
    def landmark_ids(self) -> NDArray[np.int64]:
        """(m + k,) landmark id of each primitive (indexed as ``owners``), -1 for the rest."""
        out = np.array([i if kind == "landmark" else -1 for kind, i in self.owners], np.int64)
        out.flags.writeable = False
        return out

    @cached_property
    def ray_terms(self) -> tuple[list, list, list[int], list[float]]:
        """The outlines as Python floats for one ray at a time (the camera's centre rays):
        segments ``[(x0, y0, ex, ey), ...]`` (start point and ``end - start``), circles
        ``[(cx, cy, r²), ...]``, then :attr:`landmark_ids` and :attr:`heights` as lists; the
        numbers :func:`nao_teach.geometry.ray_hits` works with."""
        s, c = self.segments.reshape(-1, 2, 2), self.circles.reshape(-1, 3)
        e = s[:, 1] - s[:, 0]
        segs = np.stack([s[:, 0, 0], s[:, 0, 1], e[:, 0], e[:, 1]], axis=1).tolist()
        circs = np.stack([c[:, 0], c[:, 1], c[:, 2] ** 2], axis=1).tolist()
        return segs, circs, self.landmark_ids.tolist(), self.heights.tolist()

    @cached_property
    def heights(self) -> Array:
        """(m + k,) height of each primitive [m] (``seg_height`` then ``circ_height``)."""
        out = np.concatenate([self.seg_height, self.circ_height])
        out.flags.writeable = False
        return out


def _three(v: Any, name: str) -> tuple[float, float, float]:
    """Three finite real numbers as floats: a list/tuple of 3, or an integer/floating array of
    any shape holding 3 (``(3, 1)`` too); else ValueError naming ``name``."""
    if isinstance(v, np.ndarray) and v.dtype.kind in "iuf":
        v = v.reshape(-1)
    x, y, z = finite_vector(v, name, 3).tolist()
    return x, y, z


def _box_edges(corners: Array) -> Array:
    return np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)  # (4, 2, 2)


class World:
    """A pymunk world built from a scenario, stepped with a fixed time step.

    Parameters
    ----------
    scenario : Scenario, or anything :func:`load_scenario` accepts
    dt : float, physics time step [s]
    seed : int or None; seeds :attr:`rng` (used by callers that want one generator per world)

    Attributes
    ----------
    time : float, simulated time [s]
    collisions : int, robot contacts begun (see :meth:`_on_begin` for the de-bounce)
    space : pymunk.Space
    robot_body, control_body : pymunk.Body
    """

    ROBOT_RADIUS = ROBOT_RADIUS
    #: a contact with the same shape that begins within this time [s] of its last separation is
    #: the same collision (contacts flicker while the robot grinds along an object).
    COLLISION_DEBOUNCE = 0.25
    #: an obstacle counts as moved when its centre moved more than this [m].
    MOVED_THRESHOLD = 0.01

    def __init__(self, scenario: Any, *, dt: float = 0.02, seed: int | None = None) -> None:
        if not (is_finite_real(dt) and 0 < dt <= 0.1):
            raise ValueError(f"World: dt must be in (0, 0.1] s, got {dt!r}")
        self.scenario = load_scenario(scenario)
        self.dt = float(dt)
        self.rng = np.random.default_rng(seed)
        self.time = 0.0
        self.collisions = 0
        self._steps = 0
        self._acc = 0.0
        self._v_R = (0.0, 0.0, 0.0)
        self._v_kicked = (0.0, 0.0, 0.0)  # the command last given to the body itself
        self._last_sep: dict[int, float] = {}
        #: bumped whenever anything may have moved; keys :meth:`memo`
        self.version = 0
        self._memo: dict[str, tuple[int, Any]] = {}
        self._static_memo: dict[str, Any] = {}
        # last values written to the control body (step writes only changes)
        self._ctrl_w = 0.0
        self._ctrl_key: tuple[float, float, float] | None = None

        # the phases of construction, in the order pymunk receives the bodies (it matters: the
        # solver visits them in that order)
        self.space = self._new_space()
        not_robot = pymunk.ShapeFilter(categories=0b10)
        self._add_walls_and_landmarks(not_robot)
        self._add_obstacles(not_robot)
        self._add_robot()
        self._watch_collisions()
        self._static_geometry = self._build_static_geometry()
        for name in ("segments", "circles", "seg_color", "circ_color", "seg_height", "circ_height"):
            # shared by every geometry() call: read-only
            getattr(self._static_geometry, name).flags.writeable = False
        self._movable = [
            (i, ob, body)
            for i, (ob, body) in enumerate(
                zip(self.scenario.obstacles, self._obstacle_bodies, strict=True)
            )
            if body is not None
        ]
        self._geometry_key: tuple | None = None
        self._geometry = self._static_geometry

    # ------------------------------------------------------------------ construction phases

    @staticmethod
    def _new_space() -> pymunk.Space:
        """A top-down space: no gravity."""
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.iterations = 10
        return space

    def _add_walls_and_landmarks(self, flt: pymunk.ShapeFilter) -> None:
        """Walls (segments) and landmarks (circles, boxes) on the static body."""
        static = self.space.static_body
        for a, b in self.scenario.walls:
            seg = pymunk.Segment(static, tuple(a), tuple(b), 0.0)
            seg.friction, seg.filter = 0.5, flt
            self.space.add(seg)
        for lm in self.scenario.landmarks:
            self.space.add(self._static_shape(static, lm.shape, flt))

    def _add_obstacles(self, flt: pymunk.ShapeFilter) -> None:
        """Static obstacles on the static body; movable ones as bodies with floor friction."""
        self._obstacle_bodies: list[pymunk.Body | None] = []
        self._obstacle_start: list[Array] = []
        for ob in self.scenario.obstacles:
            self._obstacle_start.append(np.asarray(ob.shape.center, dtype=float))
            if ob.movable:
                self._obstacle_bodies.append(self._add_movable(ob, flt))
            else:
                self.space.add(self._static_shape(self.space.static_body, ob.shape, flt))
                self._obstacle_bodies.append(None)

    def _add_movable(self, ob: Obstacle, flt: pymunk.ShapeFilter) -> pymunk.Body:
        """One movable obstacle: a dynamic body held to the floor by top-down friction."""
        sh = ob.shape
        if sh.kind == "circle":
            moment = pymunk.moment_for_circle(ob.mass, 0.0, sh.radius)
        else:
            moment = pymunk.moment_for_box(ob.mass, sh.size)
        body = pymunk.Body(ob.mass, moment)
        body.position = sh.center
        body.angle = sh.angle
        if sh.kind == "circle":
            shape = pymunk.Circle(body, sh.radius)
        else:
            shape = pymunk.Poly.create_box(body, sh.size, 0.0)
        shape.friction, shape.filter = 0.5, flt
        # Top-down friction (pymunk tank.py): joints to the static body that only resist
        # velocity (max_bias 0) up to the Coulomb friction force / torque.
        static = self.space.static_body
        f = FLOOR_FRICTION * ob.mass * _G
        pivot = pymunk.PivotJoint(static, body, (0, 0), (0, 0))
        pivot.max_bias, pivot.max_force = 0.0, f
        gear = pymunk.GearJoint(static, body, 0.0, 1.0)
        gear.max_bias, gear.max_force = 0.0, f * 0.5 * sh.diameter
        self.space.add(body, shape, pivot, gear)
        return body

    def _add_robot(self) -> None:
        """The robot's body, steered by a kinematic control body through a pivot and a gear."""
        x, y, th = (float(v) for v in self.scenario.start)
        self.control_body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control_body.position, self.control_body.angle = (x, y), th
        self.robot_body = pymunk.Body(
            ROBOT_MASS, pymunk.moment_for_circle(ROBOT_MASS, 0, ROBOT_RADIUS)
        )
        self.robot_body.position, self.robot_body.angle = (x, y), th
        self.robot_shape = pymunk.Circle(self.robot_body, ROBOT_RADIUS)
        self.robot_shape.friction = 0.3
        self.robot_shape.collision_type = _ROBOT_TYPE
        self.robot_shape.filter = pymunk.ShapeFilter(categories=_ROBOT_CATEGORY)
        # The legs push with at most ~ a body weight; enough to shove a 1 kg bin, not a wall.
        pivot = pymunk.PivotJoint(self.control_body, self.robot_body, (0, 0), (0, 0))
        pivot.max_bias, pivot.max_force = 0.0, 60.0
        gear = pymunk.GearJoint(self.control_body, self.robot_body, 0.0, 1.0)
        gear.max_bias, gear.max_force = 0.0, 20.0
        self.space.add(self.control_body, self.robot_body, self.robot_shape, pivot, gear)

    def _watch_collisions(self) -> None:
        """Count the robot's contacts (:meth:`_on_begin`, :meth:`_on_separate`)."""
        space = self.space
        if hasattr(space, "on_collision"):  # pymunk >= 7
            space.on_collision(_ROBOT_TYPE, None, begin=self._on_begin, separate=self._on_separate)
        else:  # pymunk 6
            h = space.add_wildcard_collision_handler(_ROBOT_TYPE)
            h.begin = lambda arb, sp, data: self._on_begin(arb, sp, data) or True
            h.separate = self._on_separate

    # ------------------------------------------------------------------ construction helpers

    @staticmethod
    def _static_shape(static: pymunk.Body, sh: Shape, flt: pymunk.ShapeFilter) -> pymunk.Shape:
        if sh.kind == "circle":
            s = pymunk.Circle(static, sh.radius, offset=sh.center)
        else:
            s = pymunk.Poly(static, [tuple(c) for c in sh.corners()], radius=0.0)
        s.friction, s.filter = 0.5, flt
        return s

    def _build_static_geometry(self) -> Geometry:
        sc = self.scenario
        segs = list(sc.walls)
        seg_owner: list[tuple[str, int]] = [("wall", -1)] * len(sc.walls)
        seg_color = [WALL_COLOR] * len(sc.walls)
        seg_height = [WALL_HEIGHT] * len(sc.walls)
        circ, circ_owner, circ_color, circ_height = [], [], [], []
        items = [(("landmark", lm.id), lm.shape, lm.color, lm.height) for lm in sc.landmarks]
        items += [
            (("obstacle", i), ob.shape, ob.color, ob.height)
            for i, ob in enumerate(sc.obstacles)
            if not ob.movable
        ]
        for owner, sh, color, height in items:
            if sh.kind == "circle":
                circ.append([*sh.center, sh.radius])
                circ_owner.append(owner)
                circ_color.append(color)
                circ_height.append(height)
            else:
                segs.extend(_box_edges(sh.corners()))
                seg_owner += [owner] * 4
                seg_color += [color] * 4
                seg_height += [height] * 4
        return Geometry(
            segments=np.asarray(segs, dtype=float).reshape(-1, 2, 2),
            circles=np.asarray(circ, dtype=float).reshape(-1, 3),
            seg_owner=tuple(seg_owner),
            circ_owner=tuple(circ_owner),
            seg_color=np.asarray(seg_color, dtype=np.uint8).reshape(-1, 3),
            circ_color=np.asarray(circ_color, dtype=np.uint8).reshape(-1, 3),
            seg_height=np.asarray(seg_height, dtype=float),
            circ_height=np.asarray(circ_height, dtype=float),
        )

    # --------------------------------------------------------------------------- collisions

    def _on_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        other = arbiter.shapes[1] if arbiter.shapes[0] is self.robot_shape else arbiter.shapes[0]
        last = self._last_sep.get(id(other))
        if last is None or self.time - last > self.COLLISION_DEBOUNCE:
            self.collisions += 1

    def _on_separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        other = arbiter.shapes[1] if arbiter.shapes[0] is self.robot_shape else arbiter.shapes[0]
        self._last_sep[id(other)] = self.time

    # ------------------------------------------------------------------------------ stepping

    def set_body_velocity(self, v_R: Any) -> None:
        """Set the robot's *true* body velocity ``[vx, vy, wz]`` in R [m/s, m/s, rad/s].

        This is the velocity after the walking-error model (see :mod:`nao_teach.sim.nao`); it is
        held until changed. Static objects stop the robot; movable ones are pushed.
        """
        # plain floats (this runs at every control tick): SimNao's tuple of 3 finite floats
        # skips the general check
        if (
            type(v_R) is tuple
            and len(v_R) == 3
            and type(v_R[0]) is type(v_R[1]) is type(v_R[2]) is float
            and math.isfinite(v_R[0] + v_R[1] + v_R[2])
        ):
            vx, vy, wz = v_R
        else:
            vx, vy, wz = _three(v_R, "World.set_body_velocity: v_R [vx, vy, wz]")
        self._v_R = (vx, vy, wz)

    def step(self, duration: float) -> None:
        """Advance the simulation by ``duration`` [s] in fixed steps of :attr:`dt`.

        A remainder shorter than ``dt`` is carried over to the next call, so many short calls
        add up exactly. One call advances at most :data:`MAX_STEP_DURATION` (3600 s of
        simulated time, 180 000 physics steps at the default ``dt``): a longer span is almost
        always a unit slip (ms for s) and would block for minutes, so step it in smaller
        chunks (a loop of calls) instead.

        Parameters
        ----------
        duration : real number
            Seconds to advance: ``int``, ``float`` or a numpy integer/floating scalar.

        Raises
        ------
        ValueError
            If ``duration`` is not a finite real number >= 0 (a ``bool`` or a string is not),
            or exceeds :data:`MAX_STEP_DURATION`.
        """
        if not (is_finite_real(duration) and duration >= 0):
            raise ValueError(
                f"World.step: duration must be a finite number >= 0 s, got {duration!r}"
            )
        if duration > MAX_STEP_DURATION:
            raise ValueError(
                f"World.step: duration {duration!r} s exceeds {MAX_STEP_DURATION:g} s of "
                "simulated time in one call; step in smaller chunks (a loop of calls)"
            )
        self._acc += float(duration)
        n = int(math.floor(self._acc / self.dt + 1e-9))
        self._acc -= n * self.dt
        if not n:
            return
        body, ctrl, space, dt = self.robot_body, self.control_body, self.space, self.dt
        vx, vy, wz = self._v_R
        # pymunk attribute writes are slow (Python-level __setattr__): write only on change
        if wz != self._ctrl_w:
            ctrl.angular_velocity = self._ctrl_w = wz
        if self._v_R != self._v_kicked:
            # A new command: give the body its velocity now. pymunk moves a body before it
            # solves the joints, so through the joints alone the body would lag the command by
            # one step (2 mm at 0.1 m/s, 6 mrad turning at 0.3 rad/s) while odometry does not.
            # Contacts still stop it; the joints' limited force still holds it afterwards.
            c, s = math.cos(body.angle), math.sin(body.angle)
            _set_velocity(body, (c * vx - s * vy, s * vx + c * vy))
            body.angular_velocity = wz
            self._v_kicked = self._v_R
        last = self._ctrl_key
        for _ in range(n):
            # the body velocity is held in R: turn it into W whenever the heading changed
            key = (body.angle, vx, vy)
            if key != last:
                th = key[0]
                c, s = math.cos(th), math.sin(th)
                _set_velocity(ctrl, (c * vx - s * vy, s * vx + c * vy))
                last = key
            space.step(dt)
            self._steps += 1
            self.time = self._steps * dt
        self._ctrl_key = last
        self.version += n

    # ------------------------------------------------------------------------------- queries

    def true_pose(self) -> Array:
        """Ground-truth robot pose X_WR ``[x, y, theta]`` (3,) [m, m, rad], theta wrapped."""
        p = self.robot_body.position
        return np.array([p.x, p.y, wrap_angle_scalar(self.robot_body.angle)])

    def true_velocity(self) -> Array:
        """Ground-truth body velocity ``[vx, vy, wz]`` in R (3,)."""
        b = self.robot_body
        c, s = math.cos(b.angle), math.sin(b.angle)
        vx, vy = b.velocity
        return np.array([c * vx + s * vy, -s * vx + c * vy, b.angular_velocity])

    def set_true_pose(self, X_WR: Any) -> None:
        """Teleport the robot (tests, resets); velocities are zeroed.

        Parameters
        ----------
        X_WR : (3,) array_like
            ``[x, y, theta]`` [m, m, rad]: an integer/floating array of any shape holding 3
            values, or a list/tuple of 3 real numbers (Python or numpy scalars).

        Raises
        ------
        ValueError
            If ``X_WR`` is not 3 finite real numbers ``[x, y, theta]`` (NaN would go into
            pymunk; bools and strings are not numbers here).
        """
        x, y, th = _three(X_WR, "World.set_true_pose: X_WR [x, y, theta]")
        for b in (self.robot_body, self.control_body):
            b.position, b.angle = (x, y), th
            b.velocity, b.angular_velocity = (0.0, 0.0), 0.0
        self._ctrl_w, self._ctrl_key = 0.0, None
        self._v_kicked = (0.0, 0.0, 0.0)  # the body stands: the held command is given anew
        self.space.reindex_shapes_for_body(self.robot_body)
        self.version += 1

    def memo(self, key: str, compute: Any) -> Any:
        """``compute()``, cached until the world changes (a step or a teleport).

        Sensors use it to share one noise-free ray cast of an instant (laser and sonar).
        """
        hit = self._memo.get(key)
        if hit is not None and hit[0] == self.version:
            return hit[1]
        value = compute()
        self._memo[key] = (self.version, value)
        return value

    def static_memo(self, key: str, compute: Any) -> Any:
        """``compute()``, cached for the world's lifetime: things of the scenario that never
        change (e.g. the landmarks' arrays used by the camera)."""
        hit = self._static_memo.get(key, _MISSING)
        if hit is _MISSING:
            hit = self._static_memo[key] = compute()
        return hit

    def obstacle_poses(self) -> Array:
        """(n_obstacles, 3) current ``[x, y, angle]`` of every obstacle (static ones fixed)."""
        out = []
        for ob, body in zip(self.scenario.obstacles, self._obstacle_bodies, strict=True):
            if body is None:
                out.append([*ob.shape.center, ob.shape.angle])
            else:
                out.append([body.position.x, body.position.y, body.angle])
        return np.asarray(out, dtype=float).reshape(-1, 3)

    def objects_moved(self) -> int:
        """How many obstacles moved more than :attr:`MOVED_THRESHOLD` (1 cm) from their start."""
        n = 0
        for body, p0 in zip(self._obstacle_bodies, self._obstacle_start, strict=True):
            if (
                body is not None
                and math.dist(tuple(body.position), tuple(p0)) > self.MOVED_THRESHOLD
            ):
                n += 1
        return n

    def geometry(self) -> Geometry:
        """All outlines except the robot, with movable obstacles where they are now.

        Static outlines are computed once; movable obstacles are re-read from pymunk once per
        instant (:meth:`memo`). The arrays are read-only.
        """
        if not self._movable:
            return self._static_geometry
        return self.memo("geometry", self._current_geometry)

    def _current_geometry(self) -> Geometry:
        # Movable obstacles are usually at rest: rebuild only when one of them moved, so the
        # Geometry (and its derived arrays) is shared across instants.
        key = tuple((*b.position, b.angle) for _, _, b in self._movable)
        if key != self._geometry_key:
            self._geometry_key = key
            self._geometry = self._build_geometry()
        return self._geometry

    def _build_geometry(self) -> Geometry:
        g = self._static_geometry
        segs, so, scol, sh = [g.segments], list(g.seg_owner), [g.seg_color], [g.seg_height]
        circ, co, ccol, ch = [g.circles], list(g.circ_owner), [g.circ_color], [g.circ_height]
        for i, ob, body in self._movable:
            col = np.asarray([ob.color], dtype=np.uint8)
            if ob.shape.kind == "circle":
                circ.append(np.array([[body.position.x, body.position.y, ob.shape.radius]]))
                co.append(("obstacle", i))
                ccol.append(col)
                ch.append(np.array([ob.height]))
            else:
                moved = dataclasses.replace(
                    ob.shape, center=(body.position.x, body.position.y), angle=body.angle
                )
                segs.append(_box_edges(moved.corners()))
                so += [("obstacle", i)] * 4
                scol.append(np.repeat(col, 4, axis=0))
                sh.append(np.full(4, ob.height))
        out = Geometry(
            segments=np.concatenate(segs),
            circles=np.concatenate(circ),
            seg_owner=tuple(so),
            circ_owner=tuple(co),
            seg_color=np.concatenate(scol),
            circ_color=np.concatenate(ccol),
            seg_height=np.concatenate(sh),
            circ_height=np.concatenate(ch),
        )
        for name in ("segments", "circles", "seg_color", "circ_color", "seg_height", "circ_height"):
            getattr(out, name).flags.writeable = False
        return out

    def not_robot_filter(self) -> pymunk.ShapeFilter:
        """A shape filter for pymunk queries that skips the robot's own shape."""
        return pymunk.ShapeFilter(mask=pymunk.ShapeFilter.ALL_MASKS() ^ _ROBOT_CATEGORY)
