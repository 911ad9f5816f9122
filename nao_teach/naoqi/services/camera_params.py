"""ALVideoDevice's camera parameters and subscriber bookkeeping (a mixin of the module).

Scripts switch cameras the 1.x way, ``setParam(kCameraSelectID, 1)`` (18, "CameraSelect"),
set ``kCameraAutoExpositionID`` (11) and the like, and clean up with
``unsubscribeAllInstances(name)`` before they subscribe. Sources: the ALVideoDevice API pages
(doc.aldebaran.com/1-14/naoqi/vision/alvideodevice-api.html: ``setParam``/``getParam``,
``setCameraParameter``/``getCameraParameter``, ``unsubscribeAllInstances``, ``getSubscribers``;
2-8 the same and ``setParameter(cameraIndex, ...)``) and their "Camera parameters" table, whose
IDs :data:`PARAMETERS` lists (the same numbers as the SDK's ``vision_definitions``).

The simulated camera renders the same image whatever the exposure or gain: values are kept and
read back. Resolution (14), frame rate (15) and camera select (18) act as their calls do.
Reading a parameter never set answers its default where the simulator knows it (automatic
exposure, white balance and gain on; no flip) and raises otherwise, naming it: a made-up
brightness would be a silent difference from the robot.
"""

from __future__ import annotations

from typing import Any

from .errors import NAOqiError, parse_args

__all__ = ["CameraParameters", "PARAMETERS"]

#: camera parameter IDs (the "Camera parameters" table)
PARAMETERS = {
    0: "Brightness",
    1: "Contrast",
    2: "Saturation",
    3: "Hue",
    6: "Gain",
    7: "HFlip",
    8: "VFlip",
    11: "AutoExposition",
    12: "AutoWhiteBalance",
    13: "AutoGain",
    14: "Resolution",
    15: "FrameRate",
    17: "Exposure",
    18: "CameraSelect",
    19: "SetDefaultParams",
    22: "AecAlgorithm",
    24: "Sharpness",
    33: "WhiteBalance",
}
_DEFAULTS = {7: 0, 8: 0, 11: 1, 12: 1, 13: 1}
_RESOLUTION, _FRAME_RATE, _SELECT, _SET_DEFAULTS = 14, 15, 18, 19


