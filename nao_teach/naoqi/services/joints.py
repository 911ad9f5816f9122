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

#: each joint's ``(minAngle, maxAngle [rad], maxVelocity [rad/s], maxTorque [N m])``, what
#: ``ALMotion.getLimits`` returns (hands: 0 closed ... 1 open). From the NAO V5 model Aldebaran's
#: tools generated for ROS (ros-naoqi/nao_robot, nao_description/urdf/naoV50_generated_urdf/
#: nao.urdf, commit 67476469: each joint's ``<limit lower upper velocity effort>``), which agrees
#: with the H25 "Joints" robot page's ranges to 1e-4 rad. ALMotion clips a commanded angle to the
#: range, as the robot does.
LIMITS: dict[str, tuple[float, float, float, float]] = {
    "HeadYaw": (-2.08567, 2.08567, 8.26797, 1.547),
    "HeadPitch": (-0.671952, 0.514872, 7.19407, 1.532),
    "LShoulderPitch": (-2.08567, 2.08567, 8.26797, 1.329),
    "LShoulderRoll": (-0.314159, 1.32645, 7.19407, 1.7835),
    "LElbowYaw": (-2.08567, 2.08567, 8.26797, 1.547),
    "LElbowRoll": (-1.54462, -0.0349066, 7.19407, 1.532),
    "LWristYaw": (-1.82387, 1.82387, 24.6229, 0.4075),
    "LHand": (0, 1.0, 8.33, 0.292),
    "LHipYawPitch": (-1.14529, 0.740718, 4.16174, 3.348),
    "LHipRoll": (-0.379435, 0.79046, 4.16174, 3.348),
    "LHipPitch": (-1.53589, 0.48398, 6.40239, 3.023),
    "LKneePitch": (-0.0923279, 2.11255, 6.40239, 3.023),
    "LAnklePitch": (-1.18944, 0.922581, 6.40239, 3.023),
    "LAnkleRoll": (-0.397761, 0.768992, 4.16174, 3.348),
    "RHipYawPitch": (-1.14529, 0.740718, 4.16174, 3.348),
    "RHipRoll": (-0.79046, 0.379435, 4.16174, 3.348),
    "RHipPitch": (-1.53589, 0.48398, 6.40239, 3.0226),
    "RKneePitch": (-0.0923279, 2.11255, 6.40239, 3.0226),
    "RAnklePitch": (-1.1863, 0.932006, 6.40239, 3.0226),
    "RAnkleRoll": (-0.768992, 0.397761, 4.16174, 3.348),
    "RShoulderPitch": (-2.08567, 2.08567, 8.26797, 1.329),
    "RShoulderRoll": (-1.32645, 0.314159, 7.19407, 1.783),
    "RElbowYaw": (-2.08567, 2.08567, 8.26797, 1.547),
    "RElbowRoll": (0.0349066, 1.54462, 7.19407, 1.532),
    "RWristYaw": (-1.82387, 1.82387, 24.6229, 0.4075),
    "RHand": (0, 1.0, 8.33, 0.292),
}


def clip_angle(joint: str, angle: float) -> float:
    """``angle`` [rad] clipped to the joint's range (:data:`LIMITS`)."""
    lo, hi = LIMITS[joint][:2]
    return min(max(angle, lo), hi)
