"""One skill cannot stop a robot: the tasks of a real skill manager node (/guard_robot) are isolated from each other.

A background task (``spin``, never ends) runs for the whole module; every test checks that it goes on ticking
while another task misbehaves, and that a new task starts and succeeds afterwards:

- a skill that raises any kind of exception (SystemExit, KeyboardInterrupt, GeneratorExit, a BaseException of its
  own, a RuntimeError) in execute, onStart, onPreempt, onEnd or onReset fails its own task only, with the code of
  the phase (-404 start, -405 tick, -406 preemption) and a message that names the exception;
- a skill that blocks in execute for 5 s is reported blocked while the other tasks go on and finish;
- a blocked task is preempted: interrupted at its next Python instruction, or abandoned when it blocks in C code;
- NaN and infinity in numeric parameters are refused at start (``~command`` answers ok=False, the log and the
  ``skill`` CLI say why);
- a Required Element parameter left out is an error that names it; the world model is not touched.
"""

import json
import os
import re
import subprocess

import pytest

MANAGER = "/guard_robot"
SKILLS = ["raiser", "reset_boom", "block", "spin", "hold", "typed", "wait", "wm_set_properties"]

# phase -> the progress code of the failing node
PHASE_CODES = {"onStart": -404, "execute": -405, "onEnd": -405, "onPreempt": -406}
EXCEPTIONS = ["SystemExit", "KeyboardInterrupt", "CustomStop", "RuntimeError"]
CASES = [(e, p) for e in EXCEPTIONS for p in PHASE_CODES] + [("GeneratorExit", "execute")]


@pytest.fixture(scope="module")
def manager(wm_server, helpers, ros_node):
    node = helpers.skill_manager(ros_node, wm_server.logs, "guard_robot", skills=SKILLS)
    node.start([MANAGER + "/get_skills", MANAGER + "/command"])
    yield node
    node.stop()


@pytest.fixture(scope="module")
def command(manager):
    import rospy

    import skiros2_msgs.srv as srvs

    return rospy.ServiceProxy(MANAGER + "/command", srvs.SkillCommand)


@pytest.fixture(scope="module")
def monitor(manager, helpers):
    m = helpers.Monitor(MANAGER)
    yield m
    m.close()


def param(key, type_, *values):
    import skiros2_msgs.msg as msgs

    return msgs.Param(param=json.dumps({"key": key, "type": type_, "values": list(values)}))


def skill(type_, name, *params):
    import skiros2_msgs.msg as msgs

    return msgs.ResourceDescription(type=type_, name=name, params=list(params))


def request(action, execution_id=-1, *skills):
    import skiros2_msgs.srv as srvs

    return srvs.SkillCommandRequest(author="isolation tests", action=action, execution_id=execution_id,
                                    skills=list(skills))


class TickLoops:
    """Counts the manager's tick loops (one ``~tick_rate`` message after each loop over its tasks)."""

    def __init__(self):
        import threading

        import rospy
        from std_msgs.msg import Empty

        from skiros2_common.ros.graph import wait_for_subscription

        self.count = 0
        self._lock = threading.Lock()
        self.sub = rospy.Subscriber(MANAGER + "/tick_rate", Empty, self._on_loop, queue_size=1000)
        assert wait_for_subscription(self.sub, MANAGER, 10.0), f"{MANAGER}/tick_rate did not connect"

    def _on_loop(self, _msg):
        with self._lock:
            self.count += 1


class Background:
    """The spin task that runs through the whole module: its tick count, read from its progress, and the tick loops
    of the manager (a task ticked at the manager's rate is ticked once per loop)."""

    def __init__(self, command, monitor, loops):
        self.monitor = monitor
        self.loops = loops
        res = command(request("start", -1, skill("skiros:Spin", "spin", param("Name", "str", "background"))))
        assert res.ok
        self.tid = res.execution_id

    def ticks(self):
        msgs = self.monitor.by_task.get(self.tid)
        if not msgs:
            return 0
        found = re.search(r"tick (\d+)", self.monitor.node(msgs[-1], "spin").progress_message)
        return int(found.group(1)) if found else 0

    def assert_ticking(self, more=5, timeout=10.0):
        """The task is still running and ticks ``more`` more times, once in every tick loop of the manager."""
        ticks, loops = self.ticks(), self.loops.count
        assert self.monitor.wait(lambda: self.ticks() >= ticks + more, timeout), \
            f"the background task stopped ticking at tick {self.ticks()}"
        assert self.monitor.ended(self.tid) is None
        ticked, looped = self.ticks() - ticks, self.loops.count - loops
        assert abs(ticked - looped) <= 2, f"ticked {ticked} times in {looped} tick loops: not at the manager's rate"


@pytest.fixture(scope="module")
def loops(manager):
    counter = TickLoops()
    yield counter
    counter.sub.unregister()


