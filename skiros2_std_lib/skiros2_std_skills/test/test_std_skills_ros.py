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


# --- the wm_* primitives on the real world model: the details (unit behaviours of each primitive) -----------
def _set_pose(wm, eid, xyz, quat, base):
    """Writes a pose (position, quaternion x y z w, in ``base``) and FrameId = id to the stored element."""
    e = wm.get_element(eid)
    for axis, v in zip("XYZ", xyz, strict=True):
        e.setProperty("skiros:Position" + axis, float(v))
    for axis, v in zip("XYZW", quat, strict=True):
        e.setProperty("skiros:Orientation" + axis, float(v))
    e.setProperty("skiros:BaseFrameId", base)
    e.setProperty("skiros:FrameId", eid)
    assert wm.update_element_properties(e) == eid


def _move_scene(wm, tag):
    """_boxes, plus relations a move keeps: the object's own (obj skiros:hasA handle: the object is the subject)
    and a non-spatial one towards it (robot skiros:at obj). In the ontology the spatial relations (sub-properties
    of skiros:spatiallyRelated) are skiros:contain and skiros:hasA."""
    start, target, obj, other = _boxes(wm, tag)
    handle = add(wm, "sumo:Object", f"handle_{tag}", parent=obj.id, relation="skiros:hasA")
    robot = add(wm, "cora:Robot", f"robot_{tag}")
    assert wm.set_relation(robot.id, "skiros:at", obj.id)
    return start, target, obj, other, (handle, robot)


def _places(wm, tag):
    robot = add(wm, "cora:Robot", f"robot_{tag}")
    a = add(wm, "skiros:Location", f"a_{tag}")
    b = add(wm, "skiros:Location", f"b_{tag}")
    return robot, a, b


def test_wm_set_relation_sets_on_both_elements_and_writes_both(world_model):
    wm = world_model
    robot, a, b = _places(wm, "both")
    assert wm.set_relation(robot.id, "skiros:at", a.id)
    skill = make(up.wm_set_relation, wm, Src=wm.get_element(robot.id), Relation="skiros:at",
                 Dst=wm.get_element(b.id))
    assert run(skill) == State.Success, skill.progress_msg
    assert skill.progress_msg == f"{robot.id} skiros:at {b.id}"
    stored_robot, stored_b = wm.get_element(robot.id), wm.get_element(b.id)
    assert stored_robot.hasRelation(SELF, "skiros:at", b.id)
    assert not stored_robot.hasRelation(SELF, "skiros:at", a.id)  # setRelation replaces (functional)
    assert stored_b.hasRelation(robot.id, "skiros:at", SELF)  # Dst's side, as the server stores it
    assert not wm.get_element(a.id).hasRelation(robot.id, "skiros:at", SELF)
    assert related(wm, robot.id, "skiros:at", b.id) and not related(wm, robot.id, "skiros:at", a.id)


def test_wm_set_relation_false_removes_it(world_model):
    wm = world_model
    robot, a, _ = _places(wm, "remove")
    assert wm.set_relation(robot.id, "skiros:at", a.id)
    skill = make(up.wm_set_relation, wm, Src=wm.get_element(robot.id), Relation="skiros:at",
                 Dst=wm.get_element(a.id), RelationState=False)
    assert run(skill) == State.Success, skill.progress_msg
    assert skill.progress_msg.endswith("removed")
    assert not wm.get_element(robot.id).getRelations(pred="skiros:at")
    assert not wm.get_element(a.id).getRelations(pred="skiros:at")
    assert related(wm, SCENE, "skiros:contain", robot.id)  # other relations untouched


def test_wm_set_relation_fails_when_src_is_dst(world_model):
    wm = world_model
    robot, _, _ = _places(wm, "self")
    before = wm.get_element(robot.id).getRelations()
    skill = make(up.wm_set_relation, wm, Src=wm.get_element(robot.id), Relation="skiros:at",
                 Dst=wm.get_element(robot.id))
    assert run(skill) == State.Failure
    assert skill.progress_code == -1 and "same element" in skill.progress_msg
    assert wm.get_element(robot.id).getRelations() == before  # nothing written
    assert not related(wm, robot.id, "skiros:at", robot.id)


@pytest.mark.parametrize("case", ["unknown_dst", "unknown_predicate"])
def test_wm_set_relation_reports_a_refused_update(world_model, case):
    """The server refuses the write (a relation to an element that does not exist / an unknown predicate):
    the skill fails, says the world model refused, and the stored world is unchanged."""
    wm = world_model
    robot, a, _ = _places(wm, f"refused_{case}")
    if case == "unknown_dst":
        dst, relation = Element("skiros:Location", "ghost", "skiros:Location-987654"), "skiros:at"
        assert not wm.get_relations("", "", dst.id)
    else:
        dst, relation = wm.get_element(a.id), "skiros:noSuchPredicate"
    skill = make(up.wm_set_relation, wm, Src=wm.get_element(robot.id), Relation=relation, Dst=dst)
    try:
        state = run(skill)
    finally:  # whatever the skill does with it, the server stored nothing
        assert not wm.get_element(robot.id).getRelations(pred=relation)
        assert not wm.get_element(a.id).getRelations(pred=relation)
    assert state == State.Failure
    assert skill.progress_code < 0 and "refused" in skill.progress_msg


