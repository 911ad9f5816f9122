"""ALMotion's reflexes, safety settings and task calls that client scripts make before walking.

Scripts written for a NAO switch reflexes off or on before they walk or move the arms:
``setFallManagerEnabled(False)``, ``setExternalCollisionProtectionEnabled("Move", False)``,
``setBreathEnabled("Body", False)``, ``setIdlePostureEnabled("Body", False)``,
``setSmartStiffnessEnabled(True)``, ``setOrthogonalSecurityDistance(0.3)`` ... Sources: the
NAOqi 2.8 ALMotion API pages (doc.aldebaran.com/2-8/naoqi/motion/): ``reflexes-fall-manager-api``,
``reflexes-external-collision-api``, ``reflexes-collision-avoidance-api``,
``reflexes-smart-stiffness-api``, ``reflexes-diagnosis-api``, ``reflexes-push-recovery-api``,
``idle-api`` (breath and idle posture), ``control-walk-api`` (the move's security distances:
orthogonal 0.4 m and tangential 0.1 m by default), ``control-hand-api`` (open/closeHand),
``control-task-api`` (task list, resources) and ``tools-general-api`` (getSensorNames,
getMotionCycleTime).

The 2-D simulated robot cannot fall, has no arms to collide and no breathing: the settings are
stored and returned as set, and change nothing in the simulation (the nearest honest thing).
Each call checks its arguments (a chain or group name NAOqi knows, a bool) and raises naming
the call otherwise.
"""

from __future__ import annotations

from typing import Any

from .errors import NAOqiError, parse_args
from .joints import CHAINS, JOINTS

__all__ = ["MotionReflexes", "MOTION_CYCLE_MS"]

#: ALMotion's cycle on NAO V4 and later [ms] (the motion thread runs with the DCM's 10 ms)
MOTION_CYCLE_MS = 10
#: the names setExternalCollisionProtectionEnabled takes (2.8 external-collision API page)
_EXTERNAL = ("All", "Move", "Arms", "LArm", "RArm")
#: the chains setCollisionProtectionEnabled takes (self-collision avoidance of the arms)
_SELF_COLLISION = ("Arms", "LArm", "RArm")
#: the chains of setBreathEnabled / setIdlePostureEnabled (2.8 idle API page)
_IDLE_CHAINS = ("Body", "Legs", "Arms", "LArm", "RArm", "Head")
#: default security distances of the move's external collision avoidance [m]
_ORTHOGONAL_DEFAULT = 0.4
_TANGENTIAL_DEFAULT = 0.1
_HANDS = ("LHand", "RHand")
_LEGS = ("Legs", "LLeg", "RLeg")
#: how long opening or closing a hand takes on a NAO [s] (the call blocks)
_HAND_SECONDS = 0.5


def _expand(members: tuple[str, ...], name: str) -> tuple[str, ...]:
    """The members of a flag table that ``name`` stands for: All and Body all of them, Arms
    both arms, any other name itself."""
    if name in ("All", "Body"):
        return members
    return ("LArm", "RArm") if name == "Arms" else (name,)


