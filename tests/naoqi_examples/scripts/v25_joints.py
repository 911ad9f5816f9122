# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Joints and stiffness (NAOqi 2.5 almotion_setStiffnesses, almotion_angleInterpolation,
almotion_getAngles, almotion_getSummary examples)."""
import argparse
import time

import almath
import qi


def main(session):
    motion_service = session.service("ALMotion")

    # Example showing how to set the stiffness to 1.0.
    motion_service.setStiffnesses("Body", 1.0)
    print("stiffness head", motion_service.getStiffnesses("Head"))

    # Example showing how to interpolate to maximum stiffness in 1 second
    motion_service.stiffnessInterpolation("Body", 1.0, 1.0)

    # Example showing multiple trajectories
    names      = ["HeadYaw", "HeadPitch"]
    angleLists = [30.0 * almath.TO_RAD, 15.0 * almath.TO_RAD]
    timeLists  = [1.0, 1.2]
    isAbsolute = True
    motion_service.angleInterpolation(names, angleLists, timeLists, isAbsolute)

    # Example that finds the difference between the command and sensed angles.
    useSensors = False
    commandAngles = motion_service.getAngles(names, useSensors)
    print("Command angles:", [round(a, 4) for a in commandAngles])
    useSensors = True
    sensorAngles = motion_service.getAngles(names, useSensors)
    errors = [commandAngles[i] - sensorAngles[i] for i in range(len(names))]
    print("Errors", [round(e, 4) for e in errors])

    # Example showing how to set angles, using a fraction of max speed
    motion_service.setAngles(["HeadYaw", "HeadPitch"], [0.2, -0.2], 0.2)
    time.sleep(1.0)
    print("head now", [round(a, 4) for a in motion_service.getAngles("Head", True)])

    # A command beyond a joint's range is clipped to it (the "Joints" page's table)
    motion_service.setAngles("HeadYaw", 150.0 * almath.TO_RAD, 0.2)
    time.sleep(1.0)
    print("head yaw clipped", round(motion_service.getAngles("HeadYaw", True)[0], 4))
    motion_service.setAngles("HeadYaw", 0.2, 0.2)

    # Example showing how to get the names of the body and a summary of the state
    print("body joints", len(motion_service.getBodyNames("Body")))
    print("summary lines", len(motion_service.getSummary().splitlines()) > 3)
    motion_service.setStiffnesses("Head", 0.0)
    print("OK joints", motion_service.getStiffnesses("HeadYaw"))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--ip", type=str, default="127.0.0.1",
                        help="Robot ip address")
    parser.add_argument("--port", type=int, default=9559,
                        help="Robot port number")
    args = parser.parse_args()
    session = qi.Session()
    session.connect("tcp://" + args.ip + ":" + str(args.port))
    main(session)
