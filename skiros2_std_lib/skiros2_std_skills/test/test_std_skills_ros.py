"""The standard skills against the real world model server, and through the skill engine.

- the wm_* primitives, driven through the primitive life cycle with a real WorldModelInterface;
- the same skills and the action primitive (against the real ``count_action_server``) run as tasks by the
  skill engine of skiros2_skill (grounding, blackboard, preemption), when that engine is there.
"""

import math
import time

import numpy as np
import pytest

from skiros2_common.core.abstract_skill import State
from skiros2_common.core.world_element import SELF, Element
from skiros2_std_skills import utility_primitives as up

SCENE = "skiros:Scene-0"


def add(wm, etype, label, parent=SCENE, relation="skiros:contain", props=None):
    e = Element(etype, label)
    for key, value in (props or {}).items():
        e.setProperty(key, value)
    e.addRelation(parent, relation, SELF)
    return wm.add_element(e)


def related(wm, subj, pred, obj):
    return bool(wm.get_relations(subj, pred, obj))


def make(cls, wm, **params):
    skill = cls()
    assert skill.init(wm) is True
    skill.reset()
    for key, value in params.items():
        skill.specifyParam(key, value)
    return skill


def run(skill, max_ticks=100):
    state = skill.start()
    ticks = 0
    while state == State.Running and ticks < max_ticks:
        state = skill.tick()
        ticks += 1
    return state


# --- the wm_* primitives on the real world model ----------------------------------------------------------
def test_wm_set_relation(world_model):
    wm = world_model
    robot = add(wm, "cora:Robot", "set_relation_robot")
    here = add(wm, "skiros:Location", "here")
    there = add(wm, "skiros:Location", "there")
    assert wm.set_relation(robot.id, "skiros:at", here.id)
    skill = make(up.wm_set_relation, wm, Src=wm.get_element(robot.id), Relation="skiros:at",
                 Dst=wm.get_element(there.id))
    assert run(skill) == State.Success, skill.progress_msg
    assert related(wm, robot.id, "skiros:at", there.id)
    assert not related(wm, robot.id, "skiros:at", here.id)  # replaced: the robot is at one place
    assert related(wm, SCENE, "skiros:contain", robot.id)  # other relations untouched

    skill = make(up.wm_set_relation, wm, Src=wm.get_element(robot.id), Relation="skiros:at",
                 Dst=wm.get_element(there.id), RelationState=False)
    assert run(skill) == State.Success, skill.progress_msg
    assert not related(wm, robot.id, "skiros:at", there.id)


def test_wm_set_properties(world_model):
    wm = world_model
    box = add(wm, "skiros:LargeBox", "props_box")
    skill = make(up.wm_set_properties, wm, Src=wm.get_element(box.id),
                 Properties={"skiros:ContainerState": "Full", "skiros:SizeX": 0.4})
    assert run(skill) == State.Success, skill.progress_msg
    stored = wm.get_element(box.id)
    assert stored.getProperty("skiros:ContainerState").value == "Full"
    assert stored.getProperty("skiros:SizeX").value == pytest.approx(0.4)
    assert related(wm, SCENE, "skiros:contain", box.id)


def _boxes(wm, tag):
    start = add(wm, "skiros:LargeBox", f"start_{tag}", props={"skiros:ContainerState": "Full"})
    target = add(wm, "skiros:LargeBox", f"target_{tag}", props={"skiros:ContainerState": "Empty"})
    obj = add(wm, "skiros:Starter", f"starter_{tag}", parent=start.id)
    other = add(wm, "skiros:Starter", f"other_{tag}", parent=start.id)
    return start, target, obj, other


def test_wm_move_object(world_model):
    wm = world_model
    start, target, obj, other = _boxes(wm, "move")
    skill = make(up.wm_move_object, wm, StartLocation=wm.get_element(start.id),
                 TargetLocation=wm.get_element(target.id), Object=wm.get_element(obj.id))
    assert skill.checkPreCond() == []  # StartContainObj holds in the world model
    assert run(skill) == State.Success, skill.progress_msg
    assert related(wm, target.id, "skiros:contain", obj.id)
    assert not related(wm, start.id, "skiros:contain", obj.id)
    assert related(wm, start.id, "skiros:contain", other.id)
    assert wm.get_element(start.id).getProperty("skiros:ContainerState").value == "Empty"
    assert wm.get_element(target.id).getProperty("skiros:ContainerState").value == "Full"
    parents = wm.get_element(obj.id).getRelations(pred=wm.get_sub_properties("skiros:spatiallyRelated"), obj=SELF)
    assert [r["src"] for r in parents] == [target.id]
    assert not skill.params["StartLocation"].isSpecified()  # unset by onEnd


def test_wm_move_and_transform_object(world_model):
    wm = world_model
    start, target, obj, _ = _boxes(wm, "transform")
    yaw = math.pi / 2
    poses = {start.id: ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), "map"),
             target.id: ((1.0, 0.0, 0.0), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)), "map"),
             obj.id: ((0.5, 0.5, 0.2), (0.0, 0.0, 0.0, 1.0), start.id)}
    for eid, (p, q, base) in poses.items():
        e = wm.get_element(eid)
        for axis, v in zip("XYZ", p, strict=True):
            e.setProperty("skiros:Position" + axis, v)
        for axis, v in zip("XYZW", q, strict=True):
            e.setProperty("skiros:Orientation" + axis, v)
        e.setProperty("skiros:BaseFrameId", base)
        e.setProperty("skiros:FrameId", eid)
        wm.update_element_properties(e)
    skill = make(up.wm_move_and_transform_object, wm, StartLocation=wm.get_element(start.id),
                 TargetLocation=wm.get_element(target.id), Object=wm.get_element(obj.id))
    assert run(skill) == State.Success, skill.progress_msg
    stored = wm.get_element(obj.id)
    assert related(wm, target.id, "skiros:contain", obj.id)
    assert stored.getProperty("skiros:BaseFrameId").value == target.id
    position = [stored.getProperty("skiros:Position" + a).value for a in "XYZ"]
    orientation = [stored.getProperty("skiros:Orientation" + a).value for a in "XYZW"]
    np.testing.assert_allclose(position, [0.5, 0.5, 0.2], atol=1e-6)
    np.testing.assert_allclose(orientation, [0.0, 0.0, -math.sin(yaw / 2), math.cos(yaw / 2)], atol=1e-6)


