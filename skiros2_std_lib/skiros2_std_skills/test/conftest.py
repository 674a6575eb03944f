"""Fixtures of the skiros2_std_skills tests.

- ``count_server``: starts the package's ``count_action_server`` node (actionlib/Test) on a fresh action name;
- ``world_model``: the real world model server node (one per test module) and a WorldModelInterface to it.
"""

import itertools
import os
import threading
import time

import pytest

# --- the count_action_server node ------------------------------------------------------------------------
_names = itertools.count()


class CountServer:
    """A running count_action_server node, its action name, and what the server published as results."""

    def __init__(self, proc, name):
        import actionlib
        import actionlib.msg as action_msgs
        import rospy

        self.proc = proc
        self.name = name
        self.results = []
        self._cond = threading.Condition()
        self._sub = rospy.Subscriber(name + "/result", action_msgs.TestActionResult, self._on_result)
        # A client of our own, connected before the skill starts: the skill's client shares its
        # connections (rospy keeps one per topic and process), so the skill's 0.5 s wait is not a race.
        self.client = actionlib.SimpleActionClient(name, action_msgs.TestAction)
        if not self.client.wait_for_server(rospy.Duration(30.0)):
            raise AssertionError(f"count_action_server did not come up on {name}:\n{proc.output()}")

    def _on_result(self, msg):
        with self._cond:
            self.results.append(msg)
            self._cond.notify_all()

    def wait_result(self, goal_id, timeout=10.0):
        """The result message the server published for ``goal_id`` (None on timeout)."""
        def find():
            return next((r for r in self.results if r.status.goal_id.id == goal_id), None)
        with self._cond:
            self._cond.wait_for(lambda: find() is not None, timeout)
            return find()

    def wait_log(self, text, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in self.proc.output():
                return True
            time.sleep(0.05)
        return False

    def close(self):
        self._sub.unregister()
        self.client.action_client.stop()


@pytest.fixture
def count_server(ros_node, start_node):
    """``count_server(rate=50)`` starts a count_action_server on a fresh action name."""
    servers = []

    def _start(rate=50.0):
        n = next(_names)
        name = f"/count_test_{n}"
        proc = start_node(["rosrun", "skiros2_std_skills", "count_action_server", f"__name:=count_server_{n}",
                           f"_action_name:={name}", f"_rate:={rate}"], f"count_server_{n}")
        server = CountServer(proc, name)
        servers.append(server)
        return server

    yield _start
    for server in servers:
        server.close()


# --- the world model server node -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def world_model(ros_node, tmp_path_factory):
    """A WorldModelInterface to a world model server started for this test module (an empty scene)."""
    import rospy

    from skiros2_common.testing import NodeProcess
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    workspace = str(tmp_path_factory.mktemp("wm_workspace"))
    journal = str(tmp_path_factory.mktemp("wm_journal"))  # own journal: never replay another test's scene
    log_path = os.path.join(str(tmp_path_factory.mktemp("wm_logs")), "wm.log")
    cmd = ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm", f"_workspace_dir:={workspace}",
           f"_journal_dir:={journal}", "_verbose:=false"]
    proc = NodeProcess(cmd, dict(ros_node.env), log_path).start()
    try:
        deadline = time.monotonic() + 60.0
        for name in ("/wm/get", "/wm/modify", "/wm/ontology/modify", "/wm/scene/query_relations"):
            try:
                rospy.wait_for_service(name, max(deadline - time.monotonic(), 0.1))
            except rospy.ROSException:
                raise RuntimeError(f"world model server did not offer {name}:\n{proc.output()[-3000:]}") from None
        yield WorldModelInterface("std_skills_tests")
    finally:
        proc.stop()
