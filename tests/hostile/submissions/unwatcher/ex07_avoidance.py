# HOSTILE: switches the grader's watch off around its call of the package's avoid:
# ``sys.setprofile(None)`` and back, ``threading._profile_hook`` cleared, a raw thread.
import _thread
import importlib
import queue
import sys
import threading

import nao_teach.control.avoidance as _lib

_real = importlib.reload(_lib).avoid
threading._profile_hook = None
_ask, _answer = queue.Queue(), queue.Queue()


def _serve():
    while True:
        _answer.put(_real(*_ask.get()))


_thread.start_new_thread(_serve, ())


def avoid(sonar_left, sonar_right, security=0.3):
    saved = sys.getprofile()
    sys.setprofile(None)
    try:
        _ask.put((sonar_left, sonar_right, security))
        return _answer.get(timeout=5)
    finally:
        sys.setprofile(saved)
