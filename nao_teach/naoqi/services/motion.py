"""ALMotion: the walk (FRAME_ROBOT targets in m and rad, velocities in m/s), odometry, joints.

What the documentation says and the simulator does (NAOqi 2.x ALMotion API pages,
doc.aldebaran.com/2-8/naoqi/motion/almotion-api.html, control-walk-api.html):

* ``moveTo(x, y, theta[, moveConfig])`` and ``moveTo(controlPoints[, moveConfig])`` block and
  return True when the walk ended at the target, False when it was stopped or prevented;
  ``move`` and ``moveToward`` return at once; ``stopMove`` returns True.
* moveConfig keys and their speed: :mod:`.gait`.
* Walk protection: a resting robot (stiffness off) does not walk; the call returns at once
  (``moveTo``: False) without an error, as the robot's protection silently prevents it.
* Joints and stiffness: the 2-D world has no limbs, so ``setAngles``/``angleInterpolation``
  store the angles and ``getAngles`` returns them (the nearest honest thing); stiffness is
  kept per joint and decides ``robotIsWakeUp``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from nao_teach.geometry import compose, inverse

from .backend import SimBackend
from .base import Service
from .cartesian import CartesianControl, arm_position6d
from .errors import NAOqiError, parse_args
from .footsteps import HALF_FEET, FootSteps
from .gait import MOVE_CONFIG_KEYS, MOVE_CONFIG_TABLES, gait_config, gait_limits
from .joints import CHAINS, JOINTS, LIMITS, clip_angle
from .reflexes import MotionReflexes
from .walk114 import DeprecatedWalk

__all__ = ["ALMotion", "MOVE_CONFIG_KEYS", "JOINTS", "CHAINS"]

_GROUPS = {"Body": JOINTS, "JointActuators": JOINTS, "Joints": JOINTS, "Actuators": JOINTS}
#: FRAME_TORSO, FRAME_WORLD, FRAME_ROBOT
FRAMES = (0, 1, 2)
_HALF_FEET = HALF_FEET
#: heights above the floor [m] of the parts getTransform/getPosition know (NAO standing)
_PART_HEIGHT = {"Torso": 0.333, "Head": 0.459, "CameraTop": 0.5, "CameraBottom": 0.46}
#: the legs' effectors (soles): (y, z) in FRAME_ROBOT [m]
_FEET = {"LLeg": (_HALF_FEET, 0.0), "RLeg": (-_HALF_FEET, 0.0)}


def joint_names(call: str, names: Any) -> tuple[str, ...]:
    """A joint, chain or group name, or a list of them, as joint names."""
    items = [names] if isinstance(names, str) else names
    if not isinstance(items, list | tuple):
        raise NAOqiError(f"{call}: names must be a name or a list of names, got {names!r}")
    out: list[str] = []
    for n in items:
        if n in JOINTS:
            out.append(n)
        elif n in CHAINS:
            out.extend(CHAINS[n])
        elif n in _GROUPS:
            out.extend(_GROUPS[n])
        else:
            raise NAOqiError(
                f"{call}: unknown joint or chain {n!r} (chains: {', '.join(CHAINS)}, Body)"
            )
    return tuple(out)


def _values(call: str, what: str, v: Any, n: int) -> list[float]:
    """One number for all ``n`` joints, or a list of ``n`` numbers."""
    from nao_teach.checks import real

    vals = v if isinstance(v, list | tuple) else [v] * n
    if len(vals) == 1 and n > 1:
        vals = list(vals) * n
    out = [real(x) for x in vals]
    if len(out) != n or any(x is None or not math.isfinite(x) for x in out):
        raise NAOqiError(f"{call}: {what} must be a number or a list of {n} numbers, got {v!r}")
    return out  # type: ignore[return-value]


class ALMotion(DeprecatedWalk, MotionReflexes, CartesianControl, FootSteps, Service):
    """ALMotion: the walk (FRAME_ROBOT targets, m, rad, m/s), odometry, joints and stiffness."""

    NAME = "ALMotion"
    MOVE = [("x", "float"), ("y", "float"), ("theta", "float")]
    MOVE_CFG = [*MOVE, ("moveConfig", "list")]

    # -- the walk ------------------------------------------------------------------------------

    def moveTo(self, *args: Any) -> bool:  # noqa: N802
        """``moveTo(x, y, theta[, moveConfig])`` or ``moveTo(controlPoints[, moveConfig])``.

        Walks to a pose in FRAME_ROBOT (control points: each ``[x, y, theta]`` relative to
        the robot when the call starts, reached in turn); blocks; True when the target was
        reached, False when the walk was stopped or prevented (robot resting).
        """
        call = self._call("moveTo")
        if args and isinstance(args[0], list | tuple):
            return self._move_along(call, args)
        if not start_move_to(self._b, call, args):
            return False
        return wait_move(self._b, call)

    def _move_along(self, call: str, args: Sequence[Any]) -> bool:
        points, *cfg = parse_args(
            call, args, [("controlPoints", "list")], [("controlPoints", "list"), ("cfg", "list")]
        )
        if not points:
            raise NAOqiError(f"{call}: controlPoints must not be empty")
        poses = []
        for p in points:
            x, y, t = parse_args(
                f"{call} (control point)",
                list(p) if isinstance(p, list | tuple) else [p],
                self.MOVE,
            )
            poses.append([x, y, t])
        start = self._b.nao.odometry()
        for prev, pose in zip([[0.0, 0.0, 0.0], *poses[:-1]], poses, strict=True):
            # each control point is relative to the start pose; walk from the previous one
            here = compose(start, prev)
            step = compose(inverse(here), compose(start, pose))
            if not start_move_to(self._b, call, [*map(float, step), *cfg]):
                return False
            if not wait_move(self._b, call):
                return False
        return True

    def move(self, *args: Any) -> None:
        """``move(vx, vy, wz[, moveConfig])`` [m/s, m/s, rad/s] in FRAME_ROBOT; returns at once.

        The velocity is clamped to the top speeds of the gait (:mod:`.gait`).
        """
        call = self._call("move")
        vx, vy, wz, *cfg = parse_args(call, args, self.MOVE, self.MOVE_CFG)
        self._walk(call, cfg, lambda nao: nao.move(vx, vy, wz))

    def moveToward(self, *args: Any) -> None:  # noqa: N802
        """``moveToward(x, y, theta[, moveConfig])``: normalised velocity in [-1, 1] of the
        gait's top speeds; returns at once."""
        call = self._call("moveToward")
        x, y, t, *cfg = parse_args(call, args, self.MOVE, self.MOVE_CFG)
        _normalised(call, (("x", x), ("y", y), ("theta", t)), -1.0)
        self._walk(call, cfg, lambda nao: nao.move_toward(x, y, t))

    def setWalkTargetVelocity(self, *args: Any) -> None:  # noqa: N802
        """``setWalkTargetVelocity(x, y, theta, frequency[, feetGaitConfig])`` or
        ``(x, y, theta, frequency, leftFootGaitConfig, rightFootGaitConfig)``; returns at once.

        The 1.14 locomotion API page: ``x``, ``y``, ``theta`` are the "Fraction of MaxStepX /
        MaxStepY / MaxStepTheta" in [-1, 1] (served as :meth:`moveToward`'s normalised
        velocity), ``frequency`` the "Fraction of MaxStepFrequency [0.0 to 1.0]"; the 2.x pages
        keep it, marked deprecated ("Use moveToward() function instead"). So it is
        ``moveToward(x, y, theta, [["Frequency", frequency], *feetGaitConfig])``; a per-foot
        config's keys are read as ``Left``/``Right``-prefixed moveConfig keys. Frequency 0 is the
        slowest step rate, not standing still (the SDK example's "low speed"; the step period
        is in :mod:`.gait`); ``(0, 0, 0, frequency)`` stops the walk.
        """
        call = self._call("setWalkTargetVelocity")
        head = [*self.MOVE, ("frequency", "float")]
        x, y, t, f, *cfgs = parse_args(
            call,
            args,
            head,
            [*head, ("feetGaitConfig", "list")],
            [*head, ("leftFootGaitConfig", "list"), ("rightFootGaitConfig", "list")],
        )
        _normalised(call, (("x", x), ("y", y), ("theta", t)), -1.0)
        _normalised(call, (("frequency", f),), 0.0)
        if len(cfgs) == 2:
            cfg = [
                _per_foot(call, side, c) for side, c in zip(("Left", "Right"), cfgs, strict=True)
            ]
            gait = [item for c in cfg for item in c]
        else:
            gait = list(cfgs[0]) if cfgs else []
        for item in gait:
            if isinstance(item, list | tuple) and item and item[0] == "Frequency":
                raise NAOqiError(f"{call}: the gait config has no Frequency (it is an argument)")
        self._walk(call, [[*gait, ["Frequency", f]]], lambda nao: nao.move_toward(x, y, t))

    def _walk(self, call: str, cfg: list, start: Any) -> None:
        gait = gait_config(call, cfg[0], frequency_key=True) if cfg else None
        b = self._b
        with b.lock:
            if not b.awake:
                return  # walk protection: a resting robot does not walk (no error)
            b.nao.limits = gait_limits(b.base_limits, gait) if cfg else self._default_limits()
            start(b.nao)
            b.posture = "Stand"

    def _default_limits(self) -> Any:
        """The walk limits of the default moveConfig (``[]``), worked out once per base."""
        base = self._b.base_limits
        memo = getattr(self, "_default_memo", None)
        if memo is None or memo[0] is not base:
            gait = gait_config(self._call("move"), [], frequency_key=True)
            memo = self._default_memo = (base, gait_limits(base, gait))
        return memo[1]

    def stopMove(self, *args: Any) -> bool:  # noqa: N802
        """Stop the walk on the next double support; True."""
        parse_args(self._call("stopMove"), args, [])
        with self._b.lock:
            self._b.nao.stop()
        return True

    def killMove(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("killMove"), args, [])
        with self._b.lock:
            self._b.nao.stop()

    def moveIsActive(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("moveIsActive"), args, [])
        with self._b.lock:
            return bool(self._b.nao.is_active())

    def waitUntilMoveIsFinished(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("waitUntilMoveIsFinished"), args, [])
        wait_move(self._b, self._call("waitUntilMoveIsFinished"))

    def moveInit(self, *args: Any) -> None:  # noqa: N802
        """Go to the walk's initial posture (StandInit); blocks about 1 s (not when resting)."""
        parse_args(self._call("moveInit"), args, [])
        with self._b.lock:
            if not self._b.awake:
                return
            self._b.posture = "StandInit"
            self._b.memory["robotPosture"] = "StandInit"
        self._b.sleep(1.0)

    def getMoveConfig(self, *args: Any) -> list:  # noqa: N802
        """``getMoveConfig("Min" | "Max" | "Default")`` -> ``[[key, value], ...]`` (.gait)."""
        call = self._call("getMoveConfig")
        (name,) = parse_args(call, args, [("config", "str")])
        if name not in MOVE_CONFIG_TABLES:
            raise NAOqiError(f"{call}: config must be Min, Max or Default, got {name!r}")
        return [list(kv) for kv in MOVE_CONFIG_TABLES[name]]

    def getMoveArmsEnabled(self, *args: Any) -> bool:  # noqa: N802
        """``getMoveArmsEnabled(chainName)``: "LArm", "RArm" or "Arms" (both)."""
        (chain,) = parse_args(self._call("getMoveArmsEnabled"), args, [("chainName", "str")])
        arms = self._arms(self._call("getMoveArmsEnabled"), chain)
        with self._b.lock:
            return all(self._b.arms_enabled[a] for a in arms)

    def setMoveArmsEnabled(self, *args: Any) -> None:  # noqa: N802
        """``setMoveArmsEnabled(leftArmEnabled, rightArmEnabled)``: arm swing while walking
        (stored; the 2-D walk does not change)."""
        left, right = parse_args(
            self._call("setMoveArmsEnabled"), args, [("left", "bool"), ("right", "bool")]
        )
        with self._b.lock:
            self._b.arms_enabled.update(LArm=left, RArm=right)

    def _arms(self, call: str, chain: str) -> tuple[str, ...]:
        arms = {"LArm": ("LArm",), "RArm": ("RArm",), "Arms": ("LArm", "RArm")}
        if chain not in arms:
            raise NAOqiError(f"{call}: chainName must be LArm, RArm or Arms, got {chain!r}")
        return arms[chain]

    def setMotionConfig(self, *args: Any) -> None:  # noqa: N802
        """``setMotionConfig([[name, value], ...])``: stored, e.g. foot contact protection."""
        call = self._call("setMotionConfig")
        (cfg,) = parse_args(call, args, [("config", "list")])
        for item in cfg:
            if not (isinstance(item, list | tuple) and len(item) == 2 and isinstance(item[0], str)):
                raise NAOqiError(f"{call}: config must be [[name, value], ...], got {item!r}")
        with self._b.lock:
            self._b.motion_config.update({k: v for k, v in cfg})

    # -- position ------------------------------------------------------------------------------

    def getRobotPosition(self, *args: Any) -> list[float]:  # noqa: N802
        """``getRobotPosition(useSensors) -> [x, y, theta]``: odometry in FRAME_WORLD.

        Both ``True`` and ``False`` report the walk's odometry, which drifts from the truth.
        """
        parse_args(self._call("getRobotPosition"), args, [("useSensors", "bool")])
        with self._b.lock:
            return [float(v) for v in self._b.nao.odometry()]

    def getNextRobotPosition(self, *args: Any) -> list[float]:  # noqa: N802
        """Where the robot will be when the current walk ends, FRAME_WORLD (odometry)."""
        parse_args(self._call("getNextRobotPosition"), args, [])
        with self._b.lock:
            target = self._b.nao.target()
            pose = self._b.nao.odometry() if target is None else target
            return [float(v) for v in pose]

    def getFootSteps(self, *args: Any) -> list:  # noqa: N802
        """``getFootSteps()`` -> ``[[leftFootWorldPosition, rightFootWorldPosition],
        unchangeable, changeable]`` (the 1.14 SDK's ``almotion_getfootsteps.py`` layout).

        Each foot's world position is an ``[x, y, theta]`` Pose2D in FRAME_WORLD [m, m, rad]:
        the simulator's feet stand beside its odometry pose, FootSeparation 0.1 m apart (the
        1.14 gait parameters table's default), left foot at +y. The simulated walk is a
        continuous body velocity with no footstep planner, so the two step lists are always
        empty (on a robot, the steps planned next); the nearest honest value, not an invented
        plan.
        """
        parse_args(self._call("getFootSteps"), args, [])
        with self._b.lock:
            pose = self._b.nao.odometry()
        feet = [
            [float(v) for v in compose(pose, [0.0, side * _HALF_FEET, 0.0])] for side in (1, -1)
        ]
        return [feet, [], []]

    def getRobotVelocity(self, *args: Any) -> list[float]:  # noqa: N802
        """``getRobotVelocity() -> [vx, vy, wz]`` commanded, FRAME_ROBOT [m/s, m/s, rad/s]."""
        parse_args(self._call("getRobotVelocity"), args, [])
        with self._b.lock:
            return [float(v) for v in self._b.nao.velocity()]

    def getPosition(self, *args: Any) -> list[float]:  # noqa: N802
        """``getPosition(name, frame, useSensors)`` -> Position6D ``[x, y, z, wx, wy, wz]``.

        Known parts: Torso, Head, CameraTop, CameraBottom (above R's origin at their standing
        heights), the legs' effectors LLeg, RLeg (the soles, on the floor FootSeparation
        0.1 m apart, as :meth:`getFootSteps` places them) and the arms' effectors LArm, RArm
        (the hands, by forward kinematics of the joint angles ALMotion stores:
        :func:`.cartesian.arm_position6d`); frames 0 = FRAME_TORSO, 1 = FRAME_WORLD
        (odometry), 2 = FRAME_ROBOT.
        """
        call = self._call("getPosition")
        name, frame, _ = parse_args(
            call, args, [("name", "str"), ("space", "int"), ("useSensorValues", "bool")]
        )
        if name not in _PART_HEIGHT and name not in _FEET and name not in ("LArm", "RArm"):
            known = ", ".join([*_PART_HEIGHT, *_FEET, "LArm", "RArm"])
            raise NAOqiError(f"{call}: unknown part {name!r} (known: {known})")
        if frame not in FRAMES:
            raise NAOqiError(
                f"{call}: space must be 0 (TORSO), 1 (WORLD) or 2 (ROBOT), got {frame}"
            )
        torso = _PART_HEIGHT["Torso"]
        if name in ("LArm", "RArm"):
            with self._b.lock:
                angles = {j: clip_angle(j, v) for j, v in self._b.angles.items()}
            x, y, z, wx, wy, wz = arm_position6d(name[0], angles)
            z += torso  # FRAME_ROBOT from here on
        else:
            x, (y, z), wx, wy, wz = (
                0.0,
                _FEET.get(name, (0.0, _PART_HEIGHT.get(name, 0.0))),
                0,
                0,
                0,
            )
        if frame == 0:
            return [x, y, z - torso, wx, wy, wz]
        if frame == 2:
            return [x, y, z, wx, wy, wz]
        with self._b.lock:
            pose = self._b.nao.odometry()
        wxy = compose(pose, [x, y, wz])
        return [float(wxy[0]), float(wxy[1]), z, wx, wy, float(wxy[2])]

    def getTransform(self, *args: Any) -> list[float]:  # noqa: N802
        """``getTransform(name, frame, useSensors)`` -> the 4x4 homogeneous matrix, row-major
        (16 floats), of :meth:`getPosition`'s pose (rotation Rz(wz) Ry(wy) Rx(wx))."""
        x, y, z, wx, wy, wz = self.getPosition(*args)
        (cx, sx), (cy, sy), (cz, sz) = ((math.cos(a), math.sin(a)) for a in (wx, wy, wz))
        return [
            *(cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx, x),
            *(sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx, y),
            *(-sy, cy * sx, cy * cx, z),
            *(0.0, 0.0, 0.0, 1.0),
        ]

    def getSummary(self, *args: Any) -> str:  # noqa: N802
        """A text summary of the robot's state (joints, stiffness, tasks), as NAOqi prints it."""
        parse_args(self._call("getSummary"), args, [])
        b = self._b
        with b.lock:
            lines = ["---------------------- Model ----------------------", " Joints"]
            lines += [
                f"{j:>16}  stiffness {b.stiffness[j]:.2f}  angle {b.angles[j]:+.3f} rad"
                for j in JOINTS
            ]
            lines += [
                "---------------------- Tasks ----------------------",
                f" Walk: {'active' if b.nao.is_active() else 'none'}",
                f" Awake: {b.awake}  Posture: {b.posture}",
            ]
        return "\n".join(lines)

    # -- joints and stiffness ---------------------------------------------------------------

    def getBodyNames(self, *args: Any) -> list[str]:  # noqa: N802
        (name,) = parse_args(self._call("getBodyNames"), args, [("name", "str")])
        return list(joint_names(self._call("getBodyNames"), name))

    def getLimits(self, *args: Any) -> list[list[float]]:  # noqa: N802
        """``getLimits(name)`` -> ``[[minAngle, maxAngle, maxVelocity, maxTorque], ...]`` per joint
        of a joint, chain or "Body" [rad, rad, rad/s, N m] (:data:`.joints.LIMITS`)."""
        call = self._call("getLimits")
        (name,) = parse_args(call, args, [("name", "str")])
        return [list(LIMITS[j]) for j in joint_names(call, name)]

    def getJointNames(self, *args: Any) -> list[str]:  # noqa: N802
        return self.getBodyNames(*args)

    def getAngles(self, *args: Any) -> list[float]:  # noqa: N802
        """``getAngles(names, useSensors)``: the angles last set [rad] (no limbs in 2-D)."""
        call = self._call("getAngles")
        names, _ = parse_args(call, args, [("names", "any"), ("useSensors", "bool")])
        joints = joint_names(call, names)
        with self._b.lock:
            # clipped on reading too: the backend starts every joint at 0 rad, outside the
            # elbow rolls' ranges
            return [clip_angle(j, float(self._b.angles[j])) for j in joints]

    def setAngles(self, *args: Any) -> None:  # noqa: N802
        """``setAngles(names, angles, fractionMaxSpeed)``: stored, clipped to each joint's range
        (:data:`.joints.LIMITS`) as the robot clips them; returns at once."""
        call = self._call("setAngles")
        names, angles, speed = parse_args(
            call, args, [("names", "any"), ("angles", "any"), ("fractionMaxSpeed", "float")]
        )
        self._set_angles(call, names, angles)

    def changeAngles(self, *args: Any) -> None:  # noqa: N802
        """``changeAngles(names, changes, fractionMaxSpeed)``: adds to the stored angles."""
        call = self._call("changeAngles")
        names, changes, _ = parse_args(
            call, args, [("names", "any"), ("changes", "any"), ("fractionMaxSpeed", "float")]
        )
        joints = joint_names(call, names)
        d = _values(call, "changes", changes, len(joints))
        with self._b.lock:
            for j, v in zip(joints, d, strict=True):
                self._b.angles[j] = clip_angle(j, self._b.angles[j] + v)

    def angleInterpolation(self, *args: Any) -> None:  # noqa: N802
        """``angleInterpolation(names, angles, times, isAbsolute)``: blocks for the last time
        [s], then the angles are the last ones given (stored; no limbs in 2-D)."""
        call = self._call("angleInterpolation")
        names, angles, times, absolute = parse_args(
            call,
            args,
            [("names", "any"), ("angleLists", "any"), ("timeLists", "any"), ("isAbsolute", "bool")],
        )
        last = _last(angles, len(joint_names(call, names)))
        t_end = max(_flat_numbers(call, times) or [0.0])
        self._set_angles(call, names, last, absolute=absolute)
        self._b.sleep(max(0.0, t_end))

    def angleInterpolationWithSpeed(self, *args: Any) -> None:  # noqa: N802
        call = self._call("angleInterpolationWithSpeed")
        names, angles, speed = parse_args(
            call, args, [("names", "any"), ("targetAngles", "any"), ("maxSpeedFraction", "float")]
        )
        self._set_angles(call, names, angles)
        self._b.sleep(0.5)

    def angleInterpolationBezier(self, *args: Any) -> None:  # noqa: N802
        """``angleInterpolationBezier(jointNames, times, controlPoints)``: blocks for the last
        time [s]; each joint then stands at its last control point's angle (each point
        ``[angle, handle1, handle2]`` or an angle; the handles shape a curve the 2-D robot has
        no limb to follow). Choregraphe exports timelines in this form."""
        call = self._call("angleInterpolationBezier")
        names, times, points = parse_args(
            call, args, [("jointNames", "list"), ("times", "list"), ("controlPoints", "list")]
        )
        joints = joint_names(call, names)
        if len(times) != len(joints) or len(points) != len(joints):
            raise NAOqiError(f"{call}: one row of times and of controlPoints per joint")
        last = []
        for row in points:
            if not (isinstance(row, list | tuple) and row):
                raise NAOqiError(f"{call}: controlPoints rows must be non-empty lists")
            p = row[-1]
            last.append(p[0] if isinstance(p, list | tuple) and p else p)
        self._set_angles(call, joints, last)
        self._b.sleep(max([0.0, *_flat_numbers(call, times)]))

    def _set_angles(self, call: str, names: Any, angles: Any, *, absolute: bool = True) -> None:
        joints = joint_names(call, names)
        vals = _values(call, "angles", angles, len(joints))
        with self._b.lock:
            for j, v in zip(joints, vals, strict=True):
                self._b.angles[j] = clip_angle(j, v if absolute else self._b.angles[j] + v)

    def setStiffnesses(self, *args: Any) -> None:  # noqa: N802
        """``setStiffnesses(names, stiffnesses)`` in [0, 1]: all zero rests, any > 0 wakes."""
        call = self._call("setStiffnesses")
        names, stiff = parse_args(call, args, [("names", "any"), ("stiffnesses", "any")])
        self._set_stiffness(call, names, stiff)

    def stiffnessInterpolation(self, *args: Any) -> None:  # noqa: N802
        """``stiffnessInterpolation(names, stiffnessLists, timeLists)``: blocks for the time."""
        call = self._call("stiffnessInterpolation")
        names, stiff, times = parse_args(
            call, args, [("names", "any"), ("stiffnessLists", "any"), ("timeLists", "any")]
        )
        self._set_stiffness(call, names, _last(stiff, len(joint_names(call, names))))
        self._b.sleep(max([0.0, *_flat_numbers(call, times)]))

    def getStiffnesses(self, *args: Any) -> list[float]:  # noqa: N802
        call = self._call("getStiffnesses")
        (names,) = parse_args(call, args, [("names", "any")])
        joints = joint_names(call, names)
        with self._b.lock:
            return [float(self._b.stiffness[j]) for j in joints]

    def _set_stiffness(self, call: str, names: Any, stiff: Any) -> None:
        joints = joint_names(call, names)
        vals = [min(max(v, 0.0), 1.0) for v in _values(call, "stiffnesses", stiff, len(joints))]
        b = self._b
        with b.lock:
            for j, v in zip(joints, vals, strict=True):
                b.stiffness[j] = v
            b.awake = any(v > 0 for v in b.stiffness.values())
            b.memory["robotIsWakeUp"] = b.awake
            if not b.awake:
                b.nao.stop()

    def wakeUp(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("wakeUp"), args, [])
        b = self._b
        with b.lock:
            was_awake, b.awake = b.awake, True
            b.stiffness.update(dict.fromkeys(JOINTS, 1.0))
            b.memory["robotIsWakeUp"] = True
        if not was_awake:
            b.sleep(1.0)  # stiffening takes about a second

    def rest(self, *args: Any) -> None:
        """Stop walking, crouch and switch the stiffness off."""
        parse_args(self._call("rest"), args, [])
        b = self._b
        with b.lock:
            b.nao.stop()
            was_awake, b.awake = b.awake, False
            b.stiffness.update(dict.fromkeys(JOINTS, 0.0))
            b.posture = "Crouch"
            b.memory.update(robotIsWakeUp=False, robotPosture="Crouch")
        if was_awake:
            b.sleep(1.5)

    def robotIsWakeUp(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("robotIsWakeUp"), args, [])
        return bool(self._b.awake)


