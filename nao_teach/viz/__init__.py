"""Every plot, animation and widget of nao_teach (the only layer importing matplotlib, ipywidgets).

* :mod:`nao_teach.viz.world` — the world, the robot, its laser scan, sonar cones and camera field
  of view, drawn top-down in the world frame W.
* :mod:`nao_teach.viz.plots` — covariance ellipses, trajectories, scans and clusters, controller
  responses, consistency (NEES/NIS) plots, camera images.
* :mod:`nao_teach.viz.animate` — animate a run; embed it in a notebook with ``to_jshtml``.
* :mod:`nao_teach.viz.widgets` — ipywidgets controls that redraw, and the notebooks' helpers
  (load the student's exercise module, call a student function with a friendly line when it is
  not attempted yet).

Submodules are imported lazily so that ``import nao_teach.viz`` stays cheap.
"""

from __future__ import annotations

import importlib

__all__ = ["world", "plots", "animate", "widgets"]


def __getattr__(name: str):
    if name in __all__:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
