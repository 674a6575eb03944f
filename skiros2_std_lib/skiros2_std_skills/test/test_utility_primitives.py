"""Unit tests of the utility primitives (wait, counter, wm_*), driven through the primitive life cycle.

The wm_* primitives run here against an in-memory test double of the world model interface; the
integration tests in test_wm_primitives_ros.py run them against the real world model server.
"""

import math
import subprocess
import sys
import time

import numpy as np
import pytest

from skiros2_common.core.abstract_skill import State
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import SELF, Element
from skiros2_std_skills import utility_primitives as up


def make(cls, wmi=None, **params):
    """An initialised, reset primitive with ``params`` specified."""
    skill = cls()
    assert skill.init(wmi) is True
    skill.reset()
    for key, value in params.items():
        skill.specifyParam(key, value)
    return skill


def run(skill, max_ticks=1000, period=0.0):
    """start + tick until done; returns (final state, list of (state, code, msg) per tick)."""
    trace = []
    state = skill.start()
    if state != State.Running:
        return state, trace
    for _ in range(max_ticks):
        state = skill.tick()
        trace.append((state, skill.progress_code, skill.progress_msg))
        if state != State.Running:
            return state, trace
        time.sleep(period)
    raise AssertionError(f"{skill.label} still running after {max_ticks} ticks: {trace[-3:]}")


# --- descriptions ------------------------------------------------------------------------------------
def test_descriptions_match_the_reference():
    wait = make(up.wait)
    assert wait.type == "skiros:Wait" and wait.label == "wait"
    assert wait.params["Duration"].value == 0.0 and wait.params["Duration"].paramTypeIs(ParamTypes.Required)
    assert wait.params["Robot"].paramTypeIs(ParamTypes.Inferred)

    rel = make(up.wm_set_relation)
    assert [k for k in rel.params.keys()] == ["Src", "Relation", "Dst", "RelationState", "Robot"]
    assert rel.params["Src"].value.type == "sumo:Object" and rel.params["Relation"].dataTypeIs(str)
    assert rel.params["RelationState"].value is True

    props = make(up.wm_set_properties)
    assert props.params["Properties"].dataTypeIs(dict) and props.params["Src"].paramTypeIs(ParamTypes.Required)

    for cls in (up.wm_move_object, up.wm_move_and_transform_object):
        move = make(cls)
        assert move.type == "skiros:WmMoveObject"
        p = move.params
        assert p["StartLocation"].paramTypeIs(ParamTypes.Inferred)
        assert p["TargetLocation"].paramTypeIs(ParamTypes.Optional)
        assert p["Object"].paramTypeIs(ParamTypes.Required)
        assert p["Relation"].value == "skiros:contain"
        (pre,) = move._pre_conditions
        assert pre.getDescription().startswith("[StartContainObj]")
        assert set(pre.getKeys()) == {"StartLocation", "Object"}

    count = make(up.counter)
    assert count.type == "skiros:Counter" and count.params["CountTarget"].dataTypeIs(int)


