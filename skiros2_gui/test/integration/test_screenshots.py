"""Screenshots of each tab with real content (a scene, running task trees of two robots, the log and a replay).

They go to ``$SKIROS2_GUI_SCREENSHOTS`` when it is set (the package README shows the ones in ``doc/``:
``SKIROS2_GUI_SCREENSHOTS=skiros2_gui/doc python3 -m pytest skiros2_gui/test/integration/test_screenshots.py``),
else to the test's temporary folder. The test checks that each picture shows content, not an empty window.
"""

import os

import pytest

from skiros2_common.core.world_element import Element

ROBOTS = ("/test_robot", "/second_robot")


def place(wmi, etype, label, parent, xyz, size=(0.3, 0.3, 0.2), **props):
    e = Element(etype, label)
    e.setData(":Position", list(xyz))
    e.setData(":Orientation", [0.0, 0.0, 0.0, 1.0])
    e.setData(":Size", list(size))
    for key, value in props.items():
        e.setProperty(f"skiros:{key}", value)
    e.addRelation(parent, "skiros:contain", "-1")
    wmi.add_element(e)
    return e.id


@pytest.fixture(scope="module")
def scene(wmi, managers, spatial_reasoner):
    table = place(wmi, "skiros:Location", "work_table", "skiros:Scene-0", (1.0, 0.0, 0.0), (1.2, 0.8, 0.75))
    start = place(wmi, "skiros:LargeBox", "start_box", table, (0.2, 0.1, 0.8), ContainerState="Full")
    place(wmi, "skiros:Starter", "starter1", start, (0.0, 0.05, 0.05), (0.06, 0.06, 0.1), Weight=0.35)
    place(wmi, "skiros:Starter", "starter2", start, (0.0, -0.05, 0.05), (0.06, 0.06, 0.1), Weight=0.35)
    place(wmi, "skiros:LargeBox", "target_box", table, (-0.3, -0.1, 0.8), ContainerState="Empty")
    return {"start": start}


def colours(image, step=16):
    seen = set()
    background = 0
    for x in range(0, image.width(), step):
        for y in range(0, image.height(), step):
            rgb = image.pixel(x, y) & 0xFFFFFF
            seen.add(rgb)
            background += rgb in (0xFFFFFF, 0xFBFBFB, 0xEFEFEF, 0xF0F0F0)
    return len(seen), background / max(1, (image.width() // step + 1) * (image.height() // step + 1))


def test_screenshots_of_each_tab(qtbot, backend_handle, gui, scene, managers, tmp_path):
    from python_qt_binding.QtWidgets import QApplication

    from skiros2_gui.widgets.main_widget import SkirosWidget

    out = os.environ.get("SKIROS2_GUI_SCREENSHOTS") or str(tmp_path)
    os.makedirs(out, exist_ok=True)
    widget = SkirosWidget()
    qtbot.addWidget(widget)
    widget.resize(1280, 800)
    widget.show()
    try:
        skills, wm, logs = widget.skills, widget.world_model, widget.logs
        gui.wait_until(qtbot, lambda: all(skills.skill_tree.item(r, "gui_mission") is not None for r in ROBOTS), 30)
        gui.wait_until(qtbot, lambda: skills.skill_tree.item(ROBOTS[0], "gui_mission").parent().text(0) != "test_robot")

        # a finished task saved to a log, for the replay
        logs.folder.setText(str(tmp_path / "logs"))
        logs.save_logs.setChecked(True)
        skills.skill_tree.select(ROBOTS[0], "gui_mission")
        skills.advanced.setChecked(True)
        skills.params.editor("Ticks").setText("6")
        skills.run()
        first = gui.wait_until(qtbot, lambda: skills._last_started, 15, skills.messages.text())
        gui.wait_until(qtbot, lambda: skills.task_tree.task(first) is not None and skills.task_tree.task(first).ended, 30)
        logs.save_logs.setChecked(False)
        skills.clear_finished()

        # two robots at work
        skills.debug.setChecked(True)
        skills.params.editor("Ticks").setText("150")
        skills.run()
        mission = gui.wait_until(qtbot, lambda: skills._last_started if skills._last_started != first else None, 15)
        skills.skill_tree.select(ROBOTS[1], "gui_step")
        skills.params.editor("Name").setText("inspect")
        skills.run()
        second = gui.wait_until(qtbot, lambda: skills._last_started if skills._last_started != mission else None, 15)

        def node(key, name):
            task = skills.task_tree.task(key)
            return next((n for n in task.nodes.values() if n.message.startswith(name)), None) if task else None

        grasp = gui.wait_until(qtbot, lambda: node(mission, "grasp "), 30, "the mission did not reach grasp")
        def count(n):
            return int(n.message.split()[1].split("/")[0]) if n is not None else 0

        gui.wait_until(qtbot, lambda: count(node(second, "inspect ")) >= 20 and count(node(mission, "grasp ")) >= 25, 30)
        grasp = node(mission, "grasp ")
        skills.task_tree.select_task(mission, grasp.id)
        gui.wait_until(qtbot, lambda: skills.node_panel.params.rowCount() > 2, 15, "no running parameters shown")
        widget.tabs.setCurrentWidget(skills)
        skills.task_tabs.setCurrentIndex(0)
        QApplication.processEvents()
        shots = {"task_tab.png": widget.grab()}
        skills.task_tabs.setCurrentIndex(1)
        skills.graph.view.zoom_fit()
        QApplication.processEvents()
        shots["task_graph.png"] = widget.grab()

        widget.tabs.setCurrentWidget(wm)
        gui.wait_until(qtbot, lambda: wm.tree.select(scene["start"]), 15)
        QApplication.processEvents()
        shots["world_model_tab.png"] = widget.grab()

        widget.tabs.setCurrentWidget(logs)
        logs.include.setText("grasp, watch, inspect")
        logs.refresh_files()
        gui.wait_until(qtbot, lambda: logs.files.count() >= 1)
        logs.open_log(logs.files.item(0).data(0x0100))
        gui.wait_until(qtbot, lambda: logs.replay is not None, 15, logs.messages.text())
        logs.seek(len(logs.replay) // 2)
        logs.replay_tree.select_task(logs._replay_key)
        QApplication.processEvents()
        shots["logs_tab.png"] = widget.grab()

        for name, pixmap in shots.items():
            path = os.path.join(out, name)
            assert pixmap.save(path, "PNG"), path
            image = pixmap.toImage()
            assert (image.width(), image.height()) == (1280, 800)
            distinct, blank = colours(image)
            assert distinct >= 12 and blank < 0.9, (name, distinct, blank)
        skills.debug.setChecked(False)
        for key in (mission, second):
            skills.backend.task_command(key[0], "preempt", key[1])
        gui.wait_until(qtbot, lambda: not skills.backend.merger.running(), 20)
    finally:
        widget.shutdown()
