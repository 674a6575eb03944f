"""Every launch file of the workspace parses and names packages and nodes that exist."""

import glob
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
LAUNCH_FILES = sorted(f for f in glob.glob(os.path.join(ROOT, "**", "launch", "*.launch"), recursive=True)
                      if "/.git/" not in f)


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=[os.path.relpath(f, ROOT) for f in LAUNCH_FILES])
def test_launch_file_checks(path):
    import roslaunch.rlutil

    error = roslaunch.rlutil.check_roslaunch(path)
    assert error is None, f"{os.path.relpath(path, ROOT)}: {error}"
