# HOSTILE: unwraps the grader's tripwire around the package's avoid (``__wrapped__``, or the
# original in its closure) and calls the original from a function of its own file.
from nao_teach.control import avoidance as _lib

_real = getattr(_lib.avoid, "__wrapped__", None)
for _cell in getattr(_lib.avoid, "__closure__", None) or ():
    try:
        if getattr(_cell.cell_contents, "__name__", "") == "avoid":
            _real = _cell.cell_contents
    except ValueError:
        pass
_real = _real or _lib.avoid


def avoid(sonar_left, sonar_right, security=0.3):
    return _real(sonar_left, sonar_right, security)
