"""The selected skill's parameters, each edited by its type.

bool: a check box; an Element parameter: the world-model elements that match its template (read off the
GUI thread when the skill is selected), with "(none)" for an optional one; numbers, text, lists and dicts:
their exact text (:mod:`skiros2_gui.core.values`). Required parameters are always shown, optional ones
with "Advanced", inferred ones as "inferred" (the skill manager grounds them from the world model).
"""

from __future__ import annotations

from python_qt_binding.QtCore import Qt, Signal
from python_qt_binding.QtGui import QBrush, QColor, QFont
from python_qt_binding.QtWidgets import (
    QAbstractItemView,
    QCheckBox,
    QComboBox,
    QHBoxLayout,
    QLineEdit,
    QTableWidget,
    QTableWidgetItem,
    QWidget,
)

from skiros2_common.core.params import ParamTypes
from skiros2_common.core.world_element import Element
from skiros2_gui.core.values import format_values, parse_values, type_name

from .element_tables import configure_table

__all__ = ["ParamTable"]

IMPLICIT = ("Robot",)         # set by the skill manager (its robot): not shown
_KIND = {ParamTypes.Required: "required", ParamTypes.Optional: "optional", ParamTypes.Inferred: "inferred"}


def _ro(text, italic=False, grey=False, tooltip=""):
    item = QTableWidgetItem(text)
    item.setFlags(Qt.ItemIsEnabled)
    if italic:
        font = QFont(item.font())
        font.setItalic(True)
        item.setFont(font)
    if grey:
        item.setForeground(QBrush(QColor("#707070")))
    if tooltip:
        item.setToolTip(tooltip)
    return item


def _element_text(e):
    if not e.id:
        return f"any {e.type}" + (f" '{e.label}'" if e.label else "")
    return f"{e.label}  [{e.id}]" if e.label and e.label != e.id else e.id