def test_plugin_loader_finds_every_implementation():
    """In a fresh process, as a skill manager loads the library (test modules subclass some skills here,
    and the loader registers leaf classes only)."""
    code = ("from skiros2_common.tools.plugin_loader import PluginLoader\n"
            "from skiros2_common.core.abstract_skill import SkillDescription\n"
            "loader = PluginLoader()\n"
            "loader.load('skiros2_std_skills', SkillDescription)\n"
            "print(' '.join(sorted(c.__name__ for c in loader)))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    names = set(out.stdout.split())
    assert names == {"Wait", "wait", "Counter", "counter", "WmSetRelation", "wm_set_relation", "WmSetProperties",
                     "wm_set_properties", "WmMoveObject", "wm_move_object", "wm_move_and_transform_object",
                     "TaskPlan", "ActionCounter", "action_counter"}, out.stderr


# --- wait ------------------------------------------------------------------------------------------
def test_wait_runs_for_the_duration_then_succeeds():
    skill = make(up.wait, Duration=0.3)
    started = time.monotonic()
    state, trace = run(skill, period=0.01)
    elapsed = time.monotonic() - started
    assert state == State.Success and skill.progress_msg == "Done"
    assert 0.3 <= elapsed < 1.5
    assert trace[0] == (State.Running, 1, "Waiting 0.3")
    assert [code for _, code, _ in trace] == list(range(1, len(trace) + 1))


def test_wait_zero_succeeds_at_the_first_tick():
    state, trace = run(make(up.wait))
    assert state == State.Success and len(trace) == 1


def test_wait_preempt_is_success_done():
    skill = make(up.wait, Duration=60.0)
    assert skill.start() == State.Running and skill.tick() == State.Running
    assert skill.preempt() == State.Success
    assert skill.progress_msg == "Done"


def test_wait_uses_ros_time_in_a_node(ros_node, monkeypatch):
    """In a ROS node the clock is rospy's (simulated time included): a frozen ROS clock never finishes."""
    import rospy

    clock = [100.0]
    monkeypatch.setattr(rospy, "get_time", lambda: clock[0])
    skill = make(up.wait, Duration=2.0)
    assert skill.start() == State.Running
    time.sleep(0.05)
    assert skill.tick() == State.Running  # wall time passed, ROS time did not
    clock[0] = 101.9
    assert skill.tick() == State.Running
    clock[0] = 102.0
    assert skill.tick() == State.Success


# --- counter ---------------------------------------------------------------------------------------
def test_counter_steps_to_the_target():
    state, trace = run(make(up.counter, CountTarget=3))
    assert state == State.Success
    assert trace == [(State.Running, 1, "1/3"), (State.Running, 2, "2/3"), (State.Success, 3, "3/3")]


def test_counter_restarts_from_zero():
    skill = make(up.counter, CountTarget=2)
    assert run(skill)[0] == State.Success
    skill.reset()
    skill.specifyParam("CountTarget", 2)
    state, trace = run(skill)
    assert state == State.Success and len(trace) == 2


def test_counter_without_target_fails_to_start():
    skill = make(up.counter)
    assert skill.start() == State.Failure
    assert skill.progress_code < 0 and "CountTarget" in skill.progress_msg


# --- wm_set_relation --------------------------------------------------------------------------------
def _scene(wm):
    robot = wm.put(Element("cora:Robot", "robot"))
    a = wm.put(Element("skiros:Location", "a"))
    b = wm.put(Element("skiros:Location", "b"))
    return robot, a, b


def test_wm_set_relation_sets_on_both_elements_and_writes_both(fake_world_model):
    wm = fake_world_model()
    robot, a, b = _scene(wm)
    robot.setRelation(SELF, "skiros:at", a.id)
    wm.put(robot)
    skill = make(up.wm_set_relation, wm, Src=robot, Relation="skiros:at", Dst=b)
    state, _ = run(skill)
    assert state == State.Success, skill.progress_msg
    assert skill.progress_msg == f"{robot.id} skiros:at {b.id}"
    stored_robot, stored_b = wm.stored(robot.id), wm.stored(b.id)
    assert stored_robot.hasRelation(SELF, "skiros:at", b.id)
    assert not stored_robot.hasRelation(SELF, "skiros:at", a.id)  # setRelation replaces (functional)
    assert stored_b.hasRelation(robot.id, "skiros:at", SELF)
    assert (robot.id,) in wm.calls_of("update_element") and (b.id,) in wm.calls_of("update_element")


def test_wm_set_relation_false_removes_it(fake_world_model):
    wm = fake_world_model()
    robot, a, _ = _scene(wm)
    robot.setRelation(SELF, "skiros:at", a.id)
    a.setRelation(robot.id, "skiros:at", SELF)
    wm.put(robot)
    wm.put(a)
    skill = make(up.wm_set_relation, wm, Src=robot, Relation="skiros:at", Dst=a, RelationState=False)
    assert run(skill)[0] == State.Success
    assert skill.progress_msg.endswith("removed")
    assert not wm.stored(robot.id).getRelations(pred="skiros:at")
    assert not wm.stored(a.id).getRelations(pred="skiros:at")


def test_wm_set_relation_fails_when_src_is_dst(fake_world_model):
    wm = fake_world_model()
    robot, _, _ = _scene(wm)
    skill = make(up.wm_set_relation, wm, Src=robot, Relation="skiros:at", Dst=robot)
    assert run(skill)[0] == State.Failure
    assert skill.progress_code == -1 and "same element" in skill.progress_msg
    assert not wm.calls_of("update_element")


def test_wm_set_relation_reports_a_refused_update(fake_world_model):
    wm = fake_world_model(refuse_updates=True)
    robot, a, _ = _scene(wm)
    skill = make(up.wm_set_relation, wm, Src=robot, Relation="skiros:at", Dst=a)
    assert run(skill)[0] == State.Failure and "refused" in skill.progress_msg


def test_wm_primitives_without_world_model_fail_clearly():
    skill = make(up.wm_set_relation, None, Src=Element("sumo:Object", "x", "skiros:X-1"), Relation="r",
                 Dst=Element("sumo:Object", "y", "skiros:Y-2"))
    assert run(skill)[0] == State.Failure and "world model interface" in skill.progress_msg


# --- wm_set_properties ------------------------------------------------------------------------------
def test_wm_set_properties_sets_each_pair(fake_world_model):
    wm = fake_world_model()
    _, a, _ = _scene(wm)
    skill = make(up.wm_set_properties, wm, Src=a, Properties={"skiros:ContainerState": "Full", "skiros:SizeX": 0.5})
    assert run(skill)[0] == State.Success, skill.progress_msg
    stored = wm.stored(a.id)
    assert stored.getProperty("skiros:ContainerState").value == "Full"
    assert stored.getProperty("skiros:SizeX").value == 0.5
    assert wm.calls_of("update_element_properties") == [(a.id,)]


# --- wm_move_object ---------------------------------------------------------------------------------
def _boxes(wm):
    scene = wm.put(Element("skiros:Scene", "scene"))
    start = wm.put(Element("skiros:LargeBox", "start_box"))
    target = wm.put(Element("skiros:LargeBox", "target_box"))
    obj = wm.put(Element("skiros:Starter", "starter"))
    other = wm.put(Element("skiros:Starter", "other"))
    for box in (start, target):
        box.setProperty("skiros:ContainerState", "Full" if box is start else "Empty")
    start.addRelation(SELF, "skiros:contain", obj.id)
    start.addRelation(SELF, "skiros:contain", other.id)
    obj.addRelation(start.id, "skiros:contain", SELF)
    obj.addRelation(SELF, "skiros:hasA", "skiros:Handle-9")  # not spatial: kept
    for e in (scene, start, target, obj, other):
        wm.put(e)
    return start, target, obj


@pytest.mark.parametrize("cls", [up.wm_move_object, up.wm_move_and_transform_object])
def test_wm_move_object_repoints_the_spatial_parent(fake_world_model, cls):
    wm = fake_world_model()
    start, target, obj = _boxes(wm)
    skill = make(cls, wm, StartLocation=start, TargetLocation=target, Object=obj)
    state, _ = run(skill)
    assert state == State.Success, skill.progress_msg
    assert skill.progress_msg.startswith(f"{obj.id} moved from {start.id} to {target.id}")
    stored_obj, stored_start, stored_target = wm.stored(obj.id), wm.stored(start.id), wm.stored(target.id)
    assert stored_obj.getRelations(pred="skiros:contain") == [
        {"src": target.id, "type": "skiros:contain", "dst": SELF, "state": True, "abstract": False}]
    assert stored_obj.getRelations(pred="skiros:hasA")  # non-spatial relations are kept
    assert stored_start.getProperty("skiros:ContainerState").value == "Empty"
    assert stored_target.getProperty("skiros:ContainerState").value == "Full"
    # the locations' own copies agree with the object (any order of writing them gives the same world)
    assert not stored_start.hasRelation(SELF, "skiros:contain", obj.id)
    assert stored_start.getRelations(pred="skiros:contain")  # the other starter stays in the start box
    assert stored_target.hasRelation(SELF, "skiros:contain", obj.id)
    # written back by the primitive's auto-sync after the tick
    assert {c[0] for c in wm.calls_of("update_element")} >= {obj.id, start.id, target.id}
    # onEnd unsets StartLocation so that it is grounded again next time
    assert not skill.params["StartLocation"].isSpecified()


def test_wm_move_object_without_target_goes_back_to_start(fake_world_model):
    wm = fake_world_model()
    start, _, obj = _boxes(wm)
    skill = make(up.wm_move_object, wm, StartLocation=start, Object=obj, Relation="skiros:on")
    assert run(skill)[0] == State.Success, skill.progress_msg
    stored = wm.stored(obj.id)
    assert stored.hasRelation(start.id, "skiros:on", SELF) and not stored.getRelations(pred="skiros:contain")
    assert wm.stored(start.id).getProperty("skiros:ContainerState").value == "Full"


def test_wm_move_object_without_locations_fails(fake_world_model):
    wm = fake_world_model()
    _, _, obj = _boxes(wm)
    skill = make(up.wm_move_object, wm, Object=obj)
    assert run(skill)[0] == State.Failure and "Neither TargetLocation nor StartLocation" in skill.progress_msg


# --- wm_move_and_transform_object: the pose -------------------------------------------------------------
def _set_pose(e, xyz, quat, base):
    for k, v in zip(("X", "Y", "Z"), xyz, strict=True):
        e.setProperty("skiros:Position" + k, float(v))
    for k, v in zip(("X", "Y", "Z", "W"), quat, strict=True):
        e.setProperty("skiros:Orientation" + k, float(v))
    e.setProperty("skiros:BaseFrameId", base)
    e.setProperty("skiros:FrameId", e.id)


def _pose(e):
    p = [e.getProperty("skiros:Position" + k).value for k in "XYZ"]
    q = [e.getProperty("skiros:Orientation" + k).value for k in "XYZW"]
    return np.array(p), np.array(q)


def test_wm_move_and_transform_expresses_the_pose_in_the_target_frame(fake_world_model):
    wm = fake_world_model()
    start, target, obj = _boxes(wm)
    yaw = math.pi / 2  # target box: at (1, 0, 0) in map, turned 90 degrees about z
    _set_pose(start, (0, 0, 0), (0, 0, 0, 1), "map")
    _set_pose(target, (1, 0, 0), (0, 0, math.sin(yaw / 2), math.cos(yaw / 2)), "map")
    _set_pose(obj, (0.5, 0.5, 0.2), (0, 0, 0, 1), start.id)  # in the start box, i.e. (0.5, 0.5, 0.2) in map
    for e in (start, target, obj):
        wm.put(e)
    skill = make(up.wm_move_and_transform_object, wm, StartLocation=start, TargetLocation=target, Object=obj)
    assert run(skill)[0] == State.Success, skill.progress_msg
    stored = wm.stored(obj.id)
    assert stored.getProperty("skiros:BaseFrameId").value == target.id
    p, q = _pose(stored)
    # map (0.5, 0.5) minus target origin (1, 0) = (-0.5, 0.5), rotated by -90 degrees = (0.5, 0.5)
    np.testing.assert_allclose(p, [0.5, 0.5, 0.2], atol=1e-9)
    np.testing.assert_allclose(q, [0, 0, -math.sin(yaw / 2), math.cos(yaw / 2)], atol=1e-9)


def test_wm_move_and_transform_without_pose_only_rebases(fake_world_model):
    wm = fake_world_model()
    start, target, obj = _boxes(wm)
    target.setProperty("skiros:FrameId", target.id)
    wm.put(target)
    skill = make(up.wm_move_and_transform_object, wm, StartLocation=start, TargetLocation=target, Object=obj)
    assert run(skill)[0] == State.Success, skill.progress_msg
    assert wm.stored(obj.id).getProperty("skiros:BaseFrameId").value == target.id


def test_wm_move_and_transform_fails_without_a_common_root(fake_world_model):
    wm = fake_world_model()
    start, target, obj = _boxes(wm)
    _set_pose(start, (0, 0, 0), (0, 0, 0, 1), "map")
    _set_pose(target, (1, 0, 0), (0, 0, 0, 1), "odom")
    _set_pose(obj, (0.1, 0, 0), (0, 0, 0, 1), start.id)
    for e in (start, target, obj):
        wm.put(e)
    skill = make(up.wm_move_and_transform_object, wm, StartLocation=start, TargetLocation=target, Object=obj)
    assert run(skill)[0] == State.Failure
    assert "map" in skill.progress_msg and "odom" in skill.progress_msg


def test_quaternion_round_trip():
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        back = up._matrix_quaternion(up._quaternion_matrix(q))
        assert np.allclose(back, q if q[3] >= 0 else -q, atol=1e-9)
