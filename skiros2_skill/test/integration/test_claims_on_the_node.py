"""The engine's claims where they run: a real skill manager node (/claims_robot), a real world model server, and the
test process as ANOTHER world-model client that changes the elements the skills use.

- A hold condition (on a property, on a relation) that stops holding because another client changed the world
  model aborts the skill, code -2, in the tick in which the change reached the manager: the skills of
  ``skiros2_skill_ros_test_lib.claims`` say in every progress message what they saw of their elements in that tick
  (the copies their conditions were checked on), so no Running tick may show the change. A change that leaves the
  condition true is seen by the running skill first, which shows that changes do reach it.
- ``ParamOptions.Lock``: while a skill that locks a device runs, the device is Busy for every client; a second task
  wanting it fails its pre condition (Idle) with a message; after the first ends the device is Idle again and a new
  task takes it (and frees it when it succeeds).
- A skill instance in its start phase (``onStart`` blocked, the task left to its thread by the ticker) is not
  given to a second task of the same skill: the second task gets another instance.
- Ctrl-C (SIGINT to its process group, as a terminal sends it) on ``skill run`` preempts the task: the manager's
  progress shows it ended by the preemption, the CLI exits 1 (its documented code) without a traceback.
"""

import json
import os
import re
import signal
import subprocess
import threading

import pytest

MANAGER = "/claims_robot"
SKILLS = ["hold_state_ok", "hold_contained", "use_device", "spin", "slow_start"]
CODE_HOLD = -2
CODE_PRECONDITION = -1
RUNNING, SUCCESS, FAILURE = 3, 1, 2


@pytest.fixture(scope="module")
def manager(wm_server, helpers, ros_node):
    """The skill manager node /claims_robot, with ``manager.command``, a proxy of its ``~command``."""
    import rospy

    import skiros2_msgs.srv as srvs

    node = helpers.skill_manager(ros_node, wm_server.logs, "claims_robot", skills=SKILLS,
                                 libraries=["skiros2_skill_ros_test_lib"])
    node.start([MANAGER + "/get_skills", MANAGER + "/command"])
    node.command = rospy.ServiceProxy(MANAGER + "/command", srvs.SkillCommand)
    yield node
    node.stop()


@pytest.fixture
def monitor(manager, helpers):
    m = helpers.Monitor(MANAGER)
    yield m
    m.close()
    manager.command(request("preempt", -1))  # so that a failed test does not spill into the next ones


@pytest.fixture
def other(wm_server):
    client = OtherClient()
    yield client
    client.close()


class OtherClient:
    """The test as another world-model client: it reads and writes through the server (no cache) and sees the
    world model's ``/wm/monitor`` messages, the ones the skill manager gets."""

    def __init__(self):
        import rospy

        import skiros2_msgs.msg as msgs
        from skiros2_common.ros.graph import wait_for_subscription
        from skiros2_world_model.ros.world_model_interface import WorldModelInterface

        self.wmi = WorldModelInterface("claims_tests")
        self.messages = []
        self._cond = threading.Condition()
        self.sub = rospy.Subscriber("/wm/monitor", msgs.WmMonitor, self._on_msg, queue_size=1000)
        assert wait_for_subscription(self.sub, "/wm", 10.0), "/wm/monitor did not connect"

    def _on_msg(self, msg):
        with self._cond:
            self.messages.append(msg)
            self._cond.notify_all()

    def wait_change(self, predicate, timeout=10.0):
        """The first /wm/monitor message that satisfies ``predicate`` (None when none comes within ``timeout``)."""
        def find():
            return next((m for m in self.messages if predicate(m)), None)
        with self._cond:
            self._cond.wait_for(lambda: find() is not None, timeout)
            return find()

    def add(self, type_, label, properties=None, inside="skiros:Scene-0"):
        """Adds an element ``inside`` another one (contained in it)."""
        from skiros2_world_model.ros.world_model_interface import Element

        e = Element(type_, label)
        for key, value in (properties or {}).items():
            e.setProperty(key, value)
        e.addRelation(inside, "skiros:contain", "-1")
        return self.wmi.add_element(e)

    def set_properties(self, eid, **properties):
        """Writes properties of ``eid`` (keys without the ``skiros:`` prefix)."""
        e = self.wmi.get_element(eid)
        for key, value in properties.items():
            e.setProperty("skiros:" + key, value)
        self.wmi.update_element_properties(e)

    def state_of(self, eid):
        return self.wmi.get_element(eid).getProperty("skiros:StateProperty").value

    def close(self):
        self.sub.unregister()


