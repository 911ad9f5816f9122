# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Eyes and chest as feedback: the ALLeds API page's calls (NAOqi 2.8), ALProxy style."""
import sys
import time

from naoqi import ALProxy


def main(robotIP, PORT=9559):
    leds = ALProxy("ALLeds", robotIP, PORT)
    tts = ALProxy("ALTextToSpeech", robotIP, PORT)
    memory = ALProxy("ALMemory", robotIP, PORT)

    tts.say("Watch my eyes!")
    # Red, 0.5 second fade (r, g, b in [0, 1])
    leds.fadeRGB("FaceLeds", 1.0, 0.0, 0.0, 0.5)
    print("eyes red %.2f green %.2f" % (
        leds.getIntensity("Face/Led/Red/Left/0Deg/Actuator/Value"),
        leds.getIntensity("Face/Led/Green/Right/90Deg/Actuator/Value")))
    # a colour as 0x00RRGGBB and as a name
    leds.fadeRGB("ChestLeds", 0x0000FF, 0.2)
    leds.fadeRGB("LeftFootLeds", "green", 0.2)
    print("chest blue %.2f" % memory.getData("Device/SubDeviceList/ChestBoard/Led/Blue/Actuator/Value"))
    print("foot green %.2f" % leds.getIntensity("LFoot/Led/Green/Actuator/Value"))
    # intensities and on/off of groups
    leds.setIntensity("LeftEarLeds", 0.25)
    print("left ear", leds.getIntensity("LeftEarLeds"))
    leds.off("FaceLeds")
    print("face off", max(leds.getIntensity("FaceLeds")))
    leds.on("FaceLeds")
    # a group of one's own
    leds.createGroup("MyGroup", ["Face/Led/Red/Left/0Deg/Actuator/Value",
                                 "Face/Led/Red/Right/0Deg/Actuator/Value"])
    leds.fade("MyGroup", 0.5, 0.3)
    print("my group", leds.getIntensity("MyGroup"))
    # post: the fade runs while the script goes on
    t0 = time.time()
    task = leds.post.fadeRGB("FaceLeds", 0x00FF00, 1.0)
    leds.wait(task, 0)
    print("posted fade done green %.2f" % leds.getIntensity("Face/Led/Green/Left/0Deg/Actuator/Value"))
    leds.earLedsSetAngle(180, 0.2, True)
    print("ears lit", sum(leds.getIntensity("RightEarLeds")))
    leds.rasta(0.6)
    print("groups", "FaceLeds" in leds.listGroups(), "AllLeds" in leds.listGroups(),
          len(leds.listGroup("FaceLeds")))
    try:
        leds.fadeRGB("NoSuchLeds", "red", 0.1)
    except RuntimeError as e:
        print("refused", "NoSuchLeds" in str(e))
    leds.reset("AllLeds")
    print("OK leds")


if __name__ == "__main__":
    robotIp = "127.0.0.1"
    port = 9559
    if len(sys.argv) <= 1:
        print("Usage python alleds.py robotIP (optional default: 127.0.0.1) [PORT]")
    else:
        robotIp = sys.argv[1]
    if len(sys.argv) > 2:
        port = int(sys.argv[2])
    main(robotIp, port)
