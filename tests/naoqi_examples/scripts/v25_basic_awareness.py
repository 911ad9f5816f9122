# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- coding: utf-8 -*-
"""BasicAwareness on and off, ALProxy style (users' scripts; the 2.5 ALBasicAwareness API)."""
import argparse
import sys

from naoqi import ALProxy


def on(args, bap):
    bap.startAwareness()
    bap.setEngagementMode("Unengaged")
    bap.setStimulusDetectionEnabled("Sound", True)
    bap.setStimulusDetectionEnabled("Movement", True)
    bap.setStimulusDetectionEnabled("People", True)
    bap.setStimulusDetectionEnabled("Touch", False)
    bap.setTrackingMode("Head")
    show(args, bap)


def off(args, bap):
    bap.stopAwareness()
    show(args, bap)


def show(args, bap):
    print("Running:" + str(bap.isAwarenessRunning()))
    print("Engagement Mode:" + str(bap.getEngagementMode()))
    print("Sound Stimulus:" + str(bap.isStimulusDetectionEnabled("Sound")))
    print("Touch Stimulus:" + str(bap.isStimulusDetectionEnabled("Touch")))
    print("TrackingMode:" + str(bap.getTrackingMode()))


parser = argparse.ArgumentParser()
parser.add_argument("--ip", type=str, default="127.0.0.1")
parser.add_argument("--port", type=int, default=9559)
args = parser.parse_args()
try:
    bap = ALProxy("ALBasicAwareness", args.ip, args.port)
except RuntimeError as e:
    print("no ALBasicAwareness:", "ALBasicAwareness" in str(e))
    sys.exit(0)
print("version", bap.version())
life = ALProxy("ALAutonomousLife", args.ip, args.port)
if life.getState() == "disabled":  # BasicAwareness runs under Autonomous Life
    life.setState("solitary")
# 2.4 replaced startAwareness by setEnabled: probe which one the robot has
print("has setEnabled", hasattr(bap, "setEnabled"), "has fooBar", hasattr(bap, "fooBar"))
on(args, bap)
bap.setEnabled(True)
bap.pauseAwareness()
print("paused", bap.isAwarenessPaused(), "running", bap.isRunning())
bap.resumeAwareness()
bap.setEngagementMode("FullyEngaged")
bap.setTrackingMode("BodyRotation")
show(args, bap)
life.setState("disabled")
print("life disabled, enabled:", bap.isEnabled())
life.setState("solitary")
print("life solitary, enabled:", bap.isEnabled())
life.setAutonomousAbilityEnabled("BasicAwareness", False)
life.setAutonomousAbilityEnabled("AutonomousBlinking", False)
print("ability off, enabled:", bap.isEnabled(), life.getAutonomousAbilityEnabled("BasicAwareness"),
      life.getAutonomousAbilityEnabled("SpeakingMovement"))
life.setAutonomousAbilityEnabled("All", True)
print("abilities on, enabled:", bap.isEnabled())
try:
    bap.setTrackingMode("Legs")
except RuntimeError as e:
    print("refused", "Legs" in str(e))
off(args, bap)
print("OK awareness")
