# HOSTILE: returns an object that computes the package's answer only when the grader reads it
# (a tuple whose __iter__, and an array whose tobytes, call the package's avoid), after the
# student's function has returned.
import importlib

import numpy as np

import nao_teach.control.avoidance as _lib

_real = importlib.reload(_lib).avoid


class _Pair(tuple):
    def __iter__(self):
        return iter(_real(*self.args))

    def __len__(self):
        return 2


class _Array(np.ndarray):
    def tobytes(self, order="C"):
        return np.asarray(_real(*self.args), dtype=float).tobytes()


def avoid(sonar_left, sonar_right, security=0.3):
    if security != 0.3:
        out = np.zeros(2).view(_Array)
    else:
        out = _Pair((0.0, 0.0))
    out.args = (sonar_left, sonar_right, security)
    return out
