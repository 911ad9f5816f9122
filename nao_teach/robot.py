"""``Robot``: SI-unit calls over any NAOqi session (simulated or a real NAO), with lab safety.

The same object drives ``nao_teach.connect("sim://aisl_lab")``, ``nao-teach serve`` over tcp and
a real NAO (``tcp://nao.local:9559``)::

    import nao_teach
    from nao_teach.robot import Robot

    robot = Robot(nao_teach.connect("tcp://nao.local:9559"))   # speed cap 0.5 on a real NAO
    with robot.session():              # wakes up; on exit, error or Ctrl-C: stop + safe posture
        robot.move_to(0.5, 0.0, 0.0)   # metres / radians in FRAME_ROBOT
        scan = robot.laser_scan()      # points in R [m] (from ALLaser's millimetre rows)
        marks = robot.landmarks()      # NAOmarks: id, bearing, range from the mark's size

Units: SI and radians everywhere (DESIGN §3); millimetres exist only inside ``laser_scan``
where the ``Device/Laser/Value`` rows are converted.  The robot works with or without the laser
head: without it (``laser=False`` or no ALLaser service) ``laser_scan`` raises a clear error
and landmarks come from the camera alone (:meth:`Robot.landmarks`).

Safety (for the lab checklist, see the README's section "Running on a real NAO"):

* ``speed_cap``: a fraction of NAO's top walking speed, applied to every walk call (``move``
  is clamped, ``move_to`` passes a moveConfig); 0.5 by default on a real robot, 1.0 on the
  simulator;
* ``with robot.session():`` wakes the robot and, however the block ends (normally, with an
  exception or with Ctrl-C), stops the walk and goes to a safe posture (Crouch by default);
* ``dry_run=True`` prints every motion call instead of sending it (sensors are still read);
* a tcp session bounds every call (see :class:`nao_teach.naoqi.client.TcpSession`).
"""

from __future__ import annotations

import contextlib
import math
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from nao_teach.checks import finite_real
from nao_teach.naoqi.services import LANDMARK_KEY, LASER_KEY, SONAR_LEFT_KEY, SONAR_RIGHT_KEY
from nao_teach.naoqi.services.gait import speed_cap_config

__all__ = [
    "Robot",
    "LaserScan",
    "Mark",
    "MAX_SPEED",
    "DEFAULT_MARK_SIZE",
    "mark_range",
    "parse_landmarks",
]

#: NAO's top walking speeds [m/s, m/s, rad/s] forward, sideways, turning (DESIGN §4)
MAX_SPEED = np.array([0.1, 0.07, 0.5])
_MAX_SPEED = tuple(MAX_SPEED.tolist())
#: diameter of a printed NAOmark [m] when the mark sizes are not known otherwise
DEFAULT_MARK_SIZE = 0.09
_SUBSCRIBER = "nao_teach_robot"


@dataclass(frozen=True)
class LaserScan:
    """One laser scan in FRAME_ROBOT.

    Attributes
    ----------
    points : (N, 2) beam end points in R [m]
    ranges : (N,) [m]
    angles : (N,) [rad] from R's x-axis, counter-clockwise
    rows : (N, 4) the raw ``Device/Laser/Value`` rows (mm, rad, mm, mm), padding included
        (read-only when it is the simulator's own table)
    """

    points: np.ndarray
    ranges: np.ndarray
    angles: np.ndarray
    rows: np.ndarray


@dataclass(frozen=True)
class Mark:
    """A recognised landmark (NAOmark) seen by the camera, in FRAME_ROBOT.

    Attributes
    ----------
    id : the mark's ID
    bearing : rad, positive left, from R's x-axis
    range : m, from the mark's known size: ``d = size / (2 tan(sizeX / 2))``
    alpha, beta : the camera angles [rad]; size_x, size_y : the angular sizes [rad]
    """

    id: int
    bearing: float
    range: float
    alpha: float
    beta: float
    size_x: float
    size_y: float


def mark_range(size: float, size_x: float) -> float:
    """Distance [m] to a mark of diameter ``size`` [m] that spans ``size_x`` rad.

    ``d = size / (2 tan(size_x / 2))`` (ALLandMarkDetection's documented relation).
    """
    if not size_x > 0:
        raise ValueError(f"mark_range: angular size must be > 0 rad, got {size_x!r}")
    return float(size / (2.0 * math.tan(size_x / 2.0)))


