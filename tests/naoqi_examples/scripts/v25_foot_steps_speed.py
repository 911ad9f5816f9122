# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Example: Use setFootStepsWithSpeed and setFootSteps Methods (the 2.5
almotion_setFootStepsWithSpeed.py and almotion_setFootSteps.py examples)."""
import argparse

import almath
import qi


def main(session):
    motion_service  = session.service("ALMotion")
    posture_service = session.service("ALRobotPosture")

    # Wake up robot
    motion_service.wakeUp()

    # Send robot to Stand Init
    posture_service.goToPosture("StandInit", 0.5)

    start = motion_service.getRobotPosition(False)

    # A small step forwards and anti-clockwise with the left foot
    legName = ["LLeg", "RLeg"]
    X       = 0.04
    Y       = 0.1
    Theta   = 0.0
    footSteps = [[X, Y, Theta], [X, -Y, Theta]]
    fractionMaxSpeed = [1.0, 1.0]
    clearExisting = False
    motion_service.setFootStepsWithSpeed(legName, footSteps, fractionMaxSpeed, clearExisting)
    motion_service.waitUntilMoveIsFinished()
    after = motion_service.getRobotPosition(False)
    move = almath.pose2DInverse(almath.Pose2D(start)) * almath.Pose2D(after)
    print("moved %.3f" % move.x)

    # setFootSteps: a step to the left with the left foot, then the right one joins it
    legName  = ["LLeg", "RLeg"]
    footSteps = [[0.0, 0.14, 0.0], [0.0, -0.1, 0.0]]
    timeList = [0.6, 1.2]
    motion_service.setFootSteps(legName, footSteps, timeList, clearExisting)
    motion_service.waitUntilMoveIsFinished()
    side = motion_service.getRobotPosition(False)
    move = almath.pose2DInverse(almath.Pose2D(after)) * almath.Pose2D(side)
    print("sidestep %.3f" % move.y)

    try:
        motion_service.setFootSteps(["LLeg"], [[0.0, 0.1, 0.0]], [0.6, 1.2], False)
    except RuntimeError as e:
        print("refused", "one time per foot step" in str(e))
    print("OK footsteps")


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--ip", type=str, default="127.0.0.1")
    parser.add_argument("--port", type=int, default=9559)
    args = parser.parse_args()
    session = qi.Session()
    session.connect("tcp://" + args.ip + ":" + str(args.port))
    main(session)
