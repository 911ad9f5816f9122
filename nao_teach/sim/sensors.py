"""The NAO's simulated sensors: URG-04LX laser head, chest sonars and the top camera.

Every sensor reads the :class:`~nao_teach.sim.world.World`'s outlines (``world.geometry()``; the
robot's own body is not in them, so it is never seen) and casts all its rays at once with
:func:`nao_teach.geometry.ray_cast` — no pymunk query per beam. Values come in NAOqi's units and
layouts (DESIGN.md §4): the laser in ``Device/Laser/Value`` rows of integer millimetres, sonar in
metres, landmark detections in the ``LandmarkDetected`` layout, images as RGB ``uint8``.

Noise is drawn from the ``rng`` argument; ``rng=None`` gives noise-free values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nao_teach import hardware as hw
from nao_teach import kernels
from nao_teach.geometry import RayFan, ray_hits, wrap_angle_scalar

from .world import World

__all__ = [
    "STEP_FIRST",
    "STEP_LAST",
    "STEP_CENTER",
    "STEPS_PER_REV",
    "N_BEAMS",
    "OPENING_ANGLE_MIN",
    "OPENING_ANGLE_MAX",
    "DETECTING_LENGTH_MIN_MM",
    "DETECTING_LENGTH_MAX_MM",
    "SONAR_MIN",
    "SONAR_MAX",
    "SONAR_CONE",
    "SONAR_AIM",
    "SONAR_X",
    "LaserConfig",
    "laser_angles",
    "laser_ranges",
    "laser_ranges_pymunk",
    "laser_rows",
    "laser_table",
    "laser_table_count",
    "table_rows",
    "sonar",
    "sonar_echoes",
    "sonar_limits",
    "CameraModel",
    "landmark_detections",
    "landmark_detected_value",
    "render_image",
    "camera_column_angles",
]

Array = NDArray[np.float64]

# ------------------------------------------------------------------------------------ laser

# The URG-04LX's steps and limits live in nao_teach.hardware (the one home of each fact).
STEP_FIRST = hw.URG_STEP_FIRST
STEP_LAST = hw.URG_STEP_LAST
STEP_CENTER = hw.URG_STEP_CENTER
STEPS_PER_REV = hw.URG_STEPS_PER_REV
N_BEAMS = hw.URG_N_BEAMS
OPENING_ANGLE_MIN = hw.OPENING_ANGLE_MIN
OPENING_ANGLE_MAX = hw.OPENING_ANGLE_MAX
DETECTING_LENGTH_MIN_MM = hw.DETECTING_LENGTH_MIN_MM
DETECTING_LENGTH_MAX_MM = hw.DETECTING_LENGTH_MAX_MM
#: the angle of the last beam (step 726) [rad]: the full scan's upper edge
FULL_SCAN_MAX = hw.laser_step_angle(hw.URG_STEP_LAST)
_LASER_ANGLES = (np.arange(STEP_FIRST, STEP_LAST + 1) - STEP_CENTER) * hw.URG_STEP
_LASER_ANGLES.flags.writeable = False
_LASER_DX, _LASER_DY = np.cos(_LASER_ANGLES), np.sin(_LASER_ANGLES)
_URG_MAX = DETECTING_LENGTH_MAX_MM / 1000.0
_LASER_DXY_T = np.stack([_LASER_DX, _LASER_DY], axis=1)  # (N_BEAMS, 2): rows gathered per beam
_LASER_DXY_T.flags.writeable = False
#: the N_BEAMS (683) beams as a ready-to-cast fan (read-only arrays)
_LASER_FAN = RayFan(_LASER_ANGLES, _LASER_DX, _LASER_DY)


def laser_angles() -> Array:
    """Beam angles (683,) [rad] in R: ``(i - 384) · 2π/1024`` for steps i = 44..726."""
    return _LASER_ANGLES.copy()


@dataclass(frozen=True)
class LaserConfig:
    """ALLaser settings and the URG-04LX noise model.

    Attributes
    ----------
    min_angle, max_angle : opening angle [rad] (``setOpeningAngle``); beams outside are dropped
    min_length_mm, max_length_mm : detecting length [mm, int] (``setDetectingLength``)
    sigma_near : range noise std [m] below 1 m (the URG's ±10 mm accuracy read as ±2σ)
    sigma_far_frac : relative range noise std beyond 1 m (±1 % read as ±2σ)

    The defaults are NAOqi's before any ``setOpeningAngle`` (all 683 beams, steps 44..726, the
    last at 2.0985 rad, beyond the 2.092349795 rad that ``setOpeningAngle`` accepts) and
    20–5600 mm; :meth:`paper` gives Table 3's.
    """

    min_angle: float = OPENING_ANGLE_MIN
    max_angle: float = FULL_SCAN_MAX
    min_length_mm: int = DETECTING_LENGTH_MIN_MM
    max_length_mm: int = DETECTING_LENGTH_MAX_MM
    sigma_near: float = 0.005
    sigma_far_frac: float = 0.005

    def __post_init__(self) -> None:
        for name in ("min_angle", "max_angle", "sigma_near", "sigma_far_frac"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"LaserConfig.{name}: must be a finite number, got {v!r}")
        if not (
            OPENING_ANGLE_MIN - 1e-9 <= self.min_angle < self.max_angle <= FULL_SCAN_MAX + 1e-9
        ):
            raise ValueError(
                f"LaserConfig: opening angle must satisfy {OPENING_ANGLE_MIN} <= min_angle < "
                f"max_angle <= {FULL_SCAN_MAX} rad, got [{self.min_angle}, {self.max_angle}]"
            )
        for name in ("min_length_mm", "max_length_mm"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
                raise ValueError(f"LaserConfig.{name}: must be an integer [mm], got {v!r}")
        lo, hi = DETECTING_LENGTH_MIN_MM, DETECTING_LENGTH_MAX_MM
        if not (lo <= self.min_length_mm < self.max_length_mm <= hi):
            raise ValueError(
                f"LaserConfig: detecting length must satisfy {lo} <= min_length_mm < "
                f"max_length_mm <= {hi} mm, got [{self.min_length_mm}, {self.max_length_mm}]"
            )
        if self.sigma_near < 0 or self.sigma_far_frac < 0:
            raise ValueError("LaserConfig: noise levels must be >= 0")

    @classmethod
    def paper(cls) -> LaserConfig:
        """Paper Table 3: detecting length 20–1500 mm, opening angle −90°…90°."""
        return cls(
            min_angle=-math.pi / 2, max_angle=math.pi / 2, min_length_mm=20, max_length_mm=1500
        )


def _true_scan(world: World) -> tuple[Array, NDArray[np.int64]]:
    """Noise-free (ranges (N,), hit index (N,)) of the N_BEAMS beams now, cached per instant.

    The world is turned into R (a few points: ``Geometry.points``, one product) rather than
    turning the beams into W, so the beams (:data:`_LASER_FAN`) are constants.
    """

    def compute() -> tuple[Array, NDArray[np.int64]]:
        X = world.true_pose()
        g = world.geometry()
        c, s = math.cos(X[2]), math.sin(X[2])
        Rt = np.array([[c, -s], [s, c]])  # p_R = (p_W - t) @ Rt
        pts = (g.points - X[:2]) @ Rt
        return _LASER_FAN.cast_points(_URG_MAX, pts, g.segments.shape[0], g.radii)

    return world.memo("laser", compute)


def laser_ranges(
    world: World, rng: np.random.Generator | None = None, config: LaserConfig | None = None
) -> Array:
    """Ranges of all N_BEAMS (683,) beams [m] from the true pose; ``inf`` where nothing is hit.

    Filters are not applied (see :func:`laser_rows`); only the URG's physical 5.6 m limit is.
    With ``rng`` the URG noise of ``config`` is added to the hits.
    """
    cfg = config or _DEFAULT_LASER
    r = _true_scan(world)[0]
    if rng is None:
        return r.copy()
    return _add_noise(r, rng, cfg)


def _add_noise(r: Array, rng: np.random.Generator, cfg: LaserConfig) -> Array:
    """URG noise on ranges (N_BEAMS,): σ = sigma_near below 1 m, sigma_far_frac · r beyond.

    Always draws N_BEAMS normals (so a seed fixes the sequence); misses (``inf``) stay ``inf``.
    """
    return _noisy(r, rng.standard_normal(N_BEAMS), cfg)


def _noisy(r: Array, noise: Array, cfg: LaserConfig) -> Array:
    """Ranges ``r`` (n,) [m] plus ``noise`` (n,) standard normals scaled by the URG's σ (a new
    array, >= 0); element by element, so a slice of beams gets the numbers of the whole scan."""
    # a miss gets a huge finite sigma (not inf: inf · noise < 0 would give inf - inf = nan)
    sigma = np.where(r < 1.0, cfg.sigma_near, cfg.sigma_far_frac * np.minimum(r, 1e300))
    sigma *= noise
    sigma += r
    return np.maximum(sigma, 0.0, out=sigma)


@lru_cache(maxsize=64)
def _angle_mask(min_angle: float, max_angle: float) -> NDArray[np.bool_]:
    m = (_LASER_ANGLES >= min_angle) & (_LASER_ANGLES <= max_angle)
    m.flags.writeable = False
    return m


@lru_cache(maxsize=64)
def _angle_window(min_angle: float, max_angle: float) -> tuple[int, int]:
    """The beams ``[i0, i1)`` inside the opening angle: one run, as the angles ascend."""
    idx = _angle_mask(min_angle, max_angle).nonzero()[0]
    return (int(idx[0]), int(idx[-1]) + 1) if idx.size else (0, 0)


def laser_ranges_pymunk(world: World, max_range: float = DETECTING_LENGTH_MAX_MM / 1000.0) -> Array:
    """The peer of :func:`laser_ranges`: one pymunk ``segment_query_first`` per beam (slow).

    Used by the tests (agreement beam by beam) and the benchmark (speed ratio).
    """
    X = world.true_pose()
    flt = world.not_robot_filter()
    space = world.space
    o = (float(X[0]), float(X[1]))
    out = np.full(N_BEAMS, np.inf)
    for i, a in enumerate((X[2] + _LASER_ANGLES).tolist()):
        end = (o[0] + max_range * math.cos(a), o[1] + max_range * math.sin(a))
        q = space.segment_query_first(o, end, 0.0, flt)
        if q is not None:
            out[i] = q.alpha * max_range
    return out


_DEFAULT_LASER = LaserConfig()


def laser_table(
    world: World, config: LaserConfig | None = None, rng: np.random.Generator | None = None
) -> NDArray[np.float64]:
    """The scan of ``Device/Laser/Value`` as a numpy table, without building NAOqi's row list.

    Returns
    -------
    (N_BEAMS, 4) float64 array ``[length_mm, angle_rad, x_mm, y_mm]`` in R: the rows of beams
    inside the opening angle whose (noisy, rounded) length is inside the detecting length come
    first, in step order, with whole millimetres; the rest are zeros. :func:`table_rows` turns
    it into the list :func:`laser_rows` gives (the same numbers).
    """
    return laser_table_count(world, config, rng)[0]


def laser_table_count(
    world: World, config: LaserConfig | None = None, rng: np.random.Generator | None = None
) -> tuple[NDArray[np.float64], int]:
    """:func:`laser_table` and how many of its rows passed the filters (the first ``k``)."""
    cfg = config or _DEFAULT_LASER
    # Only the beams inside the opening angle (one run of steps) are worked on; the noise is
    # still drawn for all N_BEAMS (the seed's sequence), each beam keeping its own draw.
    i0, i1 = _angle_window(cfg.min_angle, cfg.max_angle)
    r = _true_scan(world)[0][i0:i1]
    if kernels.enabled():  # the same numbers in one compiled pass (nao_teach.kernels)
        from nao_teach.sim import _sensors_kernels as K  # noqa: PLC0415 - only when on

        noise = r if rng is None else rng.standard_normal(N_BEAMS)[i0:i1]
        return K.laser_table(
            *(r, noise, rng is not None, cfg.sigma_near, cfg.sigma_far_frac),
            *(float(cfg.min_length_mm), float(cfg.max_length_mm)),
            *(_LASER_ANGLES[i0:i1], _LASER_DXY_T[i0:i1], N_BEAMS),
        )
    if rng is not None:
        r = _noisy(r, rng.standard_normal(N_BEAMS)[i0:i1], cfg)
    mm = np.rint(r * 1000.0)  # inf (no hit) fails the length test
    ok = mm >= cfg.min_length_mm
    ok &= mm <= cfg.max_length_mm
    idx = ok.nonzero()[0]  # one scan of the mask, then gathers
    k = idx.shape[0]
    T = np.zeros((N_BEAMS, 4))
    L = mm.take(idx)
    T[:k, 0] = L
    T[:k, 1] = _LASER_ANGLES[i0:i1].take(idx)
    # x, y [mm] as one (k, 2) block: one product, one rounding pass
    T[:k, 2:] = np.rint(L[:, None] * _LASER_DXY_T[i0:i1].take(idx, axis=0))
    return T, k


def table_rows(table: NDArray[np.float64]) -> list[list]:
    """A :func:`laser_table` as NAOqi's rows: lists of four floats (a robot's ALMemory holds an
    ``ALValue`` list of lists of floats), whole millimetres, padded ``[0.0, 0.0, 0.0, 0.0]``."""
    return table.tolist()


def laser_rows(
    world: World, config: LaserConfig | None = None, rng: np.random.Generator | None = None
) -> list[list]:
    """The scan as ``ALMemory.getData("Device/Laser/Value")`` gives it (DESIGN.md §4).

    Returns
    -------
    list of N_BEAMS rows ``[length_mm, angle_rad, x_mm, y_mm]`` of floats in R (whole mm). Rows
    of beams inside the opening angle whose (noisy, rounded) length is inside the detecting
    length come first, in step order; the rest are ``[0.0, 0.0, 0.0, 0.0]``.
    """
    return table_rows(laser_table(world, config, rng))


# ------------------------------------------------------------------------------------ sonar

# The sonar's cone, axis, position and noise live in nao_teach.hardware; the range here is
# NAO v4's (0.25-2.55 m, the 1.14 and 2.x "Sonars" pages).
SONAR_MIN, SONAR_MAX = hw.SONAR_RANGE["nao4"]
SONAR_CONE = hw.SONAR_CONE
SONAR_AIM = hw.SONAR_AXIS
SONAR_X = hw.SONAR_X
SONAR_SIGMA = hw.SONAR_SIGMA
_SONAR_LEFT = np.flatnonzero(np.abs(_LASER_ANGLES - SONAR_AIM) <= SONAR_CONE / 2)
_SONAR_RIGHT = np.flatnonzero(np.abs(_LASER_ANGLES + SONAR_AIM) <= SONAR_CONE / 2)
# both cones' beams (left then right) and their constant terms, for one pass per instant
_SONAR_BEAMS = np.concatenate([_SONAR_LEFT, _SONAR_RIGHT])
_SONAR_SPLIT = _SONAR_LEFT.size
_SONAR_CX = SONAR_X * _LASER_DX[_SONAR_BEAMS]
_SONAR_CY2 = (SONAR_X * _LASER_DY[_SONAR_BEAMS]) ** 2
for _a in (_SONAR_BEAMS, _SONAR_CX, _SONAR_CY2):
    _a.flags.writeable = False


def sonar_limits(profile: str = "nao4") -> tuple[float, float, float]:
    """``(min, max, nothing)`` [m] of the sonar of a NAO version: echoes closer than ``min``
    read ``min``; beyond ``max`` a NAO V4 reads ``max`` ("nothing seen") and a V5/V6 an
    estimate up to :data:`~nao_teach.hardware.SONAR_ESTIMATE_MAX`; ``nothing`` is what
    "nothing seen" reads."""
    if profile not in hw.SONAR_RANGE:
        raise ValueError(f"sonar: profile must be one of {sorted(hw.SONAR_RANGE)}, got {profile!r}")
    lo, hi = hw.SONAR_RANGE[profile]
    return lo, hi, (hi if profile == "nao4" else hw.SONAR_ESTIMATE_MAX)


def _cone_distances(world: World) -> tuple[Array, NDArray[np.int64]]:
    """Distance² from the chest transducer to each cone beam's hit (both cones), hit index."""
    return _cone_d2(world), _true_scan(world)[1][_SONAR_BEAMS]


