"""No goal freezes the task manager (issue 8.4): goal parsing, forall expansion and problem generation have a time
and size budget; past it the goal fails with a message saying so, every cancel works in every phase, and the next
goal is served. Two task managers on one system: /tm with a small fact budget (goals past it are refused at once)
and /tm_slow with no practical fact limit and a short time budget (long expansions run until the time budget, a
cancel, or a newer goal ends them)."""

import pytest

MAX_FACTS = 5000
SLOW_BUDGET_S = 8.0
HUGE_FORALL = "(forall (?a ?b ?c ?d - sumo:Object) (skiros:contain ?a ?b))"
SLOW_FORALL = "(forall (?a ?b ?c ?d ?e - sumo:Object) (skiros:contain ?a ?b))"  # tens of millions of bindings
NESTED_FORALL = ("(forall (?a - sumo:Object) (forall (?b - sumo:Object) (forall (?c - sumo:Object) "
                 "(forall (?d - sumo:Object) (and (skiros:contain ?a ?b) (not (skiros:contain ?c ?d)))))))")


@pytest.fixture(scope="module")
def system(ros_node, tm_helpers, tmp_path_factory):
    nodes = tm_helpers.start_system(ros_node, str(tmp_path_factory.mktemp("tm_budget")),
                                    tm_params={"problem_max_facts": MAX_FACTS, "problem_timeout": 60.0})
    try:
        nodes.slow_client, _ = tm_helpers.start_task_manager(
            nodes, "tm_slow", {"problem_max_facts": 10 ** 9, "problem_timeout": SLOW_BUDGET_S})
    except BaseException:
        nodes.stop()
        raise
    yield nodes
    nodes.stop()


@pytest.fixture(scope="module")
def scene(system, tm_helpers):
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    return tm_helpers.build_scene(WorldModelInterface("test_task_manager_budget"), n_products=30)


def _true_goal(scene):
    return f"(skiros:contain {scene.start_box.id} {scene.products[0].id})"


def _thousands_of_facts(scene, n):
    return ", ".join(f"(skiros:contain {scene.start_box.id} {scene.products[i % 30].id})" for i in range(n))


def _assert_served(client, scene, tm_helpers):
    """The task manager answers the next goal (the goal holds: code 2)."""
    state, result = tm_helpers.assign(client, _true_goal(scene), timeout=60.0)
    assert result.progress_code == 2 and result.progress_message.startswith("No skills to execute."), result


@pytest.mark.parametrize("goal, message", [
    (HUGE_FORALL, r"expands to \d{6,} facts, more than the budget of 5000"),
    (NESTED_FORALL, r"expands to \d{6,} facts, more than the budget of 5000"),
    (lambda scene: _thousands_of_facts(scene, 8000), "more than 5000 goal facts"),
    ("(" * 5000 + ")" * 5000, "nested deeper than 64"),
], ids=["huge_forall", "nested_forall", "thousands_of_facts", "deep_nesting"])
def test_a_goal_past_the_budget_fails_at_once_saying_why(system, scene, tm_helpers, goal, message):
    import re

    from actionlib_msgs.msg import GoalStatus

    text = goal(scene) if callable(goal) else goal
    state, result = tm_helpers.assign(system.client, text, timeout=60.0)
    assert state == GoalStatus.ABORTED and result.progress_code == 1, result
    assert re.search(message, result.progress_message), result.progress_message
    assert len(result.progress_message) < 2000  # a long goal is quoted short
    _assert_served(system.client, scene, tm_helpers)


def test_a_goal_with_thousands_of_facts_within_the_budget_is_planned(system, scene, tm_helpers):
    state, result = tm_helpers.assign(system.client, _thousands_of_facts(scene, 3000), timeout=60.0)
    assert result.progress_code == 2, result.progress_message  # all true: nothing to do


def _send_and_wait_for_phase(client, goal, phase):
    import skiros2_msgs.msg as msgs
    from skiros2_common.ros.actions import send_goal
    from skiros2_common.testing import wait_for

    phases = []
    send_goal(client, msgs.AssignTaskGoal(author="test", goals=goal),
              feedback_cb=lambda fb: phases.append(fb.progress_message))
    assert wait_for(lambda: any(phase in p for p in phases), 30.0), phases
    return phases


def test_a_long_expansion_ends_at_the_time_budget(system, scene, tm_helpers):
    from actionlib_msgs.msg import GoalStatus

    state, result = tm_helpers.assign(system.slow_client, SLOW_FORALL, timeout=60.0)
    assert state == GoalStatus.ABORTED, result
    assert f"took longer than its budget of {SLOW_BUDGET_S:g} s" in result.progress_message, result
    _assert_served(system.slow_client, scene, tm_helpers)


def test_a_cancel_during_expansion_preempts_the_goal(system, scene, tm_helpers):
    import rospy
    from actionlib_msgs.msg import GoalStatus

    client = system.slow_client
    _send_and_wait_for_phase(client, SLOW_FORALL, "expanding the goal")
    client.cancel_goal()
    # the answer comes well before the time budget would end the expansion
    assert client.wait_for_result(rospy.Duration(SLOW_BUDGET_S / 2)), "no answer to the cancel"
    assert client.get_state() == GoalStatus.PREEMPTED, client.get_result()
    assert "cancelled during goal expansion" in client.get_result().progress_message
    _assert_served(client, scene, tm_helpers)


def test_a_new_goal_preempts_a_long_expansion_and_is_served(system, scene, tm_helpers):
    import actionlib
    import rospy
    from actionlib_msgs.msg import GoalStatus

    import skiros2_msgs.msg as msgs

    first = system.slow_client
    _send_and_wait_for_phase(first, SLOW_FORALL, "expanding the goal")
    second = actionlib.SimpleActionClient("/tm_slow/task_plan", msgs.AssignTaskAction)
    assert second.wait_for_server(rospy.Duration(10.0))
    state, result = tm_helpers.assign(second, _true_goal(scene), timeout=SLOW_BUDGET_S / 2)
    assert result.progress_code == 2, result
    assert first.wait_for_result(rospy.Duration(10.0))
    assert first.get_state() == GoalStatus.PREEMPTED
