"""Skill libraries written for the original SkiROS2 load and run unchanged on the skill manager node.

The library (skiros2_skill/test/lib/skiros2_compat_test_lib) keeps the original's code: the template library's
primitive and compound skill, the test library's counting primitive under SerialStar / ParallelFf / nested
generic processor nodes, and the planning example's fake pick and place, compound skills using SerialStar with
remaps whose Container and Gripper parameters are inferred from the world model.
"""

import os

import pytest

from skiros2_common.testing import NodeProcess, wait_for

COMPAT_LIB = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "lib")
SKILLS = ["my_primitive", "my_skill", "test_skill_sequence", "test_skill_parallel", "test_skill_sequence_of_parallels",
          "test_primitive", "pick_fake", "place_fake", "wait", "wm_move_object"]
MANAGER = "/test_robot"


@pytest.fixture(scope="module")
def manager(wm_server, ros_node, tmp_path_factory):
    import rospy

    env = dict(ros_node.env)
    env["PYTHONPATH"] = COMPAT_LIB + os.pathsep + env.get("PYTHONPATH", "")
    log = str(tmp_path_factory.mktemp("compat") / "test_robot.log")
    proc = NodeProcess(["rosrun", "skiros2_skill", "skill_manager_node", "__name:=test_robot", "_prefix:=skiros",
                        "_libraries_list:=[skiros2_compat_test_lib, skiros2_std_skills]",
                        f"_skill_list:=[{', '.join(SKILLS)}]"], env, log).start()
    try:
        rospy.wait_for_service(MANAGER + "/command", 60.0)
        yield proc
    finally:
        proc.stop()


@pytest.fixture(scope="module")
def smi(manager):
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    interface = SkillManagerInterface(MANAGER, "test_original_libraries")
    interface.progress = []
    interface.set_monitor_cb(interface.progress.append)
    yield interface
    interface.shutdown()


@pytest.fixture(scope="module")
def wmi(wm_server):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return WorldModelInterface("test_original_libraries")


def run(smi, name, timeout=30.0, **params):
    """Runs a skill to its end; returns the root's last SkillProgress and the task's last tree as text."""
    skill = smi.get_skill(name)
    assert skill is not None, f"{name} is not offered by {MANAGER}: {sorted(smi.get_skill_list(update=True))}"
    for key, value in params.items():
        skill.ph.specify(key, value)
    tid = smi.execute(skill_list=[skill])
    assert tid >= 0, f"{MANAGER} refused {name}"
    end = smi.wait_for_task(tid, timeout)
    assert end is not None, f"{name} did not end within {timeout} s"
    last = [m for m in smi.progress if m.progress and m.progress[0].task_id == tid][-1]
    tree = "\n".join(f"{p.label}: state {p.state} ({p.progress_code}) {p.progress_message}" for p in last.progress)
    return end, tree


def test_every_skill_of_the_original_libraries_is_offered(smi):
    assert set(SKILLS) <= set(smi.get_skill_list(update=True))


@pytest.mark.parametrize("name", ["test_skill_sequence", "test_skill_parallel", "test_skill_sequence_of_parallels"])
def test_compound_skills_over_the_counting_primitive_succeed(smi, name):
    end, tree = run(smi, name)
    assert end.state == end.SUCCESS and end.progress_code == 1, tree


def test_template_compound_skill_with_a_required_element_param(smi, wmi):
    from skiros2_world_model.ros.world_model_interface import Element

    pose = Element("skiros:TransformationPose", "goal_pose")
    pose.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    pose = wmi.add_element(pose)
    end, tree = run(smi, "my_skill", WorldModelObject=pose)
    assert end.state == end.SUCCESS, tree


def test_fake_pick_and_place_ground_the_inferred_container_and_gripper(smi, wmi):
    from skiros2_world_model.ros.world_model_interface import Element

    robot = wait_for(lambda: wmi.resolve_element(Element("cora:Robot", "skiros:test_robot")))
    arm = next(wmi.get_element(r["dst"]) for r in robot.getRelations("-1", "skiros:hasA")
               if wmi.get_element(r["dst"]).type == "rparts:ArmDevice")
    gripper = next(wmi.get_element(r["dst"]) for r in arm.getRelations("-1", "skiros:hasA")
                   if wmi.get_element(r["dst"]).type == "rparts:GripperEffector")
    start_box, target_box = (Element("skiros:LargeBox", label) for label in ("start_box", "target_box"))
    for box in (start_box, target_box):
        box.addRelation("skiros:Scene-0", "skiros:contain", "-1")
        wmi.add_element(box)
    starter = Element("skiros:Starter", "starter")
    starter.addRelation(start_box.id, "skiros:contain", "-1")
    starter = wmi.add_element(starter)

    end, tree = run(smi, "pick_fake", Object=starter, Arm=arm)
    assert end.state == end.SUCCESS, tree
    assert wmi.get_relations(gripper.id, "skiros:contain", starter.id), "the gripper does not hold the starter"
    assert not wmi.get_relations(start_box.id, "skiros:contain", starter.id)

    end, tree = run(smi, "place_fake", PlacingLocation=target_box, Arm=arm)
    assert end.state == end.SUCCESS, tree
    assert wmi.get_relations(target_box.id, "skiros:contain", starter.id), "the starter is not in the target box"
    assert wmi.get_element(gripper.id).getProperty("skiros:ContainerState").value == "Empty"
