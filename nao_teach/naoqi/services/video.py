"""ALVideoDevice: the cameras' images in NAOqi's layout.

Codes from the 2.x ALVideoDevice API page and the "Video camera" robot page
(doc.aldebaran.com/2-8/naoqi/vision/alvideodevice-api.html, family/robots/video_robot.html):
cameras 0 (top) and 1 (bottom); resolutions 8 kQQQQVGA 40x30, 7 kQQQVGA 80x60, 0 kQQVGA
160x120, 1 kQVGA 320x240, 2 kVGA 640x480, 3 k4VGA 1280x960 (4 k16VGA 2560x1920 on a NAO6
only); colour spaces 0-8 one channel each (Y, U, V, R, G, B, H, S, Y of HSY), 9 YUV422
(two bytes a pixel), 10 YUV, 11 RGB, 12 HSY, 13 BGR; a name may be subscribed at most six
times ("_N" is appended to the handle).
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from nao_teach import hardware as hw

from .backend import SimBackend
from .base import Service
from .camera_params import CameraParameters
from .errors import NAOqiError, parse_args

__all__ = ["ALVideoDevice", "RESOLUTIONS", "COLORSPACES"]

#: ALVideoDevice resolution codes -> (width, height)
RESOLUTIONS = {
    8: (40, 30),
    7: (80, 60),
    0: (160, 120),
    1: (320, 240),
    2: (640, 480),
    3: (1280, 960),
}
#: k16VGA, NAO6 only
RESOLUTION_NAO6 = {4: (2560, 1920)}
#: colour space code -> layers
COLORSPACES = {**dict.fromkeys(range(9), 1), 9: 2, 10: 3, 11: 3, 12: 3, 13: 3}
#: at most this many subscriptions of one name (the API page)
MAX_SUBSCRIPTIONS_PER_NAME = 6


def colour_space(rgb: np.ndarray, cs: int) -> np.ndarray:
    """An (H, W, 3) uint8 RGB image in the colour space ``cs`` (H, W, layers) uint8."""
    f = rgb.astype(np.float64)
    y = f @ np.array([0.299, 0.587, 0.114])
    u = (f @ np.array([-0.169, -0.331, 0.5])) + 128.0
    v = (f @ np.array([0.5, -0.419, -0.081])) + 128.0
    mx, mn = f.max(axis=2), f.min(axis=2)
    s_ = np.where(mx > 0, (mx - mn) / np.maximum(mx, 1e-9) * 255.0, 0.0)
    hue = _hue(f, mx, mn)
    planes = {0: y, 1: u, 2: v, 3: f[..., 0], 4: f[..., 1], 5: f[..., 2], 6: hue, 7: s_, 8: y}
    if cs in planes:
        out = planes[cs][..., None]
    elif cs == 9:  # YUV422: Y U Y V ... two bytes a pixel
        uv = np.where((np.arange(rgb.shape[1]) % 2 == 0)[None, :], u, v)
        out = np.stack([y, uv], axis=2)
    elif cs == 10:
        out = np.stack([y, u, v], axis=2)
    elif cs == 12:
        out = np.stack([hue, s_, y], axis=2)
    elif cs == 13:
        out = f[..., ::-1]
    else:
        out = f
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def _hue(f: np.ndarray, mx: np.ndarray, mn: np.ndarray) -> np.ndarray:
    r, g, b = f[..., 0], f[..., 1], f[..., 2]
    d = np.where(mx > mn, mx - mn, 1.0)
    h = np.where(
        mx == r, (g - b) / d % 6.0, np.where(mx == g, (b - r) / d + 2.0, (r - g) / d + 4.0)
    )
    return np.where(mx > mn, h / 6.0 * 255.0, 0.0)


class ALVideoDevice(CameraParameters, Service):
    """ALVideoDevice: cameras 0 (top) and 1 (bottom), NAOqi's resolutions and colour spaces.

    The 2-D renderer draws every camera level from its height: the bottom camera, which on a
    NAO looks 39.7° down at the floor, is drawn level from 0.46 m (the nearest honest thing).
    """

    NAME = "ALVideoDevice"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        #: handle -> [cameraIndex, resolution, colorSpace, fps]
        self._handles: dict[str, list[int]] = {}
        self._n = 0
        self._lock = threading.Lock()
        self._active = 0  # the old setActiveCamera(cameraIndex): top camera at first

    def subscribeCamera(self, *args: Any) -> str:  # noqa: N802
        """``subscribeCamera(name, cameraIndex, resolution, colorSpace, fps) -> handle``."""
        call = self._call("subscribeCamera")
        name, cam, res, cs, fps = parse_args(
            call,
            args,
            [
                ("name", "str"),
                ("cameraIndex", "int"),
                ("resolution", "int"),
                ("colorSpace", "int"),
                ("fps", "int"),
            ],
        )
        return self._subscribe(call, name, cam, res, cs, fps)

    def subscribe(self, *args: Any) -> str:
        """The old ``subscribe(name, resolution, colorSpace, fps) -> handle`` (the active
        camera: top unless ``setActiveCamera(1)``)."""
        call = self._call("subscribe")
        name, res, cs, fps = parse_args(
            call,
            args,
            [("name", "str"), ("resolution", "int"), ("colorSpace", "int"), ("fps", "int")],
        )
        return self._subscribe(call, name, self._active, res, cs, fps)

    def _check(self, call: str, cam: int, res: int, cs: int, fps: int) -> None:
        if cam not in (0, 1):
            raise NAOqiError(f"{call}: camera {cam}: NAO has cameras 0 (top) and 1 (bottom)")
        resolutions = self._resolutions()
        if res not in resolutions:
            raise NAOqiError(f"{call}: resolution {res} not in {sorted(resolutions)}")
        if cs not in COLORSPACES:
            raise NAOqiError(f"{call}: colorSpace {cs} not in 0..13")
        if not 1 <= fps <= 30:
            raise NAOqiError(f"{call}: fps {fps} outside [1, 30]")

    def _subscribe(self, call: str, name: str, cam: int, res: int, cs: int, fps: int) -> str:
        self._check(call, cam, res, cs, fps)
        with self._lock:
            taken = {h for h in self._handles if h == name or h.startswith(f"{name}_")}
            if len(taken) >= MAX_SUBSCRIPTIONS_PER_NAME:
                raise NAOqiError(
                    f"{call}: {name!r} is subscribed {len(taken)} times already (at most "
                    f"{MAX_SUBSCRIPTIONS_PER_NAME}); unsubscribe a handle first"
                )
            handle = name
            k = 0
            while handle in self._handles:
                k += 1
                handle = f"{name}_{k}"
            self._handles[handle] = [cam, res, cs, fps]
        return handle

    def _resolutions(self) -> dict[int, tuple[int, int]]:
        extra = RESOLUTION_NAO6 if self._b.profile.name == "nao6" else {}
        return {**RESOLUTIONS, **extra}

    def _get(self, call: str, handle: str) -> tuple[int, int, int]:
        """``(cameraIndex, resolution, colorSpace)`` of a subscribed handle."""
        return tuple(self._setting(call, handle)[:3])  # type: ignore[return-value]

    def _setting(self, call: str, handle: str) -> list[int]:
        with self._lock:
            if handle not in self._handles:
                raise NAOqiError(f"{call}: unknown handle {handle!r} (subscribeCamera first)")
            return self._handles[handle]

    def _change(self, method: str, args: tuple, what: str, slot: int) -> bool:
        """``setX(handle, value)``: check ``value`` as subscribeCamera does, store it."""
        call = self._call(method)
        handle, value = parse_args(call, args, [("handle", "str"), (what, "int")])
        setting = self._setting(call, handle)
        new = list(setting)
        new[slot] = value
        self._check(call, *new)
        with self._lock:
            setting[slot] = value
        return True

    def _read(self, method: str, args: tuple, slot: int) -> int:
        call = self._call(method)
        (handle,) = parse_args(call, args, [("handle", "str")])
        return int(self._setting(call, handle)[slot])

    def setResolution(self, *args: Any) -> bool:  # noqa: N802
        """``setResolution(handle, resolution)``: the next images have the new size."""
        return self._change("setResolution", args, "resolution", 1)

    def getResolution(self, *args: Any) -> int:  # noqa: N802
        """``getResolution(handle)``: the handle's resolution code."""
        return self._read("getResolution", args, 1)

    def setColorSpace(self, *args: Any) -> bool:  # noqa: N802
        """``setColorSpace(handle, colorSpace)``."""
        return self._change("setColorSpace", args, "colorSpace", 2)

    def getColorSpace(self, *args: Any) -> int:  # noqa: N802
        """``getColorSpace(handle)``."""
        return self._read("getColorSpace", args, 2)

    def setFrameRate(self, *args: Any) -> bool:  # noqa: N802
        """``setFrameRate(handle, fps)``: kept (the simulator renders an image on each call)."""
        return self._change("setFrameRate", args, "fps", 3)

    def getFrameRate(self, *args: Any) -> int:  # noqa: N802
        """``getFrameRate(handle)``."""
        return self._read("getFrameRate", args, 3)

    def setActiveCamera(self, *args: Any) -> bool:  # noqa: N802
        """``setActiveCamera(handle, cameraIndex)`` (2.x): the handle's camera, 0 or 1; or the
        older ``setActiveCamera(cameraIndex)``: the camera of :meth:`getActiveCamera` and of
        the next ``subscribe(name, resolution, colorSpace, fps)``."""
        if len(args) == 1:
            call = self._call("setActiveCamera")
            (cam,) = parse_args(call, args, [("cameraIndex", "int")])
            self._check(call, cam, 0, 11, 5)
            self._active = cam
            return True
        return self._change("setActiveCamera", args, "cameraIndex", 0)

    def getHorizontalFOV(self, *args: Any) -> float:  # noqa: N802
        """``getHorizontalFOV(cameraIndex)`` [rad] (60.9 degrees, both cameras)."""
        call = self._call("getHorizontalFOV")
        (cam,) = parse_args(call, args, [("cameraIndex", "int")])
        self._check(call, cam, 0, 11, 5)
        return float(hw.CAMERA_HFOV)

    def getVerticalFOV(self, *args: Any) -> float:  # noqa: N802
        """``getVerticalFOV(cameraIndex)`` [rad] (47.6 degrees, both cameras)."""
        call = self._call("getVerticalFOV")
        (cam,) = parse_args(call, args, [("cameraIndex", "int")])
        self._check(call, cam, 0, 11, 5)
        return float(hw.CAMERA_VFOV)

    def getImageRemote(self, *args: Any) -> list:  # noqa: N802
        """``getImageRemote(handle)`` -> NAOqi's 12-element image list (bytes at index 6).

        ``[width, height, layers, colorSpace, ts_s, ts_us, data, cameraId, left, top, right,
        bottom]``; ``left..bottom`` are the field-of-view angles [rad].
        """
        call = self._call("getImageRemote")
        (handle,) = parse_args(call, args, [("handle", "str")])
        cam, res, cs = self._get(call, handle)
        w, h = self._resolutions()[res]
        img = colour_space(self._b.image(w, h, camera=cam), cs)
        t = self._b.time
        hfov = hw.CAMERA_HFOV / 2
        vfov = hw.CAMERA_VFOV / 2
        return [
            int(w),
            int(h),
            int(img.shape[2]),
            int(cs),
            int(t),
            int(round((t % 1.0) * 1e6)),
            np.ascontiguousarray(img).tobytes(),
            int(cam),
            hfov,
            vfov,
            -hfov,
            -vfov,
        ]

    def getActiveCamera(self, *args: Any) -> int:  # noqa: N802
        """``getActiveCamera()`` (1.14: the camera ``setActiveCamera(i)`` chose, 0 at first)
        or ``getActiveCamera(handle)`` (2.x: the handle's camera)."""
        call = self._call("getActiveCamera")
        got = parse_args(call, args, [], [("handle", "str")])
        return int(self._setting(call, got[0])[0]) if got else self._active

    def getCameraModel(self, *args: Any) -> int:  # noqa: N802
        """``getCameraModel(cameraIndex)``: 2 = MT9M114 (NAO V4/V5), 3 = OV5640 (NAO6)."""
        parse_args(self._call("getCameraModel"), args, [("cameraIndex", "int")])
        return 3 if self._b.profile.name == "nao6" else 2

    def getImageLocal(self, *args: Any) -> list:  # noqa: N802
        return self.getImageRemote(*args)

    def releaseImage(self, *args: Any) -> bool:  # noqa: N802
        call = self._call("releaseImage")
        (handle,) = parse_args(call, args, [("handle", "str")])
        self._get(call, handle)
        return True

    def unsubscribe(self, *args: Any) -> bool:
        call = self._call("unsubscribe")
        (handle,) = parse_args(call, args, [("handle", "str")])
        self._get(call, handle)
        with self._lock:
            del self._handles[handle]
        return True