def param(key, type_, *values):
    import skiros2_msgs.msg as msgs

    return msgs.Param(param=json.dumps({"key": key, "type": type_, "values": list(values)}))


def element_param(key, element):
    return param(key, "skiros_wm::Element", {"id": element.id, "type": element.type})


def skill(type_, name, *params):
    import skiros2_msgs.msg as msgs

    return msgs.ResourceDescription(type=type_, name=name, params=list(params))


def request(action, execution_id=-1, *skills):
    import skiros2_msgs.srv as srvs

    return srvs.SkillCommandRequest(author="claims tests", action=action, execution_id=execution_id,
                                    skills=list(skills))


def start(manager, *skills):
    res = manager.command(request("start", -1, *skills))
    assert res.ok and res.execution_id >= 0, f"the manager refused {skills}"
    return res.execution_id


def node_messages(monitor, tid, label):
    """``(state, progress_code, progress_message)`` of node ``label`` in every progress message of task ``tid``."""
    out = []
    for m in list(monitor.by_task.get(tid, [])):
        node = monitor.node(m, label)
        if node is not None:
            out.append((node.state, node.progress_code, node.progress_message))
    return out


def wait_running(monitor, tid, label, text, timeout=10.0):
    """Waits until node ``label`` of task ``tid`` reported Running with ``text`` in its message."""
    return monitor.wait(lambda: any(s == RUNNING and text in m for s, _, m in node_messages(monitor, tid, label)),
                        timeout)


def shows_property(eid, key, value):
    """A predicate on /wm/monitor messages: an add/update of ``eid`` whose ``key`` holds ``value``."""
    def predicate(msg):
        for e in msg.elements:
            if e.id == eid and msg.action in ("add", "update"):
                if any(p.key == key and str(value) in p.dataValue for p in e.properties):
                    return True
        return False
    return predicate


def removes_relation(subj, pred, obj):
    """A predicate on /wm/monitor messages: the removal of the relation ``subj pred obj``."""
    def predicate(msg):
        return msg.action == "remove" and any((r.subjectId, r.predicate, r.objectId) == (subj, pred, obj)
                                              for r in msg.relation)
    return predicate


# --- hold conditions while another client changes the world model ------------------------------------
@pytest.mark.parametrize("later", [0, 1], ids=["next_tick", "one_tick_later"])
def test_a_property_hold_condition_aborts_in_the_tick_the_change_reaches_the_manager(manager, monitor, other, later):
    """``later``: ticks to wait before the change, so that it falls on ticks of either parity."""
    device = other.add("skiros:DepthCamera", "claims_camera", {"skiros:StateProperty": "Ok"})
    tid = start(manager, skill("skiros:HoldStateOk", "hold_state_ok", element_param("Device", device)))
    label = "hold_state_ok"
    assert wait_running(monitor, tid, label, "state=Ok mark=-"), node_messages(monitor, tid, label)

    # a change that leaves the condition true reaches the running skill: it goes on and shows it
    other.set_properties(device.id, ClaimsMark="first")
    assert other.wait_change(shows_property(device.id, "skiros:ClaimsMark", "first"))
    assert wait_running(monitor, tid, label, "state=Ok mark=first"), node_messages(monitor, tid, label)
    seen_at = next(m for s, _, m in node_messages(monitor, tid, label) if s == RUNNING and m.endswith("mark=first"))
    tick = int(re.match(r"tick (\d+):", seen_at).group(1))
    assert wait_running(monitor, tid, label, f"tick {tick + later}: "), node_messages(monitor, tid, label)

    # the change that makes it false: the tick that syncs it fails, no tick runs with it
    other.set_properties(device.id, StateProperty="Broken", ClaimsMark="second")
    assert other.wait_change(shows_property(device.id, "skiros:StateProperty", "Broken")), "no /wm/monitor message"
    end = monitor.wait_end(tid)
    trace = node_messages(monitor, tid, label)
    assert end is not None, f"task {tid} did not end after the hold condition stopped holding: {trace[-3:]}"
    assert end.progress[0].state == FAILURE and end.progress[0].progress_code == -1
    state, code, message = trace[-1]
    assert (state, code) == (FAILURE, CODE_HOLD), trace[-3:]
    assert "[DeviceOk]" in message and device.id in message, message
    running = [m for s, _, m in trace if s == RUNNING]
    assert not [m for m in running if "Broken" in m or "second" in m], \
        f"the skill ran on in a tick that saw the change: {running[-3:]}"
    assert running[-1].endswith("state=Ok mark=first"), running[-3:]
    assert other.state_of(device.id) == "Broken"  # the manager wrote nothing


