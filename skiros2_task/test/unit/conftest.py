"""Fixtures of the task planner tests: ``test/lib`` (test skills, scenes) and the skill engine tests' in-process
world model interface (``skiros2_skill/test/lib/local_wmi.py``) on sys.path; a pick-and-place scene."""

import os
import sys

import pytest

_TESTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for _lib in (os.path.join(_TESTS, "lib"),
             os.path.join(os.path.dirname(os.path.dirname(_TESTS)), "skiros2_skill", "test", "lib")):
    if _lib not in sys.path:
        sys.path.insert(0, _lib)

from task_test_world import Scene  # noqa: E402


@pytest.fixture
def scene():
    """Two products on the table; the robot (with arm and gripper) at the table; an empty box."""
    return Scene()
