"""The task API the skill manager uses: ticking, pause, tick_once, snapshots, printing."""

import threading

from skiros2_skill_test_lib import journal

from skiros2_common.core.abstract_skill import State
from skiros2_skill.core.skill import ParallelFf, Root, SerialStar
from skiros2_skill.core.task import Task

SNAPSHOT_KEYS = {"task_id", "id", "parent_id", "parent_label", "type", "label", "processor", "state", "progress_code",
                 "progress_period", "progress_time", "progress_message", "params"}


def test_task_identity_and_states(build):
    task = build.task(build.scripted("a", 2))
    assert task.id == task.root.id and task.label == f"task_{task.id}"
    assert task.state is State.Idle and not task.finished
    assert task.tick() is State.Running
    assert task.tick() is State.Success and task.finished
    assert task.tick() is State.Success and task.ticks == 2  # a finished task is not ticked again


def test_a_plain_node_is_put_under_a_root(build):
    task = Task(build.scripted("a"), build.wmi, build.instanciator)
    assert isinstance(task.root, Root) and len(task.root.children) == 1
    assert task.run() is State.Success


def test_snapshot_has_the_skill_progress_fields_of_this_task_only(build):
    other = build.task(build.scripted("x", 5))
    other.tick()
    task = build.task(build.node(SerialStar(), build.scripted("a", 3), build.scripted("b")))
    task.tick()
    snap = task.snapshot()
    assert all(set(s) == SNAPSHOT_KEYS for s in snap)
    assert [s["label"] for s in snap] == [task.label, "->*", "scripted", "scripted"]
    assert [s["type"] for s in snap] == [":Root", ":Skill", "skiros:Scripted", "skiros:Scripted"]
    assert [s["processor"] for s in snap] == ["->*", "->*", "", ""]
    assert snap[0]["parent_id"] == -1 and snap[0]["parent_label"] == ""
    assert snap[1]["parent_id"] == task.root.id and snap[2]["parent_label"] == "->*"
    assert [s["state"] for s in snap] == [3, 3, 3, 4]
    assert snap[2]["progress_code"] == 1 and snap[2]["progress_message"] == "1"
    assert all(s["task_id"] == task.id for s in snap)
    assert snap[2]["params"] == {}
    detailed = task.snapshot(with_params=True)
    assert detailed[2]["params"]["Name"].value == "a"
    assert snap[2]["progress_time"] >= 0.0 and snap[2]["progress_period"] >= 0.0


def test_pause_resume_tick_once(build):
    task = build.task(build.scripted("a", 4))
    task.tick()
    task.pause()
    assert [task.tick() for _ in range(3)] == [State.Running] * 3
    assert len(journal.events("a", "execute")) == 1
    task.tick_once()
    task.tick()
    task.tick()
    assert len(journal.events("a", "execute")) == 2
    task.resume()
    assert task.run() is State.Success
    assert len(journal.events("a", "execute")) == 4


def test_tick_once_on_a_new_task(build):
    task = build.task(build.scripted("a", 3))
    task.tick_once()
    task.tick()
    task.tick()
    assert task.state is State.Running and task.ticks == 1


def test_preempt_from_another_thread(build):
    task = build.task(build.scripted("a", 10**6, "running"))
    task.tick()
    threading.Thread(target=task.preempt).start()
    for _ in range(1000):
        if task.tick() is not State.Running:
            break
    assert task.state is State.Failure
    assert journal.events("a", "preempt") == [("preempt", "a")]


def test_print_tree_and_py_trees_display(build):
    task = build.task(build.node(ParallelFf(), build.scripted("a", 2), build.scripted("b")))
    task.tick()
    text = task.print_tree()
    assert ":Root:" in text and "[|ff|]" in text and "skiros:Scripted:scripted Running (1) 1" in text
    assert "Name:['a']" in task.print_tree(verbose=True)
    drawn = task.py_trees_tree()
    assert "|ff|" in drawn and "skiros:Scripted:scripted" in drawn


def test_engine_error_ends_only_that_task(build, monkeypatch):
    task = build.task(build.scripted("a", 3))
    task.tick()
    monkeypatch.setattr(task._behaviour, "_subtree", lambda: (_ for _ in ()).throw(RuntimeError("engine bug")))
    assert task.tick() is State.Failure
    assert "engine bug" in task.message
    assert build.task(build.scripted("b")).run() is State.Success
