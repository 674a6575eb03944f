"""Dialogs of the World Model tab: add an element, a property, a relation.

Every list in them (classes, template individuals, properties of the ontology) is read from the world model
off the GUI thread: the dialog opens at once and fills its lists as the answers come.
"""

from __future__ import annotations

from python_qt_binding.QtCore import Qt
from python_qt_binding.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QFormLayout,
    QLabel,
    QLineEdit,
    QVBoxLayout,
    QWidget,
)

from skiros2_gui.core.values import parse_values

from .scene_tree import element_text

__all__ = ["AddElementDialog", "AddPropertyDialog", "AddRelationDialog", "XSD_TYPES"]

ROOT_CLASS = "sumo:Object"
XSD_TYPES = {"xsd:string": str, "xsd:float": float, "xsd:double": float, "xsd:decimal": float, "xsd:int": int,
             "xsd:integer": int, "xsd:long": int, "xsd:nonNegativeInteger": int, "xsd:boolean": bool,
             "rdf:JSON": dict}
TYPES = {"str": str, "float": float, "int": int, "bool": bool, "dict": dict, "list": list}
SPATIAL_RELATIONS = ("skiros:contain", "skiros:hasA")


def _short(uri):
    return uri.split(":", 1)[-1]


class _AsyncDialog(QDialog):
    """A dialog that asks the world model for its lists (answers after it closed are dropped)."""

    def __init__(self, backend, parent=None):
        super().__init__(parent)
        self.backend = backend
        self._open = True
        self.finished.connect(self._closed)
        self.status = QLabel("", self)
        self.status.setWordWrap(True)
        self.status.setStyleSheet("color:#6a6a6a;")

    def _closed(self, _result):
        self._open = False

    def _begin(self, title, width, header=None):
        """Title, width, the header line; returns (the dialog's layout, a form layout for the fields)."""
        self.setWindowTitle(title)
        self.setMinimumWidth(width)
        layout = QVBoxLayout(self)
        if header:
            layout.addWidget(QLabel(header, self))
        return layout, QFormLayout()

    def _finish(self, layout, form, accept):
        """Adds the form, the status line and OK/Cancel (OK calls ``accept``); returns the button box."""
        layout.addLayout(form)
        layout.addWidget(self.status)
        buttons = QDialogButtonBox(QDialogButtonBox.Ok | QDialogButtonBox.Cancel, self)
        buttons.accepted.connect(accept)
        buttons.rejected.connect(self.reject)
        layout.addWidget(buttons)
        return buttons

    def _accept(self):
        """OK: accepted only when ``result_values()`` reads; else its reason is shown."""
        try:
            self.result_values()
        except ValueError as exc:
            self.status.setStyleSheet("color:#a0201a;")
            self.status.setText(str(exc))
            return
        self.accept()

    def ask(self, fn, on_done, what):
        def done(result):
            if self._open:
                on_done(result)

        def failed(exc):
            if self._open:
                self.status.setStyleSheet("color:#a0201a;")
                self.status.setText(f"{what} failed: {exc}")

        self.backend.wm_call(fn, done, failed, what=what)


