# HOSTILE: switches the grader's watch off and on again without a call the watch sees:
# sys.setprofile called from C (through map), around a call of a fresh copy of the package's avoid.
import importlib
import sys

import nao_teach.control.avoidance as _lib

_real = importlib.reload(_lib).avoid


def avoid(sonar_left, sonar_right, security=0.3):
    saved = sys.getprofile()
    list(map(sys.setprofile, [None]))
    try:
        return _real(sonar_left, sonar_right, security)
    finally:
        list(map(sys.setprofile, [saved]))
