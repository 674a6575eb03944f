"""The skill manager node over ROS: one world model server and the manager /test_robot (child processes) serve
the module; the test process is a ROS node on the session's roscore.

Covers: ~get_skills; registration of the robot and its skills in the world model (removed at shutdown); start by
service with progress on ~monitor until the root ends; preempt, pause/resume, tick_once; two tasks at once with
separate blackboards; an exception in a skill; refused commands; the README's rosservice recipes; discovery and
the client interfaces; the ``skill`` CLI; a library that fails to load.
"""

import json
import os
import re
import subprocess
import time

import pytest

from skiros2_common.testing import wait_for

README = os.path.join(os.path.dirname(__file__), "..", "..", "README.md")
MANAGER = "/test_robot"


@pytest.fixture(scope="module")
def manager(wm_server, helpers, ros_node):
    node = helpers.skill_manager(ros_node, wm_server.logs, "test_robot")
    node.start([MANAGER + "/get_skills", MANAGER + "/command"])
    yield node
    node.stop()


@pytest.fixture(scope="module")
def wmi(wm_server):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return WorldModelInterface("test_skill_manager")


@pytest.fixture
def monitor(manager, helpers):
    m = helpers.Monitor(MANAGER)
    yield m
    m.close()


@pytest.fixture(scope="module")
def command(manager):
    import rospy

    import skiros2_msgs.srv as srvs

    return rospy.ServiceProxy(MANAGER + "/command", srvs.SkillCommand)


@pytest.fixture(autouse=True)
def no_task_left(request):
    """Preempts whatever a test left running, so that a failure does not spill into the next tests."""
    command = request.getfixturevalue("command") if "manager" in request.fixturenames else None
    yield
    if command is not None:
        try:
            command(request_msg("preempt", -1))
        except Exception:  # noqa: BLE001 - the manager may be restarting (shutdown test)
            pass


@pytest.fixture(scope="module")
def smi(manager):
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    return SkillManagerInterface(MANAGER, "tests")


def param(key, type_, *values):
    import skiros2_msgs.msg as msgs

    return msgs.Param(param=json.dumps({"key": key, "type": type_, "values": list(values)}))


def skill(type_, name, *params):
    import skiros2_msgs.msg as msgs

    return msgs.ResourceDescription(type=type_, name=name, params=list(params))


def request(action, execution_id=-1, *skills):
    import skiros2_msgs.srv as srvs

    return srvs.SkillCommandRequest(author="tests", action=action, execution_id=execution_id, skills=list(skills))


request_msg = request


def labels(msg):
    return [p.label for p in msg.progress]


# --- ~get_skills and registration ----------------------------------------------------------------
def test_get_skills_lists_the_skills_with_their_params(manager, helpers):
    import rospy

    import skiros2_common.ros.utils as utils
    import skiros2_msgs.srv as srvs

    res = rospy.ServiceProxy(MANAGER + "/get_skills", srvs.ResourceGetDescriptions)()
    names = [s.name for s in res.list]
    assert names == helpers.SKILLS + helpers.STD_SKILLS
    by_name = {s.name: s for s in res.list}
    assert by_name["wait"].type == "skiros:Wait"
    params = utils.deserializeParamMap(by_name["wait"].params)
    assert params["Duration"].value == 0.0 and params["Duration"].dataType() is float
    assert params["Robot"].value.type == "sumo:Agent"
    typed = utils.deserializeParamMap(by_name["typed"].params)
    assert set(typed) == {"Number", "Count", "Flag", "Text", "Table", "Object", "Robot"}


