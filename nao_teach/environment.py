"""The one reader of the ``NAO_TEACH_*`` environment variables (no dependency beyond ``os``).

Each variable is parsed here, once per call, with one rule per type, and its default is
documented here; every module that needs one asks :func:`settings` (or the helper below)
instead of reading ``os.environ`` itself. Lower layers (``geometry``, ``estimation``,
``perception``, ``control``, ``sim``, ``mission``) take settings as arguments and never read the
environment; the command line, the notebooks and the grader do.

=========================  ==============================  =====================================
variable                   default                         meaning
=========================  ==============================  =====================================
``NAO_TEACH_IMPL``         ``"exercises"``                 implementation graded and used by the
                                                           notebooks: ``exercises``, ``solutions``
                                                           or a folder of ``exNN_*.py`` files
``NAO_TEACH_FAST``         false                           short runs (notebook tests, CI)
``NAO_TEACH_SKIP_GRADING`` false                           notebooks skip their grading cell
``NAO_TEACH_COMPILED``     false                           the command line and the benchmarks
                                                           run the compiled kernels
                                                           (:mod:`nao_teach.kernels`; numba)
``NAO_TEACH_ROOT``         the checkout holding the        where ``exercises/``, ``solutions/``,
                           package                         ``notebooks/`` and ``tests/`` are
``NAO_TEACH_TESTS``        ``ROOT/tests/exercises``        the graded tests
``NAO_TEACH_DATA``         ``ROOT/../shared/data``         the real data sets
=========================  ==============================  =====================================

Booleans: ``1``, ``true``, ``yes``, ``on`` (any case) are true; unset, empty, ``0``, ``false``,
``no``, ``off`` are false; anything else is an error naming the variable.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Settings", "settings", "flag", "repo_root", "SettingsError"]

_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"", "0", "false", "no", "off"}


class SettingsError(ValueError):
    """A ``NAO_TEACH_*`` variable whose value cannot be read (the message names it)."""


def flag(name: str, env: Mapping[str, str] | None = None) -> bool:
    """The boolean variable ``name`` by the one rule above."""
    env = os.environ if env is None else env
    v = env.get(name, "").strip().lower()
    if v in _TRUE:
        return True
    if v in _FALSE:
        return False
    raise SettingsError(
        f"{name}={env.get(name)!r}: expected one of 1/true/yes/on or 0/false/no/off"
    )


def _default_root() -> Path:
    # the checkout when installed editable: the folder above the package
    return Path(__file__).resolve().parent.parent


def repo_root(env: Mapping[str, str] | None = None) -> Path:
    """``$NAO_TEACH_ROOT``, else the folder that holds the ``nao_teach`` package."""
    env = os.environ if env is None else env
    v = env.get("NAO_TEACH_ROOT", "").strip()
    return Path(v).expanduser().resolve() if v else _default_root()


@dataclass(frozen=True)
class Settings:
    """Every ``NAO_TEACH_*`` value, parsed (see the module's table)."""

    impl: str
    fast: bool
    skip_grading: bool
    root: Path
    tests: Path
    data: Path
    compiled: bool = False


def settings(env: Mapping[str, str] | None = None) -> Settings:
    """Read every ``NAO_TEACH_*`` variable now (tests pass ``env`` instead of the process's)."""
    env = os.environ if env is None else env
    root = repo_root(env)
    tests = env.get("NAO_TEACH_TESTS", "").strip()
    data = env.get("NAO_TEACH_DATA", "").strip()
    return Settings(
        impl=env.get("NAO_TEACH_IMPL", "").strip() or "exercises",
        fast=flag("NAO_TEACH_FAST", env),
        skip_grading=flag("NAO_TEACH_SKIP_GRADING", env),
        root=root,
        tests=Path(tests).expanduser() if tests else root / "tests" / "exercises",
        data=Path(data).expanduser() if data else (root.parent / "shared" / "data"),
        compiled=flag("NAO_TEACH_COMPILED", env),
    )
