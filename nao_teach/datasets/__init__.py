"""Loaders for real data sets (MRCLAM, Intel lab, Victoria Park); DESIGN.md §9.

The data live outside the package; :func:`data_dir` finds them. Nothing here is needed to
install the package or run its demo.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["data_dir", "DataError"]


class DataError(ValueError):
    """A data file is missing or malformed; the message names the file (and line)."""


def data_dir() -> Path:
    """The folder of the shared data sets.

    ``$NAO_TEACH_DATA`` when set, else ``../shared/data`` beside the repository, else
    ``/work/shared/data``. The path returned may not exist: callers check and skip or raise.
    """
    env = os.environ.get("NAO_TEACH_DATA")
    if env:
        return Path(env)
    repo = Path(__file__).resolve().parents[2]
    for cand in (repo.parent / "shared" / "data", Path("/work/shared/data")):
        if cand.is_dir():
            return cand
    return repo.parent / "shared" / "data"
