"""A small ``almath`` for Python 3: the types and functions the NAOqi examples use.

The real ``almath`` (Aldebaran's C++ library with Python bindings) ships with the NAOqi
Python SDK for Python 2.7 only. This module gives the part the documentation's examples call
(almath_robot_position.py, almath_transform.py, the motion examples): :class:`Pose2D`,
:func:`pose2DInverse`, :class:`Position2D`, :class:`Position3D`, :class:`Position6D`,
:class:`Transform`, :func:`transformFromPosition6D`, :func:`position6DFromTransform`,
:func:`transformInverse`, :func:`modulo2PI`, :func:`clipAngle`, ``PI``, ``TO_RAD``, ``TO_DEG``,
with the same names and meanings (libalmath's documentation: doc.aldebaran.com/libalmath).

``import almath`` finds it where a user asks for it (:mod:`nao_teach.naoqi.compat`):
``python -m nao_teach.naoqi SCRIPT.py`` runs a documentation example with it (a real
``almath``, when installed, wins), and the folder ``python -m nao_teach.naoqi --sdk-path``
prints, put on ``PYTHONPATH``, serves it to a plain ``python SCRIPT.py``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

__all__ = [
    "PI",
    "PI_2",
    "TO_RAD",
    "TO_DEG",
    "Pose2D",
    "Position2D",
    "Position3D",
    "Position6D",
    "Transform",
    "pose2DInverse",
    "transformFromPosition6D",
    "position6DFromTransform",
    "transformInverse",
    "transformFromPose2D",
    "pose2DFromTransform",
    "modulo2PI",
    "clipAngle",
    "vectorFloat",
    "transformFromPosition3D",
    "Transform_from3DRotation",
    "Transform_fromRotX",
    "Transform_fromRotY",
    "Transform_fromRotZ",
    "Transform_fromPosition",
    "AXIS_MASK_X",
    "AXIS_MASK_Y",
    "AXIS_MASK_Z",
    "AXIS_MASK_WX",
    "AXIS_MASK_WY",
    "AXIS_MASK_WZ",
    "AXIS_MASK_VEL",
    "AXIS_MASK_ROT",
    "AXIS_MASK_ALL",
]

PI = math.pi
PI_2 = math.pi / 2.0
TO_RAD = math.pi / 180.0
TO_DEG = 180.0 / math.pi

# ALMotion's axis masks (which of x, y, z, wx, wy, wz a Cartesian command controls)
AXIS_MASK_X, AXIS_MASK_Y, AXIS_MASK_Z = 1, 2, 4
AXIS_MASK_WX, AXIS_MASK_WY, AXIS_MASK_WZ = 8, 16, 32
AXIS_MASK_VEL = AXIS_MASK_X | AXIS_MASK_Y | AXIS_MASK_Z  # 7: the position
AXIS_MASK_ROT = AXIS_MASK_WX | AXIS_MASK_WY | AXIS_MASK_WZ  # 56: the orientation
AXIS_MASK_ALL = AXIS_MASK_VEL | AXIS_MASK_ROT  # 63


def modulo2PI(angle: float) -> float:  # noqa: N802 (almath's name)
    """``angle`` wrapped to (-pi, pi] [rad], as almath's modulo2PI."""
    a = math.fmod(float(angle) + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


def clipAngle(angle: float) -> float:  # noqa: N802
    """Alias of :func:`modulo2PI` (almath keeps both names)."""
    return modulo2PI(angle)


def vectorFloat(values: Iterable[Any] = ()) -> list[float]:  # noqa: N802
    """almath's ``vectorFloat`` (a C++ ``std::vector<float>`` in the real module) as a list of
    floats: the examples wrap NAOqi's lists in it before building a :class:`Pose2D` or a
    :class:`Transform` (``almath.Transform(almath.vectorFloat(motion.getTransform(...)))``)."""
    try:
        return [float(v) for v in values]
    except (TypeError, ValueError):
        raise TypeError(f"almath.vectorFloat: expected numbers, got {values!r:.80}") from None


def _floats(args: tuple, n: int, what: str) -> list[float]:
    if len(args) == 1 and isinstance(args[0], Iterable) and not isinstance(args[0], str):
        args = tuple(args[0])
    if len(args) == 0:
        return [0.0] * n
    if len(args) != n:
        raise TypeError(f"almath.{what}: expected {n} numbers or a list of {n}, got {args!r}")
    return [float(v) for v in args]


class Pose2D:
    """A pose on the ground ``(x, y, theta)`` [m, m, rad].

    ``Pose2D()``, ``Pose2D(x, y, theta)`` or ``Pose2D([x, y, theta])`` (e.g. from
    ``ALMotion.getRobotPosition``). ``a * b`` composes (b expressed in a's frame);
    :func:`pose2DInverse` inverts; :meth:`toVector` gives the list back.
    """

    __slots__ = ("x", "y", "theta")

    def __init__(self, *args: Any) -> None:
        self.x, self.y, self.theta = _floats(args, 3, "Pose2D")

    def __mul__(self, other: Pose2D) -> Pose2D:
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            self.theta + other.theta,
        )

    def __imul__(self, other: Pose2D) -> Pose2D:
        return self * other

    def __add__(self, other: Pose2D) -> Pose2D:
        return Pose2D(self.x + other.x, self.y + other.y, self.theta + other.theta)

    def __sub__(self, other: Pose2D) -> Pose2D:
        return Pose2D(self.x - other.x, self.y - other.y, self.theta - other.theta)

    def __neg__(self) -> Pose2D:
        return Pose2D(-self.x, -self.y, -self.theta)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Pose2D) and self.isNear(other)

    def isNear(self, other: Pose2D, epsilon: float = 1e-4) -> bool:  # noqa: N802
        return (
            abs(self.x - other.x) <= epsilon
            and abs(self.y - other.y) <= epsilon
            and abs(self.theta - other.theta) <= epsilon
        )

    def distance(self, other: Pose2D) -> float:
        """Distance [m] between the two positions."""
        return math.hypot(self.x - other.x, self.y - other.y)

    def norm(self) -> float:
        return math.hypot(self.x, self.y)

    def diff(self, other: Pose2D) -> Pose2D:
        """``pose2DInverse(self) * other``: other seen from self."""
        return pose2DInverse(self) * other

    def inverse(self) -> Pose2D:
        return pose2DInverse(self)

    def toVector(self) -> list[float]:  # noqa: N802
        return [self.x, self.y, self.theta]

    def __iter__(self):
        return iter(self.toVector())

    def __repr__(self) -> str:
        return f"Pose2D(x={self.x:.6g}, y={self.y:.6g}, theta={self.theta:.6g})"

    __hash__ = None  # type: ignore[assignment]