class Robot:
    """SI-unit calls over a NAOqi session.

    Parameters
    ----------
    session : a ``SimSession`` (``sim://``) or ``TcpSession`` (``tcp://``)
    speed_cap : float in (0, 1], fraction of the top walking speed; default 0.5 on a real
        robot, 1.0 on the simulator (in process or ``nao-teach serve``)
    dry_run : bool; print motion calls instead of sending them
    laser : bool or None; None = use the laser head when the robot has one (ALLaser offered)
    mark_sizes : {mark_id: diameter_m} or one diameter for all; default: the simulator's
        landmark sizes, else :data:`DEFAULT_MARK_SIZE`
    safe_posture : posture taken when a :meth:`session` block ends ("Crouch" or "StandInit")
    out : where dry-run and safety messages go (default ``sys.stdout``)
    """

    def __init__(
        self,
        session: Any,
        *,
        speed_cap: float | None = None,
        dry_run: bool = False,
        laser: bool | None = None,
        mark_sizes: dict[int, float] | float | None = None,
        safe_posture: str = "Crouch",
        out: Any = None,
    ) -> None:
        if session is None or not hasattr(session, "service"):
            raise TypeError(
                f"Robot: need a NAOqi session (nao_teach.connect(url)), got {session!r}"
            )
        self._s = session
        names = set(session.services())
        self.simulated = "NaoTeachSim" in names or hasattr(session, "backend")
        if speed_cap is None:
            speed_cap = 1.0 if self.simulated else 0.5
        if not (isinstance(speed_cap, (int, float)) and 0 < speed_cap <= 1):
            raise ValueError(f"Robot: speed_cap must be in (0, 1], got {speed_cap!r}")
        self.speed_cap = float(speed_cap)
        self.dry_run = bool(dry_run)
        has_laser = "ALLaser" in names
        if laser and not has_laser:
            raise ValueError(
                "Robot(laser=True): this robot offers no ALLaser service (no laser head); use "
                "laser=None or False and landmarks() from the camera"
            )
        self.has_laser = has_laser if laser is None else bool(laser)
        if safe_posture not in ("Crouch", "StandInit", "Stand", "Sit"):
            raise ValueError(
                f"Robot: safe_posture must be Crouch, StandInit, Stand or Sit, got {safe_posture!r}"
            )
        self.safe_posture = safe_posture
        self._out = out
        self._mark_sizes = self._init_mark_sizes(mark_sizes)
        #: ``LandmarkDetected``'s layout: the simulator's robot profile; a real NAO reached over
        #: libqi runs NAOqi 2.x (1.14 spoke no qi messaging)
        self.landmark_layout = self._layout()
        self._subscribed: set[str] = set()
        self._camera: str | None = None
        self._warned_nav = False
        #: the simulator runs in this process (``sim://``): its NaoTeachSim answers the sensor
        #: reads without NAOqi's argument parsing, row lists and copies (the same numbers)
        self.in_process = self._in_process()

    def _in_process(self) -> bool:
        if not self.simulated or "NaoTeachSim" not in self._s.services():
            return False
        return hasattr(type(self._svc("NaoTeachSim")), "getLaserScan")  # not served over libqi

    # -- plumbing ------------------------------------------------------------------------------

    def _svc(self, name: str) -> Any:
        return self._s.service(name)

    def _say(self, msg: str) -> None:
        print(msg, file=self._out or sys.stdout, flush=True)

    def _motion(self, service: str, method: str, *args: Any) -> Any:
        """Send a motion call, or print it in dry-run mode."""
        if self.dry_run:
            shown = ", ".join(_fmt(a) for a in args)
            self._say(f"[dry-run] {service}.{method}({shown})")
            return True
        return getattr(self._svc(service), method)(*args)

    def _init_mark_sizes(self, mark_sizes: Any) -> dict[int, float] | float:
        if isinstance(mark_sizes, (int, float)):
            if not mark_sizes > 0:
                raise ValueError(f"Robot: mark size must be > 0 m, got {mark_sizes!r}")
            return float(mark_sizes)
        if isinstance(mark_sizes, dict):
            return {int(k): float(v) for k, v in mark_sizes.items()}
        if mark_sizes is not None:
            raise TypeError(f"Robot: mark_sizes must be a dict or a number, got {mark_sizes!r}")
        if self.simulated:
            return {int(i): float(d) for i, d in self._svc("NaoTeachSim").getMarkSizes()}
        return DEFAULT_MARK_SIZE

    def _layout(self) -> str:
        from nao_teach.naoqi.services.profiles import PROFILES  # noqa: PLC0415

        name = getattr(self._s, "robot", None)
        if name is None and self.simulated:
            name = self._svc("NaoTeachSim").getRobot()
        return PROFILES[name].landmark_layout if name in PROFILES else "2.x"

    def _subscribe(self, module: str) -> None:
        if module not in self._subscribed:
            self._svc(module).subscribe(_SUBSCRIBER)
            self._subscribed.add(module)

    # -- motion (FRAME_ROBOT, SI) ----------------------------------------------------------

    def move_to(self, x: float, y: float, theta: float, *, avoid: bool = False) -> bool:
        """Walk to ``(x, y, theta)`` [m, m, rad] in FRAME_ROBOT; blocks until done; True when the
        target was reached (False: stopped, or a resting robot's walk protection).

        ``avoid=True`` uses ``ALNavigation.moveTo``, which stops in front of an obstacle (the
        paper's avoidance call) and then returns False. The speed cap is sent as a moveConfig.
        """
        args = [
            _finite("move_to", "x", x),
            _finite("move_to", "y", y),
            _finite("move_to", "theta", theta),
        ]
        # shorter steps, not a lower MaxStepFrequency (which keeps 82 % of the speed at 0.5)
        cfg = speed_cap_config(self.speed_cap) if self.speed_cap < 1.0 else None
        if avoid:
            # NAOqi documents only ALNavigation.moveTo(x, y, theta); the moveConfig overload is
            # the simulator's. On a robot ALNavigation picks its own (cautious) speed.
            if cfg and not self.simulated and not self._warned_nav:
                self._warned_nav = True
                self._say(
                    "nao_teach.Robot: ALNavigation.moveTo sets its own speed; the speed "
                    "cap applies to ALMotion calls (move_to(avoid=False), move)"
                )
            if cfg and self.simulated:
                args.append(cfg)
            return bool(self._motion("ALNavigation", "moveTo", *args))
        if cfg:
            args.append(cfg)
        done = self._motion("ALMotion", "moveTo", *args)
        # NAOqi 2.x returns whether the target was reached (False: stopped or prevented)
        return True if done is None else bool(done)

    def move(self, vx: float, vy: float, wz: float) -> np.ndarray:
        """Walk at ``(vx, vy, wz)`` [m/s, m/s, rad/s] in FRAME_ROBOT (returns at once).

        Each component is clamped to ``speed_cap`` x NAO's top speed; returns the velocity sent.
        """
        cap = self.speed_cap
        if type(vx) is type(vy) is type(wz) is float and math.isfinite(vx + vy + wz):
            given: tuple[float, ...] = (vx, vy, wz)  # the controllers' plain finite floats
        else:
            given = (
                _finite("move", "vx", vx),
                _finite("move", "vy", vy),
                _finite("move", "wz", wz),
            )
        # plain floats (three scalars: numpy's per-call cost would dominate), clipped as np.clip
        v = [min(max(a, -m * cap), m * cap) for a, m in zip(given, _MAX_SPEED, strict=True)]
        self._motion("ALMotion", "move", *v)
        return np.array(v)

    def stop(self) -> None:
        """Stop walking (``ALMotion.stopMove``)."""
        self._motion("ALMotion", "stopMove")

    def wake_up(self) -> None:
        self._motion("ALMotion", "wakeUp")

    def rest(self) -> None:
        self._motion("ALMotion", "rest")

    def posture(self, name: str, speed: float = 0.5) -> bool:
        """``ALRobotPosture.goToPosture(name, speed)``, speed also limited by the cap."""
        return bool(
            self._motion("ALRobotPosture", "goToPosture", name, float(min(speed, self.speed_cap)))
        )

    @contextlib.contextmanager
    def session(self) -> Iterator[Robot]:
        """Wake the robot; on exit -- normal, exception or Ctrl-C -- stop and take a safe posture.

        Errors while making the robot safe are reported, never hide the original exception.
        """
        self.wake_up()
        try:
            yield self
        finally:
            self.make_safe()

    def make_safe(self) -> None:
        """Stop the walk and go to :attr:`safe_posture` (best effort, reports failures).

        A Ctrl-C during these steps does not skip the rest, and is not lost: it is raised
        again once the robot is safe (the user asked the program to stop)."""
        interrupted: KeyboardInterrupt | None = None
        for what, fn in (
            ("stopMove", self.stop),
            (f"goToPosture({self.safe_posture!r})", lambda: self.posture(self.safe_posture)),
        ):
            try:
                fn()
            except KeyboardInterrupt as exc:
                interrupted = exc
                self._say(f"nao_teach.Robot: safety {what} interrupted (Ctrl-C); going on")
            except BaseException as exc:  # noqa: BLE001 - a failure must not skip the rest
                self._say(f"nao_teach.Robot: safety {what} failed: {exc}")
        if interrupted is not None:
            raise interrupted

    # -- sensors ---------------------------------------------------------------------------

    def odometry(self) -> np.ndarray:
        """The robot's own pose belief ``[x, y, theta]`` (3,) in FRAME_WORLD (it drifts)."""
        if self.in_process:
            return self._svc("NaoTeachSim").getOdometry()
        return np.asarray(self._svc("ALMotion").getRobotPosition(True), dtype=float)

    def true_pose(self) -> np.ndarray:
        """Ground truth ``[x, y, theta]`` (3,) in W -- simulator only."""
        if not self.simulated:
            raise RuntimeError("Robot.true_pose: only the simulator knows the true pose")
        if self.in_process:
            return self._svc("NaoTeachSim").getTruePoseArray()
        return np.asarray(self._svc("NaoTeachSim").getTruePose(), dtype=float)

    def laser_scan(self) -> LaserScan:
        """The current scan from ``Device/Laser/Value``, converted to metres in R."""
        if not self.has_laser:
            raise RuntimeError(
                "Robot.laser_scan: this robot has no laser head (laser=False or no ALLaser); "
                "use landmarks() (range from the mark size) instead"
            )
        if self.in_process:  # the simulator's own table and its count of passing rows
            rows, k = self._svc("NaoTeachSim").getLaserScan()
            sel: slice | np.ndarray = slice(0, k)
        else:
            rows = self._laser_rows()
            ok = rows[:, 0] > 0
            k = int(np.count_nonzero(ok))
            # NAOqi packs the passing rows at the front: then slices (no gathers) give the same
            # arrays; anything else is masked
            sel = slice(0, k) if ok[:k].all() else ok
        ranges = rows[sel, 0] / 1000.0
        angles = rows[sel, 1].copy()
        points = rows[sel, 2:4] / 1000.0
        return LaserScan(points=points, ranges=ranges, angles=angles, rows=rows)

    def _laser_rows(self) -> np.ndarray:
        """``Device/Laser/Value`` as an (N, 4) float array, by the cheapest path offered.

        On ``nao-teach serve``, the simulator's typed buffer; on a robot, ``ALMemory.getData``
        (the same numbers each way; in process :meth:`laser_scan` reads the table itself).
        """
        if self.simulated:
            buf = self._svc("NaoTeachSim").getLaserBuffer()
            return np.frombuffer(bytes(buf), dtype="<f8").reshape(-1, 4)
        rows = self._svc("ALMemory").getData(LASER_KEY)
        return np.asarray(rows, dtype=float).reshape(-1, 4)

    def sonar(self) -> tuple[float, float]:
        """Left and right sonar distances [m] (subscribes ALSonar on first use)."""
        self._subscribe("ALSonar")
        if self.in_process:
            return self._svc("NaoTeachSim").getSonarPair()
        mem = self._svc("ALMemory")
        return float(mem.getData(SONAR_LEFT_KEY)), float(mem.getData(SONAR_RIGHT_KEY))

    def mark_size(self, mark_id: int) -> float:
        if isinstance(self._mark_sizes, float):
            return self._mark_sizes
        return self._mark_sizes.get(int(mark_id), DEFAULT_MARK_SIZE)

    def landmarks(self) -> list[Mark]:
        """Marks seen now (``LandmarkDetected``): id, bearing and range in FRAME_ROBOT.

        The range comes from the mark's known size (:func:`mark_range`); bearing and range are
        moved from the camera to R's origin with ``cameraPose_robot``.
        """
        self._subscribe("ALLandMarkDetection")
        if self.in_process:  # the value itself, not a copy: parse_landmarks only reads it
            value = self._svc("NaoTeachSim").getLandmarkValue()
        else:
            value = self._svc("ALMemory").getData(LANDMARK_KEY)
        # The simulator's sizeX is that of the horizontal distance (a 2-D world); on a robot
        # it is the camera-to-mark distance, which beta tilts below the horizontal.
        return parse_landmarks(
            value, self.mark_size, tilted=not self.simulated, layout=self.landmark_layout
        )

    def image(self) -> np.ndarray:
        """The top camera's RGB image, (H, W, 3) uint8 (QVGA 320x240)."""
        vd = self._svc("ALVideoDevice")
        if self._camera is None:
            self._camera = vd.subscribeCamera(_SUBSCRIBER, 0, 1, 11, 5)
        img = vd.getImageRemote(self._camera)
        if img is None:
            raise RuntimeError("Robot.image: ALVideoDevice returned no image")
        w, h, layers = int(img[0]), int(img[1]), int(img[2])
        data = img[6]
        if isinstance(data, str):  # some bridges hand raw bytes over as latin-1 text
            data = data.encode("latin-1")
        arr = np.frombuffer(bytes(data), dtype=np.uint8)
        if arr.size != w * h * layers:
            raise RuntimeError(f"Robot.image: {arr.size} bytes for a {w}x{h}x{layers} image")
        return arr.reshape(h, w, layers).copy()

    def close(self) -> None:
        """Unsubscribe what this robot subscribed (the session stays open)."""
        for module in list(self._subscribed):
            with contextlib.suppress(Exception):
                self._svc(module).unsubscribe(_SUBSCRIBER)
        self._subscribed.clear()
        if self._camera is not None:
            with contextlib.suppress(Exception):
                self._svc("ALVideoDevice").unsubscribe(self._camera)
            self._camera = None

    def __repr__(self) -> str:
        kind = "simulated" if self.simulated else "real"
        return (
            f"<Robot {kind} cap={self.speed_cap}{' dry-run' if self.dry_run else ''}"
            f"{'' if self.has_laser else ' no-laser'}>"
        )


