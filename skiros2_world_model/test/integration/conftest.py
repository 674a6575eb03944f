"""Fixtures of the world model's integration tests: a world model server process per test.

``servers(name, journal_dir=None, extra=())`` makes a :class:`Server`: rosrun ``/wm`` on the session's roscore with
a workspace (holding ``memory.turtle``) and a journal folder of its own (the original's client finds the server by
the relative name ``wm``); ``start()`` waits until it is ready, ``kill()`` SIGKILLs it; every server is stopped by
PID after the test.
"""

import os
import signal

import pytest

from skiros2_common.testing import NodeProcess, wait_for

MEMORY = """@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
skiros:mug a owl:NamedIndividual, skiros:Product ; rdfs:label "mug" ; skiros:Weight 0.4 .
"""


class Server:
    """A world model server node ``/wm`` with a workspace and a journal folder of its own (``name`` names them)."""

    def __init__(self, env, tmp_path, name, journal_dir=None, extra=()):
        self.env, self.name = env, name
        self.workspace = tmp_path / f"{name}_ws"
        self.workspace.mkdir(exist_ok=True)
        (self.workspace / "memory.turtle").write_text(MEMORY)
        self.journal_dir = journal_dir or tmp_path / f"{name}_journal"
        self.log_dir = tmp_path
        self.extra = list(extra)
        self.proc = None
        self.runs = 0

    def start(self):
        import rospy

        self.runs += 1
        log = self.log_dir / f"{self.name}-{self.runs}.log"
        if rospy.has_param("/wm"):  # private parameters of earlier /wm nodes stay on the parameter server
            rospy.delete_param("/wm")
        self.proc = NodeProcess(["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                                 f"_workspace_dir:={self.workspace}", f"_journal_dir:={self.journal_dir}",
                                 *self.extra], dict(self.env), str(log)).start()
        try:
            rospy.wait_for_service("/wm/get", timeout=30.0)
        except rospy.ROSException:
            self.proc.stop()
            pytest.fail(f"the world model server did not start:\n{self.proc.output()}")
        assert wait_for(lambda: "World model ready" in self.proc.output(), 10.0), self.proc.output()
        return self

    def kill(self):
        os.killpg(self.proc.proc.pid, signal.SIGKILL)
        self.proc.proc.wait(10)

    def stop(self):
        if self.proc is not None:
            self.proc.stop()

    def interface(self):
        """The original's client class, talking to this server."""
        from skiros2_world_model.ros.world_model_interface import WorldModelInterface

        return WorldModelInterface(f"test_{self.name}")


@pytest.fixture
def servers(ros_node, tmp_path):
    started = []

    def _make(name, **kw):
        server = Server(ros_node.env, tmp_path, name, **kw)
        started.append(server)
        return server

    yield _make
    for server in started:
        server.stop()
