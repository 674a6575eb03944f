"""Fixtures of the GUI's integration tests: a real world model server and real skill managers as child processes
on the session's roscore (root conftest.py), the GUI's views in this process (pytest-qt, offscreen), and helpers
that wait for what the GUI shows."""

import os
import signal
import types

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
LIB = os.path.join(os.path.dirname(HERE), "lib")
SKILLS = ["gui_step", "gui_typed", "gui_mission", "gui_bench_tree", "wait"]
LIBRARIES = ["skiros2_gui_test_lib", "skiros2_std_skills"]

SECOND_ROBOT_TTL = """\
@prefix owl:    <http://www.w3.org/2002/07/owl#> .
@prefix rdfs:   <http://www.w3.org/2000/01/rdf-schema#> .
@prefix cora:   <http://www.inf.ufrgs.br/phi-group/ontologies/cora.owl#> .
@prefix rparts: <http://www.inf.ufrgs.br/phi-group/ontologies/RParts.owl#> .
@prefix skiros: <http://rvmi.aau.dk/ontologies/skiros.owl#> .

<http://rvmi.aau.dk/ontologies/gui_second_robot.owl> a owl:Ontology ;
    rdfs:comment "A second robot for the GUI tests." .

skiros:second_robot a owl:NamedIndividual , cora:Robot ;
    skiros:SkillMgr "/second_robot" ;
    skiros:hasA skiros:second_arm .

skiros:second_arm a owl:NamedIndividual , rparts:ArmDevice .
"""


def child_env(master):
    return master.env_with_path(LIB)


class Node:
    """A child ROS node (NodeProcess), restartable, stopped by PID."""

    def __init__(self, master, log_dir, name, cmd, services):
        self.master, self.log_dir, self.name, self.cmd, self.services = master, log_dir, name, cmd, services
        self.proc = None
        self.starts = 0

    def start(self, timeout=90.0):
        from skiros2_common.testing import NodeProcess, clear_private_params

        clear_private_params("/" + self.name)
        self.starts += 1
        log = os.path.join(self.log_dir, f"{self.name}{self.starts}.log")
        self.proc = NodeProcess(self.cmd, child_env(self.master), log).start()
        self.proc.wait_for_services(self.services, timeout)
        return self

    def alive(self):
        return self.proc is not None and self.proc.alive()

    def output(self):
        return self.proc.output() if self.proc is not None else ""

    def kill(self):
        """SIGKILL (a crash): the node does not clean up."""
        if self.proc is not None and self.proc.alive():
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.proc.wait(10)
        self.stop()

    def pause(self):
        os.killpg(self.proc.pid, signal.SIGSTOP)

    def resume(self):
        os.killpg(self.proc.pid, signal.SIGCONT)

    def stop(self):
        if self.proc is not None:
            self.proc.stop()
            self.proc = None


def start_all(nodes):
    """Starts nodes at the same time (they boot in parallel, as under roslaunch); raises the first failure."""
    import threading

    errors = []

    def start(node):
        try:
            node.start()
        except Exception as exc:  # noqa: BLE001 - raised below, in the caller's thread
            errors.append(exc)

    threads = [threading.Thread(target=start, args=(n,)) for n in nodes]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return nodes


def world_model_node(master, log_dir, workspace):
    with open(os.path.join(workspace, "gui_second_robot.ttl"), "w") as f:
        f.write(SECOND_ROBOT_TTL)
    cmd = ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm", f"_workspace_dir:={workspace}",
           "_verbose:=false", "_journal:=false", "_reasoners_pkgs:=[skiros2_std_reasoners]"]
    return Node(master, log_dir, "wm", cmd, ["/wm/get", "/wm/modify", "/wm/ontology/modify"])


def skill_manager_node(master, log_dir, name, skills=None, extra=()):
    skills = SKILLS if skills is None else skills
    cmd = ["rosrun", "skiros2_skill", "skill_manager_node", f"__name:={name}", "_prefix:=skiros", "_verbose:=false",
           f"_libraries_list:=[{', '.join(LIBRARIES)}]", f"_skill_list:=[{', '.join(skills)}]", *extra]
    return Node(master, log_dir, name, cmd, [f"/{name}/get_skills", f"/{name}/command"])


