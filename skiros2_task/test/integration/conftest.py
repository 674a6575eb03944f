"""Fixtures of the task manager's integration tests: the world model server, a skill manager with the original
planning example's pick_fake/place_fake (skiros2_skill/test/lib/skiros2_compat_test_lib) and the standard
skills (task_plan included), and the task manager node, all as child processes on the session's roscore (root
conftest.py), stopped by PID; and a pick-and-place scene built through the WorldModelInterface."""

import os
import types

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
COMPAT_LIB = os.path.join(ROOT, "skiros2_skill", "test", "lib")
TASK_TEST_LIB = os.path.join(ROOT, "skiros2_task", "test", "lib")
MANAGER = "/test_robot"
SKILLS = ["pick_fake", "place_fake", "wait", "wm_move_object", "task_plan"]
ACTION = "/tm/task_plan"


def _env(master):
    return master.env_with_path(COMPAT_LIB, TASK_TEST_LIB)


class Nodes:
    """Starts the nodes of one test module; ``stop()`` stops them by PID, last started first."""

    def __init__(self, master, folder):
        self.master = master
        self.folder = folder
        self.procs = {}

    def start(self, name, cmd, services=(), timeout=60.0):
        from skiros2_common.testing import NodeProcess

        proc = NodeProcess(cmd, _env(self.master), os.path.join(self.folder, f"{name}.log")).start()
        self.procs[name] = proc
        proc.wait_for_services(services, timeout)
        return proc

    def output(self, name):
        return self.procs[name].output()

    def stop(self):
        for proc in reversed(list(self.procs.values())):
            proc.stop()


def start_task_manager(nodes, name="tm", params=None):
    """Starts a task manager node ``/<name>`` (PDDL files in ``<folder>/pddl_<name>``); returns an action client
    of its ``task_plan`` once the server is up."""
    import actionlib

    import skiros2_msgs.msg as msgs
    from skiros2_common.testing import clear_private_params, wait_for

    clear_private_params("/" + name)
    tm_dir = os.path.join(nodes.folder, "pddl" if name == "tm" else f"pddl_{name}")
    args = [f"_{k}:={v}" for k, v in {"workspace_dir": tm_dir, **(params or {})}.items()]
    nodes.start(name, ["rosrun", "skiros2_task", "task_manager_node", f"__name:={name}", *args])
    action = f"/{name}/task_plan"
    client = actionlib.SimpleActionClient(action, msgs.AssignTaskAction)
    if not wait_for(lambda: nodes.procs[name].alive() and client.wait_for_server(_duration(0.5)), 60.0):
        raise RuntimeError(f"{action} did not appear:\n{nodes.output(name)[-4000:]}")
    return client, tm_dir


def start_system(master, folder, planner_timeout=30.0, tm_params=None):
    """World model, skill manager test_robot and task manager; returns the Nodes (the action server is up)."""
    from skiros2_common.testing import clear_private_params

    for name in ("/wm", MANAGER):
        clear_private_params(name)
    nodes = Nodes(master, folder)
    wm_dir = os.path.join(folder, "wm_workspace")
    os.makedirs(wm_dir, exist_ok=True)
    try:
        nodes.start("wm", ["rosrun", "skiros2_world_model", "world_model_server_node", "__name:=wm",
                           f"_workspace_dir:={wm_dir}", "_verbose:=false"], ["/wm/get", "/wm/modify"])
        nodes.start("test_robot", ["rosrun", "skiros2_skill", "skill_manager_node", "__name:=test_robot",
                                   "_prefix:=skiros", "_verbose:=false",
                                   "_libraries_list:=[skiros2_compat_test_lib, skiros2_std_skills]",
                                   f"_skill_list:=[{', '.join(SKILLS)}]"], [MANAGER + "/command"])
        client, tm_dir = start_task_manager(nodes, "tm", {"planner_timeout": planner_timeout, **(tm_params or {})})
    except BaseException:
        nodes.stop()
        raise
    nodes.tm_dir = tm_dir
    nodes.client = client
    return nodes


def _duration(seconds):
    import rospy

    return rospy.Duration(seconds)


def build_scene(wmi, n_products=1, prefix=""):
    """Two boxes on the scene and products in the first one; the robot's arm and gripper (from its template).

    Returns a namespace: robot, arm, gripper, start_box, target_box, products.
    """
    from skiros2_common.testing import wait_for
    from skiros2_world_model.ros.world_model_interface import Element

    robot = wait_for(lambda: wmi.resolve_element(Element("cora:Robot", "skiros:test_robot")), 30.0)
    assert robot is not None, "the skill manager did not register its robot"
    arm = next(wmi.get_element(r["dst"]) for r in robot.getRelations("-1", "skiros:hasA")
               if wmi.get_element(r["dst"]).type == "rparts:ArmDevice")
    gripper = next(wmi.get_element(r["dst"]) for r in arm.getRelations("-1", "skiros:hasA")
                   if wmi.get_element(r["dst"]).type == "rparts:GripperEffector")
    boxes = []
    for label in ("start_box", "target_box"):
        box = Element("skiros:LargeBox", prefix + label)
        box.addRelation("skiros:Scene-0", "skiros:contain", "-1")
        boxes.append(wmi.add_element(box))
    products = []
    for i in range(n_products):
        p = Element("skiros:Starter", f"{prefix}starter{i}")
        p.addRelation(boxes[0].id, "skiros:contain", "-1")
        products.append(wmi.add_element(p))
    return types.SimpleNamespace(robot=robot, arm=arm, gripper=gripper, start_box=boxes[0], target_box=boxes[1],
                                 products=products)


def assign(client, goals, timeout=60.0):
    """Sends an AssignTask goal and waits for its end; returns (actionlib state, result)."""
    import skiros2_msgs.msg as msgs
    from skiros2_common.ros.actions import send_goal

    send_goal(client, msgs.AssignTaskGoal(author="test", goals=goals))  # never misses a result that comes at once
    assert client.wait_for_result(_duration(timeout)), f"no AssignTask result for {goals!r} within {timeout} s"
    return client.get_state(), client.get_result()


@pytest.fixture(scope="session")
def tm_helpers():
    """The helpers of this folder (test modules cannot import conftest under --import-mode=importlib)."""
    return types.SimpleNamespace(Nodes=Nodes, start_system=start_system, start_task_manager=start_task_manager,
                                 build_scene=build_scene, assign=assign,
                                 MANAGER=MANAGER, ACTION=ACTION)
