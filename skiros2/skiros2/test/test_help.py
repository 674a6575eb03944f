"""Every executable of the stack (nodes and scripts) answers ``--help`` with its usage, without a ROS master."""

import glob
import os
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
EXECUTABLES = sorted(
    os.path.relpath(p, ROOT)
    for pattern in ("*/scripts/*", "*/nodes/*", "*/*/scripts/*", "*/*/nodes/*")
    for p in glob.glob(os.path.join(ROOT, pattern))
    if os.path.isfile(p) and os.access(p, os.X_OK)
)


def test_the_stack_has_executables():
    assert len(EXECUTABLES) >= 10, EXECUTABLES


@pytest.mark.parametrize("path", EXECUTABLES)
def test_help(path):
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:9")  # nothing listens: help must not need a master
    res = subprocess.run([os.path.join(ROOT, path), "--help"], capture_output=True, text=True, timeout=60, env=env)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "usage" in res.stdout.lower(), res.stdout
    assert "Traceback" not in res.stderr, res.stderr
