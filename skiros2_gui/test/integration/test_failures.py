"""The original GUI's known failures, each as a test against real nodes that this GUI survives: it opened only once
the world model was up and froze on a slow service; it crashed with no skill manager, when opened while a task ran,
when a manager restarted or vanished mid-task. Each test makes its own views (a fresh Backend), as a GUI started at
that moment would."""

import pytest

from skiros2_common.core.world_element import Element


@pytest.fixture(scope="module")
def nodes(ros_node, gui, logs_dir, workspace):
    """The module's world model and skill manager, started and stopped by the tests."""
    made = {"wm": gui.world_model_node(ros_node, logs_dir, workspace),
            "robot": gui.skill_manager_node(ros_node, logs_dir, "test_robot")}
    yield made
    for node in made.values():
        if node.proc is not None:
            node.resume() if node.alive() else None
            node.stop()


def up(nodes, *names):
    """Starts the named nodes that are not running (in that order): each test runs alone as in the module's order."""
    for name in names:
        if not nodes[name].alive():
            nodes[name].start()


def test_the_window_opens_before_the_world_model_and_says_what_it_waits_for(fresh_view, nodes, gui, qtbot):
    from skiros2_gui.widgets.main_widget import SkirosWidget

    assert not nodes["wm"].alive()
    widget = fresh_view(SkirosWidget)
    wm_view = widget.world_model
    gui.wait_until(qtbot, lambda: "Waiting for the world model" in wm_view.banner.text(), 15, wm_view.banner.text())
    assert not wm_view.banner.isHidden()
    assert "No skill manager" in widget.skills.banner.text()
    nodes["wm"].start()
    gui.wait_until(qtbot, lambda: wm_view.banner.level("wm") == "ok", 30, wm_view.banner.text())
    gui.wait_until(qtbot, lambda: wm_view.tree.item("skiros:Scene-0") is not None, 15, "no scene")


def test_run_pressed_before_any_manager_is_known_says_so(fresh_view, nodes, gui, qtbot):
    # the original died with StopIteration (skiros2_pyrobosim_lib#9) or IndexError (#93)
    from skiros2_gui.widgets.skills_view import SkillsView

    view = fresh_view(SkillsView)
    for action in (view.run, view.tick_once, view.pause, view.stop):
        action()
    assert "No skill manager is running yet" in view.messages.history[0][2]
    assert any("Select a task" in text for _t, _level, text in view.messages.history)
    assert not view.run_button.isEnabled() and not view.stop_button.isEnabled()


def test_nothing_selected_with_a_manager_running_says_what_to_select(fresh_view, nodes, gui, qtbot):
    from skiros2_gui.widgets.skills_view import SkillsView

    up(nodes, "wm", "robot")
    view = fresh_view(SkillsView)
    gui.wait_until(qtbot, lambda: view.skill_tree.item("/test_robot", "gui_step") is not None, 20)
    view.run()
    assert view.messages.text() == "Select a skill first."
    view.stop()
    assert "Select a task to stop" in view.messages.text()
    view.pause()
    assert "Select a task to pause" in view.messages.text()


def start_running_task(label="gui_step"):
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    robot = SkillManagerInterface("/test_robot", "failure_tests")
    holder = robot.get_skill(label)
    tid = robot.execute(skill_list=[holder])
    assert tid >= 0
    return robot, tid


def test_opening_while_a_task_runs_shows_the_task(fresh_view, nodes, gui, qtbot):
    # the original crashed (tasks[0] on a task it had not started)
    from skiros2_gui.widgets.skills_view import SkillsView

    up(nodes, "wm", "robot")
    robot, tid = start_running_task()
    try:
        view = fresh_view(SkillsView)
        key = ("/test_robot", tid)
        gui.wait_until(qtbot, lambda: view.task_tree.task(key) is not None, 20, "the running task is not shown")
        assert not view.task_tree.task(key).ended
        view.task_tree.select_task(key)
        view.stop_button.click()
        gui.wait_until(qtbot, lambda: view.task_tree.task(key).ended, 15)
    finally:
        robot.shutdown()


def test_a_manager_vanishing_mid_task_marks_the_task_lost(fresh_view, nodes, gui, qtbot):
    from skiros2_gui.widgets.skills_view import SkillsView

    up(nodes, "wm", "robot")
    view = fresh_view(SkillsView)
    gui.wait_until(qtbot, lambda: view.skill_tree.item("/test_robot", "gui_step") is not None, 20)
    view.skill_tree.select("/test_robot", "gui_step")
    view.run()
    key = gui.wait_until(qtbot, lambda: view._last_started, 15, view.messages.text())
    gui.wait_until(qtbot, lambda: view.task_tree.task(key) is not None)
    nodes["robot"].kill()
    gui.wait_until(qtbot, lambda: view.task_tree.task(key).lost, 20, "the task is not marked lost")
    assert view.task_tree.item(key).text(1) == "lost"
    gui.wait_until(qtbot, lambda: view.skill_tree.item("/test_robot", "gui_step") is None, 15,
                   "the vanished manager's skills are still offered")
    view.task_tree.select_task(key)
    view.stop()
    assert "is gone" in view.messages.text()
    view.run()                                                   # its skill is no longer selectable
    assert "No skill manager is running yet" in view.messages.text() or "Select a skill" in view.messages.text()


