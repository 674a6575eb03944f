"""The selected node of a task: what it is, its parameters (the blackboard values while it runs, when "Show
running parameters" is on) and the history of its progress."""

from __future__ import annotations

import json
import time

from python_qt_binding.QtCore import Qt
from python_qt_binding.QtGui import QBrush, QColor
from python_qt_binding.QtWidgets import (
    QAbstractItemView,
    QGroupBox,
    QLabel,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

import skiros2_common.ros.utils as utils
from skiros2_gui.core.graph import STATE_COLOURS
from skiros2_gui.core.progress import state_name
from skiros2_gui.core.values import format_values

from .element_tables import configure_table

__all__ = ["NodePanel", "param_rows"]


def param_rows(params):
    """``[(key, value text, type)]`` of a node's parameters (their JSON texts, as the progress carries them)."""
    rows = []
    for text in params or ():
        try:
            p = utils.json2param(json.loads(text))
        except (ValueError, utils.DeserializationError) as exc:
            rows.append(("?", f"unreadable parameter: {exc}", ""))
            continue
        rows.append((p.key, format_values(p.values, len(p.values) > 1), p.dataType().__name__))
    return rows


def _table(headers, parent):
    table = QTableWidget(0, len(headers), parent)
    configure_table(table, "", headers, ["fit"] * (len(headers) - 1) + ["stretch"])
    table.setEditTriggers(QAbstractItemView.NoEditTriggers)
    return table


class NodePanel(QWidget):
    """Shows one node of a TaskProgress (:meth:`show_node`)."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("nodePanel")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        self.title = QLabel("Select a node of a task to see its parameters and progress.", self)
        self.title.setWordWrap(True)
        self.title.setTextInteractionFlags(Qt.TextSelectableByMouse)
        layout.addWidget(self.title)
        split = QSplitter(Qt.Horizontal, self)
        params_box = self.params_box = QGroupBox("Parameters", split)
        pl = QVBoxLayout(params_box)
        self.params = _table(["Parameter", "Value", "Type"], params_box)
        pl.addWidget(self.params, 1)
        history_box = QGroupBox("Progress history", split)
        hl = QVBoxLayout(history_box)
        self.history = _table(["Time", "State", "Code", "Message"], history_box)
        hl.addWidget(self.history, 1)
        split.setSizes([360, 520])
        for table in (self.params, self.history):
            table.setMinimumHeight(60)
        layout.addWidget(split, 1)
        self._shown = None

    def show_node(self, task, node_id):
        """Shows ``node_id`` of ``task`` (-1: the task's root); None clears."""
        node = None
        if task is not None:
            if node_id == -1:
                node = task.root
            else:
                node = task.nodes.get(node_id)
        if node is None:
            key = None
        else:
            entries = task.history.get(node.id, ())
            key = (task.key, node.id, node.state, node.progress_code, node.message, node.params, len(entries),
                   entries[-1][0] if entries else None)
        if key == self._shown:
            return
        self._shown = key
        if node is None:
            self.title.setText("Select a node of a task to see its parameters and progress.")
            self.params.setRowCount(0)
            self.history.setRowCount(0)
            return
        processor = f" · processor <code>{node.processor}</code>" if node.processor else " · primitive"
        self.title.setText(f"<b>{node.label}</b> ({node.type}){processor} · node {node.id} of task {task.task_id} on "
                           f"{task.robot} · <b>{state_name(node.state)}</b>")
        rows = param_rows(node.params)
        self.params_box.setTitle("Parameters" if node.params is not None else
                                 "Parameters (turn on 'Show running parameters')")
        self.params.setRowCount(len(rows))
        for r, row in enumerate(rows):
            for c, text in enumerate(row):
                item = QTableWidgetItem(text)
                item.setToolTip(text)
                self.params.setItem(r, c, item)
        entries = task.history_of(node.id)
        self.history.setRowCount(len(entries))
        for r, e in enumerate(reversed(entries)):
            clock = time.strftime("%H:%M:%S", time.localtime(e.wall_time)) + f".{int(e.wall_time % 1 * 1000):03d}"
            fill, text = STATE_COLOURS.get(e.state, STATE_COLOURS[4])
            cells = (clock, state_name(e.state), str(e.progress_code), e.message)
            for c, value in enumerate(cells):
                item = QTableWidgetItem(value)
                if c == 1:
                    item.setBackground(QBrush(QColor(fill)))
                    item.setForeground(QBrush(QColor(text)))
                if c == 3:
                    item.setToolTip(value)
                self.history.setItem(r, c, item)