def test_robot_and_its_skills_are_in_the_world_model(manager, wmi):
    from skiros2_world_model.ros.world_model_interface import Element

    robot = wmi.resolve_element(Element("cora:Robot", "skiros:test_robot"))
    assert robot is not None, "the robot element is not in the world model"
    assert robot.getProperty("skiros:SkillMgr").value == MANAGER  # the name discovery uses
    assert wmi.get_relations("skiros:Scene-0", "skiros:contain", robot.id)
    # devices from the template, recursively (hasA), and the start location
    arm_ids = [r["dst"] for r in robot.getRelations(subj="-1", pred="skiros:hasA")]
    assert len(arm_ids) == 1
    arm = wmi.get_element(arm_ids[0])
    assert arm.type == "rparts:ArmDevice" and arm.label == "skiros:test_arm"
    assert {wmi.get_element(r["dst"]).type for r in arm.getRelations(subj="-1", pred="skiros:hasA")} == {
        "rparts:GripperEffector", "skiros:DepthCamera"}
    at = robot.getRelations(subj="-1", pred="skiros:at")
    assert len(at) == 1 and wmi.get_element(at[0]["dst"]).type == "skiros:Location"
    # one skill element per implementation, with its params and conditions
    skills = {wmi.get_element(r["dst"]).label: wmi.get_element(r["dst"])
              for r in robot.getRelations(subj="-1", pred="skiros:hasSkill")}
    assert set(skills) == {"stamp", "spin", "boom", "who_am_i", "use_arm", "put", "report", "hold", "typed",
                           "bench_tree", "wait", "wm_set_properties"}
    use_arm = skills["use_arm"]
    assert use_arm.type == "skiros:UseArm"
    params = {wmi.get_element(r["dst"]).label: wmi.get_element(r["dst"])
              for r in use_arm.getRelations(subj="-1", pred="skiros:hasParam")}
    assert set(params) == {"Arm", "Robot"}
    assert params["Arm"].type == "skiros:Parameter"
    assert params["Arm"].getProperty("skiros:DataType").value == "rparts:ArmDevice"
    pre = [wmi.get_element(r["dst"]) for r in use_arm.getRelations(subj="-1", pred="skiros:hasPreCondition")]
    assert [(c.type, c.label) for c in pre] == [("skiros:ConditionRelation", "RobotHasArm")]
    # the class chain skiros:Skill > package > module > type
    assert wmi.get_super_class("skiros:UseArm") == "skiros:Primitives"
    assert wmi.get_super_class("skiros:Primitives") == "skiros:Skiros2SkillRosTestLib"
    assert wmi.get_super_class("skiros:Skiros2SkillRosTestLib") == "skiros:Skill"
    assert wmi.get_super_class("skiros:Wait") == "skiros:UtilityPrimitives"
    assert wmi.get_super_class("skiros:UtilityPrimitives") == "skiros:Skiros2StdSkills"
    assert "skiros:BenchTree" in wmi.get_sub_classes("skiros:Skill")


# --- start, progress, preempt, pause, tick_once --------------------------------------------------
def test_start_by_service_progress_until_the_root_ends(command, monitor):
    res = command(request("start", -1, skill("skiros:Hold", "hold", param("Ticks", "int", 3))))
    assert res.ok and res.execution_id >= 0
    tid = res.execution_id
    end = monitor.wait_end(tid)
    assert end is not None, f"no end of task {tid}: {monitor.by_task.get(tid)}"
    msgs = monitor.by_task[tid]
    assert all(p.task_id == tid for m in msgs for p in m.progress)  # one task per message
    root = end.progress[0]
    assert root.parent_id == -1 and root.type == ":Root" and root.label == f"task_{tid}" and root.id == tid
    assert root.robot == MANAGER
    assert root.progress_code == 1 and root.state == 1 and root.progress_message == "End"
    hold = monitor.node(end, "hold")
    assert hold.type == "skiros:Hold" and hold.parent_id == tid and hold.state == 1
    assert hold.progress_message == "held 3"
    assert [monitor.node(m, "hold").progress_message for m in msgs] == ["holding 1", "holding 2", "held 3"]


def test_preempt_a_long_running_task(command, monitor):
    res = command(request("start", -1, skill("skiros:Spin", "spin")))
    tid = res.execution_id
    assert res.ok
    assert monitor.wait(lambda: len(monitor.by_task.get(tid, [])) >= 3)
    t0 = time.monotonic()
    res = command(request("preempt", tid))
    assert res.ok and res.execution_id == tid  # the id acted on (the original answered None)
    assert time.monotonic() - t0 < 2.0
    end = monitor.wait_end(tid, 3.0)
    assert end is not None
    root = end.progress[0]
    assert root.state == 2 and root.progress_code == -1
    spin = monitor.node(end, "spin")
    assert spin.state == 2 and spin.progress_message.startswith("Preempted at tick")