def _cone_d2(world: World) -> Array:
    """Distance² from the chest transducer to each cone beam's hit (both cones)."""
    # distance² from the transducer at (SONAR_X, 0) to each hit point r (cos a, sin a) of both
    # cones at once (written so that a miss, r = inf, stays inf instead of inf - inf = nan)
    d2 = _true_scan(world)[0][_SONAR_BEAMS]
    d2 -= _SONAR_CX
    d2 *= d2
    d2 += _SONAR_CY2
    return d2


def _echo(d: float, rng: np.random.Generator | None, profile: str) -> float:
    """One echo at true distance ``d`` [m] as the sonar of ``profile`` reads it."""
    lo, hi, nothing = sonar_limits(profile)
    if not d <= (hi if profile == "nao4" else nothing):
        return nothing
    if rng is not None:
        sigma = SONAR_SIGMA if d <= hi else hw.SONAR_ESTIMATE_SIGMA * d
        d += sigma * float(rng.standard_normal())
    return min(max(d, lo), nothing)


def sonar(
    world: World, rng: np.random.Generator | None = None, *, profile: str = "nao4"
) -> tuple[float, float]:
    """Left and right sonar distances [m], as ``Device/SubDeviceList/US/{Left,Right}/Sensor/Value``.

    Each is the nearest echo in a 60° cone aimed ±25° off R's x-axis (left positive): the nearest
    of the outline points met by the rays of that cone, measured from the chest transducer
    (:data:`SONAR_X` ahead of the origin). The rays are the laser's 0.35°-spaced beams (the same
    instant's cast is shared). On a NAO V4 (``profile="nao4"``) nothing within range reads
    2.55 m (NAOqi's "nothing seen") and an echo closer than 0.25 m reads 0.25 m (the sonar
    cannot measure nearer, but sees that something is there); V5/V6 read 0.20-0.80 m and
    estimate beyond (:func:`sonar_limits`). With ``rng`` a 1 cm Gaussian noise is added to
    in-range echoes (5 % of the distance to estimates).
    """
    if kernels.enabled():  # the same numbers in one compiled pass (nao_teach.kernels)
        from nao_teach.sim import _sensors_kernels as K  # noqa: PLC0415 - only when on

        r = _true_scan(world)[0]
        near = K.cone_near(r, _SONAR_BEAMS, _SONAR_CX, _SONAR_CY2, _SONAR_SPLIT)
    else:
        d2 = _cone_d2(world)
        near = (d2[:_SONAR_SPLIT].min(), d2[_SONAR_SPLIT:].min())
    left, right = (_echo(math.sqrt(float(n2)), rng, profile) for n2 in near)
    return left, right


