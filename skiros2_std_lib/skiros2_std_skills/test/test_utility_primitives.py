"""Unit tests of the utility primitives (wait, counter, wm_*), driven through the primitive life cycle.

The wm_* primitives are tested against the real world model server in test_std_skills_ros.py; here only
their descriptions and their failure without a world model interface.
"""

import subprocess
import sys
import time

from skiros2_common.core.abstract_skill import State
from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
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
                     "TaskPlan", "task_plan", "TaskPlanStep", "task_plan_step", "ActionCounter",
                     "action_counter"}, out.stderr


# --- wait ------------------------------------------------------------------------------------------
def test_wait_runs_for_the_duration_then_succeeds():
    skill = make(up.wait, Duration=0.3)
    started = time.monotonic()
    state, trace = run(skill, period=0.01)
    elapsed = time.monotonic() - started
    assert state == State.Success and skill.progress_msg == "Done"
    assert elapsed >= 0.3  # it waited the Duration (how much longer is the benchmark's business, not a test's)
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


# --- wm_* (the tests against the real world model server are in test_std_skills_ros.py) -----------------
def test_wm_primitives_without_world_model_fail_clearly():
    skill = make(up.wm_set_relation, None, Src=Element("sumo:Object", "x", "skiros:X-1"), Relation="r",
                 Dst=Element("sumo:Object", "y", "skiros:Y-2"))
    assert run(skill)[0] == State.Failure and "world model interface" in skill.progress_msg
