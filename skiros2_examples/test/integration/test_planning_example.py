"""planning_example.launch under roslaunch: task_plan plans drive/pick/drive/place for the example's goal, runs it,
and the world model then holds the starter in the target box; Ctrl-C stops everything cleanly.

The launch runs on a roscore of its own (not the session's, nor a ROS_NAMESPACE on it): the std ``task_plan``
skill talks to the task manager by the absolute name ``/tm/task_plan``, and the launch leaves its parameters
(``/wm/init_scene``...) on the parameter server, which would meet the other tests' nodes.
"""

import subprocess
import time

import pytest

GOAL = "(skiros:contain skiros:LargeBox-80 skiros:Starter-145)"
SERVICES = ("/wm/get", "/wm/modify", "/test_robot/get_skills", "/test_robot/command")


def _wait(predicate, timeout, what, proc):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not proc.alive():
            pytest.fail(f"roslaunch exited while waiting for {what}:\n{proc.output()[-4000:]}")
        if predicate():
            return
        time.sleep(0.2)
    pytest.fail(f"no {what} within {timeout} s:\n{proc.output()[-4000:]}")


def _query(env, sparql):
    run = subprocess.run(["rosrun", "skiros2_world_model", "simple_query", sparql], capture_output=True, text=True,
                         timeout=60, env=env)
    assert run.returncode == 0, run.stdout + run.stderr
    return run.stdout.split()


@pytest.fixture
def example(start_node, tmp_path):
    import rosgraph

    from skiros2_common.testing import RosMaster

    master = RosMaster(str(tmp_path / "ros_home")).start()
    try:
        env = dict(master.env)
        proc = start_node(["roslaunch", "--wait", "skiros2_examples", "planning_example.launch"],
                          name="planning_example", env=env)
        graph = rosgraph.Master("/test_planning_example", master_uri=master.uri)

        def services_up():
            try:
                return all(graph.lookupService(s) for s in SERVICES)
            except (rosgraph.MasterError, OSError):
                return False

        def task_manager_up():
            try:
                return any(t == "/tm/task_plan/status" for t, _ in graph.getPublishedTopics(""))
            except (rosgraph.MasterError, OSError):
                return False

        _wait(services_up, 90.0, "world model and skill manager services", proc)
        _wait(task_manager_up, 60.0, "task manager action /tm/task_plan", proc)
        _wait(lambda: "/test_robot ready" in proc.output(), 60.0, "skill manager ready line", proc)
        yield proc, env
        proc.stop()
    finally:
        master.stop()


def test_task_plan_puts_the_starter_in_the_target_box_and_ctrl_c_stops_cleanly(example):
    proc, env = example
    where = "SELECT ?box WHERE { ?box skiros:contain skiros:Starter-145 . }"
    assert _query(env, where) == ["skiros:LargeBox-51"], "the scene did not load as expected"

    run = subprocess.run(["rosrun", "skiros2_skill", "skill", "run", "task_plan", f"Goal={GOAL}", "--manager",
                          "test_robot", "--timeout", "120"], capture_output=True, text=True, timeout=180, env=env)
    assert run.returncode == 0, run.stdout + run.stderr + proc.output()[-4000:]
    out = run.stdout
    assert out.splitlines()[-1].endswith("Success"), out
    for step in ("drive_fake", "pick_fake", "place_fake"):
        assert step in out, out
    assert "skiros:Starter-145 moved from rparts:GripperEffector" in out and "to skiros:LargeBox-80" in out, out

    assert _query(env, where) == ["skiros:LargeBox-80"]
    at = _query(env, "SELECT ?loc WHERE { ?robot skiros:at ?loc . ?robot rdfs:label \"skiros:test_robot\" . }")
    assert at == ["skiros:LargeBox-80"], at
    state = _query(env, "SELECT ?s WHERE { ?g skiros:ContainerState ?s . ?g rdfs:label \"skiros:test_gripper\" . }")
    assert state == ["Empty"], state

    code = proc.stop()                                  # SIGINT, as Ctrl-C in the terminal of roslaunch
    log = proc.output()
    assert code == 0, log[-3000:]
    for bad in ("Traceback", "[ERROR]", "[FATAL]"):
        assert bad not in log, log[-3000:]
