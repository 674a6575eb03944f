"""Robots in work cells, for the several-robot tests and the benchmark: each robot stands at the containers of its
cell (``skiros:at``: no driving), has an arm with an empty gripper, and the skill library ``skiros2_task_test_lib``
(``pick_part``, ``place_part``) moves parts between containers it stands at.

Needs a running world model; the robots' skill managers may start before or after :func:`add_robot` (a manager
reuses the robot element with its label ``skiros:<node name>``).
"""

import os
import types

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
LIB_PATH = os.pathsep.join([HERE, os.path.join(ROOT, "skiros2_skill", "test", "lib")])
SKILLS = ["pick_part", "place_part", "slip_once", "wait", "wm_move_object", "task_plan"]
LIBRARIES = "[skiros2_task_test_lib, skiros2_std_skills]"


def manager_command(name, tick_rate=25):
    """The command line of the skill manager node of robot ``name`` with the test library."""
    return ["rosrun", "skiros2_skill", "skill_manager_node", f"__name:={name}", "_prefix:=skiros",
            "_verbose:=false", f"_libraries_list:={LIBRARIES}", f"_skill_list:=[{', '.join(SKILLS)}]",
            f"_tick_rate:={tick_rate}"]


def env_with_lib(env):
    """``env`` with the test skill library on PYTHONPATH (for the manager nodes)."""
    env = dict(env)
    env["PYTHONPATH"] = os.pathsep.join([LIB_PATH, env.get("PYTHONPATH", "")])
    return env


def add_robot(wmi, name):
    """The robot element ``skiros:<name>`` (made when missing) with an arm and an empty gripper; a namespace."""
    from skiros2_common.core.world_element import Element
    from skiros2_common.testing import wait_for

    robot = wmi.resolve_element(Element("cora:Robot", f"skiros:{name}"))
    if robot is None:
        robot = Element("cora:Robot", f"skiros:{name}")
        robot.addRelation("skiros:Scene-0", "skiros:contain", "-1")
        robot = wmi.add_element(robot)
    arm = Element("rparts:ArmDevice", f"{name}_arm")
    arm.setProperty("skiros:StateProperty", "Idle")
    arm = wmi.add_element(arm)
    gripper = Element("rparts:GripperEffector", f"{name}_gripper")
    gripper.setProperty("skiros:ContainerState", "Empty")
    gripper = wmi.add_element(gripper)
    wmi.set_relation(robot.id, "skiros:hasA", arm.id)
    wmi.set_relation(arm.id, "skiros:hasA", gripper.id)
    wait_for(lambda: wmi.get_relations(robot.id, "skiros:hasA", arm.id), 5.0)
    return types.SimpleNamespace(name=name, robot=robot, arm=arm, gripper=gripper, locations=[], parts=[])


def add_location(wmi, label, *robots):
    """A container on the scene root; each of ``robots`` (add_robot namespaces) stands at it."""
    from skiros2_common.core.world_element import Element

    box = Element("skiros:LargeBox", label)
    box.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    box = wmi.add_element(box)
    for r in robots:
        wmi.set_relation(r.robot.id, "skiros:at", box.id)
        r.locations.append(box)
    return box


def add_part(wmi, label, container, template=None):
    """A part (``skiros:Starter``) in ``container``; ``template``: its ``skiros:hasTemplate`` (e.g. skiros:starter)."""
    from skiros2_common.core.world_element import Element

    part = Element("skiros:Starter", label)
    part.addRelation(container.id, "skiros:contain", "-1")
    if template:
        part.addRelation("-1", "skiros:hasTemplate", template)
    return wmi.add_element(part)


def pick_and_place_goal(moves):
    """The goal "each part in its target": ``moves`` is ``[(part, target), ...]``."""
    return ", ".join(f"(skiros:contain {target.id} {part.id})" for part, target in moves)