@pytest.fixture(scope="module")
def background(command, monitor, loops):
    bg = Background(command, monitor, loops)
    bg.assert_ticking()
    yield bg
    command(request("preempt", bg.tid))


def start(command, *skills):
    res = command(request("start", -1, *skills))
    assert res.ok, "the start was refused"
    return res.execution_id


def assert_a_new_task_runs(command, monitor):
    tid = start(command, skill("skiros:Hold", "hold", param("Ticks", "int", 2)))
    end = monitor.wait_end(tid)
    assert end is not None and end.progress[0].state == 1, "a task started afterwards did not succeed"


# --- exceptions of any kind ----------------------------------------------------------------------
@pytest.mark.parametrize("exception,phase", CASES)
def test_an_exception_of_any_kind_fails_only_its_task(command, monitor, background, manager, exception, phase):
    tid = start(command, skill("skiros:Raise", "raiser", param("Exception", "str", exception),
                               param("Phase", "str", phase)))
    if phase == "onPreempt":
        assert monitor.wait(lambda: len(monitor.by_task.get(tid, [])) >= 2)
        assert command(request("preempt", tid)).ok
    end = monitor.wait_end(tid)
    assert end is not None, f"task {tid} did not end"
    root = end.progress[0]
    assert root.state == 2 and root.progress_code == -1
    node = monitor.node(end, "raiser")
    assert node.state == 2 and node.progress_code == PHASE_CODES[phase], node.progress_message
    assert f"{exception}: {exception} raised in {phase}" in node.progress_message
    background.assert_ticking()
    assert_a_new_task_runs(command, monitor)
    assert manager.alive()
    assert "The ticker" not in manager.output(), "a ticker or supervisor thread died"


def test_an_exception_in_on_reset_fails_only_its_task(command, monitor, background):
    tid = start(command, skill("skiros:ResetBoom", "reset_boom"))
    end = monitor.wait_end(tid)
    node = monitor.node(end, "reset_boom")
    assert node.state == 2 and node.progress_code == -404
    assert "SystemExit: SystemExit raised in onReset" in node.progress_message
    background.assert_ticking()
    assert_a_new_task_runs(command, monitor)


def test_two_failing_tasks_at_once_and_the_background_goes_on(command, monitor, background):
    a = start(command, skill("skiros:Raise", "raiser", param("Exception", "str", "SystemExit")))
    b = start(command, skill("skiros:Raise", "raiser", param("Exception", "str", "KeyboardInterrupt")))
    assert monitor.wait_end(a).progress[0].state == 2 and monitor.wait_end(b).progress[0].state == 2
    background.assert_ticking()


# --- blocking ------------------------------------------------------------------------------------
def _blocked(monitor, tid):
    msgs = monitor.by_task.get(tid, [])
    return msgs and msgs[-1].progress[0].progress_message.startswith("Blocked: execute of skiros:Block:block")


def test_a_task_blocked_five_seconds_does_not_delay_the_others(command, monitor, background, manager, loops,
                                                              tmp_path):
    mark = str(tmp_path / "returned")
    blocked = start(command, skill("skiros:Block", "block", param("Seconds", "float", 5.0),
                                   param("File", "str", mark)))
    assert monitor.wait(lambda: _blocked(monitor, blocked), 4.0), "the blocked task was not reported blocked"
    node = monitor.node(monitor.by_task[blocked][-1], "block")
    assert node.state == 3 and "has not returned for" in node.progress_message
    assert f"task {blocked} is blocked" in manager.output()
    # meanwhile another task runs to its end on time (its 10 ticks in as many tick loops), and the background goes on
    before = loops.count
    other = start(command, skill("skiros:Hold", "hold", param("Ticks", "int", 10)))
    end = monitor.wait_end(other, 4.0)
    assert end is not None and end.progress[0].state == 1
    assert not os.path.exists(mark) and monitor.ended(blocked) is None, "the other task waited for the blocked one"
    assert loops.count - before <= 10 + 2, f"10 ticks took {loops.count - before} tick loops"
    background.assert_ticking(more=3, timeout=2.0)
    # the blocked task is ticked again once its execute returned, and succeeds
    end = monitor.wait_end(blocked, 10.0)
    assert end is not None and end.progress[0].state == 1 and os.path.exists(mark)
    assert monitor.node(end, "block").progress_message == "blocked 5 s"
    background.assert_ticking()