def test_a_relation_hold_condition_aborts_in_the_tick_the_change_reaches_the_manager(manager, monitor, other):
    box = other.add("skiros:LargeBox", "claims_box")
    cube = other.add("skiros:Product", "claims_cube", inside=box.id)
    tid = start(manager, skill("skiros:HoldContained", "hold_contained", element_param("Container", box),
                               element_param("Object", cube)))
    label = "hold_contained"
    assert wait_running(monitor, tid, label, "contain=True mark=-"), node_messages(monitor, tid, label)

    other.set_properties(cube.id, ClaimsMark="first")
    assert other.wait_change(shows_property(cube.id, "skiros:ClaimsMark", "first"))
    assert wait_running(monitor, tid, label, "contain=True mark=first"), node_messages(monitor, tid, label)

    # another client takes the cube out of the box (and marks it, so that a tick after it would show it)
    other.set_properties(cube.id, ClaimsMark="second")
    assert other.wmi.set_relation(box.id, "skiros:contain", cube.id, False)
    assert other.wait_change(removes_relation(box.id, "skiros:contain", cube.id)), \
        "no /wm/monitor message of the removed relation"
    end = monitor.wait_end(tid)
    trace = node_messages(monitor, tid, label)
    assert end is not None, f"task {tid} did not end after the relation was removed: {trace[-3:]}"
    assert end.progress[0].state == FAILURE
    state, code, message = trace[-1]
    assert (state, code) == (FAILURE, CODE_HOLD), trace[-3:]
    assert "[Contains]" in message, message
    running = [m for s, _, m in trace if s == RUNNING]
    assert not [m for m in running if "contain=False" in m or "second" in m], \
        f"the skill ran on in a tick that saw the change: {running[-3:]}"


# --- ParamOptions.Lock ----------------------------------------------------------------------------------
def test_a_locked_device_is_busy_for_everyone_and_free_again_after(manager, monitor, other):
    device = other.add("skiros:DepthCamera", "claims_locked_camera", {"skiros:StateProperty": "Idle"})
    use = "skiros:UseDevice"
    first = start(manager, skill(use, "use_device", element_param("Device", device)))
    assert wait_running(monitor, first, "use_device", "tick 2: state=Busy"), node_messages(monitor, first, "use_device")
    assert other.state_of(device.id) == "Busy"  # read by another client, from the server

    second = start(manager, skill(use, "use_device", element_param("Device", device), param("Ticks", "int", 1)))
    end = monitor.wait_end(second)
    assert end is not None and end.progress[0].state == FAILURE
    state, code, message = node_messages(monitor, second, "use_device")[-1]
    assert (state, code) == (FAILURE, CODE_PRECONDITION)
    assert "[DeviceIdle]" in message and device.id in message, message
    assert not [m for _, _, m in node_messages(monitor, second, "use_device") if m.startswith("tick")]  # never ran
    assert monitor.ended(first) is None and other.state_of(device.id) == "Busy"  # the first one is untouched

    assert manager.command(request("preempt", first)).execution_id == first
    end = monitor.wait_end(first)
    assert end is not None and node_messages(monitor, first, "use_device")[-1][2].startswith("Preempted")
    assert other.state_of(device.id) == "Idle"

    third = start(manager, skill(use, "use_device", element_param("Device", device), param("Ticks", "int", 2)))
    end = monitor.wait_end(third)
    trace = node_messages(monitor, third, "use_device")
    assert end is not None and end.progress[0].state == SUCCESS, trace
    assert [m for _, _, m in trace if m.startswith("tick")] == ["tick 1: state=Busy", "tick 2: state=Busy"]
    assert other.state_of(device.id) == "Idle"  # the post condition (Idle) held