def test_a_restarted_manager_is_used_again(fresh_view, nodes, gui, qtbot):
    # the original kept the old manager's task list and crashed (#93)
    from skiros2_gui.widgets.skills_view import SkillsView

    up(nodes, "wm")
    view = fresh_view(SkillsView)
    if nodes["robot"].alive():
        nodes["robot"].kill()
        gui.wait_until(qtbot, lambda: view.skill_tree.item("/test_robot", "gui_step") is None, 15)
    nodes["robot"].start()
    gui.wait_until(qtbot, lambda: view.skill_tree.item("/test_robot", "gui_step") is not None, 20)
    view.skill_tree.select("/test_robot", "gui_step")
    view.advanced.setChecked(True)
    view.params.editor("Ticks").setText("3")
    view.run()
    key = gui.wait_until(qtbot, lambda: view._last_started, 15, view.messages.text())
    gui.wait_until(qtbot, lambda: view.task_tree.task(key) is not None and view.task_tree.task(key).ended, 20)
    assert view.task_tree.task(key).state == 1


def test_a_restarted_world_model_is_read_again(fresh_view, nodes, gui, qtbot):
    from skiros2_gui.widgets.world_model_view import WorldModelView
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    view = fresh_view(WorldModelView)
    up(nodes, "wm")
    wmi = WorldModelInterface("failure_tests")
    e = Element("skiros:Product", "before_restart")
    e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    wmi.add_element(e)
    gui.wait_until(qtbot, lambda: view.tree.item(e.id) is not None)
    nodes["wm"].kill()
    gui.wait_until(qtbot, lambda: view.banner.level("wm") == "error", 15, view.banner.text())
    assert "stopped" in view.banner.text() and view.tree.item(e.id) is not None    # the last scene stays shown
    nodes["wm"].start()                                          # no journal: a fresh scene
    gui.wait_until(qtbot, lambda: view.banner.level("wm") == "ok", 30, view.banner.text())
    gui.wait_until(qtbot, lambda: view.tree.item(e.id) is None, 20, "the old scene is still shown")
    after = Element("skiros:Product", "after_restart")
    after.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    wmi.add_element(after)
    gui.wait_until(qtbot, lambda: view.tree.item(after.id) is not None, 15, "changes after the restart are not shown")


def test_a_stopped_world_model_does_not_freeze_the_gui(fresh_view, nodes, gui, qtbot):
    # the original's Qt thread waited on the service: the window froze
    from python_qt_binding.QtCore import QTimer

    from skiros2_gui.widgets.world_model_view import WorldModelView
    from skiros2_world_model.ros.world_model_interface import WorldModelInterface

    up(nodes, "wm")
    wmi = WorldModelInterface("failure_tests")
    e = Element("skiros:Product", "frozen_server")
    e.setProperty("skiros:Weight", 1.0)
    e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
    wmi.add_element(e)
    view = fresh_view(WorldModelView)
    view.backend.wm_timeout = 1.5
    gui.wait_until(qtbot, lambda: view.tree.select(e.id), 20)
    ticks = []
    timer = QTimer()
    timer.timeout.connect(lambda: ticks.append(1))
    timer.start(20)
    nodes["wm"].pause()                                          # SIGSTOP: connections open, no answer
    try:
        row = view.properties.key_row("skiros:Weight")
        view.properties.item(row, 1).setText("5.5")              # returns at once: the call runs elsewhere
        view.refresh_button.click()
        before = len(ticks)
        gui.wait_until(qtbot, lambda: "no answer within 1.5 s" in view.messages.text(), 15, view.messages.text())
        assert len(ticks) > before + 10                          # the event loop kept running meanwhile
        view.filter.setText("frozen")                            # and the GUI still does what it is asked
        assert not view.tree.item(e.id).isHidden()
    finally:
        nodes["wm"].resume()
        timer.stop()
    gui.wait_until(qtbot, lambda: wmi.get_element(e.id).getProperty("skiros:Weight").value == 5.5, 20)
    gui.wait_until(qtbot, lambda: view.properties.item(view.properties.key_row("skiros:Weight"), 1).text() == "5.5",
                   20, "the change made once the server answered is not shown")
