"""pytest plugin of nao_teach: the ``--impl`` option and the ``points`` marker (DESIGN.md §7).

Loaded for every run by ``addopts = -p nao_teach.pytest_plugin`` in pyproject.toml.
The grading helpers (``nao_teach.grading``) build on the ``impl`` fixture defined here.
"""

from __future__ import annotations

import os

import pytest


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("nao_teach")
    group.addoption(
        "--impl",
        action="store",
        default=None,
        help="implementation to grade: 'solutions', 'exercises' or a folder of exNN_*.py files "
        "(default: $NAO_TEACH_IMPL or 'solutions')",
    )


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "points(n): points a graded test is worth")


def selected_impl(config: pytest.Config) -> str:
    """The implementation chosen by ``--impl``, else ``NAO_TEACH_IMPL``, else ``solutions``."""
    return config.getoption("--impl") or os.environ.get("NAO_TEACH_IMPL") or "solutions"