def pose2DInverse(pose: Pose2D) -> Pose2D:  # noqa: N802
    """The inverse pose: ``pose * pose2DInverse(pose)`` is the identity."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return Pose2D(-c * pose.x - s * pose.y, s * pose.x - c * pose.y, -pose.theta)


class Position2D:
    """A point ``(x, y)`` [m]."""

    __slots__ = ("x", "y")

    def __init__(self, *args: Any) -> None:
        self.x, self.y = _floats(args, 2, "Position2D")

    def norm(self) -> float:
        return math.hypot(self.x, self.y)

    def toVector(self) -> list[float]:  # noqa: N802
        return [self.x, self.y]

    def __repr__(self) -> str:
        return f"Position2D(x={self.x:.6g}, y={self.y:.6g})"


class Position3D:
    """A point ``(x, y, z)`` [m]."""

    __slots__ = ("x", "y", "z")

    def __init__(self, *args: Any) -> None:
        self.x, self.y, self.z = _floats(args, 3, "Position3D")

    def norm(self) -> float:
        return math.sqrt(self.x**2 + self.y**2 + self.z**2)

    def toVector(self) -> list[float]:  # noqa: N802
        return [self.x, self.y, self.z]

    def __repr__(self) -> str:
        return f"Position3D(x={self.x:.6g}, y={self.y:.6g}, z={self.z:.6g})"


class Position6D:
    """A pose ``(x, y, z, wx, wy, wz)`` [m, rad], NAOqi's Position6D (roll, pitch, yaw)."""

    __slots__ = ("x", "y", "z", "wx", "wy", "wz")

    def __init__(self, *args: Any) -> None:
        self.x, self.y, self.z, self.wx, self.wy, self.wz = _floats(args, 6, "Position6D")

    def toVector(self) -> list[float]:  # noqa: N802
        return [self.x, self.y, self.z, self.wx, self.wy, self.wz]

    def __repr__(self) -> str:
        v = ", ".join(f"{v:.6g}" for v in self.toVector())
        return f"Position6D({v})"