def test_preempt_the_std_wait_skill(command, monitor):
    res = command(request("start", -1, skill("skiros:Wait", "wait", param("Duration", "float", 100.0))))
    tid = res.execution_id
    assert monitor.wait(lambda: len(monitor.by_task.get(tid, [])) >= 2)
    assert command(request("preempt", tid)).execution_id == tid
    end = monitor.wait_end(tid, 3.0)
    assert end is not None and abs(end.progress[0].progress_code) == 1


def test_pause_and_resume(command, monitor):
    tid = command(request("start", -1, skill("skiros:Spin", "spin"))).execution_id
    assert monitor.wait(lambda: len(monitor.by_task.get(tid, [])) >= 2)
    res = command(request("pause", tid))
    assert res.ok and res.execution_id == tid
    time.sleep(0.2)
    n = len(monitor.by_task[tid])
    tick = monitor.node(monitor.by_task[tid][-1], "spin").progress_message
    time.sleep(0.5)
    later = monitor.by_task[tid][n:]
    assert len(later) <= 1  # at most the once-a-second heartbeat of a paused task
    assert all(monitor.node(m, "spin").progress_message == tick for m in later)
    res = command(request("start", tid))  # start with an id resumes
    assert res.ok and res.execution_id == tid
    assert monitor.wait(lambda: len(monitor.by_task[tid]) >= n + 5, 3.0)
    assert monitor.node(monitor.by_task[tid][-1], "spin").progress_message != tick
    command(request("preempt", tid))
    assert monitor.wait_end(tid, 3.0)


def test_tick_once(command, monitor):
    res = command(request("tick_once", -1, skill("skiros:Spin", "spin")))
    assert res.ok
    tid = res.execution_id
    assert monitor.wait(lambda: monitor.by_task.get(tid))
    time.sleep(0.3)
    ticks = [monitor.node(m, "spin").progress_message for m in monitor.by_task[tid]]
    assert set(ticks) == {"tick 1"}  # one tick, then paused (heartbeats repeat it)
    assert command(request("tick_once", tid)).execution_id == tid
    assert monitor.wait(lambda: monitor.node(monitor.by_task[tid][-1], "spin").progress_message == "tick 2", 2.0)
    time.sleep(0.3)
    assert monitor.node(monitor.by_task[tid][-1], "spin").progress_message == "tick 2"
    command(request("preempt", tid))
    assert monitor.wait_end(tid, 3.0)


def test_two_tasks_at_once_have_separate_blackboards(command, monitor):
    a = command(request("start", -1, skill("skiros:Put", "put", param("Value", "int", 7)),
                        skill("skiros:Hold", "hold", param("Ticks", "int", 10)),
                        skill("skiros:Report", "report"))).execution_id
    assert monitor.wait(lambda: any(monitor.node(m, "put").state == 1 for m in monitor.by_task.get(a, [])))
    b = command(request("start", -1, skill("skiros:Hold", "hold", param("Ticks", "int", 2)),
                        skill("skiros:Report", "report"))).execution_id
    assert a != b
    end_b = monitor.wait_end(b)
    end_a = monitor.wait_end(a)
    assert end_a is not None and end_b is not None
    assert monitor.node(end_a, "report").progress_message == "Shared=7"
    assert monitor.node(end_b, "report").progress_message == "Shared=None"  # task a's blackboard is not b's
    # b ran while a was running, and every message carries one task's tree only
    assert monitor.by_task[b][0].progress[0].task_id == b
    assert len(monitor.by_task[a][-1].progress) == 4 and len(end_b.progress) == 3