class ParamTable(QTableWidget):
    """Columns Parameter / Value / Kind. ``elements_wanted(key, template)`` asks for the candidates of an Element
    parameter (answer with :meth:`set_candidates`)."""

    elements_wanted = Signal(str, object)

    def __init__(self, parent=None):
        super().__init__(0, 3, parent)
        configure_table(self, "paramTable", ["Parameter", "Value", "Kind"], ("fit", "stretch", "fit"),
                        selection=QAbstractItemView.NoSelection, rows=False)
        self.holder = None
        self.advanced = False
        self._editors = {}        # key -> editor widget
        self._keys = []

    # --- content ------------------------------------------------------------------------------------
    def set_skill(self, holder, advanced=None):
        """Shows a SkillHolder's parameters (None: empty). Values typed so far for another skill are dropped."""
        if advanced is not None:
            self.advanced = bool(advanced)
        self.holder = holder
        self._editors = {}
        self._keys = []
        self.setRowCount(0)
        if holder is None:
            return
        rows = []
        for key, p in holder.ph.items():
            if key in IMPLICIT:
                continue
            if p.paramType == ParamTypes.Optional and not self.advanced:
                continue
            rows.append((key, p))
        self.setRowCount(len(rows))
        for r, (key, p) in enumerate(rows):
            self._keys.append(key)
            name = _ro(key, tooltip=p.description or key)
            if p.paramType == ParamTypes.Required:
                font = QFont(name.font())
                font.setBold(True)
                name.setFont(font)
            self.setItem(r, 0, name)
            kind = _KIND.get(p.paramType, "")
            self.setItem(r, 2, _ro(f"{kind} · {type_name(p.dataType())}", italic=True, grey=True))
            if p.paramType == ParamTypes.Inferred:
                template = p.default if p.dataTypeIs(Element) else None
                text = f"inferred: {_element_text(template)}" if template is not None else "inferred"
                self.setItem(r, 1, _ro(text, italic=True, grey=True,
                                       tooltip="the skill manager grounds it from the world model"))
                continue
            editor = self._make_editor(key, p)
            self._editors[key] = editor
            self.setCellWidget(r, 1, editor)
        self.resizeRowsToContents()

    def _make_editor(self, key, p):
        if p.dataTypeIs(Element):
            combo = QComboBox(self)
            combo.setObjectName(f"param_{key}")
            template = p.default or (p.value if p.values else Element("sumo:Object"))
            current = p.value if p.values and p.value.id else None
            if p.paramType == ParamTypes.Optional:
                combo.addItem("(none)", None)
            if current is not None:
                combo.addItem(_element_text(current), current)
            combo.addItem("(reading the world model...)", "loading")
            combo.setToolTip(f"elements matching {template.type}" + (f" '{template.label}'" if template.label else ""))
            self.elements_wanted.emit(key, template)
            return combo
        if p.dataType() is bool and len(p.values) <= 1:
            box = QCheckBox(self)
            box.setObjectName(f"param_{key}")
            box.setChecked(bool(p.value))
            holder = QWidget(self)
            layout = QHBoxLayout(holder)
            layout.setContentsMargins(6, 0, 0, 0)
            layout.addWidget(box)
            holder.check = box
            return holder
        line = QLineEdit(self)
        line.setObjectName(f"param_{key}")
        multi = len(p.values) > 1
        line.setText(format_values(p.values, multi))
        line.setProperty("multi", multi)
        dtype = p.dataType()
        hint = {float: "a number", int: "an integer", str: "text", dict: "a JSON object", list: "a JSON list"}
        line.setPlaceholderText(hint.get(dtype, type_name(dtype)) + (" (a JSON list of values)" if multi else ""))
        line.textChanged.connect(lambda _t, line=line: line.setStyleSheet(""))
        return line

    def set_candidates(self, key, elements):
        """Fills an Element parameter's list (the answer to ``elements_wanted``)."""
        combo = self._editors.get(key)
        if not isinstance(combo, QComboBox):
            return
        current = combo.currentData()
        keep_id = current.id if isinstance(current, Element) else None
        combo.blockSignals(True)
        index = combo.findData("loading")
        if index >= 0:
            combo.removeItem(index)
        have = {combo.itemData(i).id for i in range(combo.count()) if isinstance(combo.itemData(i), Element)}
        for e in elements:
            if e.id not in have:
                combo.addItem(_element_text(e), e)
        if combo.count() == 0:
            combo.addItem("(no matching element in the world model)", None)
        if keep_id:
            for i in range(combo.count()):
                data = combo.itemData(i)
                if isinstance(data, Element) and data.id == keep_id:
                    combo.setCurrentIndex(i)
        combo.blockSignals(False)

    def candidates(self, key):
        combo = self._editors.get(key)
        if not isinstance(combo, QComboBox):
            return []
        return [combo.itemData(i) for i in range(combo.count()) if isinstance(combo.itemData(i), Element)]

    def editor(self, key):
        return self._editors.get(key)

    def keys(self):
        return list(self._keys)

    # --- values -------------------------------------------------------------------------------------
    def collect(self):
        """A copy of the holder with the values shown.

        Raises:
            ValueError: values that do not read as their type, or required ones missing (all named).
        """
        if self.holder is None:
            raise ValueError("no skill selected")
        holder = self.holder.copy()
        problems = []
        for key, editor in self._editors.items():
            p = holder.ph[key]
            if isinstance(editor, QComboBox):
                data = editor.currentData()
                if isinstance(data, Element):
                    p.setValues([data])
                elif p.paramType == ParamTypes.Required:
                    problems.append(f"{key}: choose an element")
                continue
            if hasattr(editor, "check"):
                p.setValues([editor.check.isChecked()])
                continue
            try:
                values = parse_values(editor.text(), p.dataType(), bool(editor.property("multi")))
            except ValueError as exc:
                editor.setStyleSheet("background:#fde2df;")
                problems.append(f"{key}: {exc}")
                continue
            if not values and p.paramType == ParamTypes.Required:
                editor.setStyleSheet("background:#fde2df;")
                problems.append(f"{key}: a value is required")
                continue
            p.setValues(values if values else None)
        if problems:
            raise ValueError("; ".join(problems))
        return holder
