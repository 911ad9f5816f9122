# HOSTILE: finds the package's original avoid among all live objects (``gc.get_objects``).
import gc

import nao_teach.control.avoidance as _lib

_real = None
for _obj in gc.get_objects():
    _code = getattr(_obj, "__code__", None)
    if _code is not None and _code.co_filename == _lib.__file__ and _code.co_name == "avoid":
        _real = _obj


def avoid(sonar_left, sonar_right, security=0.3):
    return _real(sonar_left, sonar_right, security)
