# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Reflexes off before a walk, stopped by a head touch (NAOqi 2.5 style, qi.Session)."""
import argparse
import time

import qi


def main(session):
    memory_service = session.service("ALMemory")
    motion_service = session.service("ALMotion")
    posture_service = session.service("ALRobotPosture")

    motion_service.wakeUp()
    posture_service.goToPosture("StandInit", 0.5)
    # reflexes: the 2.5 "Reflexes" pages
    motion_service.setFallManagerEnabled(True)
    motion_service.setExternalCollisionProtectionEnabled("Move", False)
    motion_service.setBreathEnabled("Body", False)
    motion_service.setIdlePostureEnabled("Body", False)
    motion_service.setSmartStiffnessEnabled(True)
    motion_service.setOrthogonalSecurityDistance(0.3)
    motion_service.setTangentialSecurityDistance(-0.02)
    print("fall manager", motion_service.getFallManagerEnabled())
    print("move protection", motion_service.getExternalCollisionProtectionEnabled("Move"),
          "arms", motion_service.getExternalCollisionProtectionEnabled("Arms"),
          "all", motion_service.getExternalCollisionProtectionEnabled("All"))
    print("breath", motion_service.getBreathEnabled("Body"),
          "idle", motion_service.getIdlePostureEnabled("Legs"))
    print("distances %.2f %.2f" % (motion_service.getOrthogonalSecurityDistance(),
                                   motion_service.getTangentialSecurityDistance()))
    print("cycle", motion_service.getMotionCycleTime(), "ms")

    # subscribe to any change on "FrontTactilTouched" touch sensor
    touched = []
    headFrontTouched = memory_service.subscriber("FrontTactilTouched")
    headFrontTouched.signal.connect(lambda value: touched.append(value))
    print("touch before", memory_service.getData("FrontTactilTouched"))

    motion_service.move(0.05, 0.0, 0.0)
    time.sleep(0.5)
    print("tasks while walking", len(motion_service.getTaskList()),
          "legs free", motion_service.areResourcesAvailable(["LLeg"]))
    memory_service.raiseEvent("FrontTactilTouched", 1.0)  # what a finger on the head does
    for _ in range(50):
        if touched:
            break
        time.sleep(0.05)
    if touched and touched[0] == 1.0:
        motion_service.stopMove()
    print("touched", touched[:1], "walking", motion_service.moveIsActive())
    motion_service.openHand("LHand")
    motion_service.closeHand("RHand")
    print("hands %.1f %.1f" % (
        memory_service.getData("Device/SubDeviceList/LHand/Position/Sensor/Value"),
        memory_service.getData("Device/SubDeviceList/RHand/Position/Sensor/Value")))
    motion_service.setAngles("HeadYaw", 0.3, 0.2)
    print("head yaw %.2f" % memory_service.getData("Device/SubDeviceList/HeadYaw/Position/Sensor/Value"))
    motion_service.killAll()
    print("OK reflexes", motion_service.getTaskList())


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--ip", type=str, default="127.0.0.1")
    parser.add_argument("--port", type=int, default=9559)
    args = parser.parse_args()
    session = qi.Session()
    session.connect("tcp://" + args.ip + ":" + str(args.port))
    main(session)