def sonar_echoes(
    world: World,
    rng: np.random.Generator | None = None,
    *,
    profile: str = "nao4",
    n: int = hw.SONAR_ECHOES,
) -> tuple[list[float], list[float]]:
    """The ``n`` echoes of each sonar [m]: ``.../Sensor/Value``, ``Value1`` ... ``Value9``.

    The first is :func:`sonar`'s (with its noise); the k-th further one is the nearest point of
    the k-th next object met in the cone (each wall segment and object outline echoes once),
    noise-free; missing echoes read "nothing seen" (:func:`sonar_limits`).
    """
    first_echo = sonar(world, rng, profile=profile)
    d2, hit = _cone_distances(world)
    _, _, nothing = sonar_limits(profile)
    out = []
    for side, (a, b) in enumerate(((0, _SONAR_SPLIT), (_SONAR_SPLIT, d2.size))):
        dd, hh = d2[a:b], hit[a:b]
        ok = np.isfinite(dd)
        h, v = hh[ok], dd[ok]
        # the nearest point of each object met: sort by (object, distance), keep each first
        order = np.lexsort((v, h))
        h, v = h[order], v[order]
        first = np.ones(h.size, dtype=bool)
        first[1:] = h[1:] != h[:-1]
        further = np.sort(np.sqrt(v[first]))[1:].tolist()
        echoes = [first_echo[side]] + [_echo(d, None, profile) for d in further]
        echoes = [e for e in echoes if e < nothing] or [first_echo[side]]
        out.append((echoes + [nothing] * n)[:n])
    return out[0], out[1]


