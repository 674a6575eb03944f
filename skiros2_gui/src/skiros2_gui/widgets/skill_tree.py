"""The skill tree: "Recently used", then every robot's skills by ontology category, with a filter."""

from __future__ import annotations

from python_qt_binding.QtCore import Qt, Signal
from python_qt_binding.QtGui import QBrush, QColor, QFont
from python_qt_binding.QtWidgets import QAbstractItemView, QTreeWidget, QTreeWidgetItem

from skiros2_gui.core.skill_catalog import catalog, short_name, skill_matches
from skiros2_gui.resources import icon

__all__ = ["SkillTreeWidget"]

KEY_ROLE = Qt.UserRole + 1
RECENT = "Recently used"


class SkillTreeWidget(QTreeWidget):
    """``skill_selected(manager, label)`` ("", "" when no skill is selected)."""

    skill_selected = Signal(str, str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("skillTree")
        self.setHeaderLabels(["Skill"])
        self.setHeaderHidden(True)
        self.setSelectionMode(QAbstractItemView.SingleSelection)
        self.setUniformRowHeights(True)
        self._skills = {}        # manager -> {label: type}
        self._parents = {}
        self._recent = []
        self._filter = ""
        self._items = {}         # (manager, label) -> the item under its robot
        self.itemSelectionChanged.connect(self._on_selection)

    def set_skills(self, skills_by_manager, parents=None, recent=None):
        """Rebuilds the tree (selection and expanded robots kept)."""
        self._skills = {m: dict(s) for m, s in skills_by_manager.items()}
        if parents is not None:
            self._parents = dict(parents)
        if recent is not None:
            self._recent = list(recent)
        selected = self.selected()
        expanded = {self.topLevelItem(i).text(0) for i in range(self.topLevelItemCount())
                    if self.topLevelItem(i).isExpanded()}
        first = self.topLevelItemCount() == 0
        self.blockSignals(True)
        try:
            self.clear()
            self._items = {}
            entries = catalog(self._skills, self._parents)
            recent_item = QTreeWidgetItem([RECENT])
            font = QFont(recent_item.font(0))
            font.setItalic(True)
            recent_item.setFont(0, font)
            recent_item.setIcon(0, icon("category"))
            recent_item.setFlags(Qt.ItemIsEnabled)
            by_key = {e.key: e for e in entries}
            for manager, label in self._recent:
                entry = by_key.get((manager, label))
                child = QTreeWidgetItem([f"{label}  ({manager.strip('/')})"])
                child.setData(0, KEY_ROLE, (manager, label))
                child.setIcon(0, icon("skill"))
                if entry is None:
                    child.setForeground(0, QBrush(QColor("#9a9a9a")))
                    child.setToolTip(0, f"{label} on {manager}: that manager does not offer it now")
                    child.setFlags(Qt.ItemIsEnabled)
                else:
                    child.setToolTip(0, f"{entry.type} on {manager}")
                recent_item.addChild(child)
            if self._recent:
                self.addTopLevelItem(recent_item)
                recent_item.setExpanded(True)
            robots = {}
            folders = {}
            for e in entries:
                robot = robots.get(e.manager)
                if robot is None:
                    robot = robots[e.manager] = QTreeWidgetItem([e.manager.strip("/")])
                    robot.setIcon(0, icon("robot"))
                    robot.setToolTip(0, f"skill manager {e.manager}")
                    robot.setFlags(Qt.ItemIsEnabled)
                    self.addTopLevelItem(robot)
                    robot.setExpanded(first or e.manager.strip("/") in expanded)
                parent = robot
                for depth in range(len(e.path)):
                    key = (e.manager, e.path[: depth + 1])
                    folder = folders.get(key)
                    if folder is None:
                        folder = folders[key] = QTreeWidgetItem([e.path[depth]])
                        folder.setIcon(0, icon("category"))
                        folder.setFlags(Qt.ItemIsEnabled)
                        parent.addChild(folder)
                        folder.setExpanded(True)
                    parent = folder
                item = QTreeWidgetItem([e.label])
                item.setData(0, KEY_ROLE, e.key)
                item.setIcon(0, icon("skill"))
                item.setToolTip(0, f"{e.label}: {e.type} ({short_name(e.type)}) on {e.manager}")
                parent.addChild(item)
                self._items[e.key] = item
            self._apply_filter()
            kept = selected != ("", "") and self.select(*selected)   # the same skill: no signal, values stay
        finally:
            self.blockSignals(False)
        if selected != ("", "") and not kept:
            self.skill_selected.emit("", "")

    def set_recent(self, recent):
        self.set_skills(self._skills, None, recent)

    def selected(self):
        items = self.selectedItems()
        key = items[0].data(0, KEY_ROLE) if items else None
        return tuple(key) if key else ("", "")

    def select(self, manager, label):
        item = self._items.get((manager, label))
        if item is None:
            return False
        self.setCurrentItem(item)
        self.scrollToItem(item)
        return True

    def item(self, manager, label):
        return self._items.get((manager, label))

    def recent_item(self, index):
        for i in range(self.topLevelItemCount()):
            top = self.topLevelItem(i)
            if top.text(0) == RECENT and index < top.childCount():
                return top.child(index)
        return None

    def _on_selection(self):
        items = self.selectedItems()
        key = items[0].data(0, KEY_ROLE) if items else None
        if key and items[0].parent() is not None and items[0].parent().text(0) == RECENT:
            if self.select(*key):                    # the same skill, under its robot
                return
        self.skill_selected.emit(*(tuple(key) if key else ("", "")))

    def set_filter(self, text):
        self._filter = text
        self._apply_filter()

    def _apply_filter(self):
        text = self._filter.strip()
        entries = {e.key: e for e in catalog(self._skills, self._parents)}

        def visit(item):
            key = item.data(0, KEY_ROLE)
            own = bool(text) and key is not None and tuple(key) in entries and skill_matches(entries[tuple(key)], text)
            child = False
            for i in range(item.childCount()):
                child = visit(item.child(i)) or child
            shown = not text or own or child
            item.setHidden(not shown)
            if text and child:
                item.setExpanded(True)
            return own or child

        for i in range(self.topLevelItemCount()):
            visit(self.topLevelItem(i))