@pytest.fixture(scope="module")
def logs_dir(tmp_path_factory):
    return str(tmp_path_factory.mktemp("node_logs"))


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    return str(tmp_path_factory.mktemp("wm_workspace"))


@pytest.fixture(scope="module")
def wm_node(ros_node, logs_dir, workspace):
    node = world_model_node(ros_node, logs_dir, workspace).start()
    yield node
    node.stop()


@pytest.fixture(scope="module")
def managers(wm_node, ros_node, logs_dir):
    """Two robots' skill managers (/test_robot and /second_robot) with the test library, started together."""
    nodes = [skill_manager_node(ros_node, logs_dir, name) for name in ("test_robot", "second_robot")]
    try:
        yield start_all(nodes)
    finally:
        for n in nodes:
            n.stop()


@pytest.fixture(scope="module")
def spatial_reasoner():
    """The spatial reasoner registered in this process (``Element.setData(":Position", ...)``; the GUI's knowledge
    of what it manages), whatever earlier tests of the process left in the registry; restored afterwards."""
    from skiros2_common.core.world_element import reasoners
    from skiros2_std_reasoners.aau_spatial_reasoner import AauSpatialReasoner

    kinds = ("by_name", "by_data_code", "by_relation", "by_property")
    saved = {k: dict(getattr(reasoners, k)) for k in kinds}
    saved_loaded = reasoners.loaded
    reasoners.ensure_loaded()
    if "AauSpatialReasoner" not in reasoners.by_name:
        reasoners.register(AauSpatialReasoner())
    yield reasoners
    for k, v in saved.items():
        setattr(reasoners, k, v)
    reasoners.loaded = saved_loaded


@pytest.fixture(scope="module")
def wmi(wm_node):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return WorldModelInterface("gui_tests")


@pytest.fixture(scope="module")
def backend_handle(qapp, ros_node):
    """The GUI's shared Backend for the module's tests (each test makes its own views on it)."""
    from skiros2_gui.widgets.bridge import BackendHandle

    handle = BackendHandle("gui_tests_gui")
    yield handle
    handle.close()


def _view_factory(qtbot, handle):
    views = []

    def make(cls, **kwargs):
        view = cls(handle=handle, **kwargs) if handle is not None else cls(**kwargs)
        qtbot.addWidget(view)
        view.resize(1200, 760)
        view.show()
        views.append(view)
        return view

    return make, views


@pytest.fixture
def make_view(qtbot, backend_handle):
    """``make_view(ViewClass)``: a view on the module's Backend, shown; shut down after the test."""
    make, views = _view_factory(qtbot, backend_handle)
    yield make
    for view in views:
        view.shutdown()


@pytest.fixture
def fresh_view(qtbot, qapp, ros_node):
    """``fresh_view(ViewClass)``: a view with its own Backend connection (made now, as a GUI opened now)."""
    make, views = _view_factory(qtbot, None)
    yield make
    for view in views:
        view.shutdown()


def wait_until(qtbot, predicate, timeout=15.0, message=""):
    """Processes Qt events until ``predicate()`` is truthy (fails the test after ``timeout`` s, saying ``message``,
    or what ``message()`` returns then)."""
    import time

    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            text = message() if callable(message) else message
            raise AssertionError(f"waited {timeout:g} s: {text or 'condition not met'}")
        qtbot.wait(20)


@pytest.fixture(scope="session")
def gui():
    """Helpers of this folder (test modules cannot import conftest under --import-mode=importlib)."""
    return types.SimpleNamespace(wait_until=wait_until, world_model_node=world_model_node,
                                 skill_manager_node=skill_manager_node, start_all=start_all, Node=Node, LIB=LIB,
                                 SKILLS=SKILLS)