# ----------------------------------------------------------------------------------- camera


@dataclass(frozen=True)
class CameraModel:
    """NAO v4 top camera, looking level from the head (DESIGN.md §4).

    Attributes
    ----------
    hfov, vfov : field of view [rad] (60.9° × 47.6°)
    height : optical centre above the floor [m]; in 2-D it sits on R's origin
    max_range : farthest detectable landmark [m] (ALLandMarkDetection needs a mark of a few pixels)
    angle_noise : std of alpha and beta [rad]; size_noise : relative std of sizeX, sizeY
    name : camera name reported in ``LandmarkDetected``
    """

    hfov: float = hw.CAMERA_HFOV
    vfov: float = hw.CAMERA_VFOV
    height: float = 0.5
    max_range: float = 3.0
    angle_noise: float = 0.005
    size_noise: float = 0.02
    name: str = "CameraTop"
    #: height of FRAME_TORSO's origin above the floor [m] (NAO standing), for the 2.x layout
    torso_height: float = 0.333

    def __post_init__(self) -> None:
        for n in ("hfov", "vfov", "height", "max_range"):
            v = getattr(self, n)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"CameraModel.{n}: must be > 0, got {v!r}")
        if self.hfov >= math.pi or self.vfov >= math.pi:
            raise ValueError("CameraModel: field of view must be < 180°")

    def pose_robot(self) -> list[float]:
        """Camera pose in FRAME_ROBOT as NAOqi's Position6D ``[x, y, z, wx, wy, wz]``."""
        return [0.0, 0.0, float(self.height), 0.0, 0.0, 0.0]