# --- through the skill engine -------------------------------------------------------------------------------
class Task:
    """A task tree run by the engine of skiros2_skill: Root (SerialStar) over the given skill nodes."""

    def __init__(self, wm):
        from skiros2_skill.core.engine import TaskContext
        from skiros2_skill.core.instanciator import SkillInstanciator
        from skiros2_skill.core.skill import Root

        self.instanciator = SkillInstanciator(wm)
        self.instanciator.load_library("skiros2_std_skills")
        self.root = Root("task", wm)
        self.ctx = TaskContext(wm, self.instanciator)

    def add(self, stype, label, **specify):
        from skiros2_skill.core.skill import SkillWrapper

        node = SkillWrapper(stype, label, self.instanciator)
        for key, value in specify.items():
            node.specifyParamDefault(key, value)
        self.root.addChild(node)
        return node

    @property
    def behaviour(self):
        return self.ctx.behaviour_of(self.root)

    def tick(self):
        behaviour = self.behaviour
        for _ in behaviour.tick():
            pass
        return behaviour.status

    def run(self, timeout=15.0, until=None):
        """Ticks at ~50 Hz until the task ends (or ``until()`` is true); returns the py_trees status."""
        from py_trees.common import Status

        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            status = self.tick()
            if status is not Status.RUNNING or (until is not None and until()):
                return status
            time.sleep(0.02)
        raise AssertionError(f"task still running after {timeout} s")

    def preempt(self):
        from py_trees.common import Status

        self.behaviour.stop(Status.INVALID)

    def bb(self, key):
        return self.ctx.blackboard.getParamValue(key) if self.ctx.blackboard.hasParam(key) else None


@pytest.fixture(scope="module")
def engine(world_model):
    pytest.importorskip("skiros2_skill.core.engine", reason="the skill engine (skiros2_skill.core) is not there yet")
    from py_trees.common import Status

    # the implicit Robot parameter of every skill is grounded to an agent of the scene
    add(world_model, "cora:Robot", "engine_robot")
    return Status


def test_engine_action_skill_then_wait(world_model, engine, count_server):
    server = count_server(rate=40)
    task = Task(world_model)
    counting = task.add("skiros:ActionCounter", "action_counter", Target=4, Server=server.name)
    waiting = task.add("skiros:Wait", "wait", Duration=0.05)
    assert task.run() is engine.SUCCESS, task.ctx.failures
    assert counting.progress_msg == "Counted to 4" and waiting.progress_msg == "Done"
    assert task.bb("Count") == 4  # the output param reached the blackboard
    assert task.bb("Robot").id.startswith("cora:Robot-")  # grounded from the world model (its first agent)
    assert server.wait_log("goal 4 succeeded")


def test_engine_server_abort_fails_the_task(world_model, engine, count_server):
    server = count_server()
    task = Task(world_model)
    counting = task.add("skiros:ActionCounter", "action_counter", Target=-2, Server=server.name)
    task.add("skiros:Wait", "wait", Duration=0.0)
    assert task.run() is engine.FAILURE
    assert counting.progress_code < 0 and "ABORTED" in counting.progress_msg


def test_engine_unreachable_server(world_model, engine):
    task = Task(world_model)
    counting = task.add("skiros:ActionCounter", "action_counter", Target=2, Server="/nobody_serves_count")
    assert task.run() is engine.FAILURE
    assert counting.progress_code == -101 and "server not reachable" in counting.progress_msg


def test_engine_preempt_cancels_the_goal(world_model, engine, count_server):
    server = count_server(rate=20)
    task = Task(world_model)
    counting = task.add("skiros:ActionCounter", "action_counter", Target=1000, Server=server.name)
    assert task.run(until=lambda: (task.bb("Count") or 0) >= 2) is engine.RUNNING
    goal_id = counting.instance.client.gh.comm_state_machine.action_goal.goal_id.id
    task.preempt()
    assert counting.progress_msg == "Stopped"
    result = server.wait_result(goal_id)
    assert result is not None and result.status.status == 2  # PREEMPTED: the server saw the cancel
    assert server.wait_log("goal 1000 preempted at")


def test_engine_wm_move_object_grounds_the_start_location(world_model, engine):
    wm = world_model
    start, target, obj, other = _boxes(wm, "engine")
    task = Task(wm)
    moving = task.add("skiros:WmMoveObject", "wm_move_object", Object=wm.get_element(obj.id),
                      TargetLocation=wm.get_element(target.id))
    assert task.run() is engine.SUCCESS, task.ctx.failures
    assert moving.progress_msg.startswith(f"{obj.id} moved from {start.id} to {target.id}")
    assert related(wm, target.id, "skiros:contain", obj.id)
    assert not related(wm, start.id, "skiros:contain", obj.id)
    assert related(wm, start.id, "skiros:contain", other.id)
    assert not task.ctx.blackboard.hasParam("StartLocation")  # unset by onEnd: grounded again next time
