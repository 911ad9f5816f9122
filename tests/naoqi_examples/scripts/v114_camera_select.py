# ruff: noqa  (written as the NAOqi documentation writes it, not in this project's style)
#! /usr/bin/env python
# -*- encoding: UTF-8 -*-
"""Bottom camera the 1.x way, automatic exposure off, clean subscriptions (ALProxy style)."""
import sys

from naoqi import ALProxy
import vision_definitions


def main(IP, PORT):
    camProxy = ALProxy("ALVideoDevice", IP, PORT)
    # disconnect any previously connected client of that name (NAO accepts a few of them)
    camProxy.unsubscribeAllInstances("eyes")
    resolution = vision_definitions.kQVGA
    colorSpace = vision_definitions.kRGBColorSpace
    videoClient = camProxy.subscribe("eyes", resolution, colorSpace, 5)
    image = camProxy.getImageRemote(videoClient)
    print("top", image[7], image[0], image[1])

    kCameraSelectID = 18
    camProxy.setParam(kCameraSelectID, 1)  # bottom camera
    image = camProxy.getImageRemote(videoClient)
    print("after select", image[7], "param", camProxy.getParam(vision_definitions.kCameraSelectID))

    print("auto exposure", camProxy.getCameraParameter(videoClient, vision_definitions.kCameraAutoExpositionID))
    camProxy.setCameraParameter(videoClient, vision_definitions.kCameraAutoExpositionID, 0)
    camProxy.setCameraParameter(videoClient, vision_definitions.kCameraExposureID, 200)
    print("manual exposure", camProxy.getCameraParameter(videoClient, vision_definitions.kCameraAutoExpositionID),
          camProxy.getCameraParameter(videoClient, vision_definitions.kCameraExposureID))
    camProxy.setCameraParameter(videoClient, vision_definitions.kCameraResolutionID, vision_definitions.kVGA)
    image = camProxy.getImageRemote(videoClient)
    print("resolution", image[0], image[1], camProxy.getResolution(videoClient))
    camProxy.setCameraParametersToDefault(videoClient)
    print("default", camProxy.getCameraParameter(videoClient, vision_definitions.kCameraAutoExpositionID))
    try:
        camProxy.getCameraParameter(videoClient, 99)
    except RuntimeError as e:
        print("refused", "99" in str(e))
    second = camProxy.subscribe("eyes", resolution, colorSpace, 5)
    print("subscribers", camProxy.getSubscribers())
    camProxy.unsubscribeAllInstances("eyes")
    print("after cleanup", camProxy.getSubscribers())
    camProxy.setParam(kCameraSelectID, 0)
    print("OK camera select")


if __name__ == "__main__":
    IP = "127.0.0.1"
    PORT = 9559
    if len(sys.argv) > 1:
        IP = sys.argv[1]
    if len(sys.argv) > 2:
        PORT = int(sys.argv[2])
    main(IP, PORT)