class Transform:
    """A 4x4 homogeneous transform; ``Transform(list16)`` from ``ALMotion.getTransform`` (row
    major), attributes ``r1_c1`` ... ``r3_c4`` as almath names them; ``a * b`` composes."""

    def __init__(self, *args: Any) -> None:
        if len(args) == 1 and isinstance(args[0], Iterable):
            args = tuple(args[0])
        if not args:
            vals: list[Any] = [1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0]
        elif len(args) == 3:  # Transform(x, y, z): a translation
            x, y, z = args
            vals = [1.0, 0, 0, x, 0, 1.0, 0, y, 0, 0, 1.0, z, 0, 0, 0, 1.0]
        elif len(args) in (12, 16):  # the last row 0 0 0 1 may be left out
            vals = [*args, 0.0, 0.0, 0.0, 1.0][:16]
        else:
            raise TypeError(f"almath.Transform: expected 12 or 16 numbers, got {len(args)}")
        self._m = [float(v) for v in vals]

    @staticmethod
    def _cell(name: str) -> int | None:
        """The index in the row-major 16 of ``r<row>_c<col>`` (rows 1-3, columns 1-4)."""
        if len(name) == 5 and name[0] == "r" and name[2:4] == "_c" and name[1] in "123":
            if name[4] in "1234":
                return (int(name[1]) - 1) * 4 + int(name[4]) - 1
        return None

    def __getattr__(self, name: str) -> float:
        k = Transform._cell(name)
        if k is None:
            raise AttributeError(name)
        return self._m[k]

    def __setattr__(self, name: str, value: Any) -> None:
        # ``t.r1_c4 += 0.03`` moves the translation, as almath's attributes do
        k = Transform._cell(name)
        if k is None:
            object.__setattr__(self, name, value)
        else:
            self._m[k] = float(value)

    def __mul__(self, other: Transform) -> Transform:
        a, b = self._m, other._m
        return Transform(
            [sum(a[r * 4 + k] * b[k * 4 + c] for k in range(4)) for r in range(4) for c in range(4)]
        )

    def toVector(self) -> list[float]:  # noqa: N802
        return list(self._m)

    def inverse(self) -> Transform:
        return transformInverse(self)

    def __repr__(self) -> str:
        rows = [self._m[i : i + 4] for i in range(0, 16, 4)]
        return "Transform(" + "; ".join(" ".join(f"{v:.6g}" for v in r) for r in rows) + ")"


def transformFromPosition6D(p: Position6D) -> Transform:  # noqa: N802
    """``T = rotZ(wz) rotY(wy) rotX(wx)`` with the translation (the NAOqi convention)."""
    cx, sx = math.cos(p.wx), math.sin(p.wx)
    cy, sy = math.cos(p.wy), math.sin(p.wy)
    cz, sz = math.cos(p.wz), math.sin(p.wz)
    return Transform(
        [
            cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx, p.x,
            sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx, p.y,
            -sy, cy * sx, cy * cx, p.z,
            0.0, 0.0, 0.0, 1.0,
        ]
    )  # fmt: skip


