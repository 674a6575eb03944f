"""skiros.launch brings the whole system up under roslaunch, runs a skill, and Ctrl-C stops it cleanly.

The nodes start in their own namespace on the session's master, so that their parameters and names do not meet
the other tests' nodes.
"""

import subprocess

import pytest

NS = "/launch_check"


@pytest.fixture
def launched(ros_node, start_node):
    import rospy

    env = dict(ros_node.env, ROS_NAMESPACE=NS)
    proc = start_node(["roslaunch", "--wait", "skiros2", "skiros.launch", "libraries_list:=[skiros2_std_skills]",
                       "skill_list:=[wait]"], name="skiros_launch", env=env)
    try:
        proc.wait_for_services([f"{NS}/wm/get", f"{NS}/test_robot/get_skills", f"{NS}/test_robot/command"], 90.0)
        yield proc, env
    finally:
        proc.stop()
        if rospy.has_param(NS):
            rospy.delete_param(NS)


def test_launch_runs_a_skill_and_stops_cleanly(launched):
    proc, env = launched
    run = subprocess.run(["rosrun", "skiros2_skill", "skill", "run", "wait", "Duration=0.2", "--manager",
                          f"{NS}/test_robot"], capture_output=True, text=True, timeout=60, env=env)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.splitlines()[-1].endswith("Success")
    code = proc.stop()                                  # SIGINT, as Ctrl-C in the terminal of roslaunch
    out = proc.output()
    assert code == 0, out[-3000:]
    assert "Shutting down" in out and "shut down" in out            # the world model, the skill manager
    for bad in ("Traceback", "[ERROR]", "[FATAL]"):
        assert bad not in out, out[-3000:]