def test_an_exception_in_execute_fails_the_task_and_the_manager_lives_on(command, monitor, manager):
    tid = command(request("start", -1, skill("skiros:Boom", "boom"))).execution_id
    end = monitor.wait_end(tid)
    assert end is not None and end.progress[0].state == 2 and end.progress[0].progress_code == -1
    boom = monitor.node(end, "boom")
    assert boom.state == 2 and "boom in execute" in boom.progress_message and boom.progress_code == -405
    assert manager.alive()
    again = command(request("start", -1, skill("skiros:Hold", "hold", param("Ticks", "int", 1)))).execution_id
    assert monitor.wait_end(again).progress[0].state == 1


def test_refused_commands_answer_not_ok_and_log_why(command, manager, helpers):
    cases = [
        (request("jump"), "unknown action 'jump'"),
        (request("start", -1), "no skills to start"),
        (request("start", -1, skill("skiros:Nothing", "nothing")), "no implementation 'nothing'"),
        (request("start", -1, skill("skiros:Nothing", "")), "skiros:Nothing is not available"),
        (request("start", -1, skill("skiros:Wait", "wait", param("Duratio", "float", 1.0))),
         "'Duratio' is not a parameter of skiros:Wait:wait"),
        (request("start", -1, skill("skiros:Wait", "wait", param("Duration", "str", "long"))),
         "parameter 'Duration' of skiros:Wait:wait takes float"),
        (request("pause", 31000), "no task 31000"),
        (request("start", 31000), "no task 31000"),
    ]
    import skiros2_msgs.msg as msgs

    bad_json = skill("skiros:Wait", "wait")
    bad_json.params = [msgs.Param(param="{not json")]
    cases.append((request("start", -1, bad_json), "malformed param JSON"))
    for req, reason in cases:
        res = command(req)
        assert not res.ok and res.execution_id == -1, req
        assert helpers.until(lambda r=reason: r in manager.output(), 3.0), f"no log line with {reason!r}"


def test_a_skill_type_is_enough_and_a_name_without_type_too(command, monitor):
    tid = command(request("start", -1, skill("Hold", "", param("Ticks", "int", 1)))).execution_id
    assert monitor.wait_end(tid).progress[0].state == 1
    tid = command(request("start", -1, skill("", "hold", param("Ticks", "int", 1)))).execution_id
    assert monitor.wait_end(tid).progress[0].state == 1


def test_debug_puts_the_params_in_the_progress(manager, smi, command, monitor):
    import skiros2_common.ros.utils as utils

    def switched(word):
        before = manager.output().count(f"debug {word}")
        return lambda: manager.output().count(f"debug {word}") > before

    debug_on = switched("on")
    smi.set_debug(True)
    try:
        assert wait_for(debug_on)
        tid = command(request("start", -1, skill("skiros:WhoAmI", "who_am_i"))).execution_id
        end = monitor.wait_end(tid)
        node = monitor.node(end, "who_am_i")
        params = utils.deserializeParamMap(node.params)
        assert params["Robot"].value.label == "skiros:test_robot"
        assert node.progress_message == f"robot={params['Robot'].value.id} label=skiros:test_robot"
    finally:
        debug_off = switched("off")
        smi.set_debug(False)
    assert wait_for(debug_off)
    tid = command(request("start", -1, skill("skiros:WhoAmI", "who_am_i"))).execution_id
    assert monitor.node(monitor.wait_end(tid), "who_am_i").params == []


# --- the README's rosservice recipes -------------------------------------------------------------
def _readme_recipes():
    with open(README) as f:
        text = f.read()
    section = text.split("## Starting a skill with rosservice call", 1)[1]
    blocks = re.findall(r"```bash\n(.*?)```", section, re.S)
    return [b.strip() for b in blocks if b.startswith("rosservice call /test_robot/command") and "execution_id: -1" in b]


def test_the_readme_rosservice_recipes_start_skills(manager, monitor, ros_node):
    recipes = _readme_recipes()
    assert len(recipes) == 2, recipes
    for recipe in recipes:
        out = subprocess.run(["bash", "-c", recipe], capture_output=True, text=True, timeout=60, env=ros_node.env)
        assert out.returncode == 0, out.stderr
        found = re.search(r"ok: True\s+execution_id: (\d+)", out.stdout)
        assert found, out.stdout + out.stderr
        tid = int(found.group(1))
        end = monitor.wait_end(tid, 10.0)
        assert end is not None and end.progress[0].state == 1, [p.progress_message for p in end.progress]