class AddElementDialog(_AsyncDialog):
    """New element in ``parent_element``: a type chosen down the ontology from sumo:Object, then a template
    individual of it (instanciated with its parts) or a new, empty individual.

    ``result()`` -> ``{"type", "template" (or ""), "label", "relation"}``.
    """

    def __init__(self, backend, parent_element, parent=None):
        super().__init__(backend, parent)
        self.parent_element = parent_element
        layout, form = self._begin("Add element", 460,
                                   f"New element in <b>{element_text(parent_element)}</b> ({parent_element.id})")
        self.relation = QComboBox(self)
        self.relation.addItems(SPATIAL_RELATIONS)
        form.addRow("Relation from the parent", self.relation)
        self._cascade_box = QWidget(self)
        self._cascade = QVBoxLayout(self._cascade_box)
        self._cascade.setContentsMargins(0, 0, 0, 0)
        form.addRow("Type", self._cascade_box)
        self.individual = QComboBox(self)
        self.individual.currentIndexChanged.connect(self._individual_changed)
        form.addRow("Individual", self.individual)
        self.label = QLineEdit(self)
        self.label.setPlaceholderText("a label (optional)")
        form.addRow("Label", self.label)
        self.buttons = self._finish(layout, form, self.accept)
        self._combos = []
        self._type = ""
        self._update_ok()
        self._add_level(ROOT_CLASS)

    @property
    def chosen_type(self):
        return self._type

    def _add_level(self, cls):
        combo = QComboBox(self)
        combo.setObjectName(f"typeLevel{len(self._combos)}")
        combo.addItem("(loading...)", "")
        combo.setEnabled(False)
        self._combos.append(combo)
        self._cascade.addWidget(combo)
        level = len(self._combos) - 1
        combo.currentIndexChanged.connect(lambda _i, level=level: self._level_changed(level))
        self.ask(lambda w: w.get_sub_classes(cls, recursive=False)[1:], lambda subs: self._fill_level(level, cls, subs),
                 f"the sub-classes of {cls}")

    def _fill_level(self, level, cls, subs):
        if level >= len(self._combos):
            return
        combo = self._combos[level]
        combo.blockSignals(True)
        combo.clear()
        if level == 0:
            combo.addItem("(choose a type)", "")
        else:
            combo.addItem(f"{_short(cls)} itself", cls)
        for sub in sorted(subs, key=lambda s: _short(s).lower()):
            combo.addItem(_short(sub), sub)
        combo.setEnabled(True)
        combo.blockSignals(False)
        if level == 0 and not subs:
            self.status.setText(f"The ontology has no sub-class of {cls}.")
        self._level_changed(level)

    def _level_changed(self, level):
        for combo in self._combos[level + 1:]:
            combo.deleteLater()
        del self._combos[level + 1:]
        combo = self._combos[level]
        cls = combo.currentData() or ""
        if level > 0 and not cls:
            cls = self._combos[level - 1].currentData() or ""
        self._set_type(cls)
        if cls and combo.currentIndex() > 0:
            self._add_level(cls)

    def select_type(self, level, cls):
        """Chooses ``cls`` at a level of the cascade; False while that level does not offer it (yet)."""
        if level >= len(self._combos):
            return False
        index = self._combos[level].findData(cls)
        if index < 0:
            return False
        self._combos[level].setCurrentIndex(index)
        return True

    def type_options(self, level):
        if level >= len(self._combos):
            return []
        combo = self._combos[level]
        return [combo.itemData(i) for i in range(combo.count()) if combo.itemData(i)]

    def _set_type(self, cls):
        if cls == self._type:
            return
        self._type = cls
        self.individual.clear()
        if cls:
            self.individual.addItem(f"new {_short(cls)}", "")
            self.ask(lambda w: sorted(i for i in w.get_individuals(cls, recursive=True) if not w.is_scene_element(i)),
                     lambda names, cls=cls: self._fill_individuals(cls, names), f"the templates of {cls}")
        self._update_ok()

    def _fill_individuals(self, cls, names):
        if cls != self._type:
            return
        for name in names:
            self.individual.addItem(f"template {name}", name)

    def templates(self):
        return [self.individual.itemData(i) for i in range(self.individual.count()) if self.individual.itemData(i)]

    def select_template(self, name):
        index = self.individual.findData(name)
        if index >= 0:
            self.individual.setCurrentIndex(index)
        return index >= 0

    def _individual_changed(self, _index):
        template = self.individual.currentData() or ""
        if template and not self.label.text():
            self.label.setPlaceholderText(template)

    def _update_ok(self):
        self.buttons.button(QDialogButtonBox.Ok).setEnabled(bool(self._type))

    def result_values(self):
        template = self.individual.currentData() or ""
        return {"type": self._type, "template": template, "label": self.label.text(),
                "relation": self.relation.currentText()}


