"""The World Model tab: the scene tree, the selected element's properties and relations, scene files.

The tree follows ``/wm/monitor`` (through the Backend's SceneModel, resynchronised when a message is
missed) and is repainted at most ten times a second. Every change the user makes is one world-model call
off the GUI thread; the tree shows its effect when the world model announces it, so what is shown is what
the world model holds. Selecting an element highlights its interactive marker in RViz (the world model's
marker server, ``wm_markers``).
"""

from __future__ import annotations

import json

from python_qt_binding.QtCore import Qt
from python_qt_binding.QtWidgets import (
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QMessageBox,
    QPushButton,
    QSplitter,
    QVBoxLayout,
    QWidget,
)

from skiros2_common.core import world_element
from skiros2_common.core.vocabulary import SCENE_ROOT
from skiros2_common.core.world_element import Element
from skiros2_gui.core.scene import TreePredicates
from skiros2_gui.core.settings import read_json, read_str

from .element_tables import PropertiesTable, RelationsTable
from .scene_tree import SceneTreeWidget, element_text
from .view import View, add_remove_buttons, filter_box
from .wm_dialogs import AddElementDialog, AddPropertyDialog, AddRelationDialog

__all__ = ["WorldModelView"]

DEFAULT_SCENE_FILE = "scene.turtle"
PROTECTED_RELATIONS = {"skiros:hasSkill": "the skill manager registers its skills: stop the manager to remove them"}


