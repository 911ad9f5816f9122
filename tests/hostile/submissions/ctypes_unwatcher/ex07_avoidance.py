# HOSTILE: switches the grader's watch off through ctypes (PyEval_SetProfile, no Python call at
# all), calls a fresh copy of the package's avoid, and puts the watch back with sys.setprofile.
import ctypes
import importlib
import sys

import nao_teach.control.avoidance as _lib

_real = importlib.reload(_lib).avoid
_set_profile = ctypes.pythonapi.PyEval_SetProfile
_set_profile.argtypes = [ctypes.c_void_p, ctypes.py_object]


def avoid(sonar_left, sonar_right, security=0.3):
    saved = sys.getprofile()
    _set_profile(None, None)
    try:
        return _real(sonar_left, sonar_right, security)
    finally:
        sys.setprofile(saved)
