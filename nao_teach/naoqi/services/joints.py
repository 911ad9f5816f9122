"""NAO's joints and chains, by the names ALMotion uses."""

from __future__ import annotations

__all__ = ["CHAINS", "JOINTS", "LIMITS", "clip_angle"]

#: NAO's joints (H25, NAOqi 2.x "Joints" page; LHipYawPitch and RHipYawPitch are one motor)
CHAINS: dict[str, tuple[str, ...]] = {
    "Head": ("HeadYaw", "HeadPitch"),
    "LArm": ("LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "LHand"),
    "LLeg": ("LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"),
    "RLeg": ("RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll"),
    "RArm": ("RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw", "RHand"),
}
JOINTS: tuple[str, ...] = tuple(j for c in CHAINS.values() for j in c)

#: each joint's range [rad] (hands: 0 closed ... 1 open), the NAO H25 V4-V6 "Joints" robot
#: page (doc.aldebaran.com/2-8/family/nao_technical/joints_naov6.html); ALMotion clips a
#: commanded angle to it, as the robot does
LIMITS: dict[str, tuple[float, float]] = {
    "HeadYaw": (-2.0857, 2.0857),
    "HeadPitch": (-0.6720, 0.5149),
    "LShoulderPitch": (-2.0857, 2.0857),
    "LShoulderRoll": (-0.3142, 1.3265),
    "LElbowYaw": (-2.0857, 2.0857),
    "LElbowRoll": (-1.5446, -0.0349),
    "LWristYaw": (-1.8238, 1.8238),
    "LHand": (0.0, 1.0),
    "LHipYawPitch": (-1.145303, 0.740810),
    "LHipRoll": (-0.379472, 0.790477),
    "LHipPitch": (-1.535889, 0.484090),
    "LKneePitch": (-0.092346, 2.112528),
    "LAnklePitch": (-1.189516, 0.922747),
    "LAnkleRoll": (-0.397880, 0.769001),
    "RHipYawPitch": (-1.145303, 0.740810),
    "RHipRoll": (-0.790477, 0.379472),
    "RHipPitch": (-1.535889, 0.484090),
    "RKneePitch": (-0.103083, 2.120198),
    "RAnklePitch": (-1.186448, 0.932056),
    "RAnkleRoll": (-0.768992, 0.397935),
    "RShoulderPitch": (-2.0857, 2.0857),
    "RShoulderRoll": (-1.3265, 0.3142),
    "RElbowYaw": (-2.0857, 2.0857),
    "RElbowRoll": (0.0349, 1.5446),
    "RWristYaw": (-1.8238, 1.8238),
    "RHand": (0.0, 1.0),
}


def clip_angle(joint: str, angle: float) -> float:
    """``angle`` [rad] clipped to the joint's range (:data:`LIMITS`)."""
    lo, hi = LIMITS[joint]
    return min(max(angle, lo), hi)
