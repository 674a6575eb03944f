"""Start and tick phases, progress codes, preemption, exceptions, compounds that expand."""

from skiros2_skill_test_lib import journal

from skiros2_common.core.abstract_skill import State
from skiros2_skill.core.skill import ParallelFf, ParallelFs, SerialStar, SkillWrapper


def test_on_start_and_first_execute_in_the_same_tick(build):
    task = build.task(build.scripted("a", 3))
    task.tick()
    assert journal.EVENTS == [("start", "a"), ("execute", "a")]
    node = task.root.children[0]
    assert node.state is State.Running and node.progress_code == 1 and node.progress_msg == "1"


def test_progress_codes(build):
    task = build.task(build.scripted("a", 3), build.scripted("b", 1, "failure"))
    states = [task.tick() for _ in range(3)]
    assert states == [State.Running, State.Running, State.Failure]
    a, b = task.root.children
    assert a.progress_code == 3 and a.progress_msg == "done"
    assert b.progress_code == -3 and b.progress_msg == "scripted failure"
    assert task.root.progress_code == -1 and task.root.progress_msg == "End"
    ok = build.task(build.scripted("c"))
    assert ok.tick() is State.Success and ok.root.progress_code == 1 and ok.root.progress_msg == "End"


def test_on_start_refusal_fails_the_node(build):
    task = build.task(build.scripted("a", 1, "refuse"))
    assert task.tick() is State.Failure
    node = task.root.children[0]
    assert node.progress_code == -7 and node.progress_msg == "refused to start"
    assert journal.events("a", "execute") == []


def test_preemption_calls_on_preempt_and_on_end_once_per_running_skill(build):
    tree = build.node(ParallelFf(),
                      build.scripted("a", 10**6, "running"),
                      build.node(SerialStar(), build.scripted("b", 1), build.scripted("c", 10**6, "running")),
                      build.scripted("d", 2))
    task = build.task(tree)
    for _ in range(3):
        assert task.tick() is State.Running
    task.preempt()
    assert task.tick() is State.Failure
    assert task.finished
    for name in "ac":
        assert journal.events(name, "preempt") == [("preempt", name)]
        assert journal.events(name, "end") == [("end", name)]
    for name in "bd":  # finished before: not preempted, onEnd once (at their end)
        assert journal.events(name, "preempt") == []
        assert journal.events(name, "end") == [("end", name)]
    assert task.root.progress_msg == "Preempted" and task.root.progress_code == -1
    assert task.tick() is State.Failure  # nothing more happens
    assert len(journal.events("a", "preempt")) == 1


def test_preempt_before_the_first_tick(build):
    task = build.task(build.scripted("a"))
    task.preempt()
    assert task.tick() is State.Failure
    assert journal.EVENTS == []


def test_parallel_fs_preemption_is_once(build):
    task = build.task(build.node(ParallelFs(), build.scripted("a", 10**6, "running"), build.scripted("b", 2)))
    task.run()
    task.preempt()
    task.tick()
    assert journal.events("a", "preempt") == [("preempt", "a")]
    assert journal.events("a", "end") == [("end", "a")]


def test_exception_in_execute_fails_the_task_with_the_message(build, instanciator):
    task = build.task(build.scripted("boom", 2, "raise"))
    assert task.run() is State.Failure
    node = task.root.children[0]
    assert node.progress_code == -405
    assert "RuntimeError: boom broke" in node.progress_msg
    assert "Traceback" in node.progress_msg and "Blackboard" in node.progress_msg
    assert "boom broke" in task.message
    assert journal.events("boom", "end") == [("end", "boom")]  # onEnd called
    # the engine goes on: the instance is free again and the next task runs
    assert all(i.state is not State.Running for i in instanciator.get_instances("skiros:Scripted"))
    again = build.task(build.scripted("fine"))
    assert again.run() is State.Success


def test_unknown_implementation_is_not_available(build, instanciator):
    node = SkillWrapper("skiros:Scripted", "no_such_implementation", instanciator)
    task = build.task(node)
    assert task.tick() is State.Failure
    assert node.progress_code == -404
    assert "is not available" in node.progress_msg


