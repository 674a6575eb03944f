"""The Task tab against a real world model and two real skill managers: skills by robot and category, parameters
by type, Run to success with the exact values, Stop, Pause/Resume, Tick once, several tasks, each robot its own
commands (the original sent every command to the first manager), shortcuts only inside the tab, a burst of
progress merged without loss, running parameters."""

import pytest
from python_qt_binding.QtCore import Qt

from skiros2_common.core.world_element import Element

ROBOTS = ("/test_robot", "/second_robot")


@pytest.fixture(scope="module")
def products(wmi, managers):
    out = []
    for label in ("red_cube", "blue_cube"):
        e = Element("skiros:Product", label)
        e.addRelation("skiros:Scene-0", "skiros:contain", "-1")
        wmi.add_element(e)
        out.append(e.id)
    return out


@pytest.fixture
def view(make_view, gui, qtbot, managers, products):
    from skiros2_gui.widgets.skills_view import SkillsView

    v = make_view(SkillsView)
    gui.wait_until(qtbot, lambda: all(v.skill_tree.item(r, "gui_step") is not None for r in ROBOTS), 30,
                   "the managers' skills did not appear")
    yield v
    for key in v.task_tree.task_keys():                 # nothing keeps running into the next test
        task = v.task_tree.task(key)
        if task is not None and not task.ended and not task.lost:
            v.backend.task_command(key[0], "preempt", key[1])
    gui.wait_until(qtbot, lambda: not v.backend.merger.running(), 20)


def select_skill(view, manager, label, advanced=False):
    view.advanced.setChecked(advanced)
    assert view.skill_tree.select(manager, label)
    assert view.params.holder is not None and view.params.holder.name == label


def set_text(view, key, text):
    view.params.editor(key).setText(text)


def start(view, gui, qtbot, manager, label, advanced=False, **texts):
    select_skill(view, manager, label, advanced)
    for key, text in texts.items():
        set_text(view, key, text)
    before = view._last_started
    view.run_button.click()
    key = gui.wait_until(qtbot, lambda: view._last_started if view._last_started != before else None, 15,
                         f"{label} did not start: {view.messages.text()}")
    gui.wait_until(qtbot, lambda: view.task_tree.task(key) is not None, 15, "the task did not appear")
    return key


def node_messages(task):
    return [n.message for n in task.nodes.values()]


def test_every_robots_skills_appear_by_category(view, gui, qtbot):
    for robot in ROBOTS:
        gui.wait_until(qtbot, lambda robot=robot: view.skill_tree.item(robot, "gui_step").parent().text(0)
                       == "Skiros2GuiTestLib/Skills", 15, "no categories")  # the class chain from the ontology
        item = view.skill_tree.item(robot, "gui_step")
        assert item.parent().parent().text(0) == robot.strip("/")
        assert view.skill_tree.item(robot, "wait") is not None
    view.filter.setText("typed")
    assert not view.skill_tree.item("/test_robot", "gui_typed").isHidden()
    assert view.skill_tree.item("/test_robot", "gui_step").isHidden()
    view.filter.setText("")


def test_parameters_are_edited_by_type(view, gui, qtbot, products):
    select_skill(view, "/test_robot", "gui_typed")
    keys = view.params.keys()
    assert {"Flag", "Count", "Ratio", "Text", "Object", "Arm"} <= set(keys)
    assert "Items" not in keys and "Place" not in keys                    # optional: behind Advanced
    assert hasattr(view.params.editor("Flag"), "check")                    # bool: a check box
    assert view.params.editor("Ratio").text() == "0.5" and view.params.editor("Text").text() == "a, b"
    assert view.params.editor("Arm") is None                               # inferred: shown, not edited
    row = keys.index("Arm")
    assert view.params.item(row, 1).text().startswith("inferred")
    gui.wait_until(qtbot, lambda: {e.id for e in view.params.candidates("Object")} >= set(products))
    view.advanced.setChecked(True)
    assert {"Items", "Options", "Place"} <= set(view.params.keys())
    assert view.params.editor("Place").itemText(0) == "(none)"


