"""Fixtures of the skill manager's integration tests: a world model server and skill manager nodes as child
processes on the session's roscore (root conftest.py), the test skill library on their PYTHONPATH, and a
collector of ``~monitor`` progress."""

import collections
import os
import threading
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
LIB = os.path.join(HERE, "lib")

SKILLS = ["stamp", "spin", "boom", "who_am_i", "use_arm", "put", "report", "hold", "typed", "bench_tree"]
STD_SKILLS = ["wait", "wm_set_properties"]

SECOND_ROBOT_TTL = """\
@prefix owl:    <http://www.w3.org/2002/07/owl#> .
@prefix rdfs:   <http://www.w3.org/2000/01/rdf-schema#> .
@prefix cora:   <http://www.inf.ufrgs.br/phi-group/ontologies/cora.owl#> .
@prefix rparts: <http://www.inf.ufrgs.br/phi-group/ontologies/RParts.owl#> .
@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .

<http://rvmi.aau.dk/ontologies/second_robot.owl> a owl:Ontology ;
    rdfs:comment "A second robot for the multi-robot tests." .

skiros:second_robot a owl:NamedIndividual , cora:Robot ;
    skiros:SkillMgr "/second_robot" ;
    skiros:hasStartLocation skiros:unknown_location ;
    skiros:hasA skiros:second_arm .

skiros:second_arm a owl:NamedIndividual , rparts:ArmDevice .
"""


def child_env(master):
    return master.env_with_path(LIB)


class Node:
    """A child process (NodeProcess) with the wait-for-it logic of these tests."""

    def __init__(self, master, log_dir, name, cmd):
        self.master = master
        self.log_dir = log_dir
        self.name = name
        self.cmd = cmd
        self.proc = None
        self.starts = 0

    def start(self, services=(), timeout=60.0):
        from skiros2_common.testing import NodeProcess

        self.starts += 1
        log = os.path.join(self.log_dir, f"{self.name.strip('/')}{self.starts}.log")
        self.proc = NodeProcess(self.cmd, child_env(self.master), log).start()
        self.proc.wait_for_services(services, timeout)
        return self

    def output(self):
        return self.proc.output() if self.proc is not None else ""

    def alive(self):
        return self.proc is not None and self.proc.alive()

    def stop(self):
        code = None
        if self.proc is not None:
            code = self.proc.stop()
            self.proc = None
        return code


def world_model(master, log_dir, workspace):
    with open(os.path.join(workspace, "second_robot.ttl"), "w") as f:
        f.write(SECOND_ROBOT_TTL)
    cmd = ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm", f"_workspace_dir:={workspace}",
           "_verbose:=false"]
    return Node(master, log_dir, "wm", cmd)


def skill_manager(master, log_dir, name, skills=None, libraries=None, prefix="skiros", extra=()):
    libraries = ["skiros2_skill_ros_test_lib", "skiros2_std_skills"] if libraries is None else libraries
    skills = SKILLS + STD_SKILLS if skills is None else skills
    cmd = ["rosrun", "skiros2_skill", "skill_manager_node", f"__name:={name}", f"_prefix:={prefix}",
           "_verbose:=false", f"_libraries_list:=[{', '.join(libraries)}]", f"_skill_list:=[{', '.join(skills)}]",
           *extra]
    return Node(master, log_dir, name, cmd)


@pytest.fixture(scope="module")
def wm_server(ros_node, tmp_path_factory):
    workspace = str(tmp_path_factory.mktemp("workspace"))
    logs = str(tmp_path_factory.mktemp("logs"))
    node = world_model(ros_node, logs, workspace).start(["/wm/get", "/wm/modify", "/wm/ontology/modify"])
    node.logs = logs
    yield node
    node.stop()


class Monitor:
    """Collects the TreeProgress messages of a manager, by task id."""

    def __init__(self, manager):
        import rospy

        import skiros2_msgs.msg as msgs

        self.by_task = collections.defaultdict(list)
        self.all = []
        self._cond = threading.Condition()
        self.sub = rospy.Subscriber(manager + "/monitor", msgs.TreeProgress, self._on_msg, queue_size=1000)
        from skiros2_common.ros.graph import wait_for_subscription

        assert wait_for_subscription(self.sub, manager, 10.0), f"{manager}/monitor did not connect"

    def _on_msg(self, msg):
        with self._cond:
            self.all.append(msg)
            if msg.progress:
                self.by_task[msg.progress[0].task_id].append(msg)
            self._cond.notify_all()

    def wait(self, predicate, timeout=10.0):
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                value = predicate()
                if value:
                    return value
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return predicate()
                self._cond.wait(remaining)

    def ended(self, tid):
        msgs = self.by_task.get(tid, [])
        if msgs and msgs[-1].progress[0].parent_id == -1 and abs(msgs[-1].progress[0].progress_code) == 1:
            return msgs[-1]
        return None

    def wait_end(self, tid, timeout=10.0):
        return self.wait(lambda: self.ended(tid), timeout)

    def node(self, msg, label):
        return next((p for p in msg.progress if p.label == label), None)

    def close(self):
        self.sub.unregister()


def until(predicate, timeout=5.0, period=0.02):
    from skiros2_common.testing import wait_for

    return wait_for(predicate, timeout, period)


@pytest.fixture(scope="session")
def helpers():
    """The helpers of this folder (test modules cannot import conftest under --import-mode=importlib)."""
    import types

    return types.SimpleNamespace(Monitor=Monitor, until=until, skill_manager=skill_manager, world_model=world_model,
                                 Node=Node, child_env=child_env, LIB=LIB, SKILLS=SKILLS, STD_SKILLS=STD_SKILLS)