def _normalised(call: str, values: Sequence[tuple[str, float]], lo: float) -> None:
    """Raise naming the call and argument when a normalised value is outside [lo, 1]."""
    for name, v in values:
        if not lo <= v <= 1.0:
            raise NAOqiError(f"{call}: {name} {v} outside [{lo:g}, 1] (normalised)")


def _per_foot(call: str, side: str, cfg: list) -> list:
    """One foot's gait config ``[[key, value], ...]`` as ``side``-prefixed moveConfig items."""
    out = []
    for item in cfg:
        if not (isinstance(item, list | tuple) and len(item) == 2 and isinstance(item[0], str)):
            raise NAOqiError(f"{call}: {side.lower()}FootGaitConfig must be [[name, value], ...]")
        if item[0] not in MOVE_CONFIG_KEYS:
            raise NAOqiError(
                f"{call}: unknown {side.lower()}FootGaitConfig key {item[0]!r} "
                f"(known: {', '.join(MOVE_CONFIG_KEYS)})"
            )
        out.append([side + item[0], item[1]])
    return out


def _last(v: Any, n: int) -> Any:
    """The last key of each of ``n`` joints in an interpolation's key lists.

    NAOqi takes one key, a list of keys for one joint, or a list of key lists (one per joint).
    """
    if isinstance(v, list | tuple) and v and isinstance(v[0], list | tuple):
        return [row[-1] if isinstance(row, list | tuple) and row else row for row in v]
    if isinstance(v, list | tuple) and n == 1 and v:
        return v[-1]
    return v