def test_a_skill_started_from_the_gui_runs_to_success_with_the_values_typed(view, gui, qtbot, products):
    select_skill(view, "/test_robot", "gui_typed", advanced=True)
    view.params.editor("Flag").check.setChecked(True)
    set_text(view, "Count", "12")
    set_text(view, "Ratio", "0.123456789012345678")
    set_text(view, "Text", "x, y, z")
    set_text(view, "Items", '[1, "two", 3.5]')
    set_text(view, "Options", '{"speed": 0.25}')
    combo = view.params.editor("Object")
    gui.wait_until(qtbot, lambda: combo.findText(f"blue_cube  [{products[1]}]") >= 0)
    combo.setCurrentIndex(combo.findText(f"blue_cube  [{products[1]}]"))
    view.run_button.click()
    key = gui.wait_until(qtbot, lambda: view._last_started)
    task = gui.wait_until(qtbot, lambda: view.task_tree.task(key) if view.task_tree.task(key) is not None and
                          view.task_tree.task(key).ended else None, 20, "the task did not end")
    assert task.state == 1, node_messages(task)
    typed = next(n for n in task.nodes.values() if n.label == "gui_typed")
    got = eval(typed.message)  # noqa: S307 - the skill's own repr of plain values
    assert got["Flag"] is True and got["Count"] == 12 and got["Ratio"] == 0.123456789012345678
    assert got["Text"] == "x, y, z" and got["Items"] == [1, "two", 3.5] and got["Options"] == {"speed": 0.25}
    assert got["Object"] == products[1] and got["Arm"]                      # the arm was inferred
    item = view.task_tree.item(key, typed.id)
    assert item.text(1) == "Success"
    assert view.skill_tree.recent_item(0).text(0).startswith("gui_typed")


def test_a_value_that_does_not_read_as_the_type_is_not_sent(view, gui, qtbot):
    select_skill(view, "/test_robot", "gui_typed")
    set_text(view, "Count", "twelve")
    before = view._last_started
    view.run_button.click()
    assert "Count" in view.messages.text() and "not an integer" in view.messages.text()
    assert view._last_started == before


def step_count(task):
    message = next(n.message for n in task.nodes.values() if n.label == "gui_step")
    return int(message.split()[1].split("/")[0]) if message.split()[1:] else 0


def test_stop_preempts_the_running_task(view, gui, qtbot):
    key = start(view, gui, qtbot, "/test_robot", "gui_step", advanced=True, Ticks="-1", Name="forever")
    gui.wait_until(qtbot, lambda: step_count(view.task_tree.task(key)) >= 3)
    assert view.stop_button.isEnabled()
    view.stop_button.click()
    task = gui.wait_until(qtbot, lambda: view.task_tree.task(key) if view.task_tree.task(key).ended else None, 15)
    assert task.state == 2
    assert any(m.startswith("stopped at tick") for m in node_messages(task)), node_messages(task)
    assert not view.stop_button.isEnabled()


def settled_count(view, gui, qtbot, key):
    """The tick count of a paused task, once the manager republished it (it publishes a paused task once a
    second, a running one every tick) with the same count."""
    seen = {"updated": view.task_tree.task(key).updated, "count": step_count(view.task_tree.task(key))}

    def settled():
        task = view.task_tree.task(key)
        if task.updated == seen["updated"]:
            return None
        calm = task.updated - seen["updated"] > 0.7 and step_count(task) == seen["count"]
        seen["updated"], seen["count"] = task.updated, step_count(task)
        return calm

    gui.wait_until(qtbot, settled, 10, "the paused task was not republished unchanged")
    return seen["count"]


def test_pause_tick_once_and_resume(view, gui, qtbot):
    key = start(view, gui, qtbot, "/test_robot", "gui_step", advanced=True, Ticks="-1", Name="paced")
    gui.wait_until(qtbot, lambda: step_count(view.task_tree.task(key)) >= 2)
    view.pause_button.click()
    gui.wait_until(qtbot, lambda: view.task_tree.is_paused(key) and view.pause_button.text() == "Resume")
    assert view.task_tree.item(key).text(1) == "Paused"
    paused_at = settled_count(view, gui, qtbot, key)
    view.tick_button.click()
    gui.wait_until(qtbot, lambda: step_count(view.task_tree.task(key)) == paused_at + 1, 10,
                   "tick once did not advance the task")
    assert settled_count(view, gui, qtbot, key) == paused_at + 1          # exactly one tick, paused again
    view.pause_button.click()                                              # resume
    gui.wait_until(qtbot, lambda: step_count(view.task_tree.task(key)) >= paused_at + 6)
    assert not view.task_tree.is_paused(key)


def test_two_robots_each_get_their_own_commands(view, gui, qtbot):
    # the original sent every command to the first manager, and same-named skills collided (issue #46)
    first = start(view, gui, qtbot, "/test_robot", "gui_step", advanced=True, Ticks="-1", Name="mine")
    second = start(view, gui, qtbot, "/second_robot", "gui_step", advanced=True, Ticks="-1", Name="yours")
    assert first[0] == "/test_robot" and second[0] == "/second_robot"
    gui.wait_until(qtbot, lambda: any("on skiros:second_robot" in m for m in node_messages(view.task_tree.task(second))))
    assert any("on skiros:test_robot" in m for m in node_messages(view.task_tree.task(first)))
    view.task_tree.select_task(second)
    view.stop_button.click()
    gui.wait_until(qtbot, lambda: view.task_tree.task(second).ended)
    assert not view.task_tree.task(first).ended                    # only the second robot's task stopped
    view.task_tree.select_task(first)
    view.stop_button.click()
    gui.wait_until(qtbot, lambda: view.task_tree.task(first).ended)