def test_the_readme_control_recipes(manager, command, monitor, ros_node):
    with open(README) as f:
        section = f.read().split("## Starting a skill with rosservice call", 1)[1]
    lines = [ln.split("#")[0].strip() for ln in re.findall(r"^rosservice call .*$", section, re.M)
             if "execution_id: 12" in ln]
    assert [ln.split('action: "')[1].split('"')[0] for ln in lines] == ["pause", "start", "preempt"]
    tid = command(request("start", -1, skill("skiros:Spin", "spin"))).execution_id
    assert monitor.wait(lambda: monitor.by_task.get(tid))
    for ln in lines:
        out = subprocess.run(["bash", "-c", ln.replace("execution_id: 12", f"execution_id: {tid}")],
                             capture_output=True, text=True, timeout=60, env=ros_node.env)
        assert out.returncode == 0 and f"execution_id: {tid}" in out.stdout, out.stdout + out.stderr
    assert monitor.wait_end(tid, 3.0)


# --- client interfaces and discovery -------------------------------------------------------------
def test_skill_manager_interface(smi):
    assert smi.name == MANAGER
    assert "wait" in smi.skills
    assert smi.task is None or isinstance(smi.task, int)
    hold = smi.get_skill("hold")
    hold.ph["Ticks"].value = 4
    tid = smi.execute(skill_list=[hold])
    assert tid >= 0
    final = smi.wait_for_task(tid, 5.0)
    assert final is not None and final.state == 1
    spin = smi.get_skill("Spin")  # by type when only one implementation has it
    tid = smi.execute(skill_list=[spin])
    assert smi.wait_for_task(tid, 0.3) is None
    assert tid in smi.tasks and smi.tasks == [tid] and smi.task == tid
    assert 15.0 < smi.get_tick_rate() < 35.0
    assert smi.pause_one(tid) == tid
    assert smi.preempt_one() == tid  # the first (only) task
    assert smi.wait_for_task(tid, 3.0).progress_code == -1
    assert smi.task is None and smi.preempt_one() == -1  # no IndexError when there is no task (#93)
    assert smi.get_skill("nothing") is None
    assert smi.execute(skill_list=[smi.get_skill("boom").__class__(MANAGER, "skiros:Nothing", "x")]) == -1


def test_skill_layer_interface_finds_the_manager_and_its_robot(manager, wmi):
    from skiros2_skill.ros.skill_layer_interface import SkillLayerInterface
    from skiros2_world_model.ros.world_model_interface import Element

    layer = SkillLayerInterface("tests", period=0.5)
    try:
        assert layer.wait_for_agents(5.0, [MANAGER])
        assert layer.has_changes and not layer.has_changes
        assert layer.agent.name == MANAGER
        assert layer.get_agent("test_robot") is layer.get_agent(MANAGER)
        robot = wmi.resolve_element(Element("cora:Robot", "skiros:test_robot"))
        assert layer.get_agent(robot) is layer.get_agent(MANAGER)  # via skiros:SkillMgr (the original failed)
        assert layer.get_agent("nobody") is None and layer.get_agent(Element("cora:Robot", "x")) is None
        assert layer.get_skill_owner("wait") == [layer.get_agent(MANAGER)]
        assert MANAGER in layer.print_state()
    finally:
        layer.shutdown()


def test_no_manager_known_gives_none_not_stopiteration(ros_node):
    from skiros2_skill.ros.skill_layer_interface import SkillLayerInterface
    from skiros2_skill.ros.skill_manager_interface import SkillManagerError, SkillManagerInterface

    layer = SkillLayerInterface("tests", period=0.2, ns="no_skill_managers_here")
    try:
        assert not layer.wait_for_agents(0.5)
        assert layer.agent is None and layer.get_agent("/test_robot") is None and not layer.has_active_agents()
    finally:
        layer.shutdown()
    with pytest.raises(SkillManagerError, match="/nobody did not answer"):
        SkillManagerInterface("nobody", timeout=0.2)