def position6DFromTransform(t: Transform) -> Position6D:  # noqa: N802
    """The inverse of :func:`transformFromPosition6D` (roll, pitch, yaw)."""
    m = t.toVector()
    wy = math.atan2(-m[8], math.hypot(m[0], m[4]))
    wz = math.atan2(m[4], m[0])
    wx = math.atan2(m[9], m[10])
    return Position6D(m[3], m[7], m[11], wx, wy, wz)


def transformInverse(t: Transform) -> Transform:  # noqa: N802
    """The inverse of a rigid transform: ``[R^T, -R^T p]``."""
    m = t.toVector()
    R = [[m[r * 4 + c] for c in range(3)] for r in range(3)]
    p = [m[3], m[7], m[11]]
    Rt = [[R[c][r] for c in range(3)] for r in range(3)]
    q = [-sum(Rt[r][k] * p[k] for k in range(3)) for r in range(3)]
    return Transform([*Rt[0], q[0], *Rt[1], q[1], *Rt[2], q[2], 0.0, 0.0, 0.0, 1.0])


def transformFromPose2D(pose: Pose2D) -> Transform:  # noqa: N802
    return transformFromPosition6D(Position6D(pose.x, pose.y, 0.0, 0.0, 0.0, pose.theta))


def pose2DFromTransform(t: Transform) -> Pose2D:  # noqa: N802
    p = position6DFromTransform(t)
    return Pose2D(p.x, p.y, p.wz)


def transformFromPosition3D(p: Position3D) -> Transform:  # noqa: N802
    """The translation by ``p`` [m]."""
    return Transform(p.x, p.y, p.z)


def Transform_fromPosition(x: float, y: float, z: float, *angles: float) -> Transform:  # noqa: N802
    """``Transform.fromPosition(x, y, z)`` (a translation), or with ``wx, wy, wz`` the pose of
    :func:`transformFromPosition6D`."""
    if angles and len(angles) != 3:
        raise TypeError("almath.Transform_fromPosition: expected x, y, z [, wx, wy, wz]")
    return transformFromPosition6D(Position6D(x, y, z, *(angles or (0.0, 0.0, 0.0))))


def Transform_from3DRotation(wx: float, wy: float, wz: float) -> Transform:  # noqa: N802
    """``Transform.from3DRotation(wx, wy, wz) = rotZ(wz) rotY(wy) rotX(wx)`` [rad], no
    translation (the landmark localization example's rotation towards a mark)."""
    return transformFromPosition6D(Position6D(0.0, 0.0, 0.0, wx, wy, wz))


def Transform_fromRotX(angle: float) -> Transform:  # noqa: N802
    """The rotation by ``angle`` [rad] about x."""
    return Transform_from3DRotation(angle, 0.0, 0.0)


def Transform_fromRotY(angle: float) -> Transform:  # noqa: N802
    """The rotation by ``angle`` [rad] about y."""
    return Transform_from3DRotation(0.0, angle, 0.0)


def Transform_fromRotZ(angle: float) -> Transform:  # noqa: N802
    """The rotation by ``angle`` [rad] about z."""
    return Transform_from3DRotation(0.0, 0.0, angle)


# the static methods as the SWIG module has them too: almath.Transform.from3DRotation(...)
Transform.from3DRotation = staticmethod(Transform_from3DRotation)  # type: ignore[attr-defined]
Transform.fromRotX = staticmethod(Transform_fromRotX)  # type: ignore[attr-defined]
Transform.fromRotY = staticmethod(Transform_fromRotY)  # type: ignore[attr-defined]
Transform.fromRotZ = staticmethod(Transform_fromRotZ)  # type: ignore[attr-defined]
Transform.fromPosition = staticmethod(Transform_fromPosition)  # type: ignore[attr-defined]