def test_a_second_task_gets_its_own_tree(view, gui, qtbot):
    # the original crashed when a second task started
    a = start(view, gui, qtbot, "/test_robot", "gui_step", advanced=True, Ticks="-1", Name="first")
    b = start(view, gui, qtbot, "/test_robot", "gui_step", advanced=True, Ticks="-1", Name="second")
    assert a != b
    gui.wait_until(qtbot, lambda: step_count(view.task_tree.task(b)) >= 1)
    assert view.task_tree.item(a).childCount() == 1 and view.task_tree.item(b).childCount() == 1
    view.task_tree.select_task(a)
    view.stop_button.click()
    gui.wait_until(qtbot, lambda: view.task_tree.task(a).ended)
    assert not view.task_tree.task(b).ended
    assert view.task_tree.selected()[0] == a


def test_a_burst_of_tasks_all_end_in_the_tree(view, gui, qtbot, managers):
    # the original cut a batch of progress messages short
    from skiros2_skill.ros.skill_manager_interface import SkillManagerInterface

    robot = SkillManagerInterface("/test_robot", "burst")
    try:
        holder = robot.get_skill("gui_step")
        holder.ph["Ticks"].setValues([2])
        ids = [robot.execute(skill_list=[holder]) for _ in range(12)]
        assert min(ids) >= 0
        keys = [("/test_robot", tid) for tid in ids]
        gui.wait_until(qtbot, lambda: all(view.task_tree.task(k) is not None and view.task_tree.task(k).ended
                                          for k in keys), 30, "not every task of the burst ended in the tree")
        assert all(view.task_tree.task(k).state == 1 for k in keys)
    finally:
        robot.shutdown()


def test_shortcuts_act_only_inside_the_tab(make_view, gui, qtbot, managers):
    # the original's Space and + started or stopped the robot from any rqt plugin: here another plugin of the same
    # window has the focus, and no key of the skills view acts there
    from python_qt_binding.QtWidgets import QApplication, QHBoxLayout, QWidget

    from skiros2_gui.widgets.skills_view import SkillsView
    from skiros2_gui.widgets.world_model_view import WorldModelView

    view, other = make_view(SkillsView), make_view(WorldModelView)
    window = QWidget()
    layout = QHBoxLayout(window)
    layout.addWidget(view)
    layout.addWidget(other)
    window.show()
    try:
        QApplication.setActiveWindow(window)
        gui.wait_until(qtbot, lambda: view.skill_tree.item("/test_robot", "gui_step") is not None, 20)
        select_skill(view, "/test_robot", "gui_step", advanced=True)
        set_text(view, "Ticks", "-1")
        other.filter.setFocus()
        gui.wait_until(qtbot, lambda: QApplication.focusWidget() is other.filter, 5, "no focus in the other plugin")
        for key in (Qt.Key_F5, Qt.Key_F10, Qt.Key_F6, Qt.Key_Space, Qt.Key_Plus):
            qtbot.keyClick(other.filter, key)
        qtbot.keyClick(other.filter, Qt.Key_Return, Qt.ControlModifier)
        qtbot.wait(300)
        assert view._last_started is None and not view.backend.merger.running()
        view.skill_tree.setFocus()
        gui.wait_until(qtbot, lambda: QApplication.focusWidget() is view.skill_tree, 5)
        qtbot.keyClick(view.skill_tree, Qt.Key_F5)
        key = gui.wait_until(qtbot, lambda: view._last_started, 10, "F5 inside the tab did not run the skill")
        gui.wait_until(qtbot, lambda: view.task_tree.select_task(key))
        view.task_tree.setFocus()
        qtbot.keyClick(view.task_tree, Qt.Key_F5, Qt.ShiftModifier)
        gui.wait_until(qtbot, lambda: view.task_tree.task(key).ended, 15, "Shift+F5 did not stop the task")
    finally:
        for w in (view, other):
            w.setParent(None)
        window.deleteLater()


def test_show_running_parameters_fills_the_node_panel(view, gui, qtbot):
    view.debug.setChecked(True)
    try:
        key = start(view, gui, qtbot, "/test_robot", "gui_step", advanced=True, Ticks="-1", Name="watched")
        task = gui.wait_until(qtbot, lambda: view.task_tree.task(key))
        node = next(n for n in task.nodes.values() if n.label == "gui_step")
        view.task_tree.select_task(key, node.id)

        def shown():
            table = view.node_panel.params
            return {table.item(r, 0).text(): table.item(r, 1).text() for r in range(table.rowCount())
                    if table.item(r, 1) is not None}

        values = gui.wait_until(qtbot, lambda: shown() if shown().get("Name") == "watched" else None, 15,
                                f"parameters not shown: {shown()}")
        assert values["Ticks"] == "-1" and values["Robot"]
        assert view.node_panel.history.rowCount() >= 1
    finally:
        view.debug.setChecked(False)
