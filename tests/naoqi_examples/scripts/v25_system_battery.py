# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Who am I, how full is my battery, say it with body language (NAOqi 2.5 style)."""
import argparse
import sys

import qi


def main(session):
    system = session.service("ALSystem")
    battery = session.service("ALBattery")
    memory = session.service("ALMemory")
    speech = session.service("ALAnimatedSpeech")
    tts = session.service("ALTextToSpeech")
    print("robot", system.robotName(), "naoqi", system.systemVersion())
    charge = battery.getBatteryCharge()
    print("battery %d %%" % charge)
    print("battery key %.2f" % memory.getData("Device/SubDeviceList/Battery/Charge/Sensor/Value"))
    configuration = {"bodyLanguageMode": "contextual"}
    speech.say("^start(animations/Stand/Gestures/Hey_1) Hello, I am " + system.robotName()
               + " \\pau=300\\ my battery is at %d percent" % charge, configuration)
    speech.setBodyLanguageModeFromStr("disabled")
    print("body language", speech.getBodyLanguageMode(), speech.getBodyLanguageModeToStr())
    try:
        session.service("ALSegmentation3D")
    except RuntimeError as e:
        print("no ALSegmentation3D:", "ALSegmentation3D" in str(e))
    print("OK system")


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--ip", type=str, default="127.0.0.1")
    parser.add_argument("--port", type=int, default=9559)
    args = parser.parse_args()
    app = qi.Application(["SystemBattery", "--qi-url=tcp://" + args.ip + ":" + str(args.port)])
    try:
        app.start()
    except RuntimeError:
        print("Can't connect to Naoqi at ip \"" + args.ip + "\" on port " + str(args.port))
        sys.exit(1)
    main(app.session)
