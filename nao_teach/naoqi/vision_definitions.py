"""The NAOqi SDK's ``vision_definitions`` module for Python 3: ALVideoDevice's codes.

``import vision_definitions`` (``vision_definitions.kQVGA``, ``kRGBColorSpace``) finds this
module where nao_teach's shim is asked for (:mod:`nao_teach.naoqi.compat`). The codes are the
ALVideoDevice API page's, the ones :mod:`nao_teach.naoqi.services.video` serves (k16VGA on a
NAO6 only).
"""

from __future__ import annotations

__all__ = [
    "kQQQQVGA",
    "kQQQVGA",
    "kQQVGA",
    "kQVGA",
    "kVGA",
    "k4VGA",
    "k16VGA",
    "kYuvColorSpace",
    "kyUvColorSpace",
    "kyuVColorSpace",
    "kRgbColorSpace",
    "krGbColorSpace",
    "krgBColorSpace",
    "kHsyColorSpace",
    "khSyColorSpace",
    "khsYColorSpace",
    "kYUV422ColorSpace",
    "kYUVColorSpace",
    "kRGBColorSpace",
    "kHSYColorSpace",
    "kBGRColorSpace",
    "kTopCamera",
    "kBottomCamera",
    "kCameraBrightnessID",
    "kCameraContrastID",
    "kCameraSaturationID",
    "kCameraHueID",
    "kCameraGainID",
    "kCameraHFlipID",
    "kCameraVFlipID",
    "kCameraAutoExpositionID",
    "kCameraAutoWhiteBalanceID",
    "kCameraAutoGainID",
    "kCameraResolutionID",
    "kCameraFrameRateID",
    "kCameraExposureID",
    "kCameraSelectID",
    "kCameraSetDefaultParamsID",
    "kCameraAecAlgorithmID",
    "kCameraSharpnessID",
    "kCameraWhiteBalanceID",
]

# resolutions: 40x30, 80x60, 160x120, 320x240, 640x480, 1280x960, 2560x1920
kQQQQVGA, kQQQVGA, kQQVGA, kQVGA, kVGA, k4VGA, k16VGA = 8, 7, 0, 1, 2, 3, 4
# colour spaces: one channel (0-8), YUV422 (9, two bytes a pixel), three channels (10-13)
kYuvColorSpace, kyUvColorSpace, kyuVColorSpace = 0, 1, 2
kRgbColorSpace, krGbColorSpace, krgBColorSpace = 3, 4, 5
kHsyColorSpace, khSyColorSpace, khsYColorSpace = 6, 7, 8
kYUV422ColorSpace, kYUVColorSpace = 9, 10
kRGBColorSpace, kHSYColorSpace, kBGRColorSpace = 11, 12, 13
# cameras
kTopCamera, kBottomCamera = 0, 1
# camera parameters (the ALVideoDevice "Camera parameters" table; served by
# nao_teach.naoqi.services.camera_params)
kCameraBrightnessID, kCameraContrastID, kCameraSaturationID, kCameraHueID = 0, 1, 2, 3
kCameraGainID, kCameraHFlipID, kCameraVFlipID = 6, 7, 8
kCameraAutoExpositionID, kCameraAutoWhiteBalanceID, kCameraAutoGainID = 11, 12, 13
kCameraResolutionID, kCameraFrameRateID, kCameraExposureID = 14, 15, 17
kCameraSelectID, kCameraSetDefaultParamsID, kCameraAecAlgorithmID = 18, 19, 22
kCameraSharpnessID, kCameraWhiteBalanceID = 24, 33
