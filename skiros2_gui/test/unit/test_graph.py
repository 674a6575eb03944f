"""The drawing of a task: boxes without overlap, parents centred over their children, collapsed subtrees hidden,
and the same tree as Graphviz dot; the Qt view draws it and exports PNG, SVG and dot."""

import xml.etree.ElementTree as ET

import pytest

from skiros2_gui.core.graph import layout_tree, to_dot
from skiros2_gui.core.progress import NodeProgress, TaskProgress


def make_task(lost=False):
    task = TaskProgress("/test_robot", 1)
    shape = [(1, -1, "task_1", "->*", 3), (2, 1, "pick", "->*", 3), (3, 2, "locate", "", 1), (4, 2, "grasp", "|ff|", 3),
             (5, 4, "close", "", 3), (6, 4, "watch", "", 3), (7, 1, "place", "", 4)]
    nodes = [NodeProgress("/test_robot", 1, nid, parent, "", ":Skill", label, proc, state, 0, 0.0, 1.5,
                          f"{label} says \"hi\"") for nid, parent, label, proc, state in shape]
    task.apply(nodes, 1.0)
    task.lost = lost
    return task


def sizes_of(task, w=80.0, h=40.0):
    return {nid: (w + 10 * (nid % 3), h) for nid in task.nodes}


def test_layout_has_no_overlap_and_centres_parents():
    task = make_task()
    order = list(task.nodes)
    parents = {n.id: n.parent_id for n in task.nodes.values()}
    sizes = sizes_of(task)
    pos = layout_tree(order, parents, sizes)
    boxes = [(pos[i][0], pos[i][1], pos[i][0] + sizes[i][0], pos[i][1] + sizes[i][1]) for i in order]
    for a in range(len(boxes)):
        for b in range(a + 1, len(boxes)):
            ax0, ay0, ax1, ay1 = boxes[a]
            bx0, by0, bx1, by1 = boxes[b]
            assert ax1 <= bx0 or bx1 <= ax0 or ay1 <= by0 or by1 <= ay0, (order[a], order[b])
    centre = lambda i: pos[i][0] + sizes[i][0] / 2  # noqa: E731
    assert centre(4) == pytest.approx((centre(5) + centre(6)) / 2)
    assert pos[2][1] < pos[3][1] and pos[1][1] < pos[2][1]          # depth goes down


def test_collapsed_subtrees_are_not_placed():
    task = make_task()
    pos = layout_tree(list(task.nodes), {n.id: n.parent_id for n in task.nodes.values()}, sizes_of(task),
                      collapsed={4})
    assert 4 in pos and 5 not in pos and 6 not in pos


def test_dot_text_has_every_visible_node_with_its_state_colour():
    text = to_dot(make_task(), collapsed={4})
    assert text.startswith('digraph "task"')
    assert 'n3 [label="locate\\nlocate says \\"hi\\""' in text and 'fillcolor="#b9e3b2"' in text
    assert "n5" not in text and "n4 -> n5" not in text and "n1 -> n2;" in text
    assert 'fillcolor="#ececec"' in to_dot(make_task(lost=True))


def test_graph_view_draws_collapses_and_exports(qtbot, tmp_path):
    from python_qt_binding.QtGui import QImage

    from skiros2_gui.widgets.graph_view import ExportError, GraphPanel

    panel = GraphPanel()
    qtbot.addWidget(panel)
    panel.resize(800, 500)
    panel.show()
    task = make_task()
    panel.show_task(task)
    assert sorted(panel.view.visible_ids()) == sorted(task.nodes)
    panel.view.toggle(4)
    assert 5 not in panel.view.visible_ids() and 4 in panel.view.visible_ids()
    panel.view.toggle(4)
    assert 5 in panel.view.visible_ids()
    png, svg, dot = (str(tmp_path / f"task.{ext}") for ext in ("png", "svg", "dot"))
    assert panel.export(png) and panel.export(svg) and panel.export(dot)
    image = QImage(png)
    assert not image.isNull() and image.width() > 200 and image.height() > 100
    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg") and len(list(root.iter())) > 20
    assert "n6" in open(dot).read()
    with pytest.raises(ExportError, match="use .png, .svg or .dot"):
        panel.view.export(str(tmp_path / "task.pdf"))
    messages = []
    panel.message.connect(lambda level, text: messages.append((level, text)))
    assert not panel.export(str(tmp_path / "missing" / "x.png"))
    assert messages and messages[-1][0] == "error" and "cannot write" in messages[-1][1]


def test_graph_view_updates_in_place_while_the_task_runs(qtbot):
    from skiros2_gui.widgets.graph_view import GraphView

    view = GraphView()
    qtbot.addWidget(view)
    task = make_task()
    view.show_task(task)
    frames = {nid: box.frame for nid, box in view._boxes.items()}
    later = task.copy()
    n = later.nodes[5]
    later.apply([NodeProgress(n.robot, n.task_id, n.id, n.parent_id, n.parent_label, n.type, n.label, n.processor, 1,
                              1, 0.0, 2.0, "closed")], 2.0, full=False)
    view.show_task(later)
    assert {nid: box.frame for nid, box in view._boxes.items()} == frames       # no rebuild
    assert view._boxes[5].message.text() == "closed"
    view.show_task(None)
    assert view.visible_ids() == []