def test_exception_while_expanding_is_a_start_error(build, instanciator):
    node = SkillWrapper("skiros:TestSkill", "test_skill_sequence", instanciator)
    task = build.task(node)
    instanciator._loader._plugins = [p for p in instanciator._loader._plugins if p.__name__ != "TestPrimitive"]
    assert task.tick() is State.Failure
    assert node.progress_code == -404
    assert "TestPrimitive" in node.progress_msg


def test_compound_skills_of_the_test_library(build):
    for label, ticks in (("test_skill_sequence", 5), ("test_skill_parallel", 4),
                         ("test_skill_sequence_of_parallels", 5)):
        task = build.task(build.skill("TestSkill", label))
        assert task.run() is State.Success, label
        assert task.ticks == ticks, label
    seq = build.task(build.skill("TestSkill", "test_skill_sequence"))
    seq.run()
    forces = [c.params["Force"].value for c in seq.root.children[0].children]
    assert forces == [0.0, 2.0]  # specify


def test_compound_that_adds_children_while_running(build):
    node = build.skill("Planner", "planner", Steps=3)
    task = build.task(node)
    states = [task.tick() for _ in range(4)]
    assert states[-1] is State.Success, task.print_tree()
    assert [c.params["Name"].value for c in node.children] == ["step0", "step1", "step2"]
    assert node.progress_msg == "planned"
    # expand_on_start: a restart rebuilds the subtree
    again = build.task(node)
    assert again.run() is State.Success
    assert len(node.children) == 3


def test_expand_on_start_is_a_public_switch_over_the_originals_attribute(build, instanciator):
    assert instanciator.get_instance("planner").expand_on_start  # the library sets _expand_on_start = True
    sequence = instanciator.get_instance("test_skill_sequence")
    assert sequence.expand_on_start is False
    node = build.skill("TestSkill", "test_skill_sequence")
    assert build.task(node).run() is State.Success
    first = list(node.children)
    assert build.task(node).run() is State.Success and node.children == first  # built once per class
    sequence.expand_on_start = True
    assert sequence._expand_on_start is True  # the original's attribute is the same switch
    assert build.task(node).run() is State.Success
    assert len(node.children) == 2 and not any(c in first for c in node.children)  # rebuilt at the start


def test_compound_node_state_follows_children(build):
    node = build.skill("TestSkill", "test_skill_sequence")
    task = build.task(node)
    task.tick()
    assert node.state is State.Running and node.hasChildren()
    task.run()
    assert node.state is State.Success


def test_world_model_reads_once_per_element_per_tick(build, wmi):
    task = build.task(build.node(ParallelFf(), *[build.scripted(f"n{i}", 100, "running") for i in range(10)]))
    task.tick()
    before = wmi.calls.get("get_element", 0)
    for _ in range(5):
        task.tick()
    assert wmi.calls["get_element"] - before == 5  # the Robot of the 10 primitives: read once per tick
    assert wmi.calls.get("resolve_elements", 0) == 1  # grounded once (the first node), then from the blackboard


def test_a_tree_ticked_without_task_still_reads_fresh_elements(build, wmi):
    from skiros2_skill.core.engine import TaskContext

    robot = wmi.robot
    root = build.task(build.scripted("a", 100, "running")).root
    ctx = TaskContext(wmi, build.instanciator)
    behaviour = ctx.behaviour_of(root)
    for _ in behaviour.tick():
        pass
    wmi.set_property(robot.id, "skiros:SkillMgr", "renamed")
    for _ in behaviour.tick():
        pass
    node = root.children[0]
    assert node.params["Robot"].value.getProperty("skiros:SkillMgr").value == "renamed"


def test_execute_returning_idle_is_a_failure(build, instanciator, monkeypatch):
    from skiros2_skill_test_lib.primitives import scripted

    monkeypatch.setattr(scripted, "execute", lambda self: State.Idle)
    task = build.task(build.scripted("idle"))
    assert task.tick() is State.Failure
    node = task.root.children[0]
    assert node.state is State.Failure and node.progress_code == -405 and "Idle" in node.progress_msg
