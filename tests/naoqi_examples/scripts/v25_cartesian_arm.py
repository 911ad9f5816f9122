# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Example: Use transformInterpolations / positionInterpolations with an arm (the 2.5
almotion_cartesianArm1.py and almotion_cartesianArm2.py examples)."""
import argparse
import motion
import almath
import qi


def main(session):
    # Get the services ALMotion & ALRobotPosture.
    motion_service  = session.service("ALMotion")
    posture_service = session.service("ALRobotPosture")

    # Wake up robot
    motion_service.wakeUp()

    # Send robot to Stand Init
    posture_service.goToPosture("StandInit", 0.5)

    effector   = "LArm"
    frame      = motion.FRAME_TORSO
    axisMask   = almath.AXIS_MASK_VEL # just control position
    useSensorValues = False

    path = []
    currentTf = motion_service.getTransform(effector, frame, useSensorValues)
    targetTf  = almath.Transform(currentTf)
    targetTf.r1_c4 += 0.03 # x
    targetTf.r2_c4 += 0.03 # y

    path.append(list(targetTf.toVector()))
    path.append(currentTf)
    print("hand x %.4f -> %.4f" % (currentTf[3], path[0][3]))

    # Go to the target and back again
    times      = [2.0, 4.0] # seconds
    motion_service.transformInterpolations(effector, frame, path, axisMask, times)

    # the same with positions (cartesianArm2): both arms
    effectors = ["LArm", "RArm"]
    paths = []
    for eff in effectors:
        currentPos = motion_service.getPosition(eff, frame, useSensorValues)
        targetPos = almath.Position6D(currentPos)
        targetPos.z += 0.05
        paths.append([list(targetPos.toVector()), currentPos])
        print("%s at %.4f %.4f %.4f" % (eff, currentPos[0], currentPos[1], currentPos[2]))
    motion_service.positionInterpolations(effectors, frame, paths, [axisMask, axisMask],
                                          [[1.0, 2.0], [1.0, 2.0]])

    # the arm down along the body: the hand falls below the shoulder
    motion_service.setAngles("LShoulderPitch", 1.5708, 0.5)
    down = motion_service.getPosition("LArm", frame, useSensorValues)
    print("arm down z %.4f" % down[2])

    # Go to rest position
    motion_service.rest()
    print("OK cartesian")


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--ip", type=str, default="127.0.0.1")
    parser.add_argument("--port", type=int, default=9559)
    args = parser.parse_args()
    session = qi.Session()
    session.connect("tcp://" + args.ip + ":" + str(args.port))
    main(session)
