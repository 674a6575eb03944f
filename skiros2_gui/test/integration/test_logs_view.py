"""The Logs tab against a real skill manager: the progress lines in the original's format, filtered; task logs
saved per task; a saved log replayed step by step in the tree."""

import os

import pytest


@pytest.fixture(scope="module")
def manager(wm_node, gui, ros_node, logs_dir):
    node = gui.skill_manager_node(ros_node, logs_dir, "test_robot").start()
    yield node
    node.stop()


@pytest.fixture(scope="module")
def robot(manager):
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    agent = SkillManagerInterface("/test_robot", "logs_tests")
    yield agent
    agent.shutdown()


@pytest.fixture
def view(make_view, gui, qtbot, manager):
    from skiros2_gui.widgets.logs_view import LogsView

    v = make_view(LogsView)
    gui.wait_until(qtbot, lambda: "/test_robot" in v.backend.agents, 30, "the manager was not found")
    return v


def run(robot, label, **params):
    holder = robot.get_skill(label)
    for key, value in params.items():
        holder.ph[key].setValues([value])
    tid = robot.execute(skill_list=[holder])
    assert tid >= 0
    final = robot.wait_for_task(tid, timeout=30)
    assert final is not None, f"task {tid} did not end"
    return tid, final


def test_progress_lines_are_shown_in_the_originals_format_and_filtered(view, robot, gui, qtbot):
    tid, _ = run(robot, "gui_step", Ticks=4, Name="logged")
    line = gui.wait_until(qtbot, lambda: next((ln for ln in view.lines() if "logged 4/4" in ln), None))
    fields = line.split(";")
    assert len(fields) == 9 and fields[4] == "gui_step" and fields[6] == "Success" and fields[7] == "4"
    assert any(ln.split(";")[4] == f"task_{tid}" for ln in view.lines())
    view.include.setText("logged 2")
    assert view.lines() and all("logged 2" in ln for ln in view.lines())
    view.include.setText("")
    view.exclude.setText("success, task_")
    assert view.lines() and not any(ln.split(";")[6] == "Success" or "task_" in ln.split(";")[4] for ln in view.lines())
    view.exclude.setText("")


def test_a_saved_task_log_replays_step_by_step(view, robot, gui, qtbot, tmp_path):
    view.folder.setText(str(tmp_path))
    view.save_logs.setChecked(True)
    try:
        tid, final = run(robot, "gui_mission", Ticks=4)
    finally:
        view.save_logs.setChecked(False)
    assert final.state == 1
    view.refresh_files()
    paths = [view.files.item(i).data(0x0100) for i in range(view.files.count())]     # Qt.UserRole
    [path] = [p for p in paths if f"_test_robot_task{tid}_" in os.path.basename(p)]
    assert f"test_robot #{tid}" in view.files.item(paths.index(path)).text()
    view.open_log(path)
    gui.wait_until(qtbot, lambda: view.replay is not None and view.replay.position == 0, 15, view.messages.text())
    key = ("/test_robot", tid)
    first = view.replay_tree.task(key)
    assert first is not None and not first.ended
    view.last_button.click()
    assert view.replay_tree.task(key).ended and view.replay_tree.task(key).state == 1
    assert view.replay_tree.item(key).text(1) == "Success"
    steps = len(view.replay)
    assert steps > 5 and view.position.text().startswith(f"{steps} / {steps}")
    view.back_button.click()
    assert view.replay.position == steps - 2 and not view.replay_tree.task(key).ended
    view.first_button.click()
    assert view.replay.position == 0
    for _ in range(3):
        view.forward_button.click()
    assert view.replay.position == 3
    view.slider.setValue(steps // 2)
    assert view.replay.position == steps // 2
    live = set(view.backend.merger.get(key).nodes)
    view.last_button.click()
    assert set(view.replay_tree.task(key).nodes) == live


def test_opening_a_file_that_is_no_task_log_says_why(view, gui, qtbot, tmp_path):
    bad = tmp_path / "notes.jsonl"
    bad.write_text("hello\n")
    view.open_log(str(bad))
    gui.wait_until(qtbot, lambda: "Cannot replay" in view.messages.text())
    assert "not a task log" in view.messages.text() and view.replay is None