class MotionReflexes:
    """A mixin of :class:`~nao_teach.naoqi.services.motion.ALMotion` (its ``_b``, ``_call``):
    reflexes and safety settings (stored), hands, task list, sensor names, cycle time."""

    def _flags(self) -> dict[str, Any]:
        flags = getattr(self, "_reflex_flags", None)
        if flags is None:
            flags = self._reflex_flags = {
                "fall": True,
                "external": dict.fromkeys(("Move", "LArm", "RArm"), True),
                "self": dict.fromkeys(("LArm", "RArm"), True),
                "breath": dict.fromkeys(("Head", "LArm", "RArm", "Legs"), False),
                "idle": dict.fromkeys(("Head", "LArm", "RArm", "Legs"), True),
                "smart": True,
                "push": True,
                "diagnosis": True,
                "orthogonal": _ORTHOGONAL_DEFAULT,
                "tangential": _TANGENTIAL_DEFAULT,
                "wb": False,
            }
        return flags

    def _chain_flag(self, what: str, method: str, allowed: tuple[str, ...], args: Any) -> Any:
        """Set (two arguments) or get (one) a per-chain flag; the call checked."""
        call = self._call(method)  # type: ignore[attr-defined]
        if method.startswith("set"):
            name, on = parse_args(call, args, [("name", "str"), ("enable", "bool")])
        else:
            (name,) = parse_args(call, args, [("name", "str")])
        if name not in allowed:
            raise NAOqiError(f"{call}: name must be one of {', '.join(allowed)}, got {name!r}")
        table = self._flags()[what]
        members = _expand(tuple(table), name)
        if method.startswith("set"):
            for m in members:
                table[m] = bool(on)
            return None
        return all(table[m] for m in members)

    def _global_flag(self, what: str, method: str, args: Any, *, setter: bool = False) -> Any:
        """Set (``setter`` or a ``set...`` method: one bool) or get (no argument) a flag."""
        call = self._call(method)  # type: ignore[attr-defined]
        if setter or method.startswith("set"):
            (on,) = parse_args(call, args, [("enable", "bool")])
            self._flags()[what] = bool(on)
            return None
        parse_args(call, args, [])
        return bool(self._flags()[what])

    # -- reflexes (stored) ---------------------------------------------------------------------

    def setFallManagerEnabled(self, *args: Any) -> None:  # noqa: N802 (NAOqi's names)
        """``setFallManagerEnabled(enable)``: stored (the 2-D robot cannot fall)."""
        self._global_flag("fall", "setFallManagerEnabled", args)

    def getFallManagerEnabled(self, *args: Any) -> bool:  # noqa: N802
        return self._global_flag("fall", "getFallManagerEnabled", args)

    def setExternalCollisionProtectionEnabled(self, *args: Any) -> None:  # noqa: N802
        """``setExternalCollisionProtectionEnabled(name, enable)``, name All, Move, Arms, LArm
        or RArm: stored. The simulated ALMotion walk never stopped at obstacles (ALNavigation's
        ``moveTo`` does, with its own security distance), so "Move" changes nothing."""
        self._chain_flag("external", "setExternalCollisionProtectionEnabled", _EXTERNAL, args)

    def getExternalCollisionProtectionEnabled(self, *args: Any) -> bool:  # noqa: N802
        """``getExternalCollisionProtectionEnabled(name)``; for a group, all its members on."""
        return self._chain_flag(
            "external", "getExternalCollisionProtectionEnabled", _EXTERNAL, args
        )

    def setCollisionProtectionEnabled(self, *args: Any) -> bool:  # noqa: N802
        """``setCollisionProtectionEnabled(chainName, enable) -> bool`` (arms' self-collision
        avoidance: Arms, LArm, RArm): stored; True (the setting was applied)."""
        self._chain_flag("self", "setCollisionProtectionEnabled", _SELF_COLLISION, args)
        return True

    def getCollisionProtectionEnabled(self, *args: Any) -> bool:  # noqa: N802
        return self._chain_flag("self", "getCollisionProtectionEnabled", _SELF_COLLISION, args)

    def setBreathEnabled(self, *args: Any) -> None:  # noqa: N802
        """``setBreathEnabled(chainName, enable)``: Body, Legs, Arms, LArm, RArm or Head
        (stored; off by default as on a NAO)."""
        self._chain_flag("breath", "setBreathEnabled", _IDLE_CHAINS, args)

    def getBreathEnabled(self, *args: Any) -> bool:  # noqa: N802
        return self._chain_flag("breath", "getBreathEnabled", _IDLE_CHAINS, args)

    def setIdlePostureEnabled(self, *args: Any) -> None:  # noqa: N802
        """``setIdlePostureEnabled(chainName, enable)``: stored."""
        self._chain_flag("idle", "setIdlePostureEnabled", _IDLE_CHAINS, args)

    def getIdlePostureEnabled(self, *args: Any) -> bool:  # noqa: N802
        return self._chain_flag("idle", "getIdlePostureEnabled", _IDLE_CHAINS, args)

    def setSmartStiffnessEnabled(self, *args: Any) -> None:  # noqa: N802
        self._global_flag("smart", "setSmartStiffnessEnabled", args)

    def getSmartStiffnessEnabled(self, *args: Any) -> bool:  # noqa: N802
        return self._global_flag("smart", "getSmartStiffnessEnabled", args)

    def setPushRecoveryEnabled(self, *args: Any) -> None:  # noqa: N802
        self._global_flag("push", "setPushRecoveryEnabled", args)

    def getPushRecoveryEnabled(self, *args: Any) -> bool:  # noqa: N802
        return self._global_flag("push", "getPushRecoveryEnabled", args)

    def setDiagnosisEffectEnabled(self, *args: Any) -> None:  # noqa: N802
        self._global_flag("diagnosis", "setDiagnosisEffectEnabled", args)

    def getDiagnosisEffectEnabled(self, *args: Any) -> bool:  # noqa: N802
        return self._global_flag("diagnosis", "getDiagnosisEffectEnabled", args)

    def _distance(self, what: str, method: str, args: Any) -> Any:
        call = self._call(method)  # type: ignore[attr-defined]
        if method.startswith("get"):
            parse_args(call, args, [])
            return float(self._flags()[what])
        (d,) = parse_args(call, args, [("distance", "float")])
        # scripts written for a robot pass small negative values (setTangentialSecurityDistance(
        # -0.02) in users' code) and run: stored as 0 m, the nearest distance there is
        self._flags()[what] = max(d, 0.0)
        return None

    def setOrthogonalSecurityDistance(self, *args: Any) -> None:  # noqa: N802
        """``setOrthogonalSecurityDistance(m)`` (default 0.4 m): stored."""
        self._distance("orthogonal", "setOrthogonalSecurityDistance", args)

    def getOrthogonalSecurityDistance(self, *args: Any) -> float:  # noqa: N802
        return self._distance("orthogonal", "getOrthogonalSecurityDistance", args)

    def setTangentialSecurityDistance(self, *args: Any) -> None:  # noqa: N802
        """``setTangentialSecurityDistance(m)`` (default 0.1 m): stored."""
        self._distance("tangential", "setTangentialSecurityDistance", args)

    def getTangentialSecurityDistance(self, *args: Any) -> float:  # noqa: N802
        return self._distance("tangential", "getTangentialSecurityDistance", args)

    # -- whole body balancer (2.8 "Whole Body control" API page: stored) ----------------------

    def wbEnable(self, *args: Any) -> None:  # noqa: N802
        """``wbEnable(isEnabled)``: the whole body balancer on or off (stored)."""
        self._global_flag("wb", "wbEnable", args, setter=True)

    def wbFootState(self, *args: Any) -> None:  # noqa: N802
        """``wbFootState(stateName, supportLeg)``: Fixed, Plane or Free for Legs, LLeg or RLeg."""
        call = self._call("wbFootState")  # type: ignore[attr-defined]
        state, leg = parse_args(call, args, [("stateName", "str"), ("supportLeg", "str")])
        self._choice(call, "stateName", state, ("Fixed", "Plane", "Free"))
        self._choice(call, "supportLeg", leg, _LEGS)

    def wbEnableBalanceConstraint(self, *args: Any) -> None:  # noqa: N802
        """``wbEnableBalanceConstraint(isEnable, supportLeg)``: stored."""
        call = self._call("wbEnableBalanceConstraint")  # type: ignore[attr-defined]
        _, leg = parse_args(call, args, [("isEnable", "bool"), ("supportLeg", "str")])
        self._choice(call, "supportLeg", leg, _LEGS)

    def wbGoToBalance(self, *args: Any) -> None:  # noqa: N802
        """``wbGoToBalance(supportLeg, duration)``: blocks for ``duration`` [s]."""
        call = self._call("wbGoToBalance")  # type: ignore[attr-defined]
        leg, t = parse_args(call, args, [("supportLeg", "str"), ("duration", "float")])
        self._choice(call, "supportLeg", leg, _LEGS)
        if t < 0:
            raise NAOqiError(f"{call}: duration {t} must be >= 0 s")
        self._b.sleep(t)  # type: ignore[attr-defined]

    def wbEnableEffectorControl(self, *args: Any) -> None:  # noqa: N802
        """``wbEnableEffectorControl(effectorName, isEnabled)``: Head, LArm or RArm (stored)."""
        self._wb_effector("wbEnableEffectorControl", args, ("Head", "LArm", "RArm"))

    def wbEnableEffectorOptimization(self, *args: Any) -> None:  # noqa: N802
        """``wbEnableEffectorOptimization(effectorName, isActive)``: Head, LArm, RArm, LLeg,
        RLeg (stored)."""
        self._wb_effector(
            "wbEnableEffectorOptimization", args, ("Head", "LArm", "RArm", "LLeg", "RLeg")
        )

    def wbSetEffectorControl(self, *args: Any) -> None:  # noqa: N802
        """``wbSetEffectorControl(effectorName, targetCoordinate)``: Head (``[wx, wy, wz]``
        rad) or LArm/RArm (``[x, y, z]`` m, FRAME_ROBOT); checked, nothing moves (no limbs)."""
        call = self._call("wbSetEffectorControl")  # type: ignore[attr-defined]
        name, target = parse_args(
            call, args, [("effectorName", "str"), ("targetCoordinate", "list")]
        )
        self._choice(call, "effectorName", name, ("Head", "LArm", "RArm"))
        from nao_teach.checks import finite_vector  # noqa: PLC0415

        if len(target) not in (3, 6):
            raise NAOqiError(f"{call}: targetCoordinate must hold 3 (or 6) numbers, got {target!r}")
        finite_vector(target, f"{call}: targetCoordinate", exc=NAOqiError)

    def _wb_effector(self, method: str, args: Any, known: tuple[str, ...]) -> None:
        call = self._call(method)  # type: ignore[attr-defined]
        name, _ = parse_args(call, args, [("effectorName", "str"), ("isEnabled", "bool")])
        self._choice(call, "effectorName", name, known)

    @staticmethod
    def _choice(call: str, what: str, v: str, known: tuple[str, ...]) -> None:
        if v not in known:
            raise NAOqiError(f"{call}: {what} must be one of {', '.join(known)}, got {v!r}")

    # -- hands, tasks, sensors -----------------------------------------------------------------

    def _hand(self, method: str, args: Any, value: float) -> None:
        call = self._call(method)  # type: ignore[attr-defined]
        (hand,) = parse_args(call, args, [("handName", "str")])
        if hand not in _HANDS:
            raise NAOqiError(f"{call}: handName must be LHand or RHand, got {hand!r}")
        b = self._b  # type: ignore[attr-defined]
        with b.lock:
            b.angles[hand] = value
        b.sleep(_HAND_SECONDS)

    def openHand(self, *args: Any) -> None:  # noqa: N802
        """``openHand("LHand" | "RHand")``: blocks; the hand's angle is then 1.0 (open)."""
        self._hand("openHand", args, 1.0)

    def closeHand(self, *args: Any) -> None:  # noqa: N802
        """``closeHand("LHand" | "RHand")``: blocks; the hand's angle is then 0.0 (closed)."""
        self._hand("closeHand", args, 0.0)

    def getTaskList(self, *args: Any) -> list:  # noqa: N802
        """``getTaskList() -> [[taskName, motionId], ...]``: ``[["move", 1]]`` while the robot
        walks (whatever call started the walk), else ``[]``."""
        parse_args(self._call("getTaskList"), args, [])  # type: ignore[attr-defined]
        b = self._b  # type: ignore[attr-defined]
        with b.lock:
            return [["move", 1]] if b.nao.is_active() else []

    def areResourcesAvailable(self, *args: Any) -> bool:  # noqa: N802
        """``areResourcesAvailable(resourceNames)``: False for the legs while walking."""
        call = self._call("areResourcesAvailable")  # type: ignore[attr-defined]
        (names,) = parse_args(call, args, [("resourceNames", "any")])
        from .motion import joint_names  # noqa: PLC0415 (motion imports this mixin)

        joints = set(joint_names(call, names))
        b = self._b  # type: ignore[attr-defined]
        with b.lock:
            walking = b.nao.is_active()
        return not (walking and joints & set(CHAINS["LLeg"] + CHAINS["RLeg"]))

    def killTasksUsingResources(self, *args: Any) -> None:  # noqa: N802
        """``killTasksUsingResources(resourceNames)``: the walk stops if it uses them."""
        call = self._call("killTasksUsingResources")  # type: ignore[attr-defined]
        (names,) = parse_args(call, args, [("resourceNames", "any")])
        if not self.areResourcesAvailable(names):
            b = self._b  # type: ignore[attr-defined]
            with b.lock:
                b.nao.stop()

    def killAll(self, *args: Any) -> None:  # noqa: N802
        """``killAll()``: every motion task stops (the walk)."""
        parse_args(self._call("killAll"), args, [])  # type: ignore[attr-defined]
        b = self._b  # type: ignore[attr-defined]
        with b.lock:
            b.nao.stop()

    def getSensorNames(self, *args: Any) -> list[str]:  # noqa: N802
        """``getSensorNames()``: the joints with a position sensor (every joint of NAO)."""
        parse_args(self._call("getSensorNames"), args, [])  # type: ignore[attr-defined]
        return list(JOINTS)

    def getMotionCycleTime(self, *args: Any) -> int:  # noqa: N802
        """``getMotionCycleTime()`` [ms]."""
        parse_args(self._call("getMotionCycleTime"), args, [])  # type: ignore[attr-defined]
        return MOTION_CYCLE_MS