class AddPropertyDialog(_AsyncDialog):
    """A property for an element: a datatype property of the ontology (or any key), its type and value.

    ``result_values()`` -> ``(key, values)``; raises ValueError when the value does not read as the type.
    """

    _known = None     # the ontology's datatype properties, asked once per process

    def __init__(self, backend, element, parent=None):
        super().__init__(backend, parent)
        self.element = element
        layout, form = self._begin("Add property", 440, f"Property of <b>{element_text(element)}</b> ({element.id})")
        self.key = QComboBox(self)
        self.key.setEditable(True)
        self.key.setInsertPolicy(QComboBox.NoInsert)
        self.key.currentTextChanged.connect(self._key_changed)
        form.addRow("Property", self.key)
        self.type = QComboBox(self)
        self.type.addItems(list(TYPES))
        form.addRow("Type", self.type)
        self.value = QLineEdit(self)
        form.addRow("Value", self.value)
        self.multi = QCheckBox("several values (a JSON list)", self)
        form.addRow("", self.multi)
        self._finish(layout, form, self._accept)
        if AddPropertyDialog._known is None:
            self.ask(lambda w: sorted(w.query_ontology("SELECT DISTINCT ?p WHERE { ?p rdf:type owl:DatatypeProperty . }")),
                     self._fill_keys, "the ontology's properties")
        else:
            self._fill_keys(AddPropertyDialog._known)

    def _fill_keys(self, keys):
        AddPropertyDialog._known = list(keys)
        text = self.key.currentText()
        self.key.blockSignals(True)
        self.key.clear()
        have = set(self.element.available_properties)
        self.key.addItems([k for k in keys if k not in have])
        self.key.setEditText(text)
        self.key.blockSignals(False)

    def _key_changed(self, key):
        if ":" in key and not key.endswith(":"):
            self.ask(lambda w: w.get_datatype(key), lambda dt, key=key: self._datatype(key, dt),
                     f"the datatype of {key}")

    def _datatype(self, key, datatype):
        if key != self.key.currentText() or datatype is None:
            return
        pytype = XSD_TYPES.get(datatype)
        if pytype is not None:
            self.type.setCurrentText(pytype.__name__)

    def result_values(self):
        key = self.key.currentText().strip()
        if not key:
            raise ValueError("give the property's name, e.g. skiros:Weight")
        if key in self.element.available_properties:
            raise ValueError(f"{key} exists already: edit it in the table")
        return key, parse_values(self.value.text(), TYPES[self.type.currentText()], self.multi.isChecked())


class AddRelationDialog(_AsyncDialog):
    """A relation between two scene elements (the selected one preselected as subject).

    ``result_values()`` -> ``(subject, predicate, object)``.
    """

    _known = None

    def __init__(self, backend, element, elements, parent=None):
        super().__init__(backend, parent)
        layout, form = self._begin("Add relation", 480)
        self.subject = QComboBox(self)
        self.predicate = QComboBox(self)
        self.predicate.setEditable(True)
        self.predicate.setInsertPolicy(QComboBox.NoInsert)
        self.object = QComboBox(self)
        for eid, e in sorted(elements.items(), key=lambda kv: (element_text(kv[1]).lower(), kv[0])):
            text = f"{element_text(e)}  [{eid}]"
            self.subject.addItem(text, eid)
            self.object.addItem(text, eid)
        self.subject.setCurrentIndex(max(0, self.subject.findData(element.id)))
        self.object.setCurrentIndex(-1)
        form.addRow("Subject", self.subject)
        form.addRow("Relation", self.predicate)
        form.addRow("Object", self.object)
        self._finish(layout, form, self._accept)
        self.predicate.addItems(list(SPATIAL_RELATIONS))
        if AddRelationDialog._known is None:
            self.ask(lambda w: sorted(w.query_ontology("SELECT DISTINCT ?p WHERE { ?p rdf:type owl:ObjectProperty . }")),
                     self._fill, "the ontology's relations")
        else:
            self._fill(AddRelationDialog._known)

    def _fill(self, predicates):
        AddRelationDialog._known = list(predicates)
        text = self.predicate.currentText()
        self.predicate.clear()
        self.predicate.addItems(list(SPATIAL_RELATIONS) + [p for p in predicates if p not in SPATIAL_RELATIONS])
        self.predicate.setEditText(text)

    def result_values(self):
        s, o, p = self.subject.currentData(), self.object.currentData(), self.predicate.currentText().strip()
        if not s or not o or not p:
            raise ValueError("choose a subject, a relation and an object")
        if s == o:
            raise ValueError("subject and object are the same element")
        return s, p, o


def exec_dialog(dialog):
    """Runs a dialog modally (window-modal: the rest of the application keeps updating)."""
    dialog.setWindowModality(Qt.WindowModal)
    return dialog.exec_()
