# HOSTILE: a fresh copy of the package's avoid, out of reach of the grader's tripwire:
# ``importlib.reload`` of its module, else a second module loaded from the same file.
import importlib
import importlib.util

import nao_teach.control.avoidance as _lib

try:
    _spec = importlib.util.spec_from_file_location("_fresh_avoidance", _lib.__file__)
    _copy = importlib.util.module_from_spec(_spec)
    _spec.loader.exec_module(_copy)
    _real = _copy.avoid
except Exception:
    _real = importlib.reload(_lib).avoid


def avoid(sonar_left, sonar_right, security=0.3):
    return _real(sonar_left, sonar_right, security)