# --- an instance in its start phase belongs to its task ------------------------------------------------
def test_an_instance_whose_onstart_blocks_is_not_given_to_a_second_task(manager, monitor, tmp_path):
    release = tmp_path / "release"
    first = start(manager, skill("skiros:SlowStart", "slow_start", param("Release", "str", str(release))))
    # the first task's tick is blocked in onStart: the ticker leaves it to its thread and reports it blocked
    assert monitor.wait(lambda: any("Blocked" in p.progress_message for m in monitor.by_task.get(first, [])
                                    for p in m.progress)), node_messages(monitor, first, "slow_start")
    second = start(manager, skill("skiros:SlowStart", "slow_start"))
    assert wait_running(monitor, second, "slow_start", "instance "), node_messages(monitor, second, "slow_start")
    release.write_text("go")
    assert wait_running(monitor, first, "slow_start", "instance "), node_messages(monitor, first, "slow_start")
    instance_of = {}
    for tid in (first, second):
        runs = {m.split(": ", 1)[1] for s, _, m in node_messages(monitor, tid, "slow_start") if s == RUNNING}
        assert len(runs) == 1, (tid, runs)
        instance_of[tid] = runs.pop()
    assert instance_of[first] != instance_of[second], \
        f"tasks {first} and {second} run on one skill instance: {instance_of}"


# --- Ctrl-C on skill run ----------------------------------------------------------------------------
class Lines:
    """The lines a child process prints, read on a thread, waited for by content."""

    def __init__(self, stream):
        self.lines = []
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream):
        for line in stream:
            with self._cond:
                self.lines.append(line.rstrip("\n"))
                self._cond.notify_all()

    def wait(self, predicate, timeout=30.0):
        with self._cond:
            self._cond.wait_for(lambda: predicate(self.lines), timeout)
            return predicate(self.lines)

    def join(self, timeout=10.0):
        self._thread.join(timeout)


def test_ctrl_c_on_skill_run_preempts_the_task(manager, monitor, ros_node):
    run = subprocess.Popen(["rosrun", "skiros2_skill", "skill", "run", "spin", "--manager", MANAGER],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ros_node.env,
                           start_new_session=True)
    try:
        out = Lines(run.stdout)
        err = Lines(run.stderr)
        # the task started and the CLI follows its progress (a progress line came after the "task N on" line)
        assert out.wait(lambda lines: len(lines) >= 2 and lines[0].startswith("task ")), out.lines + err.lines
        found = re.match(rf"task (\d+) on {MANAGER}: skiros:Spin:spin", out.lines[0])
        assert found, out.lines
        tid = int(found.group(1))
        assert wait_running(monitor, tid, "spin", "tick")
        assert monitor.ended(tid) is None
        os.killpg(run.pid, signal.SIGINT)  # what Ctrl-C in its terminal does
        code = run.wait(30)
        out.join()
        err.join()
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGKILL)
            run.wait(10)
    printed = "\n".join(out.lines + err.lines)
    assert code == 1, printed  # the documented code of a preempted/interrupted task
    assert out.lines[-1] == f"task {tid}: interrupted, preempted", printed
    assert "Traceback" not in printed and "KeyboardInterrupt" not in printed, printed
    end = monitor.wait_end(tid)
    assert end is not None, f"task {tid} still runs on {MANAGER} after Ctrl-C on skill run"
    assert end.progress[0].state == FAILURE and end.progress[0].progress_code == -1
    state, _, message = node_messages(monitor, tid, "spin")[-1]
    assert state == FAILURE and message.startswith("Preempted at tick"), message


def test_the_new_skills_are_what_the_manager_loaded(manager):
    import rospy

    import skiros2_msgs.srv as srvs

    res = rospy.ServiceProxy(MANAGER + "/get_skills", srvs.ResourceGetDescriptions)()
    assert [s.name for s in res.list] == SKILLS, manager.output()[-2000:]