class CameraParameters:
    """A mixin of :class:`~nao_teach.naoqi.services.video.ALVideoDevice` (its ``_handles``,
    ``_lock``, ``_active``, ``_setting``, ``_check``, ``_call``)."""

    def _camera_params(self) -> dict[int, dict[int, int]]:
        """camera index -> {parameter id: value} set so far."""
        params = getattr(self, "_params_by_camera", None)
        if params is None:
            params = self._params_by_camera = {0: {}, 1: {}}
        return params

    def _param_id(self, call: str, pid: int) -> int:
        if pid not in PARAMETERS:
            known = ", ".join(f"{k} {v}" for k, v in PARAMETERS.items())
            raise NAOqiError(f"{call}: unknown camera parameter {pid} (known: {known})")
        return pid

    def _set_param(self, call: str, cam: int, pid: int, value: int, handle: str | None) -> bool:
        self._param_id(call, pid)
        if pid == _SET_DEFAULTS:
            self._camera_params()[cam].clear()
            return True
        if pid == _SELECT:
            self._check(call, value, 0, 11, 5)  # type: ignore[attr-defined]
            self._select(value, handle)
            return True
        if handle is not None and pid in (_RESOLUTION, _FRAME_RATE):
            method = "setResolution" if pid == _RESOLUTION else "setFrameRate"
            return getattr(self, method)(handle, value)
        self._camera_params()[cam][pid] = int(value)
        return True

    def _select(self, cam: int, handle: str | None) -> None:
        """Camera select: one handle's camera, or (1.x ``setParam``) the active camera of every
        subscriber, as the 1.x module had one active camera."""
        with self._lock:  # type: ignore[attr-defined]
            handles = [handle] if handle is not None else list(self._handles)  # type: ignore[attr-defined]
            for h in handles:
                self._handles[h][0] = cam  # type: ignore[attr-defined]
            if handle is None:
                self._active = cam  # type: ignore[attr-defined]

    def _get_param(self, call: str, cam: int, pid: int, handle: str | None) -> int:
        self._param_id(call, pid)
        if pid == _SELECT:
            return cam
        if handle is not None and pid in (_RESOLUTION, _FRAME_RATE):
            return int(self._setting(call, handle)[1 if pid == _RESOLUTION else 3])  # type: ignore[attr-defined]
        values = self._camera_params()[cam]
        if pid in values:
            return values[pid]
        if pid in _DEFAULTS:
            return _DEFAULTS[pid]
        raise NAOqiError(
            f"{call}: the simulator has no default for {PARAMETERS[pid]} ({pid}); set it first "
            f"(setCameraParameter) to read it back"
        )

    # -- the 1.x calls: the active camera -------------------------------------------------------

    def setParam(self, *args: Any) -> None:  # noqa: N802 (NAOqi's names)
        """``setParam(parameterId, value)`` (1.x, deprecated): a parameter of the active camera;
        ``setParam(18, 1)`` (kCameraSelectID) switches every subscriber to the bottom camera."""
        call = self._call("setParam")  # type: ignore[attr-defined]
        pid, value = parse_args(call, args, [("parameterId", "int"), ("value", "int")])
        self._set_param(call, self._active, pid, value, None)  # type: ignore[attr-defined]

    def getParam(self, *args: Any) -> int:  # noqa: N802
        """``getParam(parameterId)`` (1.x) of the active camera."""
        call = self._call("getParam")  # type: ignore[attr-defined]
        (pid,) = parse_args(call, args, [("parameterId", "int")])
        return self._get_param(call, self._active, pid, None)  # type: ignore[attr-defined]

    # -- per subscriber and per camera ----------------------------------------------------------

    def setCameraParameter(self, *args: Any) -> bool:  # noqa: N802
        """``setCameraParameter(handle, parameterId, value) -> bool`` (the handle's camera)."""
        call = self._call("setCameraParameter")  # type: ignore[attr-defined]
        handle, pid, value = parse_args(
            call, args, [("handle", "str"), ("parameterId", "int"), ("value", "int")]
        )
        cam = self._setting(call, handle)[0]  # type: ignore[attr-defined]
        return self._set_param(call, cam, pid, value, handle)

    def getCameraParameter(self, *args: Any) -> int:  # noqa: N802
        call = self._call("getCameraParameter")  # type: ignore[attr-defined]
        handle, pid = parse_args(call, args, [("handle", "str"), ("parameterId", "int")])
        cam = self._setting(call, handle)[0]  # type: ignore[attr-defined]
        return self._get_param(call, cam, pid, handle)

    def setCameraParametersToDefault(self, *args: Any) -> bool:  # noqa: N802
        call = self._call("setCameraParametersToDefault")  # type: ignore[attr-defined]
        (handle,) = parse_args(call, args, [("handle", "str")])
        cam = self._setting(call, handle)[0]  # type: ignore[attr-defined]
        self._camera_params()[cam].clear()
        return True

    def setParameter(self, *args: Any) -> bool:  # noqa: N802
        """``setParameter(cameraIndex, parameterId, value) -> bool`` (2.x)."""
        call = self._call("setParameter")  # type: ignore[attr-defined]
        cam, pid, value = parse_args(
            call, args, [("cameraIndex", "int"), ("parameterId", "int"), ("value", "int")]
        )
        self._check(call, cam, 0, 11, 5)  # type: ignore[attr-defined]
        if pid == _SELECT:
            raise NAOqiError(f"{call}: CameraSelect is per subscriber: use setActiveCamera")
        return self._set_param(call, cam, pid, value, None)

    def getParameter(self, *args: Any) -> int:  # noqa: N802
        call = self._call("getParameter")  # type: ignore[attr-defined]
        cam, pid = parse_args(call, args, [("cameraIndex", "int"), ("parameterId", "int")])
        self._check(call, cam, 0, 11, 5)  # type: ignore[attr-defined]
        return self._get_param(call, cam, pid, None)

    # -- subscribers ----------------------------------------------------------------------------

    def getSubscribers(self, *args: Any) -> list[str]:  # noqa: N802
        """The handles subscribed."""
        parse_args(self._call("getSubscribers"), args, [])  # type: ignore[attr-defined]
        with self._lock:  # type: ignore[attr-defined]
            return sorted(self._handles)  # type: ignore[attr-defined]

    def unsubscribeAllInstances(self, *args: Any) -> None:  # noqa: N802
        """``unsubscribeAllInstances(name)``: every handle of ``name`` (``name``, ``name_1``,
        ...); nothing to do when there is none."""
        call = self._call("unsubscribeAllInstances")  # type: ignore[attr-defined]
        (name,) = parse_args(call, args, [("name", "str")])
        with self._lock:  # type: ignore[attr-defined]
            for h in [h for h in self._handles if h == name or h.startswith(f"{name}_")]:  # type: ignore[attr-defined]
                del self._handles[h]  # type: ignore[attr-defined]
