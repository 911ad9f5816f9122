"""Graded tests: each ``test_exNN_topic.py`` grades the implementation's ``exNN_topic.py``.

The implementation comes from ``--impl`` / ``$NAO_TEACH_IMPL`` (``solutions`` by default; see
``nao_teach.pytest_plugin``). The ``ex`` fixture is the module under test, imported by path.
Assert messages are read by students: say what was called, what came back and what was expected.
"""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def ex(request: pytest.FixtureRequest, load_exercise):
    """The implementation's module of this test file: ``test_ex01_motion.py`` → ``ex01_motion``."""
    stem = request.path.stem
    return load_exercise(stem.removeprefix("test_"))
