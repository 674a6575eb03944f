"""Live task trees: one top-level item per task (several robots, several tasks at once), its nodes below with
processor icons, state colours, time and progress message. Updated in place from merged progress."""

from __future__ import annotations

from python_qt_binding.QtCore import Qt, Signal
from python_qt_binding.QtGui import QBrush, QColor, QFont
from python_qt_binding.QtWidgets import QAbstractItemView, QHeaderView, QTreeWidget, QTreeWidgetItem

from skiros2_gui.core.graph import LOST_COLOURS, STATE_COLOURS
from skiros2_gui.core.progress import shown_fields, state_name, time_text
from skiros2_gui.resources import icon, processor_icon

__all__ = ["TaskTreeWidget", "task_state_text"]

KEY_ROLE = Qt.UserRole + 1
NODE_ROLE = Qt.UserRole + 2
COLUMNS = ["Task / skill", "State", "Time", "Progress"]


def task_state_text(task, paused=False):
    if task.lost and not task.ended:
        return "lost"
    if paused and not task.ended:
        return "Paused"
    return state_name(task.state)


_BRUSHES = {}
_PAUSED = (QBrush(QColor("#d6e4f5")), QBrush(QColor("#1f3b66")))


def _colours(state, lost=False):
    """(fill, text) brushes of a state (made once: a QBrush per update costs more than the update)."""
    key = (state, lost)
    brushes = _BRUSHES.get(key)
    if brushes is None:
        fill, text = LOST_COLOURS if lost else STATE_COLOURS.get(state, STATE_COLOURS[4])
        brushes = _BRUSHES[key] = (QBrush(QColor(fill)), QBrush(QColor(text)))
    return brushes


class _Task:
    __slots__ = ("item", "nodes", "shown", "pending", "ids", "revision", "task")

    def __init__(self, item):
        self.item = item
        self.nodes = {}       # node id -> item
        self.shown = {}       # node id -> what the item shows
        self.pending = {}     # node id -> (NodeProgress, lost) not drawn yet: the row is out of view
        self.ids = []
        self.revision = -1
        self.task = None


