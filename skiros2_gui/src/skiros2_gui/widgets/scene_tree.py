"""The scene tree: world-model elements under their parents, updated in place as the scene changes."""

from __future__ import annotations

from python_qt_binding.QtCore import Qt, Signal
from python_qt_binding.QtGui import QBrush, QColor, QFont
from python_qt_binding.QtWidgets import QAbstractItemView, QHeaderView, QTreeWidget, QTreeWidgetItem

from skiros2_common.core.vocabulary import SCENE_ROOT
from skiros2_gui.core.scene import SKILLS_GROUP, scene_tree
from skiros2_gui.resources import icon

__all__ = ["SceneTreeWidget", "element_text"]

ID_ROLE = Qt.UserRole + 1


def element_text(e):
    """What the tree shows for an element: its label, or its id when it has none."""
    return e.label if e.label else e.id


def _icon_name(e):
    if e.id == SCENE_ROOT or e.type == "skiros:Scene":
        return "scene"
    if e.type == "cora:Robot" or e.hasProperty("skiros:SkillMgr"):
        return "robot"
    return "element"


class SceneTreeWidget(QTreeWidget):
    """Columns Element / Type / ID. ``element_selected(id)`` ("" when nothing is selected)."""

    element_selected = Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("sceneTree")
        self.setColumnCount(3)
        self.setHeaderLabels(["Element", "Type", "ID"])
        self.setSelectionMode(QAbstractItemView.SingleSelection)
        self.setUniformRowHeights(True)
        self.setAlternatingRowColors(True)
        self.header().setSectionResizeMode(0, QHeaderView.Interactive)
        self.header().setStretchLastSection(True)
        self.setColumnWidth(0, 250)
        self.setColumnWidth(1, 150)
        self._items = {}           # element id -> item
        self._groups = {}          # robot id -> its "skills" group item
        self._filter = ""
        self._first = True
        self.itemSelectionChanged.connect(self._on_selection)

    # --- content ------------------------------------------------------------------------------------
    def set_scene(self, elements, predicates=None):
        """Shows ``{id: Element}``: items are kept (expansion and selection stay), moved or removed as needed."""
        parents = scene_tree(elements, predicates)
        selected = self.selected_id()
        self.blockSignals(True)
        try:
            for eid in [i for i in self._items if i not in elements]:
                self._drop(eid)
            for eid in self._order(parents):
                self._place(elements[eid], parents[eid])
            for robot in [r for r, g in self._groups.items() if g.childCount() == 0 or r not in self._items]:
                self._drop_group(robot)
            self._apply_filter()
        finally:
            self.blockSignals(False)
        if self._first and self._items:
            self._first = False
            self.expandToDepth(1)
        if selected and selected not in self._items:
            self.element_selected.emit("")

    @staticmethod
    def _order(parents):
        """Ids with every parent before its children."""
        depth = {}

        def d(eid):
            if eid not in depth:
                parent = parents[eid][0]
                depth[eid] = 0 if parent is None else d(parent) + 1
            return depth[eid]

        return sorted(parents, key=lambda i: (d(i), i))

    def _place(self, e, parent_info):
        parent_id, group = parent_info
        item = self._items.get(e.id)
        if item is None:
            item = QTreeWidgetItem()
            item.setData(0, ID_ROLE, e.id)
            self._items[e.id] = item
        texts = (element_text(e), e.type, e.id)
        if item.text(1) != e.type or item.icon(0).isNull():
            item.setIcon(0, icon(_icon_name(e)))
            item.setToolTip(0, f"{e.id} ({e.type})")
        for col, text in enumerate(texts):
            if item.text(col) != text:
                item.setText(col, text)
        if parent_id is None:
            target = None
        elif group == SKILLS_GROUP:
            target = self._group(parent_id)
        else:
            target = self._items.get(parent_id)
        current = item.parent()
        in_top = current is None and self.indexOfTopLevelItem(item) >= 0
        if target is None:
            if not in_top:
                if current is not None:
                    current.removeChild(item)
                self._insert(None, item)
        elif current is not target:
            if current is not None:
                current.removeChild(item)
            elif in_top:
                self.takeTopLevelItem(self.indexOfTopLevelItem(item))
            self._insert(target, item)

    def _insert(self, parent, item):
        """Inserts at the sorted place (by text), groups last."""
        key = (item.data(0, ID_ROLE) is None, item.text(0).lower(), item.text(2))
        count = parent.childCount() if parent is not None else self.topLevelItemCount()
        at = count
        for i in range(count):
            other = parent.child(i) if parent is not None else self.topLevelItem(i)
            if key < (other.data(0, ID_ROLE) is None, other.text(0).lower(), other.text(2)):
                at = i
                break
        if parent is not None:
            parent.insertChild(at, item)
        else:
            self.insertTopLevelItem(at, item)

    def _group(self, robot_id):
        group = self._groups.get(robot_id)
        robot = self._items.get(robot_id)
        if group is None and robot is not None:
            group = QTreeWidgetItem(["skills", "", ""])
            group.setIcon(0, icon("skill"))
            font = QFont(group.font(0))
            font.setItalic(True)
            group.setFont(0, font)
            group.setForeground(0, QBrush(QColor("#606060")))
            self._groups[robot_id] = group
            self._insert(robot, group)
        return group

    def _drop(self, eid):
        item = self._items.pop(eid)
        for i in reversed(range(item.childCount())):     # children are placed again below their new parent
            child = item.takeChild(i)
            if child.data(0, ID_ROLE) is None:
                continue
            self._insert(None, child)
        parent = item.parent()
        if parent is not None:
            parent.removeChild(item)
        else:
            index = self.indexOfTopLevelItem(item)
            if index >= 0:
                self.takeTopLevelItem(index)

    def _drop_group(self, robot_id):
        group = self._groups.pop(robot_id)
        for i in reversed(range(group.childCount())):
            self._insert(None, group.takeChild(i))
        if group.parent() is not None:
            group.parent().removeChild(group)

    # --- selection and filter -----------------------------------------------------------------------
    def selected_id(self):
        items = self.selectedItems()
        return (items[0].data(0, ID_ROLE) or "") if items else ""

    def select(self, eid):
        item = self._items.get(eid)
        if item is not None:
            self.setCurrentItem(item)
            self.scrollToItem(item)
            return True
        return False

    def item(self, eid):
        return self._items.get(eid)

    def ids(self):
        return list(self._items)

    def _on_selection(self):
        self.element_selected.emit(self.selected_id())

    def set_filter(self, text):
        self._filter = text.strip().lower()
        self._apply_filter()

    def _apply_filter(self):
        words = self._filter.split()

        def visit(item):
            text = " ".join(item.text(c) for c in range(3)).lower()
            own = all(w in text for w in words)
            child_match = False
            for i in range(item.childCount()):
                child_match = visit(item.child(i)) or child_match
            item.setHidden(bool(words) and not (own or child_match))
            if words and child_match:
                item.setExpanded(True)
            return own or child_match

        for i in range(self.topLevelItemCount()):
            visit(self.topLevelItem(i))
