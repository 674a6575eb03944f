"""Two skill managers (robots) on one world model: each registers its own robot and skills, and each task runs
on its own manager's robot (the implicit Robot parameter), never on the other's."""

import threading

import pytest

ROBOTS = {"/test_robot": "skiros:test_robot", "/second_robot": "skiros:second_robot"}
SKILLS = ["who_am_i", "use_arm", "spin", "fly"]


@pytest.fixture(scope="module")
def managers(wm_server, helpers, ros_node):
    nodes = {name: helpers.skill_manager(ros_node, wm_server.logs, name.strip("/"), skills=SKILLS) for name in ROBOTS}
    errors = []

    def start(name):
        try:
            nodes[name].start([name + "/get_skills", name + "/command"])
        except Exception as exc:  # reported below, from the test thread
            errors.append(exc)

    threads = [threading.Thread(target=start, args=(name,)) for name in ROBOTS]  # both boot at the same time
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    try:
        assert not errors, errors
        yield nodes
    finally:
        for n in nodes.values():
            n.stop()


@pytest.fixture(scope="module")
def wmi(wm_server):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return WorldModelInterface("test_multi_robot")


@pytest.fixture(scope="module")
def layer(managers):
    from skiros2_skill.ros.skill_layer_interface import SkillLayerInterface

    layer = SkillLayerInterface("tests", period=0.5)
    assert layer.wait_for_agents(10.0, list(ROBOTS))
    from skiros2_common.testing import wait_for

    before = {name: node.output().count("debug on") for name, node in managers.items()}
    layer.set_debug(True)
    assert wait_for(lambda: all(node.output().count("debug on") > before[name] for name, node in managers.items()))
    yield layer
    layer.set_debug(False)
    layer.shutdown()


def robot_element(wmi, name):
    from skiros2_world_model.ros.world_model_interface import Element

    return wmi.resolve_element(Element("cora:Robot", ROBOTS[name]))


def test_each_manager_registers_its_own_robot_and_skills(managers, wmi):
    robots = {name: robot_element(wmi, name) for name in ROBOTS}
    assert robots["/test_robot"].id != robots["/second_robot"].id
    for name, robot in robots.items():
        assert robot.getProperty("skiros:SkillMgr").value == name
        skills = [wmi.get_element(r["dst"]) for r in robot.getRelations(subj="-1", pred="skiros:hasSkill")]
        assert sorted(s.label for s in skills) == sorted(SKILLS)
    arm = wmi.get_element(robots["/second_robot"].getRelation(subj="-1", pred="skiros:hasA")["dst"])
    assert arm.label == "skiros:second_arm"


def test_layer_interface_routes_by_robot_element(layer, wmi):
    # issue #46: a command for the second robot must reach the second manager
    for name in ROBOTS:
        agent = layer.get_agent(robot_element(wmi, name))
        assert agent is not None and agent.name == name


def test_each_task_grounds_its_own_robot_and_devices(layer, wmi):
    import skiros2_common.ros.utils as utils

    progress = {name: [] for name in ROBOTS}
    for name in ROBOTS:
        layer.get_agent(name).set_monitor_cb(progress[name].append)
    ids = {}
    for _ in range(3):  # interleaved, several times
        for name in ROBOTS:
            agent = layer.get_agent(name)
            ids.setdefault(name, []).append(agent.execute(skill_list=[agent.get_skill("use_arm"),
                                                                      agent.get_skill("who_am_i")]))
    for name in ROBOTS:
        robot = robot_element(wmi, name)
        arm = robot.getRelation(subj="-1", pred="skiros:hasA")["dst"]
        agent = layer.get_agent(name)
        for tid in ids[name]:
            final = agent.wait_for_task(tid, 10.0)
            assert final is not None and final.state == 1, (name, tid)
            assert final.robot == name
            last = [m for m in progress[name] if m.progress[0].task_id == tid][-1]
            use_arm = next(p for p in last.progress if p.label == "use_arm")
            who = next(p for p in last.progress if p.label == "who_am_i")
            assert use_arm.progress_message == f"robot={robot.id} arm={arm}"
            assert who.progress_message == f"robot={robot.id} label={ROBOTS[name]}"
            assert utils.deserializeParamMap(use_arm.params)["Robot"].value.id == robot.id
            assert utils.deserializeParamMap(use_arm.params)["Arm"].value.id == arm


def test_a_failing_robot_condition_never_takes_the_other_robot(layer, wmi):
    flyer = robot_element(wmi, "/second_robot")
    flyer.setProperty("skiros:CanFly", True)
    wmi.update_element_properties(flyer)
    second = layer.get_agent("/second_robot")
    final = second.wait_for_task(second.execute(skill_list=[second.get_skill("fly")]), 10.0)
    assert final is not None and final.state == 1
    first = layer.get_agent("/test_robot")
    progress = []
    first.set_monitor_cb(progress.append)
    tid = first.execute(skill_list=[first.get_skill("fly")])
    final = first.wait_for_task(tid, 10.0)
    fly = [p for m in progress if m.progress[0].task_id == tid for p in m.progress if p.label == "fly"]
    assert final is not None and final.state == 2, [p.progress_message for p in fly]
    assert "CanFly" in fly[-1].progress_message and "flown" not in fly[-1].progress_message


def test_commands_reach_only_their_manager(layer):
    first, second = layer.get_agent("/test_robot"), layer.get_agent("/second_robot")
    a = first.execute(skill_list=[first.get_skill("spin")])
    b = second.execute(skill_list=[second.get_skill("spin")])
    assert a >= 0 and b >= 0
    assert first.preempt_one(a) == a
    assert first.wait_for_task(a, 3.0).progress_code == -1
    assert second.wait_for_task(b, 0.5) is None  # still running on the other manager
    assert second.preempt_all()
    assert second.wait_for_task(b, 3.0) is not None


def test_cli_with_two_managers(managers, ros_node, wmi):
    import subprocess

    def cli(*args):
        return subprocess.run(["rosrun", "skiros2_skill", "skill", *args], capture_output=True, text=True,
                              timeout=60, env=ros_node.env)

    out = cli("list")
    assert out.returncode == 0 and "/second_robot (4 skills)" in out.stdout and "/test_robot (4 skills)" in out.stdout
    out = cli("run", "who_am_i")
    assert out.returncode == 2 and "several managers have 'who_am_i'" in out.stderr and "--manager" in out.stderr
    out = cli("run", "who_am_i", "--manager", "second_robot")
    second = robot_element(wmi, "/second_robot")
    assert out.returncode == 0 and f"robot={second.id} label=skiros:second_robot" in out.stdout, out.stdout