class TaskTreeWidget(QTreeWidget):
    """``node_selected(task_key, node_id)``: node_id -1 for a task's own row; (None, -1) when nothing is selected."""

    node_selected = Signal(object, int)

    def __init__(self, parent=None, newest_first=True):
        super().__init__(parent)
        self.setObjectName("taskTree")
        self.setColumnCount(len(COLUMNS))
        self.setHeaderLabels(COLUMNS)
        self.setSelectionMode(QAbstractItemView.SingleSelection)
        self.setUniformRowHeights(True)
        self.header().setSectionResizeMode(0, QHeaderView.Interactive)
        self.header().setStretchLastSection(True)
        self.setColumnWidth(0, 340)
        self.setColumnWidth(1, 76)
        self.setColumnWidth(2, 62)
        self._tasks = {}
        self._paused = set()
        self._newest_first = newest_first
        self.itemSelectionChanged.connect(self._on_selection)
        self.itemExpanded.connect(self._flush_visible)
        self.verticalScrollBar().valueChanged.connect(self._flush_visible)
        self.horizontalScrollBar().valueChanged.connect(self._flush_visible)

    # --- content ------------------------------------------------------------------------------------
    def update_tasks(self, changed, removed=()):
        """Applies merged progress: ``changed`` {key: TaskProgress}, ``removed`` keys."""
        self.setUpdatesEnabled(False)
        try:
            for key in removed:
                self._remove(key)
            for key, task in changed.items():
                self._update(key, task)
        finally:
            self.setUpdatesEnabled(True)

    def set_paused(self, key, paused):
        (self._paused.add if paused else self._paused.discard)(key)
        t = self._tasks.get(key)
        if t is not None and t.task is not None:
            self._update_task_row(t, t.task)

    def is_paused(self, key):
        return key in self._paused

    def clear_tasks(self, keys=None):
        for key in list(self._tasks) if keys is None else keys:
            self._remove(key)

    def _remove(self, key):
        t = self._tasks.pop(key, None)
        self._paused.discard(key)
        if t is not None:
            index = self.indexOfTopLevelItem(t.item)
            if index >= 0:
                self.takeTopLevelItem(index)

    def _update(self, key, task):
        t = self._tasks.get(key)
        if t is None:
            item = QTreeWidgetItem()
            item.setData(0, KEY_ROLE, key)
            item.setData(0, NODE_ROLE, -1)
            item.setIcon(0, icon("robot"))
            font = QFont(item.font(0))
            font.setBold(True)
            item.setFont(0, font)
            t = self._tasks[key] = _Task(item)
            if self._newest_first:
                self.insertTopLevelItem(0, item)
            else:
                self.addTopLevelItem(item)
            fresh = True
        else:
            fresh = False
        if task.revision == t.revision and t.task is not None and task.lost == t.task.lost:
            return
        t.revision = task.revision
        t.task = task
        self._update_task_row(t, task)
        ids = list(task.nodes)
        if ids != t.ids:
            self._rebuild(t, task)
        lost = task.lost and not task.ended
        viewport = self.viewport().rect()
        for nid, node in task.nodes.items():
            item = t.nodes.get(nid)
            if item is None:
                continue
            shown = shown_fields(node, lost)
            if t.shown.get(nid) == shown:
                t.pending.pop(nid, None)
                continue
            if nid in t.shown and not viewport.intersects(self.visualItemRect(item)):
                t.pending[nid] = (node, lost)        # drawn when it scrolls or expands into view
                continue
            self._paint_node(t, nid, item, node, lost, shown)
        if fresh:
            t.item.setExpanded(True)
            self._expand_all(t.item)

    def _paint_node(self, t, nid, item, node, lost, shown=None):
        if shown is None:
            shown = shown_fields(node, lost)
        t.pending.pop(nid, None)
        old = t.shown.get(nid)
        t.shown[nid] = shown
        if old is None or old[0] != node.label:
            item.setText(0, node.label)
            item.setToolTip(0, f"{node.type} · {node.label} · processor {node.processor or '(primitive)'} · id {node.id}")
        if old is None or old[1] != node.processor:
            item.setIcon(0, processor_icon(node.processor, node.parent_id == -1))
        if old is None or old[2] != node.state or old[3] != lost:
            fill, text = _colours(node.state, lost)
            item.setText(1, "lost" if lost else state_name(node.state))
            item.setBackground(1, fill)
            item.setForeground(1, text)
        if old is None or old[4] != shown[4]:
            item.setText(2, shown[4])
        if old is None or old[5] != node.message:
            item.setText(3, node.message)
            item.setToolTip(3, node.message)

    def _flush_visible(self, *_args):
        """Draws the pending changes of the rows that came into view (scrolled, expanded, resized)."""
        viewport = self.viewport().rect()
        for t in self._tasks.values():
            for nid, (node, lost) in list(t.pending.items()):
                item = t.nodes.get(nid)
                if item is None:
                    t.pending.pop(nid, None)
                elif viewport.intersects(self.visualItemRect(item)):
                    self._paint_node(t, nid, item, node, lost)

    def resizeEvent(self, event):  # noqa: N802 - Qt's name
        super().resizeEvent(event)
        self._flush_visible()

    def _update_task_row(self, t, task):
        root = task.root
        robot = task.robot.strip("/")
        t.item.setText(0, f"{robot} · {task.title}")
        t.item.setToolTip(0, f"task {task.task_id} of {task.robot}")
        state = task_state_text(task, t.item.data(0, KEY_ROLE) in self._paused)
        fill, text = _colours(task.state, task.lost and not task.ended)
        if state == "Paused":
            fill, text = _PAUSED
        t.item.setText(1, state)
        t.item.setBackground(1, fill)
        t.item.setForeground(1, text)
        if root is not None:
            t.item.setText(2, time_text(root.progress_time))
            message = "manager lost before the task ended" if task.lost and not task.ended else root.message
            t.item.setText(3, message)

    def _rebuild(self, t, task):
        expanded = {nid for nid, item in t.nodes.items() if item.isExpanded()}
        selected = self.selected()
        previous = set(t.ids)
        t.item.takeChildren()
        t.nodes = {}
        t.shown = {}
        t.pending = {}
        for nid, node in task.nodes.items():
            if node.parent_id == -1:
                continue                       # the root is the task's own row
            item = QTreeWidgetItem()
            item.setData(0, KEY_ROLE, task.key)
            item.setData(0, NODE_ROLE, nid)
            parent = t.nodes.get(node.parent_id, t.item)
            parent.addChild(item)
            t.nodes[nid] = item
        t.ids = list(task.nodes)
        for nid, item in t.nodes.items():
            if nid in expanded or nid not in previous:
                item.setExpanded(True)
        if selected[0] == task.key and selected[1] in t.nodes:
            self.setCurrentItem(t.nodes[selected[1]])

    @staticmethod
    def _expand_all(item):
        item.setExpanded(True)
        for i in range(item.childCount()):
            TaskTreeWidget._expand_all(item.child(i))

    # --- selection ----------------------------------------------------------------------------------
    def selected(self):
        """``(task key, node id)`` of the selection (node id -1: the task row), or ``(None, -1)``."""
        items = self.selectedItems()
        if not items:
            return None, -1
        key = items[0].data(0, KEY_ROLE)
        return (tuple(key) if key is not None else None), items[0].data(0, NODE_ROLE)

    def select_task(self, key, node_id=-1):
        t = self._tasks.get(key)
        if t is None:
            return False
        item = t.item if node_id == -1 else t.nodes.get(node_id)
        if item is None:
            return False
        self.setCurrentItem(item)
        self.scrollToItem(item)
        return True

    def task(self, key):
        t = self._tasks.get(key)
        return t.task if t is not None else None

    def task_keys(self):
        return list(self._tasks)

    def item(self, key, node_id=-1):
        t = self._tasks.get(key)
        if t is None:
            return None
        return t.item if node_id == -1 else t.nodes.get(node_id)

    def _on_selection(self):
        self.node_selected.emit(*self.selected())