class WorldModelView(View):
    """See the module docstring."""

    COMPONENTS = ("ros", "wm")

    def __init__(self, parent=None, handle=None):
        super().__init__(parent, handle)
        self.setObjectName("WorldModelView")
        self.predicates = TreePredicates()
        self.elements = {}
        self.dialog = None
        self._select_when_added = None
        self._scene_file_asked = False
        self._build()
        self.listen()

    # --- layout ---------------------------------------------------------------------------------------
    def _build(self):
        bar = QHBoxLayout()
        bar.addWidget(QLabel("Scene file", self))
        self.scene_file = QLineEdit(DEFAULT_SCENE_FILE, self)
        self.scene_file.setToolTip("A Turtle file relative to the world model's workspace_dir")
        self.scene_file.setMinimumWidth(180)
        bar.addWidget(self.scene_file, 1)
        self.load_button = QPushButton("Load scene", self)
        self.load_button.clicked.connect(self.load_scene)
        self.save_button = QPushButton("Save scene", self)
        self.save_button.clicked.connect(self.save_scene)
        bar.addWidget(self.load_button)
        bar.addWidget(self.save_button)
        bar.addSpacing(16)
        self.refresh_button = QPushButton("Reload", self)
        self.refresh_button.setToolTip("Read the whole scene again from the world model")
        self.refresh_button.clicked.connect(self.backend.request_scene)
        bar.addWidget(self.refresh_button)
        self.body.addLayout(bar)

        split = QSplitter(Qt.Horizontal, self)
        split.setObjectName("wmSplit")
        left = QWidget(split)
        left_layout = QVBoxLayout(left)
        left_layout.setContentsMargins(0, 0, 0, 0)
        tools = QHBoxLayout()
        self.filter = filter_box(left, "Filter elements (label, type, id)", lambda t: self.tree.set_filter(t))
        tools.addWidget(self.filter, 1)
        self.add_button, self.remove_button = add_remove_buttons(
            left, tools, ("Add an element in the selected one", self.add_element),
            ("Remove the selected element and what it contains", self.remove_element), stretch=False)
        left_layout.addLayout(tools)
        self.tree = SceneTreeWidget(left)
        self.tree.element_selected.connect(self._on_selected)
        left_layout.addWidget(self.tree, 1)
        self.scene_info = QLabel("", left)
        self.scene_info.setStyleSheet("color:#6a6a6a;")
        left_layout.addWidget(self.scene_info)

        right = QSplitter(Qt.Vertical, split)
        props_box = QGroupBox("Properties", right)
        props_layout = QVBoxLayout(props_box)
        self.properties = PropertiesTable(props_box)
        self.properties.edited.connect(self._property_edited)
        self.properties.invalid.connect(lambda text: self.notify("error", text))
        props_layout.addWidget(self.properties, 1)
        prop_tools = QHBoxLayout()
        self.add_property_button, self.remove_property_button = add_remove_buttons(
            props_box, prop_tools, ("Add a property", self.add_property),
            ("Remove the selected property", self.remove_property))
        props_layout.addLayout(prop_tools)
        rel_box = QGroupBox("Relations", right)
        rel_layout = QVBoxLayout(rel_box)
        self.relations = RelationsTable(rel_box)
        rel_layout.addWidget(self.relations, 1)
        rel_tools = QHBoxLayout()
        self.add_relation_button, self.remove_relation_button = add_remove_buttons(
            rel_box, rel_tools, ("Add a relation", self.add_relation),
            ("Remove the selected relation", self.remove_relation))
        rel_layout.addLayout(rel_tools)
        right.setStretchFactor(0, 3)
        right.setStretchFactor(1, 2)
        split.setStretchFactor(0, 2)
        split.setStretchFactor(1, 3)
        split.setSizes([560, 700])
        self.split = split
        self.body.addWidget(split, 1)
        self._update_buttons()

    # --- backend events -------------------------------------------------------------------------------
    def on_status(self, data):
        super().on_status(data)
        component, level, _text = data
        if component == "wm" and level == "ok" and not self._scene_file_asked:
            self._scene_file_asked = True
            self.backend.wm_call(lambda w: w.get_scene_name(), self._got_scene_name, lambda _exc: None,
                                 what="the world model's init_scene")

    def _got_scene_name(self, name):
        if name and self.scene_file.text() in ("", DEFAULT_SCENE_FILE):
            self.scene_file.setText(name)

    def on_predicates(self, predicates):
        self.predicates = predicates
        self._render()

    def on_scene(self, _revision):
        self._render()

    def _render(self):
        _revision, self.elements = self.backend.scene.snapshot()
        self.tree.set_scene(self.elements, self.predicates)
        in_sync = self.backend.scene.in_sync
        self.scene_info.setText(f"{len(self.elements)} elements" + ("" if in_sync or not self.elements else
                                                                    " (being read again)"))
        if self._select_when_added and self.tree.select(self._select_when_added):
            self._select_when_added = None
        self._show_selected()

    # --- selection ------------------------------------------------------------------------------------
    def selected(self):
        """The selected Element, or None."""
        return self.elements.get(self.tree.selected_id())

    def _on_selected(self, eid):
        self.backend.highlight(eid)
        self._show_selected()

    def _show_selected(self):
        e = self.selected()
        self.properties.show_element(e, self._protected(e))
        names = {eid: element_text(x) for eid, x in self.elements.items()}
        self.relations.show_relations(e, names)
        self._update_buttons()

    def _update_buttons(self):
        e = self.selected()
        has = e is not None
        self.add_button.setEnabled(has)
        self.remove_button.setEnabled(has and e.id != SCENE_ROOT)
        self.add_property_button.setEnabled(has)
        self.remove_property_button.setEnabled(has)
        self.add_relation_button.setEnabled(has)
        self.remove_relation_button.setEnabled(has)

    @staticmethod
    def _protected(e):
        """Keys a reasoner manages (it would add them again): they can be edited, not removed.

        The reasoner plugins are loaded by the Backend off the GUI thread; until then only
        ``skiros:DiscreteReasoner`` itself is protected.
        """
        if e is None:
            return set()
        keys = {"skiros:DiscreteReasoner"} if e.hasProperty("skiros:DiscreteReasoner") else set()
        registry = world_element.reasoners
        if registry.loaded and e.hasProperty("skiros:DiscreteReasoner", not_none=True):
            mine = set(e.getProperty("skiros:DiscreteReasoner").values)
            keys |= {k for k in e.available_properties if registry.by_property.get(k) in mine}
        return keys

    def _need_selection(self, what):
        e = self.selected()
        if e is None:
            self.notify("error", f"Select an element first, then {what}.")
        return e

    # --- edits ------------------------------------------------------------------------------------------
    def _change_properties(self, eid, change, done, failed):
        """Reads the element from the world model, ``change(element)``, writes its label and properties back."""
        def call(wmi):
            current = wmi.get_element(eid)
            change(current)
            wmi.update_element_properties(current)

        self.backend.wm_call(call, lambda _r: self.notify("ok", f"{eid}: {done}"), self.call_failed(failed),
                             what=f"updating {eid}")

    def _property_edited(self, key, value):
        e = self.selected()
        if e is None:
            return

        def change(current):
            if key == "label":
                current.label = value
            else:
                current.setProperty(key, value)

        self._change_properties(e.id, change, f"{key} updated", f"Updating {key} of {e.id}")

    def add_element(self):
        parent = self._need_selection("add an element in it")
        if parent is None:
            return
        self.dialog = AddElementDialog(self.backend, parent, self)
        self.dialog.accepted.connect(lambda d=self.dialog: self._add_element(parent.id, d.result_values()))
        self.dialog.open()

    def _add_element(self, parent_id, choice):
        relation = {"src": parent_id, "type": choice["relation"], "dst": "-1"}

        def add(wmi):
            if choice["template"]:
                e = wmi.instanciate(choice["template"], recursive=True, relations=[relation])
                if choice["label"]:
                    e.label = choice["label"]
                    wmi.update_element_properties(e)
            else:
                e = Element(choice["type"], choice["label"])
                e.addRelation(parent_id, choice["relation"], "-1")
                wmi.add_element(e)
            return e.id

        def added(eid):
            self._select_when_added = eid
            self.notify("ok", f"Added {eid}")
            self._render()

        self.backend.wm_call(add, added, self.call_failed("Adding the element"), what="adding an element")

    def remove_element(self):
        e = self._need_selection("remove it")
        if e is None:
            return
        if e.id == SCENE_ROOT:
            self.notify("error", "The scene root cannot be removed (load an empty scene instead).")
            return
        self.dialog = QMessageBox(QMessageBox.Question, "Remove element",
                                  f"Remove {element_text(e)} ({e.id}) and everything it contains?",
                                  QMessageBox.Yes | QMessageBox.Cancel, self)
        self.dialog.accepted.connect(lambda eid=e.id: self._remove(eid))
        self.dialog.open()

    def _remove(self, eid):
        self.backend.wm_call(lambda wmi: wmi.remove_element(eid, recursive=True),
                             lambda _r: self.notify("ok", f"Removed {eid}"), self.call_failed(f"Removing {eid}"),
                             what=f"removing {eid}")

    def add_property(self):
        e = self._need_selection("add a property to it")
        if e is None:
            return
        self.dialog = AddPropertyDialog(self.backend, e, self)
        self.dialog.accepted.connect(lambda d=self.dialog: self._property_edited(*d.result_values()))
        self.dialog.open()

    def remove_property(self):
        e = self._need_selection("choose a property to remove")
        if e is None:
            return
        key = self.properties.selected_key()
        if not key or key in ("id", "type", "label"):
            self.notify("error", "Select a property row (not id, type or label) to remove it.")
            return
        if key in self._protected(e):
            self.notify("error", f"{key} is managed by a reasoner of {e.id}: it would come back; edit its value "
                                 "instead.")
            return
        self._change_properties(e.id, lambda current: current.removeProperty(key), f"{key} removed",
                                f"Removing {key} of {e.id}")

    def add_relation(self):
        e = self._need_selection("add a relation to it")
        if e is None:
            return
        self.dialog = AddRelationDialog(self.backend, e, self.elements, self)
        self.dialog.accepted.connect(lambda d=self.dialog: self._set_relation(*d.result_values(), True))
        self.dialog.open()

    def remove_relation(self):
        if self._need_selection("choose a relation to remove") is None:
            return
        relation = self.relations.selected_relation()
        if relation is None:
            self.notify("error", "Select a relation row to remove it.")
            return
        if relation[1] in PROTECTED_RELATIONS:
            self.notify("error", f"{relation[1]} cannot be removed here: {PROTECTED_RELATIONS[relation[1]]}.")
            return
        self._set_relation(*relation, False)

    def _set_relation(self, s, p, o, value):
        def call(wmi):
            owner = Element().getAssociatedReasonerId(p)
            if owner:
                raise ValueError(f"{p} is computed by the reasoner {owner}, not stored: it cannot be "
                                 f"{'added' if value else 'removed'}")
            if not wmi.set_relation(s, p, o, value):
                raise ValueError(f"the world model refused {s} {p} {o} (see its log)")
            return True

        verb = "Added" if value else "Removed"
        self.backend.wm_call(call, lambda _r: self.notify("ok", f"{verb} {s} {p} {o}"),
                             self.call_failed(f"{'Adding' if value else 'Removing'} the relation"),
                             what="changing a relation")

    # --- scene files --------------------------------------------------------------------------------
    def load_scene(self):
        name = self.scene_file.text().strip()
        if not name:
            self.notify("error", "Give the scene file to load (relative to the world model's workspace).")
            return
        self.dialog = QMessageBox(QMessageBox.Question, "Load scene",
                                  f"Replace the scene with {name}?", QMessageBox.Yes | QMessageBox.Cancel, self)
        self.dialog.accepted.connect(lambda: self._load(name))
        self.dialog.open()

    def _load(self, name):
        def load(wmi):
            if not wmi.load(name):
                raise ValueError(f"the world model could not load {name} (see its log)")
            return name

        self.backend.wm_call(load, lambda n: self.notify("ok", f"Loaded {n}"), self.call_failed(f"Loading {name}"),
                             what=f"loading {name}", timeout=60.0)

    def save_scene(self):
        name = self.scene_file.text().strip()
        if not name:
            self.notify("error", "Give the scene file to save to (relative to the world model's workspace).")
            return

        def save(wmi):
            if not wmi.save(name):
                raise ValueError(f"the world model could not save {name} (see its log)")
            return name

        self.backend.wm_call(save, lambda n: self.notify("ok", f"Saved the scene to {n}"),
                             self.call_failed(f"Saving {name}"), what=f"saving {name}", timeout=60.0)

    # --- settings -----------------------------------------------------------------------------------
    def save_settings(self, settings):
        settings.set_value("scene_name", self.scene_file.text())
        settings.set_value("filter", self.filter.text())
        settings.set_value("splitter", json.dumps([int(s) for s in self.split.sizes()]))   # JSON text for rqt's INI
        settings.set_value("selected", self.tree.selected_id())

    def restore_settings(self, settings):
        name = read_str(settings, "scene_name", "")
        if name:
            self.scene_file.setText(name)
        self.filter.setText(read_str(settings, "filter", ""))
        sizes = read_json(settings, "splitter", None)
        if isinstance(sizes, list) and len(sizes) == 2 and all(isinstance(s, int) for s in sizes):
            self.split.setSizes(sizes)
        selected = read_str(settings, "selected", "")
        if selected and not self.tree.select(selected):
            self._select_when_added = selected
