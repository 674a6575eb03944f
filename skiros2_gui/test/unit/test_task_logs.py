"""Task logs: the original's text line, filters, one file per task, and a replay that steps through the updates
to the same trees the live view showed."""

import json

import pytest

from skiros2_gui.core.log_format import LineFilter, LogFormatError, TaskLogBook, format_line, task_log_name
from skiros2_gui.core.progress import NodeProgress, ProgressMerger
from skiros2_gui.core.replay import Replay, TaskLog


def node(task, nid, parent, state=3, code=0, message="", label="n", processor=""):
    return NodeProgress("/test_robot", task, nid, parent, "p", ":Skill", label, processor, state, code, 0.5, 1.25,
                        message)


def test_line_is_the_originals_format():
    line = format_line(node(7, 8, 7, 3, 2, "a;b\nc", "spin"), 0.0)
    fields = line.split(";")
    assert fields[1:8] == ["1.250", "p", "7", "spin", "8", "Running", "2"]
    assert line.endswith("a;b\\nc")


def test_filters_include_and_exclude_by_label_message_state():
    spin, done = node(1, 2, 1, 3, 1, "tick 1", "spin"), node(1, 3, 1, 1, 1, "arrived", "drive")
    assert LineFilter("spin").matches(spin) and not LineFilter("spin").matches(done)
    assert not LineFilter("", "success").matches(done) and LineFilter("", "success").matches(spin)
    assert LineFilter("drive, tick", "").matches(spin) and LineFilter("drive, tick").matches(done)


def test_file_names_are_safe():
    name = task_log_name(0.0, "/ns/robot 1", 12, "task_12: pick, place")
    assert name.endswith("_ns_robot_1_task12_task_12_pick_place.jsonl") and "/" not in name


def feed_task(merger, book, steps):
    for step in range(1, steps + 1):
        ended = step == steps
        tree = [node(10, 10, -1, 1 if ended else 3, 1 if ended else 0, "End" if ended else "", "task_10", "->*"),
                node(10, 11, 10, 1 if ended else 3, step, f"tick {step}", "spin")]
        if step >= 3:
            tree.append(node(10, 12, 10, 3, 0, "late child", "late"))
        for update in merger.feed("/test_robot", tree, wall_time=100.0 + step):
            book.record(update, update.nodes)


def test_a_saved_task_replays_step_by_step(tmp_path):
    merger, book = ProgressMerger(), TaskLogBook(str(tmp_path), enabled=True)
    feed_task(merger, book, 6)
    [path] = book.paths.values()
    log = TaskLog.load(path)
    assert (log.robot, log.task_id) == ("/test_robot", 10)
    replay = Replay(log)
    assert len(replay) == 6
    replay.seek(0)
    assert replay.task.nodes[11].message == "tick 1" and 12 not in replay.task.nodes
    replay.seek(5)
    assert replay.task.ended and replay.task.nodes[11].message == "tick 6" and 12 in replay.task.nodes
    assert list(replay.task.nodes) == list(merger.get(("/test_robot", 10)).nodes)
    replay.back()
    assert replay.task.nodes[11].message == "tick 5" and not replay.task.ended
    replay.seek(1)
    assert replay.task.nodes[11].message == "tick 2" and replay.changed_ids() == {11}


def test_saving_started_while_a_task_runs_begins_with_its_whole_tree(tmp_path):
    merger, book = ProgressMerger(), TaskLogBook(str(tmp_path), enabled=False)
    feed_task(merger, book, 3)
    book.set_saving(True)
    tree = [node(10, 10, -1), node(10, 11, 10, message="tick 4"), node(10, 12, 10, message="late child")]
    for update in merger.feed("/test_robot", tree, wall_time=200.0):
        book.record(update, update.nodes)
    replay = Replay(TaskLog.load(next(iter(book.paths.values()))))
    replay.seek(0)
    assert set(replay.task.nodes) == {10, 11, 12}


def test_a_cut_last_line_is_skipped_and_a_foreign_file_refused(tmp_path):
    merger, book = ProgressMerger(), TaskLogBook(str(tmp_path), enabled=True)
    feed_task(merger, book, 4)
    [path] = book.paths.values()
    with open(path, "a") as f:
        f.write('{"t": 1.0, "nodes": [{"id"')
    assert len(TaskLog.load(path).updates) == 4
    other = tmp_path / "other.jsonl"
    other.write_text(json.dumps({"hello": 1}) + "\n")
    with pytest.raises(LogFormatError, match="not a task log"):
        TaskLog.load(str(other))
    broken = tmp_path / "broken.jsonl"
    broken.write_text(open(path).read().splitlines()[0] + "\n" + '{"t": 1, "nodes": [{"bogus": 1}]}\n{"t": 2}\n')
    with pytest.raises(LogFormatError, match="broken.jsonl:2"):
        TaskLog.load(str(broken))


def test_a_folder_that_cannot_be_written_turns_saving_off_and_says_so(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    merger, book = ProgressMerger(), TaskLogBook(str(blocker / "logs"), enabled=True)
    feed_task(merger, book, 2)
    assert not book.saving and "Cannot write the task log" in book.error