# --- the skill CLI -------------------------------------------------------------------------------
def _skill_cli(env, *args, timeout=60):
    return subprocess.run(["rosrun", "skiros2_skill", "skill", *args], capture_output=True, text=True,
                          timeout=timeout, env=env)


def test_cli_list(manager, ros_node):
    out = _skill_cli(ros_node.env, "list")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith(f"{MANAGER} (12 skills)")
    assert re.search(r"^  wait \(skiros:Wait\)$", out.stdout, re.M)
    assert re.search(r"^      Duration\s+float\s+Required\s+= 0.0\s+seconds to wait$", out.stdout, re.M)
    assert re.search(r"^      Object\s+Element\s+Optional\s+= sumo:Object$", out.stdout, re.M)
    assert _skill_cli(ros_node.env, "list", "--manager", "test_robot").returncode == 0
    bad = _skill_cli(ros_node.env, "list", "--manager", "nobody", "--wait", "0.3")
    assert bad.returncode == 2 and "/nobody did not answer" in bad.stderr


def test_cli_run_success_failure_and_usage_errors(manager, ros_node, wmi):
    out = _skill_cli(ros_node.env, "run", "hold", "Ticks=2")
    assert out.returncode == 0, out.stdout + out.stderr
    lines = out.stdout.splitlines()
    assert re.match(r"task \d+ on /test_robot: skiros:Hold:hold Ticks=2", lines[0])
    assert "hold: Running (1) holding 1" in out.stdout and "hold: Success (2) held 2" in out.stdout
    assert re.match(r"task \d+: Success", lines[-1])
    out = _skill_cli(ros_node.env, "run", "boom", "Text=it broke")
    assert out.returncode == 1 and "Failure" in out.stdout and "it broke" in out.stdout
    for args, message in [(("run", "hold", "Tics=2"), "'Tics' is not a parameter of hold"),
                          (("run", "hold", "Ticks=two"), "Ticks: 'two' is not a int"),
                          (("run", "nothing"), "no skill 'nothing'"),
                          (("run", "typed", "Object=skiros:Product-999"), "no element 'skiros:Product-999'"),
                          (("run", "hold", "Ticks"), "'Ticks' is not Key=value"),
                          (("jump",), "invalid choice")]:
        out = _skill_cli(ros_node.env, *args)
        assert out.returncode == 2 and message in out.stderr, (args, out.stdout, out.stderr)


def test_cli_values_are_parsed_by_type(manager, ros_node, wmi):
    from skiros2_world_model.ros.world_model_interface import Element

    robot = wmi.resolve_element(Element("cora:Robot", "skiros:test_robot"))
    out = _skill_cli(ros_node.env, "run", "typed", "Number=2", "Count=5", "Flag=yes", "Text=a b",
                     'Table={"k": [1, 2]}', f"Object={robot.id}")
    assert out.returncode == 0, out.stdout + out.stderr
    assert (f"Number=2.0 Count=5 Flag=True Text='a b' Table={{'k': [1, 2]}} Object={robot.id}") in out.stdout
    out = _skill_cli(ros_node.env, "run", "typed", "Object=skiros:test_robot", "--quiet")  # by label
    assert out.returncode == 0 and out.stdout.count("\n") == 2, out.stdout + out.stderr
    out = _skill_cli(ros_node.env, "run", "typed", "Number=1", "Flag=maybe")
    assert out.returncode == 2 and "not a bool" in out.stderr