def landmark_detections(
    world: World, camera: CameraModel | None = None, rng: np.random.Generator | None = None
) -> list:
    """Marks of the landmarks the camera sees now, in ``LandmarkDetected``'s MarkInfo layout.

    A landmark is seen when it lies within ``max_range``, entirely inside the horizontal field of
    view, its vertical centre inside the vertical one, and nothing on the ray to its centre rises
    above the line of sight from the camera to the landmark's mid-height (not occluded; objects
    lower than that line, seen over, do not hide it — as in :func:`render_image`). Obstacles are
    never reported.

    Returns
    -------
    list of ``[[1, alpha, beta, sizeX, sizeY, heading], [markID]]``, nearest first (ShapeInfo's
    first field is 1, as the ALLandMarkDetection API page writes it). alpha: bearing
    of the centre [rad], positive left; beta: angle of its vertical centre below the optical
    axis [rad] (NAOqi's pitch sign); sizeX = sizeY = ``2 atan(size / (2 d))`` with ``size`` the
    landmark's diameter and ``d`` the distance to its centre, so ``d = size / (2 tan(sizeX/2))``;
    heading 0 (a round landmark shows the camera the same face from every side).
    """
    cam = camera or _DEFAULT_CAMERA
    sc = world.scenario
    if not sc.landmarks:
        return []
    X = world.true_pose()
    ox, oy, th = X.tolist()
    centers, half_diam, half_h = world.static_memo("landmark_arrays", lambda: _landmark_arrays(sc))
    # the transcendental functions on the arrays, the rest on the few landmarks' floats
    rel = centers - X[:2]
    dist = np.hypot(rel[:, 0], rel[:, 1])
    bearing = np.arctan2(rel[:, 1], rel[:, 0]).tolist()
    size = (2.0 * np.arctan2(half_diam, dist)).tolist()
    beta = np.arctan2(cam.height - half_h, dist).tolist()
    d = dist.tolist()
    idx, alpha = [], []
    for j, dj in enumerate(d):
        a = wrap_angle_scalar(bearing[j] - th)
        seen = abs(a) + size[j] / 2 <= cam.hfov / 2 and abs(beta[j]) <= cam.vfov / 2
        if dj <= cam.max_range and seen:
            idx.append(j)
            alpha.append(a)
    if not idx:
        return []
    g = world.geometry()
    ang = np.array([th + a for a in alpha])  # the centre rays, as ray_hits turns them
    dxs, dys = np.cos(ang).tolist(), np.sin(ang).tolist()
    prim_lm, prim_h = g.ray_terms[2:]
    K = None
    if kernels.enabled():  # the visibility test compiled (nao_teach.kernels)
        from nao_teach.sim import _sensors_kernels as K  # noqa: PLC0415 - only when on
    out = []
    for row, j in enumerate(idx):
        lm = sc.landmarks[j]
        if K is not None:
            k, dj = lm.height / 2.0 - cam.height, d[j]
            terms = (g.segments, g.circles, g.landmark_ids, g.heights, ox, oy)
            if not K.centre_ray_visible(*terms, dxs[row], dys[row], lm.id, cam.height, k, dj):
                continue
        else:
            t_row = _centre_ray_hits(g, ox, oy, dxs[row], dys[row])
            t_lm = [t for t, i in zip(t_row, prim_lm, strict=True) if i == lm.id]
            t_self = min(t_lm or [math.inf])
            if not math.isfinite(t_self):
                continue
            # Occluded when something nearer on the centre ray rises above the line of sight
            # from the camera to the landmark's mid-height (a low box does not hide a tall one).
            k, dj = lm.height / 2.0 - cam.height, d[j]
            if any(
                h >= cam.height + k * t / dj
                for t, i, h in zip(t_row, prim_lm, prim_h, strict=True)
                if i != lm.id and t < t_self
            ):
                continue
        a, b, sx = alpha[row], beta[j], size[j]
        if rng is not None:
            n = rng.standard_normal(3)
            a += cam.angle_noise * float(n[0])
            b += cam.angle_noise * float(n[1])
            sx *= 1.0 + cam.size_noise * float(n[2])
        out.append((d[j], [[1, a, b, sx, sx, 0.0], [int(lm.id)]]))
    out.sort(key=lambda t: t[0])
    return [m for _, m in out]