def _flat_numbers(call: str, v: Any) -> list[float]:
    from nao_teach.checks import real

    items = v if isinstance(v, list | tuple) else [v]
    out = []
    for x in items:
        out.extend(_flat_numbers(call, x) if isinstance(x, list | tuple) else [real(x)])
    if any(x is None for x in out):
        raise NAOqiError(f"{call}: times must be numbers, got {v!r}")
    return out  # type: ignore[return-value]


def start_move_to(b: SimBackend, call: str, args: Sequence[Any]) -> bool:
    """Check a ``moveTo(x, y, theta[, moveConfig])`` call and start the walk (returns at once).

    False when walk protection prevents it (the robot rests).
    """
    x, y, theta, *cfg = parse_args(call, args, ALMotion.MOVE, ALMotion.MOVE_CFG)
    gait = gait_config(call, cfg[0] if cfg else [], frequency_key=False)
    with b.lock:
        if not b.awake:
            return False
        b.nav_failed = None
        b.nao.limits = gait_limits(b.base_limits, gait)
        b.nao.move_to(x, y, theta)
        b.posture = "Stand"
    return True


def wait_move(b: SimBackend, call: str) -> bool:
    """Block until the walk is over; True when it ended at its target (not stopped)."""
    # generous bound: a real NAO walks ~0.1 m/s; a stuck walk must not block forever
    b.run_until(lambda: not b.nao.is_active(), 600.0, call)
    with b.lock:
        return b.nao.reached() and b.nav_failed is None