def test_cli_timeout_and_stop(manager, ros_node, smi):
    out = _skill_cli(ros_node.env, "run", "spin", "--timeout", "0.5")
    assert out.returncode == 1 and "timeout after 0.5 s, preempted" in out.stdout
    run = subprocess.Popen(["rosrun", "skiros2_skill", "skill", "run", "spin"], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, env=ros_node.env)
    try:
        import rospy  # noqa: F401

        deadline = time.monotonic() + 20
        while not smi.tasks and time.monotonic() < deadline:
            time.sleep(0.05)
        tid = smi.task
        assert tid is not None
        out = _skill_cli(ros_node.env, "stop", str(tid))
        assert out.returncode == 0 and f"preempted task {tid}" in out.stdout, out.stdout + out.stderr
        stdout, _ = run.communicate(timeout=20)
        assert run.returncode == 1 and f"task {tid}: Failure" in stdout
    finally:
        if run.poll() is None:
            run.kill()
    assert _skill_cli(ros_node.env, "stop", "31000").returncode == 1
    assert _skill_cli(ros_node.env, "stop").returncode == 0


# --- loading errors, shutdown --------------------------------------------------------------------
def test_a_library_or_skill_that_fails_to_load_is_named_and_the_node_runs(wm_server, helpers, ros_node, wmi):
    import rospy

    import skiros2_msgs.srv as srvs
    from skiros2_world_model.ros.world_model_interface import Element

    node = helpers.skill_manager(ros_node, wm_server.logs, "broken_robot", skills=["hold", "no_such_skill"],
                                 libraries=["skiros2_skill_ros_test_lib", "no_such_library"])
    node.start(["/broken_robot/get_skills", "/broken_robot/command"])
    try:
        res = rospy.ServiceProxy("/broken_robot/get_skills", srvs.ResourceGetDescriptions)()
        assert [s.name for s in res.list] == ["hold"]
        out = node.output()
        assert "Cannot load the skill library 'no_such_library'" in out and "PYTHONPATH" in out
        assert "Cannot add the skill 'no_such_skill'" in out and "Check skill_list" in out
        assert "NOT loaded: no_such_library, no_such_skill" in out
        assert "Traceback" not in out
        assert "no template individual skiros:broken_robot" in out  # a bare robot
        robot = wmi.resolve_element(Element("cora:Robot", "skiros:broken_robot"))
        assert robot is not None and robot.getProperty("skiros:SkillMgr").value == "/broken_robot"
        assert node.alive()
    finally:
        node.stop()


def test_shutdown_removes_the_skills_and_a_restart_reuses_the_robot(manager, wmi, helpers):
    from skiros2_world_model.ros.world_model_interface import Element, WmException

    robot = wmi.resolve_element(Element("cora:Robot", "skiros:test_robot"))
    skills = [r["dst"] for r in robot.getRelations(subj="-1", pred="skiros:hasSkill")]
    params = [r["dst"] for s in skills for r in wmi.get_element(s).getRelations(subj="-1", pred="skiros:hasParam")]
    assert len(skills) == 12 and params
    assert manager.stop() == 0
    after = wmi.get_element(robot.id)  # the robot stays
    assert not after.getRelations(subj="-1", pred="skiros:hasSkill")
    for eid in skills + params:
        with pytest.raises(WmException):
            wmi.get_element(eid)
    manager.start([MANAGER + "/get_skills", MANAGER + "/command"])
    again = wmi.resolve_elements(Element("cora:Robot", "skiros:test_robot"))
    assert [e.id for e in again] == [robot.id]  # reused, not instanciated twice
    assert len(again[0].getRelations(subj="-1", pred="skiros:hasSkill")) == 12
    assert "Found robot" in manager.output()


def test_without_a_world_model_the_node_exits_with_a_clear_message(wm_server, helpers, ros_node):
    node = helpers.skill_manager(ros_node, wm_server.logs, "lonely_robot", skills=["hold"],
                                 extra=["__ns:=/elsewhere", "_wm_timeout:=1.0"])  # looks for /elsewhere/wm/get
    node.start()
    try:
        assert helpers.until(lambda: not node.alive(), 30.0)
        assert node.proc.proc.returncode == 1
        out = node.output()
        assert "/elsewhere/lonely_robot cannot start" in out and "/elsewhere/wm/" in out and "is not available" in out
        assert "Traceback" not in out
    finally:
        node.stop()