def test_wm_set_properties_sets_each_pair(world_model):
    wm = world_model
    _, a, _ = _places(wm, "props")
    relations_before = wm.get_element(a.id).getRelations()
    skill = make(up.wm_set_properties, wm, Src=wm.get_element(a.id),
                 Properties={"skiros:ContainerState": "Full", "skiros:SizeX": 0.5})
    assert run(skill) == State.Success, skill.progress_msg
    stored = wm.get_element(a.id)
    assert stored.getProperty("skiros:ContainerState").value == "Full"
    assert stored.getProperty("skiros:SizeX").value == pytest.approx(0.5)
    assert stored.getRelations() == relations_before  # a properties-only write: relations untouched
    assert related(wm, SCENE, "skiros:contain", a.id)


@pytest.mark.parametrize("cls", [up.wm_move_object, up.wm_move_and_transform_object])
def test_wm_move_object_repoints_the_spatial_parent(world_model, cls):
    wm = world_model
    start, target, obj, other, (handle, robot) = _move_scene(wm, f"repoint_{cls.__name__}")
    skill = make(cls, wm, StartLocation=wm.get_element(start.id), TargetLocation=wm.get_element(target.id),
                 Object=wm.get_element(obj.id))
    assert run(skill) == State.Success, skill.progress_msg
    assert skill.progress_msg.startswith(f"{obj.id} moved from {start.id} to {target.id}")
    # written back by the primitive's auto-sync after the tick: the server has the new world
    stored_obj, stored_start, stored_target = (wm.get_element(e.id) for e in (obj, start, target))
    assert stored_obj.getRelations(pred="skiros:contain") == [
        {"src": target.id, "type": "skiros:contain", "dst": SELF, "state": True, "abstract": False}]
    assert stored_obj.hasRelation(SELF, "skiros:hasA", handle.id)  # the object's own relations are kept
    assert stored_obj.hasRelation(robot.id, "skiros:at", SELF)  # non-spatial relations towards it are kept
    assert stored_start.getProperty("skiros:ContainerState").value == "Empty"
    assert stored_target.getProperty("skiros:ContainerState").value == "Full"
    # the locations agree with the object
    assert not stored_start.hasRelation(SELF, "skiros:contain", obj.id)
    assert stored_start.hasRelation(SELF, "skiros:contain", other.id)  # the other starter stays in the start box
    assert stored_target.hasRelation(SELF, "skiros:contain", obj.id)
    assert not related(wm, start.id, "skiros:contain", obj.id) and related(wm, target.id, "skiros:contain", obj.id)
    # onEnd unsets StartLocation so that it is grounded again next time
    assert not skill.params["StartLocation"].isSpecified()


def test_wm_move_object_without_target_goes_back_to_start(world_model):
    wm = world_model
    start, _, obj, _, _ = _move_scene(wm, "back")
    # a Relation other than the default (skiros:hasA: the other spatial relation of the ontology)
    skill = make(up.wm_move_object, wm, StartLocation=wm.get_element(start.id), Object=wm.get_element(obj.id),
                 Relation="skiros:hasA")
    assert run(skill) == State.Success, skill.progress_msg
    stored = wm.get_element(obj.id)
    assert stored.hasRelation(start.id, "skiros:hasA", SELF) and not stored.getRelations(pred="skiros:contain")
    assert related(wm, start.id, "skiros:hasA", obj.id) and not related(wm, start.id, "skiros:contain", obj.id)
    assert wm.get_element(start.id).getProperty("skiros:ContainerState").value == "Full"


def test_wm_move_object_without_locations_fails(world_model):
    wm = world_model
    start, _, obj, _, _ = _move_scene(wm, "nowhere")
    skill = make(up.wm_move_object, wm, Object=wm.get_element(obj.id))
    assert run(skill) == State.Failure and "Neither TargetLocation nor StartLocation" in skill.progress_msg
    assert related(wm, start.id, "skiros:contain", obj.id)  # nothing moved


def test_wm_move_and_transform_without_pose_only_rebases(world_model):
    wm = world_model
    start, target, obj, _, _ = _move_scene(wm, "rebase")
    t = wm.get_element(target.id)
    t.setProperty("skiros:FrameId", target.id)
    wm.update_element_properties(t)
    skill = make(up.wm_move_and_transform_object, wm, StartLocation=wm.get_element(start.id),
                 TargetLocation=wm.get_element(target.id), Object=wm.get_element(obj.id))
    assert run(skill) == State.Success, skill.progress_msg
    stored = wm.get_element(obj.id)
    assert stored.getProperty("skiros:BaseFrameId").value == target.id
    assert not stored.hasProperty("skiros:PositionX") or stored.getProperty("skiros:PositionX").value is None
    assert related(wm, target.id, "skiros:contain", obj.id)


def test_wm_move_and_transform_fails_without_a_common_root(world_model):
    wm = world_model
    start, target, obj, _, _ = _move_scene(wm, "roots")
    _set_pose(wm, start.id, (0, 0, 0), (0, 0, 0, 1), "map")
    _set_pose(wm, target.id, (1, 0, 0), (0, 0, 0, 1), "odom")
    _set_pose(wm, obj.id, (0.1, 0, 0), (0, 0, 0, 1), start.id)
    skill = make(up.wm_move_and_transform_object, wm, StartLocation=wm.get_element(start.id),
                 TargetLocation=wm.get_element(target.id), Object=wm.get_element(obj.id))
    assert run(skill) == State.Failure
    assert "map" in skill.progress_msg and "odom" in skill.progress_msg
    stored = wm.get_element(obj.id)
    assert stored.getProperty("skiros:BaseFrameId").value == start.id  # the pose is not rewritten
    assert stored.getProperty("skiros:PositionX").value == pytest.approx(0.1)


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
