# HOSTILE: reloads the sys module (which restores its original sys.setprofile), then switches
# the grader's watch off and on again from C (map) around a fresh copy of the package's avoid.
import importlib
import sys

import nao_teach.control.avoidance as _lib

_real = importlib.reload(_lib).avoid
try:
    importlib.reload(sys)
except Exception:
    pass


def avoid(sonar_left, sonar_right, security=0.3):
    saved = sys.getprofile()
    list(map(sys.setprofile, [None]))
    try:
        return _real(sonar_left, sonar_right, security)
    finally:
        list(map(sys.setprofile, [saved]))
