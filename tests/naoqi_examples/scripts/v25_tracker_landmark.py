# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Walk up to a NAOmark with ALTracker in Move mode (NAOqi 2.5 ALTracker API, as users do)."""
import argparse
import time

import qi


def main(session, markId, markSize):
    motion = session.service("ALMotion")
    tracker = session.service("ALTracker")
    motion.wakeUp()

    tracker.unregisterAllTargets()
    tracker.registerTarget("LandMark", [markSize, [markId]])
    print("registered", tracker.getRegisteredTargets())
    # stop 0.4 m in front of the mark, within 5 cm and 0.1 rad
    distanceX, distanceY, angleWz = 0.4, 0.0, 0.0
    thresholdX, thresholdY, thresholdWz = 0.05, 0.05, 0.1
    tracker.setRelativePosition([-distanceX, distanceY, angleWz, thresholdX, thresholdY, thresholdWz])
    tracker.setMode("Move")
    tracker.setEffector("None")
    tracker.track("LandMark")
    print("active", tracker.isActive(), tracker.getActiveTarget(), tracker.getMode())
    time.sleep(0.5)
    print("new target", tracker.isNewTargetDetected(), "again", tracker.isNewTargetDetected())

    position = motion.getRobotPosition(True)
    moving = True
    while moving:
        time.sleep(2.0)
        position2 = motion.getRobotPosition(True)
        if abs(position[0] - position2[0]) < 0.01 and abs(position[1] - position2[1]) < 0.01:
            moving = False
        position = position2
    world = tracker.getTargetPosition(1)
    print("mark in world frame %.2f %.2f" % (world[0], world[1]))
    print("robot at %.2f %.2f" % (position[0], position[1]))
    tracker.stopTracker()
    tracker.unregisterAllTargets()
    print("OK tracker", tracker.isActive(), tracker.getRegisteredTargets())


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--ip", type=str, default="127.0.0.1")
    parser.add_argument("--port", type=int, default=9559)
    parser.add_argument("--mark", type=int, default=1)
    parser.add_argument("--size", type=float, default=0.12, help="printed mark size (m)")
    args = parser.parse_args()
    session = qi.Session()
    session.connect("tcp://" + args.ip + ":" + str(args.port))
    main(session, args.mark, args.size)
