"""The README's demo command, end to end: ``skiros2/skiros2/scripts/demo.sh`` (set-up, then use case A on the pybullet
simulator) exits 0 with the last line ``RESULT: success: ...``; ``demo.sh --quick`` (the tour) exits 0.

The demo runs next to the test session's roscore (as it would next to a user's), with its own ROS_HOME and TMPDIR
under the test's folder: it must use its private master and ROS home only, so it sets no parameter on the
session's master and writes nothing into the ROS_HOME it was given (which is also what keeps it from clashing
with the tests that run in parallel workers).
"""

import os
import re
import subprocess
import xmlrpc.client

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
README = os.path.join(ROOT, "README.md")
TIMEOUT = 240.0  # the demo takes about 30 s here (the tour about 20 s); a slow CI machine gets room


def readme_demo_command():
    """The command the README gives under "Run the demo:" (an indented line)."""
    with open(README) as f:
        text = f.read()
    found = re.search(r"^Run the demo:\n\n {4}(\S.*)$", text, re.M)
    assert found, "the README has no 'Run the demo:' command"
    return found.group(1).split()


def session_params(master):
    """The names of every parameter on the test session's master."""
    code, _, names = xmlrpc.client.ServerProxy(master.uri).getParamNames("/demo_test")
    assert code == 1
    return set(names)


def run_demo(master, tmp_path, *args):
    """Runs the README's command (with ``args``) from the repository root; returns (exit code, output lines)."""
    from skiros2_common.testing import stop_process

    ros_home = tmp_path / "given_ros_home"
    ros_home.mkdir()
    temp = tmp_path / "tmp"
    temp.mkdir()
    env = dict(master.env, ROS_HOME=str(ros_home), TMPDIR=str(temp))
    before = session_params(master)
    log = tmp_path / "demo.out"
    with open(log, "w") as out:
        proc = subprocess.Popen(readme_demo_command() + list(args), cwd=ROOT, env=env, stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True)
        try:
            code = proc.wait(TIMEOUT)
        except subprocess.TimeoutExpired:
            stop_process(proc)  # SIGINT first: the demo stops what it started
            pytest.fail(f"the demo did not end within {TIMEOUT:.0f} s:\n{log.read_text()[-4000:]}")
    lines = log.read_text().splitlines()
    text = "\n".join(lines)
    assert session_params(master) == before, "the demo set parameters on the master it was given:\n" + text[-3000:]
    assert not list(ros_home.iterdir()), f"the demo wrote into the ROS_HOME it was given: {list(ros_home.iterdir())}"
    assert "Traceback" not in text, text[-4000:]
    return code, lines


def test_the_readme_demo_command_runs_use_case_a_to_success(ros_master, tmp_path):
    code, lines = run_demo(ros_master, tmp_path)
    text = "\n".join(lines[-40:])
    assert code == 0, text
    assert lines[-1].startswith("RESULT: success: "), text
    assert "cube_red" in lines[-1] and "tray_b" in lines[-1], lines[-1]


def test_the_quick_tour_exits_0(ros_master, tmp_path):
    code, lines = run_demo(ros_master, tmp_path, "--quick")
    text = "\n".join(lines[-40:])
    assert code == 0, text
    assert lines[-1] == "=== Demo done", text
    assert not [ln for ln in lines if ln.startswith("RESULT: failure")], text