def test_a_blocked_task_is_preempted_by_interrupting_it(command, monitor, background, tmp_path):
    mark = str(tmp_path / "mark")
    tid = start(command, skill("skiros:Block", "block", param("Seconds", "float", 60.0),
                               param("Mode", "str", "slices"), param("File", "str", mark)))
    assert monitor.wait(lambda: _blocked(monitor, tid), 4.0)
    res = command(request("preempt", tid))
    assert res.ok and res.execution_id == tid
    end = monitor.wait_end(tid, 3.0)
    assert end is not None and end.progress[0].state == 2 and end.progress[0].progress_code == -1
    node = monitor.node(end, "block")
    assert node.state == 2 and node.progress_message == "Preempted while blocking"
    with open(mark) as f:
        assert f.read() == "preempted"  # onPreempt ran; execute never returned
    background.assert_ticking()
    assert_a_new_task_runs(command, monitor)


def test_a_task_blocked_in_c_code_is_abandoned_when_preempted(command, monitor, background, manager, helpers,
                                                              tmp_path):
    mark = str(tmp_path / "mark")
    tid = start(command, skill("skiros:Block", "block", param("Seconds", "float", 8.0),
                               param("File", "str", mark)))
    assert monitor.wait(lambda: _blocked(monitor, tid), 4.0)
    assert command(request("preempt", tid)).ok  # returns after the preemption wait (5 s)
    end = monitor.wait_end(tid, 3.0)
    assert end is not None, "the abandoned task was not reported ended"
    root = end.progress[0]
    assert root.state == 2 and root.progress_code == -1 and "the task is abandoned" in root.progress_message
    node = monitor.node(end, "block")
    assert node.state == 2 and node.progress_code == -406 and "did not return within 5 s" in node.progress_message
    # the same skill runs again meanwhile (a new instance), and so does everything else
    again = start(command, skill("skiros:Block", "block", param("Seconds", "float", 0.0)))
    assert monitor.wait_end(again).progress[0].state == 1
    background.assert_ticking()
    # when the sleep returns, the interrupt stops execute and the skill is preempted (onPreempt, onEnd)
    assert helpers.until(lambda: f"task {tid}: the abandoned tick returned" in manager.output(), 10.0)
    with open(mark) as f:
        assert f.read() == "preempted"


# --- refused at start ----------------------------------------------------------------------------
@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")])
def test_non_finite_numbers_are_refused_at_start(command, manager, helpers, value):
    cases = [
        (skill("skiros:Wait", "wait", param("Duration", "float", value)), "parameter 'Duration'"),
        (skill("skiros:Typed", "typed", param("Table", "dict", {"speed": [1.0, value]})),
         "parameter 'Table' of skiros:Typed:typed is ['speed'][1]"),
    ]
    for description, reason in cases:
        before = manager.output().count("NaN and infinity are refused")
        res = command(request("start", -1, description))
        assert not res.ok and res.execution_id == -1
        assert helpers.until(lambda b=before: manager.output().count("NaN and infinity are refused") > b, 3.0)
        assert reason in manager.output()
    assert f"is {value!r}: numbers must be finite" in manager.output()


def test_the_cli_refuses_non_finite_numbers_and_says_why(manager, ros_node):
    for args, shown in [(("Duration=nan",), "'nan' is nan"), (("Duration=1e999",), "'1e999' is inf")]:
        out = subprocess.run(["rosrun", "skiros2_skill", "skill", "run", "wait", *args, "--manager", MANAGER],
                             capture_output=True, text=True, timeout=60, env=ros_node.env)
        assert out.returncode == 2, out.stdout + out.stderr
        assert shown in out.stderr and "NaN and infinity are refused" in out.stderr
    out = subprocess.run(["rosrun", "skiros2_skill", "skill", "run", "typed", 'Table={"a": NaN}', "--manager",
                          MANAGER], capture_output=True, text=True, timeout=60, env=ros_node.env)
    assert out.returncode == 2 and "['a']: nan" in out.stderr


# --- what nobody named is not touched ------------------------------------------------------------
def test_a_required_element_left_out_is_an_error_and_nothing_is_written(command, monitor, wm_server):
    from skiros2_world_model.ros.world_model_interface import Element, WorldModelInterface

    wmi = WorldModelInterface("isolation_tests")
    robot = wmi.resolve_element(Element("cora:Robot", "skiros:guard_robot"))
    tid = start(command, skill("skiros:WmSetProperties", "wm_set_properties",
                               param("Properties", "dict", {"skiros:FrameId": "touched"})))
    end = monitor.wait_end(tid)
    node = monitor.node(end, "wm_set_properties")
    assert end.progress[0].state == 2 and node.progress_code == -1
    assert node.progress_message.startswith("Required parameter Src was not given")
    assert "no pre condition of the skill singles one out: give the sumo:Object it is about" in \
        node.progress_message
    after = wmi.get_element(robot.id)
    assert not after.hasProperty("skiros:FrameId") or after.getProperty("skiros:FrameId").value != "touched"
    assert not any(e.hasProperty("skiros:FrameId") and e.getProperty("skiros:FrameId").value == "touched"
                   for e in wmi.resolve_elements(Element("sumo:Object")))
