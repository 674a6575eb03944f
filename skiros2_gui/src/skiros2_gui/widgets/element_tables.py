"""The selected element's properties and relations, as editable tables whose values round-trip exactly."""

from __future__ import annotations

from python_qt_binding.QtCore import Qt, Signal
from python_qt_binding.QtGui import QBrush, QColor, QFont
from python_qt_binding.QtWidgets import QAbstractItemView, QHeaderView, QTableWidget, QTableWidgetItem

from skiros2_gui.core.values import format_values, parse_values, type_name

__all__ = ["PropertiesTable", "RelationsTable", "configure_table"]

KEY_ROLE = Qt.UserRole + 1
_READ_ONLY = QColor("#6a6a6a")


def configure_table(table, name, headers, modes, selection=QAbstractItemView.SingleSelection, rows=True):
    """The common set-up of the GUI's tables: headers, no row numbers, one resize mode per column
    (``"fit"`` or ``"stretch"``), the selection mode, whole-row selection and alternating colours."""
    table.setObjectName(name)
    table.setColumnCount(len(headers))
    table.setHorizontalHeaderLabels(headers)
    table.verticalHeader().hide()
    table.setSelectionMode(selection)
    if rows:
        table.setSelectionBehavior(QAbstractItemView.SelectRows)
        table.setAlternatingRowColors(True)
    for c, mode in enumerate(modes):
        table.horizontalHeader().setSectionResizeMode(
            c, QHeaderView.Stretch if mode == "stretch" else QHeaderView.ResizeToContents)


def _item(text, editable=False, tooltip=""):
    item = QTableWidgetItem(text)
    flags = Qt.ItemIsSelectable | Qt.ItemIsEnabled
    if editable:
        flags |= Qt.ItemIsEditable
    item.setFlags(flags)
    if tooltip:
        item.setToolTip(tooltip)
    return item


class PropertiesTable(QTableWidget):
    """ID, Type, Label, then the properties (sorted). Signals: ``edited(key, value)`` (``"label"`` with a str, or
    a property key with its new list of values), ``invalid(text)`` for input that does not read as the type."""

    edited = Signal(str, object)
    invalid = Signal(str)

    def __init__(self, parent=None):
        super().__init__(0, 3, parent)
        configure_table(self, "propertiesTable", ["Property", "Value", "Type"], ("fit", "stretch", "fit"))
        self._rows = []   # (key, text, type name, editable, checkable, multi, data type, protected, bool value)
        self._element = None
        self._pending = None
        self._loading = False
        self.itemChanged.connect(self._on_changed)

    @property
    def element(self):
        return self._element

    def show_element(self, e, protected=()):
        """Shows an Element (None: empty). Refreshing waits while a cell is being edited."""
        if self.state() == QAbstractItemView.EditingState:
            self._pending = (e, protected)
            return
        self._pending = None
        self._element = e
        rows = []
        if e is not None:
            rows += [("id", e.id, "", False, False, False, str, False, None),
                     ("type", e.type, "", False, False, False, str, False, None),
                     ("label", e.label, "str", True, False, False, str, False, None)]
            for key in sorted(e.available_properties):
                p = e.getProperty(key)
                dtype = p.dataType()
                multi = len(p.values) > 1
                checkable = dtype is bool and not multi
                text = "" if checkable else format_values(p.values, multi)
                rows.append((key, text, type_name(dtype) + (" list" if multi else ""), True, checkable, multi, dtype,
                             key in protected, p.value if checkable else None))
        if rows == self._rows:
            return
        self._rows = rows
        self._loading = True
        try:
            self.setRowCount(len(rows))
            for r, row in enumerate(rows):
                key, text, tname, editable, checkable, _multi, _dtype, protected, flag = row
                name = _item(key, tooltip="managed by a reasoner: it can be edited but not removed"
                             if protected else "")
                name.setData(KEY_ROLE, key)
                if r < 3:
                    font = QFont(name.font())
                    font.setBold(True)
                    name.setFont(font)
                if protected:
                    name.setForeground(QBrush(_READ_ONLY))
                self.setItem(r, 0, name)
                value = _item(text, editable and not checkable)
                if checkable:
                    value.setFlags(Qt.ItemIsSelectable | Qt.ItemIsEnabled | Qt.ItemIsUserCheckable)
                    value.setCheckState(Qt.Checked if flag else Qt.Unchecked)
                    value.setText("true" if flag else "false")
                if not editable:
                    value.setForeground(QBrush(_READ_ONLY))
                self.setItem(r, 1, value)
                self.setItem(r, 2, _item(tname))
        finally:
            self._loading = False

    def closeEditor(self, editor, hint):  # noqa: N802 - Qt's name
        super().closeEditor(editor, hint)
        if self._pending is not None:
            self.show_element(*self._pending)

    def selected_key(self):
        rows = {i.row() for i in self.selectedItems()}
        if not rows:
            return ""
        return self._rows[min(rows)][0] if min(rows) < len(self._rows) else ""

    def key_row(self, key):
        for r, row in enumerate(self._rows):
            if row[0] == key:
                return r
        return -1

    def _on_changed(self, item):
        if self._loading or item.column() != 1 or item.row() >= len(self._rows):
            return
        row = self._rows[item.row()]
        key, old_text, _tname, _editable, checkable, multi, dtype = row[:7]
        if checkable:
            value = item.checkState() == Qt.Checked
            self._loading = True
            item.setText("true" if value else "false")
            self._loading = False
            self.edited.emit(key, [value])
            return
        text = item.text()
        if key == "label":
            if text != old_text:
                self.edited.emit("label", text)
            return
        try:
            values = parse_values(text, dtype, multi)
        except ValueError as exc:
            self._loading = True
            item.setText(old_text)
            self._loading = False
            self.invalid.emit(f"{key}: {exc}")
            return
        if text != old_text:
            self.edited.emit(key, values)


class RelationsTable(QTableWidget):
    """Subject / Relation / Object of the element's relations ("-1", the element itself, shown as its id)."""

    def __init__(self, parent=None):
        super().__init__(0, 3, parent)
        configure_table(self, "relationsTable", ["Subject", "Relation", "Object"], ("stretch", "fit", "stretch"))
        self.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self._rows = []

    def show_relations(self, e, names=None):
        """Shows the relations of an Element; ``names`` maps ids to the text shown (label [id])."""
        names = names or {}
        rows = []
        if e is not None:
            for r in e.getRelations():
                s = e.id if r["src"] == "-1" else r["src"]
                o = e.id if r["dst"] == "-1" else r["dst"]
                rows.append((s, r["type"], o))
            rows.sort(key=lambda t: (t[0] != e.id, t[1], t[2]))
        shown = [(r, names.get(r[0], r[0]), names.get(r[2], r[2])) for r in rows]
        if shown == self._rows:
            return
        self._rows = shown
        self.setRowCount(len(rows))
        for i, (triple, s_text, o_text) in enumerate(shown):
            for c, text in enumerate((s_text, triple[1], o_text)):
                item = _item(text, tooltip=f"{triple[0]}  {triple[1]}  {triple[2]}")
                item.setData(KEY_ROLE, triple)
                if e is not None and triple[c] == e.id and c != 1:
                    font = QFont(item.font())
                    font.setBold(True)
                    item.setFont(font)
                self.setItem(i, c, item)

    def selected_relation(self):
        rows = sorted({i.row() for i in self.selectedItems()})
        return self._rows[rows[0]][0] if rows else None

    def relations(self):
        return [r[0] for r in self._rows]