def _centre_ray_hits(g: Any, ox: float, oy: float, dx: float, dy: float) -> list[float]:
    """:func:`nao_teach.geometry.ray_hits` of one ray (origin ``o``, unit direction ``d``) in
    Python floats: the distance to every primitive of ``g`` (segments, then circles), ``inf``
    where it misses. The same operations in the same order, so the same numbers (a test holds
    them to ray_hits), without numpy's per-call cost on a (1, P) array."""
    segs, circs = g.ray_terms[:2]
    out = []
    for x0, y0, ex, ey in segs:
        ax, ay = x0 - ox, y0 - oy
        den = dx * ey - dy * ex
        if den == 0.0:  # parallel: numpy's inf/nan fail the tests below
            out.append(math.inf)
            continue
        inv = 1.0 / den
        t = (ax * ey - ay * ex) * inv
        u = (ax * dy - ay * dx) * inv
        out.append(t if t > 1e-9 and 0.0 <= u <= 1.0 else math.inf)
    for cx, cy, r2 in circs:
        ocx, ocy = ox - cx, oy - cy
        b = dx * ocx + dy * ocy
        c = ocx * ocx + ocy * ocy - r2
        disc = b * b - c
        t = -b - math.sqrt(disc) if disc >= 0.0 else math.nan  # nan: the line misses it
        out.append(t if t > 1e-9 and c > 0.0 else math.inf)
    return out


