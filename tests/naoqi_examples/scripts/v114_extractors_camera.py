# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Extractor periods, the bottom camera and a Choregraphe timeline (NAOqi 1.14, ALProxy)."""
import sys
import time

from naoqi import ALProxy


def main(IP, PORT=9559):
    landMarkProxy = ALProxy("ALLandMarkDetection", IP, PORT)
    sonarProxy = ALProxy("ALSonar", IP, PORT)
    memoryProxy = ALProxy("ALMemory", IP, PORT)
    camProxy = ALProxy("ALVideoDevice", IP, PORT)
    motionProxy = ALProxy("ALMotion", IP, PORT)

    # Subscribe to the ALLandMarkDetection extractor
    period = 500
    landMarkProxy.subscribe("Test_LandMark", period, 0.0)
    sonarProxy.subscribe("Test_Sonar")
    print("landmark period", landMarkProxy.getCurrentPeriod(), "mine", landMarkProxy.getMyPeriod("Test_LandMark"),
          "precision", landMarkProxy.getCurrentPrecision())
    landMarkProxy.updatePeriod("Test_LandMark", 250)
    print("updated", landMarkProxy.getSubscribersInfo())
    print("outputs", landMarkProxy.getOutputNames(), len(sonarProxy.getOutputNames()))
    print("sonar events", memoryProxy.getExtractorEvent("ALSonar"))
    landMarkProxy.unsubscribe("Test_LandMark")
    sonarProxy.unsubscribe("Test_Sonar")
    print("after", landMarkProxy.getSubscribersInfo())

    # the bottom camera, chosen the old way
    camProxy.setActiveCamera(1)
    videoClient = camProxy.subscribe("python_client", 1, 11, 5)
    image = camProxy.getImageRemote(videoClient)
    camProxy.unsubscribe(videoClient)
    print("camera", image[7], "active", camProxy.getActiveCamera(), "size", image[0], image[1])
    print("fov %.1f %.1f" % (camProxy.getHorizontalFOV(1) * 180 / 3.14159265, camProxy.getVerticalFOV(1) * 180 / 3.14159265))
    camProxy.setActiveCamera(0)

    # a timeline as Choregraphe exports it
    names = list()
    times = list()
    keys = list()
    names.append("HeadPitch")
    times.append([0.8, 1.56])
    keys.append([[-0.17, [3, -0.266667, 0], [3, 0.253333, 0]], [0.25, [3, -0.253333, 0], [3, 0, 0]]])
    names.append("HeadYaw")
    times.append([0.8, 1.56])
    keys.append([[0.0, [3, -0.266667, 0], [3, 0.253333, 0]], [-0.4, [3, -0.253333, 0], [3, 0, 0]]])
    motionProxy.angleInterpolationBezier(names, times, keys)
    print("head", ["%.2f" % a for a in motionProxy.getAngles(["HeadPitch", "HeadYaw"], True)])

    # the 1.14 face detection example: no face in a world of walls and marks
    faceProxy = ALProxy("ALFaceDetection", IP, PORT)
    faceProxy.subscribe("Test_Face", period, 0.0)
    memValue = "FaceDetected"
    for i in range(0, 3):
        time.sleep(0.5)
        val = memoryProxy.getData(memValue)
        if (val and isinstance(val, list) and len(val) >= 2):
            print("face seen")
        else:
            print("No face detected")
    faceProxy.unsubscribe("Test_Face")

    memoryProxy.raiseMicroEvent("MyMicroEvent", 42)
    print("micro", memoryProxy.getMicroEventList(), memoryProxy.getData("MyMicroEvent"))
    print("OK extractors")


if __name__ == "__main__":
    IP = "127.0.0.1"
    PORT = 9559
    if len(sys.argv) > 1:
        IP = sys.argv[1]
    if len(sys.argv) > 2:
        PORT = int(sys.argv[2])
    main(IP, PORT)
