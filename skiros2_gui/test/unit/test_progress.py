"""Progress merged per task: the newest tree of each task, the change history of each node, nothing lost from a
burst or from a message carrying several tasks (the original cut such batches short)."""

from skiros2_gui.core.progress import NodeProgress, ProgressMerger, shown_fields, time_text


def node(task, nid, parent, state=3, code=0, message="", label="n", robot="/r"):
    return NodeProgress(robot, task, nid, parent, "", ":Skill", label, "", state, code, 0.0, 0.0, message)


def tree(task, step, ended=False):
    root_state, root_code = (1, 1) if ended else (3, 0)
    return [node(task, task, -1, root_state, root_code, "End" if ended else "", f"task_{task}"),
            node(task, task + 1, task, 1 if ended else 3, step, f"tick {step}", "spin")]


def test_one_message_with_several_tasks_updates_every_task():
    merger = ProgressMerger(clock=lambda: 1.0)
    merger.feed("/r", tree(10, 1) + tree(20, 1) + tree(30, 1))
    changed, _ = merger.take_changes()
    assert sorted(k[1] for k in changed) == [10, 20, 30]
    assert all(t.nodes[t.task_id + 1].message == "tick 1" for t in changed.values())


def test_a_burst_is_merged_to_the_newest_state_with_the_whole_history():
    merger = ProgressMerger(clock=lambda: 1.0)
    for step in range(1, 101):
        merger.feed("/r", tree(10, step))
    merger.feed("/r", tree(10, 101, ended=True))
    changed, _ = merger.take_changes()
    task = changed[("/r", 10)]
    assert task.ended and task.state == 1
    assert [e.message for e in task.history_of(11)][-3:] == ["tick 99", "tick 100", "tick 101"]
    assert len(task.history[11]) == 101
    assert merger.take_changes() == ({}, set())


def test_only_changes_are_logged_and_a_reused_id_is_a_new_task():
    merger = ProgressMerger(clock=lambda: 1.0)
    first = merger.feed("/r", tree(10, 1))
    again = merger.feed("/r", tree(10, 1))
    assert len(first[0].changed) == 2 and again[0].changed == []
    merger.feed("/r", tree(10, 2, ended=True))
    merger.feed("/r", tree(10, 1))                       # the manager gave the id to a new task
    task = merger.get(("/r", 10))
    assert not task.ended and len(task.history[11]) == 1


def test_tasks_of_a_vanished_or_silent_manager_are_lost():
    now = [0.0]
    merger = ProgressMerger(clock=lambda: now[0])
    merger.feed("/a", tree(1, 1, ended=False))
    merger.feed("/b", tree(2, 1, ended=False))
    assert merger.mark_lost(robot="/a") == [("/a", 1)]
    now[0] = 10.0
    assert merger.mark_lost(silent_for=4.0) == [("/b", 2)]
    assert merger.running() == []
    merger.clear_finished()
    _, removed = merger.take_changes()
    assert removed == {("/a", 1), ("/b", 2)}


def test_a_changed_node_set_is_reported_for_the_log():
    merger = ProgressMerger(clock=lambda: 1.0)
    merger.feed("/r", tree(10, 1))
    grown = tree(10, 2) + [node(10, 12, 10, message="child")]
    update = merger.feed("/r", grown)[0]
    assert update.ids == [10, 11, 12]
    assert list(merger.get(("/r", 10)).nodes) == [10, 11, 12]


def test_time_text_tenths_for_the_first_ten_seconds_then_whole_seconds():
    assert [time_text(t) for t in (0.0, 0.26, 9.94, 10.0, 12.96, 600.4)] == \
        ["0.0 s", "0.3 s", "9.9 s", "10 s", "12 s", "600 s"]
    assert time_text(float("nan")) == "nan s" and time_text(float("inf")) == "inf s"  # shown, never raised
    # a long-running node is drawn again once a second, not at every repaint
    long_running = [node(1, 2, 1)._replace(progress_time=20.0 + k / 10) for k in range(10)]
    assert len({shown_fields(n, False) for n in long_running}) == 1
    assert shown_fields(long_running[0], False) != shown_fields(long_running[0], True)