def _landmark_arrays(sc: Any) -> tuple[Array, Array, Array]:
    """Per landmark: centres (n, 2) [m, W], half diameters (n,) and half heights (n,) [m]."""
    centers = np.array([lm.shape.center for lm in sc.landmarks], dtype=float).reshape(-1, 2)
    half_diam = np.array([lm.shape.diameter for lm in sc.landmarks], dtype=float) / 2.0
    half_h = np.array([lm.height for lm in sc.landmarks], dtype=float) / 2.0
    for a in (centers, half_diam, half_h):
        a.flags.writeable = False
    return centers, half_diam, half_h


def landmark_detected_value(
    world: World,
    camera: CameraModel | None = None,
    t: float = 0.0,
    rng: np.random.Generator | None = None,
    *,
    X_WR: Any = None,
    layout: str = "1.14",
) -> list:
    """``ALMemory.getData("LandmarkDetected")``: ``[]`` when nothing is seen, else
    ``[[ts_s, ts_us], marks, cameraPose_A, cameraPose_B, "CameraTop"]``.

    ``layout`` picks the two camera poses (Position6D ``[x, y, z, wx, wy, wz]``), as the
    ALLandMarkDetection API page of each NAOqi version has them: ``"1.14"``
    CameraPoseInNAOSpace (FRAME_ROBOT) and CameraPoseInWorldSpace (FRAME_WORLD); ``"2.x"``
    CameraPoseInFrameTorso and CameraPoseInFrameRobot. ``t`` is the time stamp [s]; ``X_WR``
    the pose used for the world pose (NAOqi's FRAME_WORLD is the odometry frame: pass the
    odometry; defaults to the true pose).
    """
    cam = camera or _DEFAULT_CAMERA
    if layout not in ("1.14", "2.x"):
        raise ValueError(f"landmark_detected_value: layout must be '1.14' or '2.x', got {layout!r}")
    marks = landmark_detections(world, cam, rng)
    if not marks:
        return []
    X = world.true_pose() if X_WR is None else np.asarray(X_WR, dtype=float)
    ts_s = int(math.floor(t))
    ts_us = int(round((t - ts_s) * 1e6))
    if ts_us >= 1_000_000:
        ts_s, ts_us = ts_s + 1, ts_us - 1_000_000
    if layout == "2.x":
        pose_t = [0.0, 0.0, float(cam.height - cam.torso_height), 0.0, 0.0, 0.0]
        return [[ts_s, ts_us], marks, pose_t, cam.pose_robot(), cam.name]
    pose_w = [float(X[0]), float(X[1]), float(cam.height), 0.0, 0.0, float(X[2])]
    return [[ts_s, ts_us], marks, cam.pose_robot(), pose_w, cam.name]


_DEFAULT_CAMERA = CameraModel()

#: Colours of the rendered background (unsaturated, never in the landmark palette).
CEILING_COLOR = (228, 228, 222)
FLOOR_COLORS = ((150, 140, 126), (136, 127, 114))
FLOOR_TILE = 0.5  # floor checker tile [m]


def camera_column_angles(camera: CameraModel, width: int) -> Array:
    """Bearing in R (positive left) of each image column's centre (width,) [rad] (pinhole)."""
    f = (width / 2.0) / math.tan(camera.hfov / 2.0)
    u = np.arange(width) + 0.5
    return np.arctan((width / 2.0 - u) / f)