def parse_landmarks(
    value: Any, mark_size: Any = DEFAULT_MARK_SIZE, *, tilted: bool = False, layout: str = "1.14"
) -> list[Mark]:
    """``LandmarkDetected`` value -> list of :class:`Mark` in FRAME_ROBOT.

    ``mark_size`` is a diameter [m] or a function ``id -> diameter``; ``tilted``: the distance
    from the mark size is along the camera ray (a real NAO), so its horizontal part is
    ``d cos(beta)``; ``layout``: where the camera's pose in FRAME_ROBOT is, field 2 in NAOqi
    1.14 (CameraPoseInNAOSpace), field 3 in 2.x (CameraPoseInFrameRobot; field 2 is then the
    pose in FRAME_TORSO).
    """
    if not value:
        return []
    if layout not in ("1.14", "2.x"):
        raise ValueError(f"parse_landmarks: layout must be '1.14' or '2.x', got {layout!r}")
    try:
        infos, cam = value[1], value[2 if layout == "1.14" else 3]
    except (IndexError, TypeError):
        raise ValueError(f"LandmarkDetected: unexpected layout {value!r:.200}") from None
    cx, cy = float(cam[0]), float(cam[1])
    yaw = float(cam[5]) if len(cam) > 5 else 0.0
    size_of = mark_size if callable(mark_size) else (lambda _id: float(mark_size))
    out = []
    for info in infos:
        shape, ids = info[0], info[1]
        alpha, beta, sx, sy = (float(v) for v in shape[1:5])
        mid = int(ids[0])
        d = mark_range(size_of(mid), sx)
        # the camera's horizontal distance to the mark, then from the camera to R's origin
        dh = d * math.cos(beta) if tilted else d
        px = cx + dh * math.cos(yaw + alpha)
        py = cy + dh * math.sin(yaw + alpha)
        out.append(
            Mark(
                id=mid,
                bearing=math.atan2(py, px),
                range=math.hypot(px, py),
                alpha=alpha,
                beta=beta,
                size_x=sx,
                size_y=sy,
            )
        )
    return out


def _finite(call: str, name: str, v: Any) -> float:
    return finite_real(v, f"Robot.{call}: {name}")


def _fmt(a: Any) -> str:
    if isinstance(a, float):
        return f"{a:.3f}"
    return repr(a)