def render_image(
    world: World, camera: CameraModel | None = None, width: int = 320, height: int = 240
) -> NDArray[np.uint8]:
    """Render what the camera sees, by column ray casting: (height, width, 3) RGB uint8.

    Each column casts one ray and meets every wall and object on it; from the farthest to the
    nearest, each paints its rows between the floor (``v = cy + f h / Z``) and its top
    (``v = cy - f (H - h) / Z``), with Z the depth along the optical axis, so nearer objects
    hide farther ones and the apparent height falls as 1/distance. Object colours are the
    scenario's, times a shading factor in [0.8, 1] (faces turned away are darker). Below the
    horizon the floor is a dull checker, above it a pale ceiling.
    """
    cam = camera or _DEFAULT_CAMERA
    if not (isinstance(width, int) and isinstance(height, int) and width >= 8 and height >= 8):
        raise ValueError(
            f"render_image: width and height must be integers >= 8, got {width}x{height}"
        )
    X = world.true_pose()
    g = world.geometry()
    alpha = camera_column_angles(cam, width)
    ang = X[2] + alpha
    cos_a = np.cos(alpha)
    fy = (height / 2.0) / math.tan(cam.vfov / 2.0)
    cy = height / 2.0
    v = np.arange(height) + 0.5  # row centres

    img = np.empty((height, width, 3), dtype=np.uint8)
    img[: int(cy)] = CEILING_COLOR
    # Floor: where each pixel's ray meets the ground, in W, coloured by a checker.
    rows = v[v > cy]
    zf = cam.height * fy / (rows - cy)  # (r,) depth of the floor point
    dist = zf[:, None] / cos_a[None, :]
    gx = X[0] + dist * np.cos(ang)[None, :]
    gy = X[1] + dist * np.sin(ang)[None, :]
    checker = (np.floor(gx / FLOOR_TILE) + np.floor(gy / FLOOR_TILE)).astype(np.int64) & 1
    fc = np.asarray(FLOOR_COLORS, dtype=np.uint8)
    img[height - rows.size :] = fc[checker]

    T = ray_hits(X[:2], ang, g.segments, g.circles)  # (W, P)
    P = T.shape[1]
    if P == 0:
        return img
    colors = np.concatenate([g.seg_color, g.circ_color]).astype(np.float64)
    heights = np.concatenate([g.seg_height, g.circ_height])
    # Shading: |cos| between the ray and the surface normal.
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)  # (W, 2)
    m = g.segments.shape[0]
    shade = np.ones_like(T)
    if m:
        e = g.segments[:, 1] - g.segments[:, 0]
        nrm = np.stack([-e[:, 1], e[:, 0]], axis=-1) / np.linalg.norm(e, axis=1)[:, None]
        shade[:, :m] = np.abs(d @ nrm.T)
    if g.circles.shape[0]:
        with np.errstate(invalid="ignore"):
            px = X[0] + T[:, m:] * d[:, 0:1]
            py = X[1] + T[:, m:] * d[:, 1:2]
            nx = (px - g.circles[:, 0]) / g.circles[:, 2]
            ny = (py - g.circles[:, 1]) / g.circles[:, 2]
            shade[:, m:] = np.abs(nx * d[:, 0:1] + ny * d[:, 1:2])
    shade = 0.8 + 0.2 * np.nan_to_num(shade, nan=1.0).clip(0.0, 1.0)

    finite = np.isfinite(T)
    n_layers = int(finite.sum(axis=1).max())
    order = np.argsort(-np.where(finite, T, -1.0), axis=1)  # farthest first, misses last
    cols = np.arange(width)
    n_hits = finite.sum(axis=1)
    for k in range(n_layers):  # farthest hit of every column first, the nearest paints last
        pk = order[:, k]
        valid = k < n_hits
        Z = T[cols, pk] * cos_a
        valid &= np.isfinite(Z) & (Z > 1e-3)
        Zs = np.where(valid, Z, 1.0)
        top = cy - fy * (heights[pk] - cam.height) / Zs
        bot = cy + fy * cam.height / Zs
        mask = (v[:, None] >= top[None, :]) & (v[:, None] < bot[None, :]) & valid[None, :]
        col = np.clip(colors[pk] * shade[cols, pk][:, None], 0, 255).astype(np.uint8)  # (W, 3)
        img = np.where(mask[:, :, None], col[None, :, :], img)
    return img
